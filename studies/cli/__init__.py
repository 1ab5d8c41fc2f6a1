"""The ``chisel`` command line: argparse only, a thin layer over the study functions.

Each command lives in a module of this package exposing ``register(subparsers, common)``
(:data:`chisel.studies.cli.commands.COMMANDS`); the parser it adds sets
``func(args, params) -> int``, and its text output is formatted from the typed results.
Only the module of the command being run is imported, so a command starts with what it uses.
Parameters (``--config``, ``--set``) are validated before any command runs, so bad input
fails fast, exits non-zero and writes nothing. The shared option groups are
:mod:`.options`; progress bars and log lines are :mod:`.progress`.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import logging
import os
import signal
import sys
import traceback
from collections.abc import Sequence
from typing import Any

from chisel import __version__
from chisel.studies.cli.commands import COMMANDS
from chisel.studies.cli.progress import StderrHandler, ours_or_warning


def common_options() -> argparse.ArgumentParser:
    """Options shared by every subcommand."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--config", metavar="FILE.toml", help="chisel parameters from a TOML file")
    common.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override one parameter, e.g. --set ram_length_mm=120 (repeatable)",
    )
    common.add_argument("--json", action="store_true", help="print machine-readable JSON")
    common.add_argument("--quiet", action="store_true", help="no progress output")
    common.add_argument("--verbose", action="store_true",
                        help="debug logging, third-party libraries' messages and tracebacks")
    return common


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The parser: the command named in ``argv`` registered by its module, every other
    command a summary line (``chisel --help`` lists them from these)."""
    parser = argparse.ArgumentParser(
        prog="chisel", description="Axial dynamics of a hammer-drill chisel (1D rod and 3D FEM)."
    )
    parser.add_argument("--version", action="version", version=f"chisel {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    common = common_options()
    for name in [a for a in (argv or ()) if a in COMMANDS][:1]:
        importlib.import_module(f"chisel.studies.cli.{COMMANDS[name][0]}").register(sub, common)
    for name, (_, text) in COMMANDS.items():
        if name not in sub.choices:
            sub.add_parser(name, help=text)
    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str]) -> argparse.Namespace:
    """Parse ``argv``; an option the command does not know is reported by the command's
    parser (its usage line and ``chisel CMD: error:``), not the top-level one."""
    args, extra = parser.parse_known_args(argv)
    if extra:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        sub.choices[args.command].error(f"unrecognized arguments: {' '.join(extra)}")
    return args


def _configure_logging(args: argparse.Namespace) -> None:
    """INFO from chisel (WARNING with ``--quiet``/``--json``); others only with ``--verbose``."""
    if args.verbose:
        level = logging.DEBUG
    else:
        level = logging.WARNING if (args.quiet or args.json) else logging.INFO
    handler = StderrHandler()
    if not args.verbose:
        handler.addFilter(ours_or_warning)
    logging.basicConfig(level=level, format="%(message)s", handlers=[handler], force=True)


#: OS errors that mean a machine or file-system fault (exit 1), not a bad path (exit 2).
_INTERNAL_ERRNOS = (errno.ENOSPC, errno.EIO, errno.ENOMEM, errno.EDQUOT, errno.EFBIG)
EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED = 2, 1, 130  #: exit statuses besides 0
EXIT_CLOSED_PIPE = 141  #: 128 + SIGPIPE, what a shell reports for a writer whose pipe closed


def _os_error_text(err: OSError) -> str:
    """``strerror: file`` (both files for a rename), else the error's own text."""
    names = [str(f) for f in (err.filename, err.filename2) if f is not None]
    if err.strerror and names:
        return f"{err.strerror}: {' -> '.join(names)}"
    return str(err) or type(err).__name__


def _failure(err: BaseException) -> tuple[int, str]:
    """Exit status and one-line message of an exception escaping a command."""
    if isinstance(err, OSError):
        status = EXIT_INTERNAL if err.errno in _INTERNAL_ERRNOS else EXIT_BAD_INPUT
        return status, _os_error_text(err)
    if isinstance(err, ValueError):
        return EXIT_BAD_INPUT, str(err)
    if isinstance(err, MemoryError):
        return EXIT_INTERNAL, "out of memory (lower --max-memory-gb or coarsen --h-mm)"
    return EXIT_INTERNAL, f"internal failure ({type(err).__name__}: {err})"


class _Interrupts:
    """Records a Ctrl-C before raising it: a SIGINT that lands inside a C extension can
    surface as another exception (an ``ImportError: initialization failed``), which is
    still an interruption."""

    def __init__(self) -> None:
        self.seen = False

    def __enter__(self) -> _Interrupts:
        self._previous = signal.getsignal(signal.SIGINT)
        if self._previous is signal.default_int_handler:
            signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.seen = True
        raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        if self._previous is signal.default_int_handler:
            signal.signal(signal.SIGINT, self._previous)


def _closed_pipe() -> int:
    """Stdout's reader went away (``chisel params | head``): stop quietly, as ``cat`` does."""
    with contextlib.suppress(OSError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return EXIT_CLOSED_PIPE


#: numpy's switch for backing large arrays with transparent huge pages (read when numpy is
#: imported). The commands run with it off unless it is set: on the 2-core VMs measured a fresh
#: huge page costs ~10 ms/MB to fault in, 20 times a small page (docs/benchmarks.md).
HUGE_PAGES_VARIABLE = "NUMPY_MADVISE_HUGEPAGE"


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``chisel`` with ``argv`` (default: ``sys.argv[1:]``); return the exit status.

    Status 0 on success, 2 on bad input (``ValueError``, a path that cannot be read or
    written), 1 on an internal failure (solver, full disk, any other exception), 130 on
    Ctrl-C. Errors print as one line ``chisel CMD: error: ...``; ``--verbose`` adds the
    traceback. numpy's huge pages are off unless ``NUMPY_MADVISE_HUGEPAGE`` is set
    (:data:`HUGE_PAGES_VARIABLE`).
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    os.environ.setdefault(HUGE_PAGES_VARIABLE, "0")  # before a command module imports numpy
    try:
        args = _parse(build_parser(argv), argv)
    except KeyboardInterrupt:  # while the command modules load
        print("chisel: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    _configure_logging(args)
    interrupts = _Interrupts()
    try:
        from chisel.geometry import make_params
        from chisel.studies.report.output import command_context

        params = make_params(args.config, args.overrides)
        args.context = command_context(args, params)
        with interrupts:
            status = int(args.func(args, params) or 0)
        sys.stdout.flush()
        return status
    except KeyboardInterrupt:
        return _interrupted(args)
    except BrokenPipeError:
        return _closed_pipe()
    except Exception as err:  # the one error path of every command
        if interrupts.seen:
            return _interrupted(args)
        status, text = _failure(err)
        if args.verbose:
            traceback.print_exc()
        hint = "" if args.verbose or status == EXIT_BAD_INPUT else " (--verbose: traceback)"
        print(f"chisel {args.command}: error: {text}{hint}", file=sys.stderr)
        return status


def _interrupted(args: argparse.Namespace) -> int:
    print(f"chisel {args.command}: interrupted; rerun the same command to resume",
          file=sys.stderr)
    return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
