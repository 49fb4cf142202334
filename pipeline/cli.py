"""Command-line entry: ``python -m pipeline <command> ...``.

Each command lives in its own module under :mod:`pipeline.commands` with ``register(subparsers)``
that adds its parser and sets ``func``. User errors (bad input, infeasible design) print one
line naming the problem and exit with status 2, without a traceback. Output paths are checked
with :func:`check_output_path` before anything is computed; any other ``OSError`` (a path that is
a directory, unwritable, missing) is reported the same way.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import threading
from pathlib import Path

from model.control import TuningError
from model.validation import InfeasibleDesignError, InputError, NonFiniteResultError

# Commands in the order shown by --help; a module that is not there yet is skipped.
COMMAND_MODULES = ("design", "turbine", "hydro", "linearize", "case", "submit", "status", "query", "indicators", "report",
                   "cache")


class UserError(Exception):
    """An error caused by the user's input, reported without a traceback."""


USER_ERRORS = (InputError, InfeasibleDesignError, UserError, FileNotFoundError)


def existing_ancestor(path: Path) -> Path:
    """``path`` itself if it exists, else its nearest existing parent."""
    p = Path(path).absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _cannot_write_in(directory: Path) -> str | None:
    """Why a new file cannot be made in the existing ``directory`` (None if it can): tried with a
    temporary file, since the permission bits (os.access) say yes to root in e.g. /proc, where
    nothing can be created (review 2026-12-25: a figure, a report and a hydrodynamics cache
    there failed only after the work)."""
    import tempfile

    if not os.access(directory, os.W_OK | os.X_OK):
        return "is not writable"
    try:
        fd, name = tempfile.mkstemp(dir=directory, prefix=".fowt-write-check-")
    except OSError as err:
        return f"refuses new files ({err.strerror or err})"
    os.close(fd)
    os.unlink(name)
    return None


def check_not_empty(option: str, path) -> None:
    """An empty path (``--out ''``) is refused: ``Path("")`` is the working directory, where
    `report --out ''` wrote its files and `--plot ''` was called a directory (CLI review
    2026-12-25)."""
    if not str(path).strip():
        raise UserError(f"{option}: the path is empty; give a file or directory name")


def check_output_path(option: str, path, *, create_parents: bool = False) -> Path:
    """Check before computing that ``path`` can be written as a file: not a directory, its parent
    an existing writable directory (or, with ``create_parents``, creatable). Raises UserError
    naming ``option``."""
    check_not_empty(option, path)
    p = Path(path)
    if str(path).endswith(os.sep) or p.is_dir():
        raise UserError(f"{option} {path}: is a directory, give a file name")
    if p.exists() and not os.access(p, os.W_OK):
        raise UserError(f"{option} {path}: file is not writable")
    parent = p.absolute().parent
    if not parent.is_dir():
        ancestor = existing_ancestor(parent)
        if not create_parents:
            raise UserError(f"{option} {path}: directory {parent} does not exist")
        if not ancestor.is_dir():
            raise UserError(f"{option} {path}: cannot create directory {parent} ({ancestor} is not a directory)")
        parent = ancestor
    if (why := _cannot_write_in(parent)):
        raise UserError(f"{option} {path}: directory {parent} {why}")
    return p


FIGURE_FORMATS = ("png", "pdf", "svg", "svgz", "eps", "ps", "jpg", "jpeg", "tif", "tiff", "webp")
"""Figure formats ``--plot`` accepts: those matplotlib's Agg backend writes without a TeX install
(not pgf) and that are image files (not raw pixel buffers)."""


def check_figure_path(option: str, path, *, create_parents: bool = False) -> Path:
    """Check before computing that ``path`` can be written (:func:`check_output_path`) and that
    its suffix is one of :data:`FIGURE_FORMATS`. Raises UserError naming ``option`` and the
    formats allowed."""
    p = check_output_path(option, path, create_parents=create_parents)
    fmt = p.suffix.lower().lstrip(".")
    allowed = ", ".join("." + f for f in FIGURE_FORMATS)
    if not fmt:
        raise UserError(f"{option} {path}: has no suffix; give a file name ending in one of {allowed}")
    if fmt not in FIGURE_FORMATS:
        raise UserError(f"{option} {path}: unknown figure format {fmt!r}; give a file name ending in one of {allowed}")
    return p


def check_directory(option: str, path) -> Path:
    """Check before computing that ``path`` is a writable directory or can be created as one."""
    check_not_empty(option, path)
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UserError(f"{option} {path}: exists and is not a directory")
    ancestor = existing_ancestor(p)
    if not ancestor.is_dir():
        raise UserError(f"{option} {path}: cannot create directory ({ancestor} is not a directory)")
    if (why := _cannot_write_in(ancestor)):
        raise UserError(f"{option} {path}: directory {ancestor} {why}")
    return p


def _os_error_message(err: OSError) -> str:
    if err.filename is None:
        return str(err)
    names = f"{err.filename}" + (f" -> {err.filename2}" if err.filename2 else "")
    return f"{names}: {err.strerror or err}"


