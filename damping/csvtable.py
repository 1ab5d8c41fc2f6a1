"""A delimited text file's table: its encoding, the preamble before it, its rows.

Encoding (:func:`decode`), unless one is given: a byte-order mark says UTF-8, UTF-16 or UTF-32;
without one, UTF-8 if the bytes are valid UTF-8, else cp1252 (Windows' Western code page, in
which ``µ`` is byte 0xB5), else latin-1 (which decodes any byte). Bytes holding NUL and no
byte-order mark are refused: UTF-16 without a mark needs ``--encoding utf-16-le``/``-be``.

Table (:func:`parse_table`): ``#`` comment lines and blank lines are skipped; the delimiter is
``;``, tab, ``,`` or white space, the first that occurs in the first data row in that order;
with ``;``, tab or white space, a ``,`` inside numbers is a decimal comma. The table starts at
the first line followed by a numeric row of as many cells (any line, over one column): that
line is the header if it is not numeric itself. The lines before it (a DAQ's ``Date:``,
``Channel:`` lines) are the preamble; ``skip_rows`` instead skips exactly that many lines of
the file (blank ones counted), and the next line is the header or the first data row.

Sample rate (:func:`preamble_rates`): a preamble or comment line ``Sample rate: 250000 Hz``,
``Sampling rate = 250 kHz`` or ``fs = 250 kHz`` (name, ``:`` or ``=``, a number, Hz, kHz,
MHz or S/s, kS/s, MS/s).
"""

from __future__ import annotations

import codecs
import re
from dataclasses import dataclass

import numpy as np
from chisel.damping.records import fail
from numpy.typing import NDArray

#: byte-order marks, longest first (UTF-32 LE starts with UTF-16 LE's mark)
BOMS = ((codecs.BOM_UTF32_LE, "utf-32"), (codecs.BOM_UTF32_BE, "utf-32"),
        (codecs.BOM_UTF8, "utf-8-sig"), (codecs.BOM_UTF16_LE, "utf-16"),
        (codecs.BOM_UTF16_BE, "utf-16"))
RATE_UNITS = {"hz": 1.0, "khz": 1e3, "mhz": 1e6, "s/s": 1.0, "ks/s": 1e3, "ms/s": 1e6}  #: to Hz
_RATE_LINE = re.compile(r"^\s*#?\s*(?:sample\s*rate|sampling\s*(?:rate|frequency)|fs)\s*[:=]\s*"
                        r"([0-9]+(?:\.[0-9]*)?(?:e[+-]?[0-9]+)?)\s*(hz|khz|mhz|s/s|ks/s|ms/s)\s*$",
                        re.IGNORECASE)


@dataclass(frozen=True)
class Table:
    """The numeric table of a text file, and what came before it."""

    header: list[str]  #: header cells, [] without a header row
    data: NDArray[np.float64]  #: (n_rows, n_columns)
    preamble: list[tuple[int, str]]  #: (1-based line number, text) of the lines before it
    start_line: int  #: 1-based line number of the header (or first data row)


def check_encoding(encoding: str | None) -> None:
    """``ValueError`` naming ``--encoding`` unless ``encoding`` is None or a text codec."""
    if encoding is None:
        return
    try:
        b"a".decode(encoding, errors="ignore")  # LookupError: unknown, or bytes-to-bytes
    except LookupError:
        raise ValueError(f"encoding (--encoding) must be a text encoding Python knows, such as "
                         f"utf-8, utf-16, cp1252 or latin-1; got {encoding!r}") from None


def _detect(data: bytes) -> str | None:
    """The encoding a BOM or valid UTF-8 shows, cp1252 or latin-1; None: NUL bytes, no BOM."""
    for bom, name in BOMS:
        if data.startswith(bom):
            return name
    if b"\x00" in data:  # no text file holds NUL; ASCII in UTF-16 is valid UTF-8 with NULs
        return None
    try:
        data.decode("utf-8")
        return "utf-8"
    except UnicodeDecodeError:
        pass
    try:
        data.decode("cp1252")
        return "cp1252"
    except UnicodeDecodeError:  # 0x81, 0x8D, 0x8F, 0x90, 0x9D are unassigned in cp1252
        return "latin-1"


