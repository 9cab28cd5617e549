"""The ``skcontact`` command: ``skcontact <command> [options]``.

Each command lives in its own module of this package with two functions,
``add_arguments(parser)`` and ``run(args) -> int``; :data:`COMMANDS` lists them. Errors a
user can cause (bad paths, bad options, bad files) print one line and exit with status 2;
``--traceback`` shows the full traceback instead.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from .. import __version__

#: command name -> (module in skcontact.cli, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("demo", "fit the recommendation for a decision-time budget and the paper's best "
             "pipeline on the built-in data, test and save both"),
    "tune": ("tune", "tune windowing, network and voting jointly with an Optuna study"),
    "replay": ("replay", "replay recordings or ROS bags through the streaming classifier"),
    "guarantee": ("guarantee", "calibrate a human-recall guarantee on held-out recordings "
                  "and report its false alarms"),
    "simulate": ("simulate", "simulate a generated plan's recordings into the cache "
                 "(load_simulated_contacts reads them)"),
    "recommend": ("recommend", "choose the configuration per decision-time budget on your "
                  "own contacts (grouped CV and measured compute)"),
    "benchmark": ("benchmark", "reproduce the paper's experiments beside sktime baselines"),
    "export": ("export", "write a deployment bundle (manifest, model graph, ONNX, golden "
               "vectors) for a runtime outside Python"),
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``skcontact`` and of every command in :data:`COMMANDS`.

    Examples
    --------
    >>> args = build_parser().parse_args(["demo", "--quick", "--epochs", "3"])
    >>> args.command, args.quick, args.epochs
    ('demo', True, 3)
    """
    parser = argparse.ArgumentParser(
        prog="skcontact",
        description="Tell what a robot arm touched from its joint torques and tracking errors.",
        allow_abbrev=False,
    )
    parser.add_argument("--version", action="version", version=f"skcontact {__version__}")
    parser.add_argument("--traceback", action="store_true", help="show full tracebacks")
    subparsers = parser.add_subparsers(dest="command", metavar="<command>")
    for name, (module_name, help_text) in COMMANDS.items():
        module = importlib.import_module(f"skcontact.cli.{module_name}")
        sub = subparsers.add_parser(
            name, help=help_text, description=plain_text(module.__doc__),
            formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False,
        )
        module.add_arguments(sub)
        sub.set_defaults(run_command=module.run)
    return parser


def plain_text(doc: str) -> str:
    """A docstring as terminal text: reStructuredText roles and literals made plain.

    Examples
    --------
    >>> plain_text("fits ``ContactClassifier()``; see :func:`skcontact.load`.")
    'fits ContactClassifier(); see skcontact.load.'
    """
    text = re.sub(r":[a-z]+:`~?([^`]+)`", r"\1", doc or "")
    return re.sub(r"``([^`]+)``", r"\1", text).strip()


def main(argv: list[str] | None = None) -> int:
    """Run ``skcontact`` with the arguments ``argv`` (default: ``sys.argv[1:]``).

    Returns the exit status: 0 on success, 2 after a usage error or an error the user can
    fix (printed as one line on stderr; ``--traceback`` raises it instead), 130 when
    interrupted.

    Examples
    --------
    >>> main(["demo", "--epochs", "0"])   # stderr: skcontact demo: error: --epochs must ...
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.run_command(args) or 0)
    except KeyboardInterrupt:
        print("skcontact: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, ImportError, KeyError) as error:
        if args.traceback:
            raise
        message = " ".join(str(error).split())  # one line, whatever the message holds
        print(f"skcontact {args.command}: error: {message}", file=sys.stderr)
        return 2

