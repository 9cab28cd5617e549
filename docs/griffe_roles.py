"""Griffe extension for the API reference: skcontact's docstrings in Markdown.

skcontact's docstrings are numpydoc with Sphinx roles (``:class:`ContactWindows```,
``:meth:`~skcontact.ContactClassifier.fit```, ``:data:`SIGNALS```). mkdocstrings renders
docstrings as Markdown, where a role would show up verbatim. This extension rewrites each
role into

* a link to the object's entry in the API reference when the target is an object of
  skcontact (resolved the way Sphinx would: relative to the class, the module, its
  parent packages, then the top-level package). It is an *optional* cross-reference: it
  becomes plain code where the reference pages do not render the target (a private
  helper, an undocumented constant);
* plain code (``name``) for anything else (scikit-learn, skorch, torch ...), since the
  build runs offline and fetches no other project's inventory.

It also fills in the docstrings that static analysis cannot see: those the networks build
at import time (``__doc__`` assembled from shared parts) and the ``#:`` comments above
module constants.
"""

from __future__ import annotations

import html
import importlib
import inspect
import re

import griffe

ROLE = re.compile(
    r":(?:py:)?(?:class|func|meth|attr|data|mod|obj|exc|const|func)s?:`(?P<body>[^`]+)`"
)
PACKAGE = "skcontact"


class SphinxRoles(griffe.Extension):
    """Turn Sphinx roles into autorefs links (see the module docstring)."""

    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        if pkg.path != PACKAGE:
            return
        for obj in _walk(pkg):
            _runtime_docstring(obj)
            _comment_docstring(obj)
            if obj.docstring is not None:
                obj.docstring.value = _rewrite(obj.docstring.value, obj, pkg)


def _walk(obj, seen=None):
    seen = set() if seen is None else seen
    if obj.path in seen:
        return
    seen.add(obj.path)
    yield obj
    for member in obj.members.values():
        if member.is_alias:
            continue
        yield from _walk(member, seen)


def _runtime_docstring(obj) -> None:
    """Take the docstring from the imported object when the source has none."""
    if obj.docstring is not None or not (obj.is_class or obj.is_function):
        return
    if obj.name.startswith("_") or obj.parent is None or not obj.parent.is_module:
        return
    try:
        runtime = getattr(importlib.import_module(obj.parent.path), obj.name)
    except Exception:  # an optional dependency missing: leave it
        return
    doc = inspect.getdoc(runtime)
    own = runtime.__dict__.get("__doc__") if inspect.isclass(runtime) else runtime.__doc__
    if doc and own:
        obj.docstring = griffe.Docstring(doc, parent=obj)


def _comment_docstring(obj) -> None:
    """A module constant's ``#:`` comment lines (Sphinx autodoc style) as its docstring."""
    if obj.docstring is not None or not obj.is_attribute or not obj.parent.is_module:
        return
    try:
        lines = obj.parent.lines
    except Exception:
        return
    index = (obj.lineno or 0) - 2  # the line above, 0-based
    comment = []
    while index >= 0 and lines[index].lstrip().startswith("#:"):
        comment.insert(0, lines[index].lstrip()[2:].strip())
        index -= 1
    if comment:
        obj.docstring = griffe.Docstring("\n".join(comment), parent=obj)


def _target(pkg: griffe.Module, path: str) -> str | None:
    """Canonical path of the skcontact object ``path`` names, or None."""
    if path == PACKAGE:
        return PACKAGE
    if not path.startswith(PACKAGE + "."):
        return None
    try:
        target = pkg[path[len(PACKAGE) + 1 :]]
        if target.is_alias:
            target = target.final_target
    except Exception:  # unknown member, or an alias to another package
        return None
    return target.path if target.path.startswith(PACKAGE) else None


def _candidates(name: str, obj):
    if name.startswith(PACKAGE + ".") or name == PACKAGE:
        yield name
        return
    scope = obj if (obj.is_class or obj.is_module) else obj.parent
    while scope is not None:
        yield f"{scope.path}.{name}"
        scope = scope.parent
    yield f"{PACKAGE}.{name}"


def _resolve(name: str, obj, pkg) -> str | None:
    for path in _candidates(name, obj):
        target = _target(pkg, path)
        if target:
            return target
    return None


def _rewrite(text: str, obj, pkg) -> str:
    def replace(match: re.Match) -> str:
        body = match["body"].strip()
        explicit = re.fullmatch(r"(?P<title>.+?)\s*<(?P<target>[^>]+)>", body)
        if explicit:
            title, target = explicit["title"], explicit["target"]
        else:
            target = body.lstrip("~.")
            title = target.rsplit(".", 1)[-1] if body.startswith("~") else target
        target = target.lstrip("~.").removesuffix("()")
        path = _resolve(target, obj, pkg)
        if not path:
            return f"`{title}`"
        code = f"<code>{html.escape(title)}</code>"
        return f'<autoref identifier="{path}" optional>{code}</autoref>'

    return ROLE.sub(replace, text)
