"""Command-line entry: ``python -m pipeline <command> ...``.

Each command lives in its own module under :mod:`pipeline.commands` with ``register(subparsers)``
that adds its parser and sets ``func``. User errors (bad input, infeasible design) print one
line naming the problem and exit with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from model.validation import InfeasibleDesignError, InputError

# Commands in the order shown by --help; a module that is not there yet is skipped.
COMMAND_MODULES = ("design", "turbine", "hydro", "linearize", "case", "submit", "status", "query", "indicators", "report")


class UserError(Exception):
    """An error caused by the user's input, reported without a traceback."""


USER_ERRORS = (InputError, InfeasibleDesignError, UserError, FileNotFoundError)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m pipeline",
        description="Semi-submersible FOWT hull-shape design study (Lemmer et al.).",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"pipeline.commands.{name}")
        except ModuleNotFoundError as err:
            if err.name == f"pipeline.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except USER_ERRORS as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early
        sys.stderr.close()
        return 0