def decode(source: str, data: bytes, encoding: str | None = None) -> tuple[str, str]:
    """(text, encoding used) of a file's bytes: ``encoding`` if given, else detected.

    Raises ``ValueError`` naming ``source`` if the bytes are not valid in ``encoding``, or hold
    NUL bytes without a byte-order mark (UTF-16 or UTF-32 without a mark).
    """
    check_encoding(encoding)
    name = encoding or _detect(data)
    if name is None:
        raise fail(source, "holds NUL bytes and no byte-order mark (UTF-16 without a mark?): "
                           "give --encoding utf-16-le or utf-16-be")
    try:
        text = data.decode(name)
    except UnicodeDecodeError as err:
        line = data[:err.start].count(b"\n") + 1
        raise fail(source, f"not valid {name} (--encoding): byte {data[err.start]:#04x} on line "
                           f"{line}; leave --encoding out to detect it, or try cp1252") from None
    return text.removeprefix("\ufeff"), name


def _split(line: str) -> tuple[str | None, bool]:
    """(delimiter, decimal comma) of a data row."""
    for d in (";", "\t"):
        if d in line:
            return d, "," in line
    if "," in line:
        return ",", False
    return None, "," in line


def _cells(line: str, delim: str | None, comma: bool) -> list[str]:
    parts = [p.strip() for p in (line.split(delim) if delim else line.split())]
    return [p.replace(",", ".") for p in parts] if comma else parts


def _numeric(cells: list[str]) -> bool:
    try:
        [float(v) for v in cells]
    except ValueError:
        return False
    return True


def _content(lines: list[str], first: int) -> list[tuple[int, str]]:
    """(1-based line number, text) of the lines from index ``first`` that are neither blank
    nor ``#`` comments."""
    return [(i + 1, ln) for i, ln in enumerate(lines) if i >= first and ln.strip()
            and not ln.lstrip().startswith("#")]


def _header(line: str, delim: str | None, width: int) -> list[str]:
    """The header's cells; over one column, the whole line (its name may hold spaces)."""
    if width == 1:
        return [line.strip()]
    return [c.strip() for c in (line.split(delim) if delim else line.split())]


def _table_start(rows: list[tuple[int, str]]) -> int:
    """Index in ``rows`` of the first one followed by a numeric row of as many cells (0 if
    there is none: the table's own checks then say what is wrong)."""
    for k in range(len(rows) - 1):
        delim, comma = _split(rows[k + 1][1])
        after = _cells(rows[k + 1][1], delim, comma)
        if _numeric(after) and len(after) in (1, len(_cells(rows[k][1], delim, comma))):
            return k
    return 0


def parse_table(source: str, text: str, *, skip_rows: int | None = None) -> Table:
    """The header, data rows and preamble of a delimited text file (module docstring).

    Raises ``ValueError`` naming ``source`` for an empty file, rows of unequal width or a
    non-numeric data row.
    """
    lines = text.splitlines()
    rows = _content(lines, skip_rows or 0)
    if not rows:
        raise fail(source, "empty file (no data rows)" if not skip_rows else
                   f"no data rows after the {skip_rows} lines skipped (--skip-rows)")
    start = 0 if skip_rows is not None else _table_start(rows)
    first_line = rows[start][0]
    preamble = [(i + 1, ln) for i, ln in enumerate(lines[:first_line - 1]) if ln.strip()]
    rows = rows[start:]
    delim, comma = _split(rows[1][1] if len(rows) > 1 else rows[0][1])
    header: list[str] = []
    if not _numeric(_cells(rows[0][1], delim, comma)):
        header = _header(rows[0][1], delim, len(_cells(rows[-1][1], delim, comma)))
        rows = rows[1:]
    if not rows:
        raise fail(source, "empty file (a header but no data rows)")
    cells = [_cells(ln, delim, comma) for _, ln in rows]
    width = len(cells[0])
    for i, ((line, _), parts) in enumerate(zip(rows, cells, strict=True)):
        if len(parts) != width:
            raise fail(source, f"data row {i + 1} has {len(parts)} columns, expected {width} "
                               f"(line {line})")
        if not _numeric(parts):
            raise fail(source, f"data row {i + 1} is not numeric: {parts!r:.60} (line {line})")
    return Table(header, np.array(cells, float), preamble, first_line)


def preamble_rates(preamble: list[tuple[int, str]]) -> list[tuple[float, str]]:
    """(sample rate [Hz], "line N: 'text'") of each ``Sample rate: 250000 Hz`` line of the
    preamble (module docstring), in file order."""
    found = []
    for line, text in preamble:
        m = _RATE_LINE.match(text)
        if m:
            rate = float(m.group(1)) * RATE_UNITS[m.group(2).lower()]
            found.append((rate, f"line {line}: {text.strip()!r}"))
    return found
