"""MkDocs hooks of the skcontact site (``hooks:`` in ``mkdocs.yml``).

* ``benchmarks/results/`` is embedded where a page says so, always from the committed
  files, so that the site shows the results as they are now:

  ``<!-- results: NAME.md | command -->``
      the file's content (its title a section with the anchor ``res-NAME``, its headings
      demoted), or "pending" with the command that writes it when the file is missing;
      a name with a folder is a path from the repository's root instead
      (``verification/results/fuzz.md``: the verification scripts' reports);
  ``<!-- results-figure: NAME.png | caption -->``
      the figure, or "pending";
  ``<!-- results-others -->``
      every result file that no marker named.

  Non-Markdown result files are copied to ``benchmarks/results/`` of the site, and links
  in any page to ``../benchmarks/results/NAME.md`` (how the pages link to them on GitHub)
  lead to the embedded section, links to other result files to the copied file.
* ``<!-- examples-gallery -->`` becomes one section per script of ``examples/``: its
  docstring, how to run it and its source.
* ``<!-- cli-help -->`` becomes the ``--help`` of ``skcontact`` and of every command.
* ``<!-- include: PATH -->`` is replaced by that file, PATH relative to ``docs/``:
  ``snippets/NAME.md`` (tables that ``docs/figures.py`` writes beside its figures, so that
  text and figure agree) or ``../CHANGELOG.md`` (the changelog page).
"""

from __future__ import annotations

import ast
import io
import logging
import os
import re
from contextlib import redirect_stdout
from pathlib import Path

from mkdocs.structure.files import File

log = logging.getLogger("mkdocs.hooks.skcontact")

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
EXAMPLES = ROOT / "examples"
SITE_RESULTS = "benchmarks/results"

#: Gallery order; scripts not listed follow in name order.
EXAMPLE_ORDER = (
    "quickstart", "own_arrays", "tune_with_optuna", "grid_search", "baselines", "streaming",
    "sim_to_real",
)  # fmt: skip

MARKER = re.compile(r"<!--\s*(?P<kind>results-figure|results-others|results|examples-gallery"
                    r"|cli-help|include)\s*:?\s*(?P<args>.*?)\s*-->")
RESULT_LINK = re.compile(
    r"\]\((?:\.\./)+benchmarks/results/(?P<name>[^)#\s]+)(?P<anchor>#[^)\s]*)?\)"
)
EXAMPLE_LINK = re.compile(r"\]\((?:\.\./)+examples/(?P<stem>[\w-]+)\.py\)")
FENCE = re.compile(r"^\s*(```|~~~)")

# -- files -------------------------------------------------------------------------------
def on_files(files, config, **kwargs):
    if RESULTS.is_dir():
        for path in sorted(RESULTS.iterdir()):
            if path.is_file() and path.suffix != ".md":
                files.append(File.generated(
                    config, f"{SITE_RESULTS}/{path.name}", abs_src_path=str(path)))
    return files


# -- pages -------------------------------------------------------------------------------
def on_page_markdown(markdown, page, config, files, **kwargs):
    depth = page.file.src_uri.count("/")
    up = "../" * depth
    state = {"used": set()}

    def results_link(match):
        name, anchor = match["name"], match["anchor"] or ""
        if name.endswith(".md"):
            return f"]({up}results.md#res-{_slug(name)})"
        return f"]({up}{SITE_RESULTS}/{name}{anchor})"

    markdown = RESULT_LINK.sub(results_link, markdown)
    markdown = EXAMPLE_LINK.sub(lambda m: f"]({up}examples.md#{m['stem']})", markdown)

    def expand(match):
        kind, args = match["kind"], [a.strip() for a in match["args"].split("|")]
        if kind == "results":
            state["used"].add(args[0])
            return _result_section(args[0], args[1] if len(args) > 1 else "", up)
        if kind == "results-figure":
            state["used"].add(args[0])
            return _result_figure(args[0], args[1] if len(args) > 1 else args[0], up)
        if kind == "results-others":
            return _other_results(state["used"], up)
        if kind == "include":
            return (Path(config["docs_dir"]) / args[0]).read_text(encoding="utf-8")
        if kind == "examples-gallery":
            return _gallery()
        return _cli_help()

    return MARKER.sub(expand, markdown)


