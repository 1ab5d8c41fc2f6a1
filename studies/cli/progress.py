"""Progress of long commands, driven by logging records (the library never prints).

Library code reports progress with an ordinary log record carrying
``extra={"progress": (task, done, total)}``. :func:`progress_display` installs, for the
duration of a command, a handler that shows such records: rich progress bars (one per task)
on a terminal, or one plain line per record, written as it happens, when stderr is a file or
a pipe (a log file then shows progress while the command runs). Every other INFO record from
chisel is printed as a line. Records of other libraries below WARNING (scikit-fem logs every
basis it builds at INFO) are dropped unless ``--verbose``. With ``--quiet`` or ``--json``
nothing is shown.
"""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator

OUR_PACKAGES = ("chisel", "__main__")


def ours_or_warning(record: logging.LogRecord) -> bool:
    """True for records of chisel's own loggers and for any WARNING or worse."""
    return record.levelno >= logging.WARNING or record.name.split(".")[0] in OUR_PACKAGES


class StderrHandler(logging.StreamHandler):
    """A stream handler that always writes to the current ``sys.stderr``.

    ``main()`` can then be called in-process many times (tests capture stderr anew each
    time) without a handler holding on to a stream that has since been closed.
    """

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    @property
    def stream(self):  # type: ignore[override]
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:  # set by StreamHandler.__init__; always sys.stderr
        pass


class _ProgressHandler(logging.Handler):
    """A logging handler that feeds a ``rich.progress.Progress``."""

    def __init__(self, progress) -> None:
        super().__init__(level=logging.INFO)
        self.progress = progress
        self.tasks: dict[str, int] = {}

    def emit(self, record: logging.LogRecord) -> None:
        info = getattr(record, "progress", None)
        if info is None:
            self.progress.console.print(record.getMessage(), markup=False, highlight=False)
            return
        task, done, total = info
        if task not in self.tasks:
            self.tasks[task] = self.progress.add_task(str(task), total=total)
        self.progress.update(self.tasks[task], completed=done, total=total,
                             description=f"{task}: {record.getMessage()}")


class _LineHandler(StderrHandler):
    """One flushed line per record; progress records as ``task [done/total] message``."""

    def format(self, record: logging.LogRecord) -> str:
        info = getattr(record, "progress", None)
        if info is None:
            return record.getMessage()
        task, done, total = info
        return f"{task} [{done}/{total}] {record.getMessage()}"


@contextlib.contextmanager
def _handler(handler: logging.Handler, verbose: bool) -> Iterator[None]:
    """Replace the root logger's handlers by ``handler`` while the block runs."""
    if not verbose:
        handler.addFilter(ours_or_warning)
    root = logging.getLogger()
    saved, saved_level = root.handlers[:], root.level
    root.handlers = [handler]
    root.setLevel(logging.DEBUG if verbose else logging.INFO)
    try:
        yield
    finally:
        root.handlers = saved
        root.setLevel(saved_level)


@contextlib.contextmanager
def progress_display(enabled: bool, *, verbose: bool = False) -> Iterator[None]:
    """Show progress from log records while the block runs (if ``enabled``).

    Bars on a terminal, plain lines otherwise; the root logger's handlers are replaced for
    the block and restored afterwards.
    """
    if not enabled:
        yield
        return
    if not sys.stderr.isatty():
        with _handler(_LineHandler(), verbose):
            yield
        return
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TimeElapsedColumn())
    with Progress(*columns, console=Console(stderr=True), transient=False) as progress:
        with _handler(_ProgressHandler(progress), verbose):
            yield


def command_progress(args) -> contextlib.AbstractContextManager[None]:
    """:func:`progress_display` as a command's ``--quiet``, ``--json``, ``--verbose`` ask."""
    return progress_display(not (args.quiet or args.json), verbose=args.verbose)