class _Parser(argparse.ArgumentParser):
    """argparse's own usage errors (a malformed number, an unknown choice, a missing option) in
    one line like every other user error, naming the command; status 2 as argparse's."""

    def error(self, message: str):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


class _VersionAction(argparse.Action):
    """--version: the package version and the model digest a store of this checkout records
    (pipeline.store.model_digest), worked out only when asked for (it imports zarr)."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        from importlib import metadata

        from .store import model_digest

        try:
            version = metadata.version("fowt-hullshape")
        except metadata.PackageNotFoundError:  # a checkout without `pip install -e .`
            version = "(not installed)"
        print(f"{parser.prog} {version} (model digest {model_digest()[:12]})")
        parser.exit(0)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="python -m pipeline",
        description="Semi-submersible FOWT hull-shape design study (Lemmer et al.).",
    )
    parser.add_argument("--version", action=_VersionAction, help="print the version and the model digest and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    parser.set_defaults(command_parsers=sub.choices)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(f"pipeline.commands.{name}")
        except ModuleNotFoundError as err:
            if err.name == f"pipeline.commands.{name}":
                continue
            raise
        module.register(sub)
    return parser


@contextlib.contextmanager
def _sigterm_as_interrupt(active: bool):
    """Within ``submit``, SIGTERM (SLURM's scancel and walltime, ``kill``) stops the run as Ctrl-C
    does: the local cluster closed, one line, the store resumable (pipeline review 2026-12-25: it
    exited 143 with a leaked-semaphore warning and no word). Only in the main thread, where Python
    delivers signals; the previous handler comes back afterwards."""
    if not active or threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextlib.contextmanager
def _one_line_warnings():
    """This project's own warnings (e.g. ``pipeline.hydro_cache.CacheWriteWarning``) as one
    ``warning: ...`` line on stderr, like the errors; other libraries' keep Python's format."""
    import warnings

    previous = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if category.__module__.split(".")[0] in ("model", "pipeline"):
            print(f"warning: {message}", file=sys.stderr if file is None else file)
        else:
            previous(message, category, filename, lineno, file, line)

    warnings.showwarning = show
    try:
        yield
    finally:
        warnings.showwarning = previous


# A model field and the command-line option that sets it: (field, args attribute, option)
FIELD_OPTIONS = (("spacing", "spacing", "--spacing"), ("heave_plate_height", "heave_plate_height", "--heave-plate-height"),
                 ("peak_period", "tp", "--tp"), ("significant_wave_height", "hs", "--hs"),
                 ("mesh_size", "mesh_size", "--mesh-size"), ("wind_speed", "wind_speed", "--wind-speed"))


def as_option(err: BaseException, args) -> BaseException:
    """An :class:`InputError` raised by the model on a value the user gave as an option, renamed
    after that option (``--tp = -1.0 is not allowed``, ``--hull max_draft = 5.0 ...``; CLI review
    2026-12-25: they named the model's field, ``peak_period``); other errors unchanged."""
    if not isinstance(err, InputError):
        return err
    for field, attribute, option in FIELD_OPTIONS:
        if err.field == field and getattr(args, attribute, None) is not None:
            return InputError(option, err.value, err.allowed)
    hull = getattr(args, "hull", None) or []
    if any(text.partition("=")[0].strip() == err.field for text in hull):
        return InputError(f"--hull {err.field}", err.value, err.allowed)
    return err


def main(argv: list[str] | None = None) -> int:
    try:
        parser = build_parser()  # imports every command module: Ctrl-C may land here too
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # blamed on the command they were given to (after its name), else on the program
        words = sys.argv[1:] if argv is None else list(argv)
        after_command = words.index(unknown[0]) > words.index(args.command) if unknown[0] in words else True
        (args.command_parsers[args.command] if after_command else parser).error(
            f"unrecognized arguments: {' '.join(unknown)}")
    try:
        with _sigterm_as_interrupt(args.command == "submit"), _one_line_warnings():
            return int(args.func(args) or 0)
    except USER_ERRORS as err:
        print(f"error: {as_option(err, args)}", file=sys.stderr)
        return 2
    except TuningError as err:  # a model outcome, not bad input: one line, status 1
        print(f"error: controller: {err}", file=sys.stderr)
        return 1
    except NonFiniteResultError as err:  # a solver's failure, not bad input: status 1
        print(f"error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # done results are in the store; submit resumes from them
        resume = ""
        if args.command == "submit":  # a Ctrl-C before the store was made leaves nothing to resume
            resume = ("; results already written are kept, submit again to resume" if Path(args.store).exists()
                      else f"; nothing was written yet ({args.store} was not created)")
        print(f"interrupted: {args.command} stopped{resume}", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early
        sys.stderr.close()
        return 0
    except OSError as err:  # e.g. an output path that is a directory or not writable
        print(f"error: {_os_error_message(err)}", file=sys.stderr)
        return 2
