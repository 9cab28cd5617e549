"""The networks' data path: whole batches.

skorch's default iteration indexes its Dataset one sample at a time and stacks the
samples (default_collate); the networks instead index the window tensor once per batch
(one gather per shuffled batch, a view per sequential one), as a plain PyTorch loop does.
"""

from __future__ import annotations

import numpy as np
import torch
from skorch.dataset import Dataset
from torch.utils.data import DataLoader, Sampler, Subset

#: DataLoader parameters that replace the batching itself: with any of them set by the
#: user, skorch's own per-sample iteration is used.
_CUSTOM_BATCHING = frozenset({"sampler", "batch_sampler", "collate_fn"})


def as_tensor(array) -> torch.Tensor:
    """A torch view of a numpy array (a copy only if torch cannot share its memory)."""
    if isinstance(array, torch.Tensor):
        return array
    array = np.asarray(array)
    shareable = array.flags.writeable and array.dtype.isnative and all(
        stride >= 0 for stride in array.strides)
    return torch.from_numpy(array if shareable else np.array(array))


class WindowDataset(Dataset):
    """skorch's :class:`~skorch.dataset.Dataset` over arrays ``X`` (and ``y``) that also
    returns a whole batch at once for an index tensor or a slice.

    The arrays stay what skorch's helpers read (``.X``, ``.y``); torch views of them
    (``torch.from_numpy``, no copy) serve the batches.
    """

    def __init__(self, X, y=None, length=None):
        super().__init__(X, y, length=length)
        self.X_tensor = as_tensor(X)
        self.y_tensor = None if y is None else as_tensor(y)

    def batch(self, index):
        """``(X[index], y[index])``; without ``y``, zeros as skorch's Dataset returns."""
        X = self.X_tensor[index]
        y = self.y_tensor[index] if self.y_tensor is not None else torch.zeros(len(X), 1)
        return X, y


def batch_loader(dataset, batch_size, loader_params) -> DataLoader | None:
    """A DataLoader over whole batches of ``dataset``, or None where skorch's own
    per-sample iteration applies (datasets of other kinds, a user-set sampler,
    batch_sampler or collate_fn).

    ``loader_params`` are the net's ``iterator_train__*`` / ``iterator_valid__*``
    parameters: ``batch_size`` (else ``batch_size``; -1 is the whole set), ``shuffle``,
    ``drop_last``, ``generator`` and the other DataLoader parameters act as in skorch's own
    DataLoader, on the same random stream, so that the batches are the same ones.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.arange(10, dtype="float32").reshape(5, 1, 2)
    >>> loader = batch_loader(WindowDataset(X, np.arange(5)), 2, {})
    >>> [y.tolist() for _, y in loader]
    [[0, 1], [2, 3], [4]]
    """
    rows = _batched(dataset)
    kwargs = dict(loader_params)
    if rows is None or _CUSTOM_BATCHING & kwargs.keys():
        return None
    batch_size = kwargs.pop("batch_size", batch_size)
    batch_size = len(rows) if batch_size == -1 else batch_size
    sampler = _Batches(len(rows), max(batch_size, 1), kwargs.pop("shuffle", False),
                       kwargs.pop("drop_last", False), kwargs.get("generator"))
    return DataLoader(rows, batch_size=None, sampler=sampler, **kwargs)


def _batched(dataset) -> _Rows | None:
    """The rows of ``dataset`` as whole batches, or None for datasets of other kinds.

    Takes the networks' own datasets, skorch's ValidSplit subsets of them and plain skorch
    Datasets of arrays (e.g. ``predefined_split(Dataset(X, y))``).
    """
    rows = None
    if isinstance(dataset, Subset) and isinstance(dataset.dataset, WindowDataset):
        rows = torch.as_tensor(np.asarray(dataset.indices, dtype=np.int64))
        dataset = dataset.dataset
    elif type(dataset) is Dataset and _is_array(dataset.X) and (
            dataset.y is None or _is_array(dataset.y)):
        dataset = WindowDataset(dataset.X, dataset.y)
    return _Rows(dataset, rows) if isinstance(dataset, WindowDataset) else None


def _is_array(data) -> bool:
    return isinstance(data, (np.ndarray, torch.Tensor))


class _Rows(torch.utils.data.Dataset):
    """Batches of some rows of a :class:`WindowDataset` (all of them if ``rows`` is None):
    ``rows_dataset[batch]`` for an index tensor or a slice into those rows."""

    def __init__(self, dataset: WindowDataset, rows: torch.Tensor | None):
        self.dataset, self.rows = dataset, rows

    def __len__(self):
        return len(self.dataset) if self.rows is None else len(self.rows)

    def __getitem__(self, batch):
        return self.dataset.batch(batch if self.rows is None else self.rows[batch])


class _Batches(Sampler):
    """Batches of ``range(n)``: index tensors of one random permutation per pass (drawn as
    :class:`torch.utils.data.RandomSampler` draws it, so the batches are those of
    ``DataLoader(shuffle=True)``), or consecutive slices."""

    def __init__(self, n, batch_size, shuffle, drop_last, generator=None):
        self.n, self.batch_size, self.shuffle = n, batch_size, shuffle
        self.drop_last, self.generator = drop_last, generator

    def __len__(self):
        full, rest = divmod(self.n, self.batch_size)
        return full + (1 if rest and not self.drop_last else 0)

    def __iter__(self):
        order = torch.randperm(self.n, generator=self._generator()) if self.shuffle else None
        for start in range(0, len(self) * self.batch_size, self.batch_size):
            stop = min(start + self.batch_size, self.n)
            yield order[start:stop] if order is not None else slice(start, stop)

    def _generator(self):
        if self.generator is not None:
            return self.generator
        seed = int(torch.empty((), dtype=torch.int64).random_().item())  # as RandomSampler
        return torch.Generator().manual_seed(seed)