def _slug(name: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", Path(name).stem.lower()).strip("-")


def _shown_path(name: str) -> str:
    """Where a marker's result file is, from the repository's root."""
    return name if "/" in name else f"benchmarks/results/{name}"


def _pending(name: str, command: str) -> str:
    how = f" It is written by `{command}`." if command else ""
    return (f'!!! note "Pending"\n    `{_shown_path(name)}` is not committed yet, so '
            f"there is nothing to show here.{how}\n")


def _result_section(name: str, command: str, up: str) -> str:
    path = ROOT / _shown_path(name)
    anchor = f"res-{_slug(name)}"
    if not path.is_file():
        return f"### `{name}` (pending) {{#{anchor}}}\n\n{_pending(name, command)}"
    lines = path.read_text(encoding="utf-8").splitlines()
    title = Path(name).stem
    if lines and lines[0].startswith("# "):
        title, lines = lines[0][2:].strip(), lines[1:]
    body, fenced = [], False
    for line in lines:
        if FENCE.match(line):
            fenced = not fenced
        elif not fenced and re.match(r"#{1,4} ", line):
            line = "##" + line
        body.append(line)
    text = "\n".join(body).strip()
    # relative links of the result file point at its neighbours in benchmarks/results/:
    # another result page is a section of this page, a figure or table a site file
    text = re.sub(r"(\]\()(?![a-z]+:|/|#|\.\./)([^)\s]+\))", rf"\1{up}{SITE_RESULTS}/\2", text)
    text = re.sub(rf"\]\({re.escape(up + SITE_RESULTS)}/([^)\s#/]+)\.md\)",
                  lambda m: f"]({up}results.md#res-{_slug(m[1])})", text)
    source = f"*From `{_shown_path(name)}`*"
    return f"### {title} {{#{anchor}}}\n\n{source}\n\n{text}\n"


def _result_figure(name: str, caption: str, up: str) -> str:
    if not (RESULTS / name).is_file():
        return _pending(name, "")
    return f"![{caption}]({up}{SITE_RESULTS}/{name})\n\n*{caption}* (`benchmarks/results/{name}`)\n"


def _other_results(used: set[str], up: str) -> str:
    others = [p.name for p in sorted(RESULTS.glob("*.md")) if p.name not in used]
    figures = [p.name for p in sorted(RESULTS.glob("*.png")) if p.name not in used]
    if not others and not figures:
        return "Every committed result file is shown above.\n"
    parts = [_result_section(name, "", up) for name in others]
    parts += [_result_figure(name, name, up) for name in figures]
    return "\n".join(parts)


# -- examples ----------------------------------------------------------------------------
def _gallery() -> str:
    scripts = sorted(EXAMPLES.glob("*.py"),
                     key=lambda p: (EXAMPLE_ORDER.index(p.stem) if p.stem in EXAMPLE_ORDER
                                    else len(EXAMPLE_ORDER), p.stem))
    sections = []
    for script in scripts:
        source = script.read_text(encoding="utf-8")
        doc = ast.get_docstring(ast.parse(source)) or ""
        summary, _, rest = doc.partition("\n")
        rest = re.sub(r"^\s*python examples/\S+.*$", "", rest.strip(), flags=re.M).strip()
        sections.append(
            f"## {script.stem} {{#{script.stem}}}\n\n**{summary.strip()}**\n\n{rest}\n\n"
            f"```bash\npython examples/{script.name}            # the full run\n"
            f"python examples/{script.name} --quick    # a quick smoke run (what CI runs)\n```\n\n"
            f'??? example "examples/{script.name}"\n\n'
            + "    ```python\n"
            + "".join(f"    {line}\n" if line else "\n" for line in source.splitlines())
            + "    ```\n"
        )
    return "\n".join(sections)


# -- command line ------------------------------------------------------------------------
def _cli_help() -> str:
    os.environ["COLUMNS"] = "92"
    from skcontact.cli import COMMANDS, build_parser

    def help_of(argv) -> str:
        out = io.StringIO()
        with redirect_stdout(out):
            try:
                build_parser().parse_args([*argv, "--help"])
            except SystemExit:
                pass
        return out.getvalue().rstrip()

    parts = [f"```text\n$ skcontact --help\n{help_of([])}\n```\n"]
    for name in COMMANDS:
        parts.append(f"## skcontact {name}\n\n```text\n$ skcontact {name} --help\n"
                     f"{help_of([name])}\n```\n")
    return "\n".join(parts)

