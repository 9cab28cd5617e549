"""A window module as a deployment bundle's model graph: nodes and the arrays they name.

The package's own torch modules describe themselves (``runtime_node(graph, x)``: Hydra's
features, the heads' layers, the decision output, the inference module, the wrappers of
:mod:`skcontact.deployment`, a ChannelScaler's affine map); any other module (a network,
MiniRocket's or MultiRocket's features) becomes a ``torchscript`` node, traced. The node
kinds are those of ``docs/bundle-schema.md``.
"""

from __future__ import annotations

import io
import warnings

import numpy as np
import torch

#: dtypes an array of the graph may have (``weights.bin`` holds them little-endian).
ARRAY_DTYPES = ("float32", "float64", "int64")
#: Byte alignment of each array in ``weights.bin``.
ALIGNMENT = 64


class RuntimeGraph:
    """Builds the model graph of a bundle: walks a torch module into nodes, collects the
    arrays they name and the TorchScript files of the modules that do not describe
    themselves.

    A module describes itself with ``runtime_node(graph, x) -> dict``, ``x`` being an
    example input (float32, batch 1); it adds its arrays with :meth:`array` and its
    children's nodes with :meth:`node` / :meth:`nodes`.

    Attributes
    ----------
    arrays : dict of str to ndarray
        The arrays the nodes name, in the order they were added.
    scripted : dict of str to bytes
        TorchScript files of the ``torchscript`` nodes (file name -> ``torch.jit.save``
        bytes).
    prefix : str
        Put before every array name added (a cascade's ``exit0/``, ``exit1/``, … walk its
        exits into one graph, so their arrays share one ``weights.bin``); "" at first.

    Examples
    --------
    >>> import torch
    >>> from skcontact.classifiers.convolution_based import LinearLayer, SignedSqrt
    >>> graph = RuntimeGraph()
    >>> module = torch.nn.Sequential(SignedSqrt(), LinearLayer(4, 2))
    >>> graph.nodes(list(module), torch.zeros(1, 4))[1]["op"], sorted(graph.arrays)
    ('linear', ['linear.bias', 'linear.weight'])
    """

    def __init__(self):
        self.arrays: dict[str, np.ndarray] = {}
        self.scripted: dict[str, bytes] = {}
        self.prefix = ""

    def array(self, name: str, value) -> dict:
        """Add an array (a tensor or ndarray of :data:`ARRAY_DTYPES`) under
        :attr:`prefix` + ``name`` (made unique with ``.1``, ``.2``, … when taken); returns
        ``{"array": name}``."""
        name = self.prefix + name
        if torch.is_tensor(value):
            value = value.detach().cpu().numpy()
        value = np.ascontiguousarray(value)
        if value.dtype.name not in ARRAY_DTYPES:
            raise TypeError(f"array {name!r} has dtype {value.dtype}; a bundle holds "
                            f"{ARRAY_DTYPES} only")
        unique, i = name, 0
        while unique in self.arrays:
            i += 1
            unique = f"{name}.{i}"
        self.arrays[unique] = value.copy()
        return {"array": unique}

    def node(self, module: torch.nn.Module, x: torch.Tensor) -> tuple[dict, torch.Tensor]:
        """The node of ``module`` on input ``x`` and its output on ``x``."""
        with torch.no_grad():
            y = module(x)
        describe = getattr(module, "runtime_node", None)
        node = describe(self, x) if callable(describe) else self._torchscript(module, x, y)
        return node, y

    def nodes(self, modules, x: torch.Tensor) -> list[dict]:
        """The nodes of modules applied one after another to ``x`` (a chain's steps)."""
        steps = []
        for module in modules:
            node, x = self.node(module, x)
            steps.append(node)
        return steps

    def _torchscript(self, module, x, y) -> dict:
        file = "model.pt" if not self.scripted else f"model_{len(self.scripted)}.pt"
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore", torch.jit.TracerWarning)
            warnings.simplefilter("ignore", DeprecationWarning)  # TorchScript, torch 2.13
            frozen = torch.jit.freeze(torch.jit.trace(module.eval(), x))
            buffer = io.BytesIO()
            torch.jit.save(frozen, buffer)
        self.scripted[file] = buffer.getvalue()
        return {"op": "torchscript", "file": file, "input": list(x.shape[1:]),
                "output": list(y.shape[1:]), "module": type(module).__name__}

    def layout(self) -> tuple[dict, bytes]:
        """The manifest's ``arrays`` (dtype, shape, byte offset) and ``weights.bin``: the
        arrays little-endian, one after another, each at a multiple of :data:`ALIGNMENT`."""
        table, chunks, offset = {}, [], 0
        for name, value in self.arrays.items():
            data = value.astype(value.dtype.newbyteorder("<"), copy=False).tobytes()
            table[name] = {"dtype": value.dtype.name, "shape": list(value.shape),
                           "offset": offset}
            padding = -len(data) % ALIGNMENT
            chunks += [data, b"\0" * padding]
            offset += len(data) + padding
        return table, b"".join(chunks)


def model_graph(module: torch.nn.Module, input_shape,
                graph: RuntimeGraph | None = None) -> tuple[dict, RuntimeGraph]:
    """The graph of a window module whose windows have ``input_shape`` (n_channels,
    length), and the :class:`RuntimeGraph` holding its arrays and TorchScript files
    (``graph``, to add to one already holding others', e.g. a cascade's earlier exits).

    Examples
    --------
    >>> import torch
    >>> node, graph = model_graph(torch.nn.Softmax(dim=-1), (2, 3))
    >>> node["op"], node["input"], node["output"], list(graph.scripted)
    ('torchscript', [2, 3], [2, 3], ['model.pt'])
    """
    example = torch.zeros((1, *input_shape), dtype=torch.float32)
    graph = RuntimeGraph() if graph is None else graph
    node, _ = graph.node(module.eval(), example)
    return node, graph


def iter_nodes(node: dict):
    """Every node of a graph, depth first (``steps``, ``members``, ``inner``).

    Examples
    --------
    >>> graph = {"op": "chain", "steps": [{"op": "signed_sqrt"}, {"op": "onehot",
    ...          "inner": {"op": "linear"}, "n_classes": 2}]}
    >>> [n["op"] for n in iter_nodes(graph)]
    ['chain', 'signed_sqrt', 'onehot', 'linear']
    """
    yield node
    for child in [*node.get("steps", ()), *node.get("members", ()),
                  *([node["inner"]] if "inner" in node else [])]:
        yield from iter_nodes(child)
