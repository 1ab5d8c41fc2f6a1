"""Writing results: every file goes to a temporary name beside its target, then is renamed.

An interrupted run therefore never leaves a half-written file under the final name; the
temporary names (``.NAME.tmp-XXXXXXXX.EXT``) left by a killed run are removed by the next run
that holds the directory's lock (:func:`output_lock`, :func:`remove_stale_temporaries`).
Output paths are checked before any work (:func:`check_writable`). Every JSON object the tool
prints or writes starts with the same context block (:func:`context`): the tool's name and
version, the time it was created, the chisel parameters and the options.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import logging
import math
import os
import re
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import asdict, is_dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from chisel.geometry.locks import TEMP_MARK, locked

log = logging.getLogger(__name__)

#: Temporary names made by :func:`atomic_path` (mkstemp's 8 random characters).
_TEMP_NAME = re.compile(r"^\..*" + re.escape(TEMP_MARK) + r"[a-z0-9_]{8}(\.[^.]*)?$")
LOCK_NAME = ".chisel.lock"  #: the lock file of an output directory


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}{TEMP_MARK}", suffix=path.suffix,
                               dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as err:
        if err.filename is not None:
            raise
        # a writer that names no file (a library writing to the temporary): name the target
        raise OSError(err.errno, err.strerror or str(err), str(path)) from err
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def remove_stale_temporaries(directory: str | Path) -> list[Path]:
    """Delete the temporary files of :func:`atomic_path` under ``directory`` (recursively).

    Call it only while holding the directory's lock: a live writer's temporary looks the same.
    """
    removed = []
    root = Path(directory)
    if root.is_dir():
        for path in root.rglob(f".*{TEMP_MARK}*"):
            if _TEMP_NAME.match(path.name) and path.is_file():
                path.unlink(missing_ok=True)
                removed.append(path)
    if removed:
        log.info("removed %d temporary file(s) of an interrupted run in %s", len(removed), root)
    return removed


@contextlib.contextmanager
def output_lock(directory: str | Path, *, option: str = "--out") -> Iterator[Path]:
    """Hold ``directory``'s lock file for the block, after removing stale temporaries.

    A second process gets :class:`chisel.geometry.locks.LockedError` naming the holder (pid,
    host, start time); a lock left by a dead process is taken over. A directory this call
    created and nothing was written to is removed again.
    """
    directory = Path(directory)
    created = not directory.exists()
    try:
        with locked(directory / LOCK_NAME, what=f"{option} {directory}"):
            remove_stale_temporaries(directory)
            yield directory
    finally:
        if created and directory.is_dir() and not any(directory.iterdir()):
            directory.rmdir()  # a run that wrote nothing leaves nothing


def check_writable(path: str | Path, *, option: str, directory: bool = False) -> None:
    """Raise ``ValueError`` naming ``option`` unless ``path`` can be written (or created).

    ``directory``: ``path`` is an output directory, else an output file. Run it before the
    work, so a bad output path does not waste the run.
    """
    path = Path(path)
    if path.exists():
        if path.is_dir() != directory:
            kind = "a directory" if path.is_dir() else "not a directory"
            raise ValueError(f"{option} {path}: is {kind}")
        target = path
    else:
        target = next((p for p in path.parents if p.exists()), Path("."))
        if not target.is_dir():
            raise ValueError(f"{option} {path}: {target} is not a directory")
    if not os.access(target, os.W_OK | (os.X_OK if target.is_dir() else 0)):
        raise ValueError(f"{option} {path}: {target} is not writable")


def _umask() -> int:
    """The process umask (read by setting and restoring it)."""
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def to_jsonable(obj: Any) -> Any:
    """numpy scalars/arrays to plain Python; non-finite floats to None (strict JSON)."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    np = sys.modules.get("numpy")  # no numpy value exists before numpy is imported
    if np is not None and isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if np is not None and isinstance(obj, np.generic):
        return to_jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def dumps(obj: Any) -> str:
    """Stable JSON text: sorted keys are not used, so the order of the result objects is kept."""
    return json.dumps(to_jsonable(obj), indent=2, allow_nan=False)


#: argparse attributes that are not options of the command
_NOT_OPTIONS = frozenset({"func", "command", "config", "overrides", "json", "quiet", "verbose",
                          "context"})


def context(parameters: Any, options: Mapping[str, Any] | Any) -> dict[str, Any]:
    """The context block: ``{"tool": {"name", "version"}, "created", "parameters", "options"}``.

    ``parameters`` is a :class:`~chisel.geometry.ChiselParams` (or its field dict), ``options``
    a mapping or an options dataclass; ``created`` is UTC in ISO 8601.
    """
    from chisel import __version__

    def plain(x: Any) -> Any:
        return asdict(x) if is_dataclass(x) else dict(x)

    return {"tool": {"name": "chisel", "version": __version__},
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "parameters": to_jsonable(plain(parameters)),
            "options": to_jsonable(plain(options))}


def command_context(args: Any, parameters: Any) -> dict[str, Any]:
    """:func:`context` of a CLI command: its parsed options, less the common flags."""
    options = {k: v for k, v in sorted(vars(args).items()) if k not in _NOT_OPTIONS}
    return context(parameters, options)


def with_context(ctx: Mapping[str, Any], data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` after the context block ``ctx`` (keys of ``data`` must not clash with it)."""
    clash = sorted(set(ctx) & set(data))
    if clash:
        raise ValueError(f"result keys {clash} clash with the JSON context block")
    return {**ctx, **data}


def print_json(args: Any, data: Mapping[str, Any]) -> None:
    """Print a command's ``--json`` object: the context block, then ``data``."""
    print(dumps(with_context(args.context, data)))


def write_json(path: str | Path, obj: Any) -> Path:
    """Write ``obj`` as JSON atomically."""
    return write_text(path, dumps(obj) + "\n")


def write_csv(path: str | Path, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> Path:
    """Write a CSV table atomically."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return write_text(path, buf.getvalue())


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """Save a matplotlib figure atomically and close it."""
    import matplotlib.pyplot as plt

    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
    finally:
        plt.close(fig)
    return Path(path)


def format_table(header: Sequence[str], rows: Sequence[Sequence[Any]], *,
                 width: int | None = None) -> str:
    """A plain aligned text table (numbers formatted by the caller): text columns flush left,
    numbers flush right; with ``width``, the last column wraps so that no line is longer."""
    import textwrap

    cells = [list(map(str, header))] + [[str(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    if width is not None:
        widths[-1] = max(12, min(widths[-1], width - sum(widths[:-1]) - 2 * (len(widths) - 1)))
    numeric = [all(_is_number(r[i]) for r in cells[1:]) for i in range(len(header))]

    def line(row: list[str]) -> list[str]:
        last = textwrap.wrap(row[-1], widths[-1]) or [""]
        first = "  ".join(c.rjust(w) if n else c.ljust(w)
                          for c, w, n in zip(row[:-1], widths, numeric, strict=False))
        indent = " " * len(first)
        return [f"{first}  {last[0]}".rstrip()] + [f"{indent}  {x}" for x in last[1:]]

    lines = [x for r in cells for x in line(r)]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
