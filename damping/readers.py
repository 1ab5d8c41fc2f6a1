"""Strain records as labs write them: CSV/text with units in the header, LabVIEW TDMS.

CSV (:func:`read_csv`; encoding, preamble and table in :mod:`chisel.damping.csvtable`):

* a header row names the columns; a unit in ``[..]`` or ``(..)``, or a suffix (``_s``,
  ``_ms``, ``_us``; ``strain_ue``), is read (units in :mod:`chisel.damping.units`). A strain
  column whose unit is unknown is refused; one with no unit, or a file without a header, is
  refused unless ``units`` (``--units``) gives it: the amplitude carries the gauge factor, so
  m/m is never assumed. ``units`` that disagrees with the header's unit is refused too. A time
  column without a unit is in seconds;
* columns: one column is strain (``--fs`` required, or a ``Sample rate: 250000 Hz`` line of
  the preamble); two are time and strain unless the first one is a sample index (named
  index/sample/n, or integer steps of 1 with no time name), which is refused without a rate
  rather than taken as time; more than two need ``time_column``/``strain_column`` (a header
  name or a 1-based index). A preamble's sample rate is used only without a time column and
  without ``--fs``.

TDMS (:func:`read_tdms`): without ``channel``, the one channel whose name says strain or whose
``unit_string`` is a strain unit is taken, and the choice is noted; the sample rate is
1/``wf_increment``; string channels and ``wf_increment`` = 0 are refused.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from chisel.damping.csvtable import Table, check_encoding, decode, parse_table, preamble_rates
from chisel.damping.records import (
    MIN_SAMPLES,
    RawRecord,
    check_samples,
    fail,
    sample_rate_from_time,
)
from chisel.damping.units import (
    NAME_UNITS,
    STRAIN_UNITS,
    STRAIN_UNITS_HELP,
    TIME_UNITS,
    canonical,
    check_units_option,
    strain_factor,
    time_factor,
)
from numpy.typing import NDArray

INDEX_NAMES = ("index", "sample", "n", "#", "no")  #: header names of a sample-index column
_SUFFIX = re.compile(r"^(.*?)_(s|ms|us|[µμ]s|ue|[µμ][εϵɛ]|mm/m|um/m|[µμ]m/m|microstrain)$",
                     re.IGNORECASE)  #: "time_ms", "strain_ue": a name and a unit


def _name_unit(header: str) -> tuple[str, str | None]:
    """("time", "ms") from "Time [ms]", "time (ms)" or "time_ms"; ("µε", "µε") from "µε"."""
    h = header.strip().strip('"').strip()
    m = re.match(r"^(.*?)\s*[\[(]\s*([^\])]*)\s*[\])]\s*$", h)
    if m:
        return m.group(1).strip().lower(), m.group(2).strip()
    m = _SUFFIX.match(h)
    if m:
        return m.group(1).lower(), m.group(2)
    return h.lower(), (h if canonical(h) in NAME_UNITS else None)


def check_csv_options(*, units: str | None = None, encoding: str | None = None,
                      skip_rows: int | None = None) -> None:
    """``ValueError`` naming the option and value for a bad ``units``, ``encoding`` or
    ``skip_rows`` (``--units``, ``--encoding``, ``--skip-rows``), before any file is read."""
    check_units_option(units)
    check_encoding(encoding)
    if skip_rows is not None and not (isinstance(skip_rows, int) and skip_rows >= 0):
        raise ValueError(f"skip_rows (--skip-rows) must be an integer >= 0, got {skip_rows!r}")


def _column(source: str, header: list[str], width: int, which: str | int, kind: str) -> int:
    """0-based index of a column given by name or 1-based index."""
    names = [_name_unit(h)[0] for h in header]
    if isinstance(which, int) or str(which).isdigit():
        k = int(which) - 1
        if not 0 <= k < width:
            raise fail(source, f"--{kind}-column {which}: the file has columns 1..{width}")
        return k
    full = [h.strip().strip('"').strip().lower() for h in header]
    key = str(which).strip().lower()
    for choices in (names, full):  # the bare name ("time") or the whole header ("time [s]")
        if key in choices:
            return choices.index(key)
    raise fail(source, f"no column {which!r} (--{kind}-column); columns: "
                       f"{', '.join(header) or 'unnamed'}")


def _time_scale(source: str, header: list[str], k: int) -> float:
    """Seconds per unit of time column ``k`` (no header or no unit: seconds)."""
    unit = _name_unit(header[k])[1] if header else None
    if unit is None:
        return 1.0
    factor = time_factor(unit)
    if factor is None:
        raise fail(source, f"unknown time unit {unit!r} in column {header[k]!r}; known: "
                           f"{', '.join(TIME_UNITS)} (µ: U+00B5 or U+03BC)")
    return factor


def _strain_scale(source: str, header: list[str], k: int,
                  units: str | None) -> tuple[float, str]:
    """(strain per unit of column ``k``, a note or "") from its header unit and ``units``."""
    given = check_units_option(units)
    name = repr(header[k]) if header else "1 (no header)"
    unit = _name_unit(header[k])[1] if header else None
    factor = None if unit is None else strain_factor(unit)
    if given is None:
        if unit is None:
            where = f"column {k + 1} {name} has no strain unit" if header else \
                "no header, so the strain column has no unit"
            raise fail(source, f"{where}, and none is assumed (the amplitude carries the "
                               f"gauge factor): give --units (um/m, mm/m, m/m, ue, ...) or "
                               f"write it in the header, e.g. 'strain [um/m]'")
        if factor is None:
            raise fail(source, f"unknown strain unit {unit!r} in column {name}; known: "
                               f"{STRAIN_UNITS_HELP} (or give the unit with --units)")
        return factor, ""
    if factor is not None and factor != given:
        raise fail(source, f"--units {units} disagrees with the unit {unit!r} of column {name}")
    if unit is not None and factor is None:
        return given, f"column {name}: unit {unit!r} is no strain unit; --units {units} used"
    return given, ""


def _is_index(header: list[str], col: NDArray[np.float64]) -> bool:
    if header and _name_unit(header[0])[0] in INDEX_NAMES:
        return True
    named_time = header and _name_unit(header[0])[0].startswith(("t", "zeit"))
    steps = np.diff(col)
    return not named_time and bool(np.all(col == np.round(col))) and bool(np.all(steps == 1))


def _choose(source, header, data, time_column, strain_column, sample_rate):
    """(time column index or None, strain column index)."""
    width = data.shape[1]
    if strain_column is not None:
        strain = _column(source, header, width, strain_column, "strain")
        time = None if time_column is None else _column(source, header, width, time_column,
                                                        "time")
        if time is None and sample_rate is None:
            raise fail(source, "--strain-column without --time-column needs --fs HZ")
        return time, strain
    if time_column is not None and width == 2:
        time = _column(source, header, width, time_column, "time")
        return time, 1 - time
    if width > 2:
        raise fail(source, f"{width} columns ({', '.join(header) or 'unnamed'}): choose them "
                           f"with --time-column and --strain-column (name or 1-based index)")
    if width == 1:
        if sample_rate is None:
            raise fail(source, "one column (strain only): give the sample rate (--fs HZ)")
        return None, 0
    if _is_index(header, data[:, 0]):
        if sample_rate is None:
            raise fail(source, "the first column is a sample index, not time: give --fs HZ "
                               "(or --time-column if it is time)")
        return None, 1
    return 0, 1


def _table_notes(table: Table, encoding: str, skip_rows: int | None) -> list[str]:
    """What the reader chose: a non-UTF-8 encoding, the preamble lines skipped."""
    notes = []
    if encoding not in ("utf-8", "utf-8-sig"):
        notes.append(f"decoded as {encoding}")
    text = [ln for ln, t in table.preamble if not t.lstrip().startswith("#")]
    if skip_rows:
        notes.append(f"{skip_rows} lines skipped (--skip-rows); the table starts on line "
                     f"{table.start_line}")
    elif text:
        notes.append(f"{len(text)} preamble lines skipped (lines {text[0]}-{text[-1]}); the "
                     f"table starts on line {table.start_line}")
    return notes


def _preamble_rate(source: str, found: list[tuple[float, str]]) -> tuple[float, str]:
    """(rate [Hz], note) of the preamble's sample-rate lines; raise if they disagree."""
    if any(abs(f / found[0][0] - 1.0) > 1e-9 for f, _ in found):
        raise fail(source, f"the preamble gives {len(found)} different sample rates "
                           f"({'; '.join(w for _, w in found)}): give --fs HZ")
    return found[0][0], f"sample rate {found[0][0]:.6g} Hz from the preamble ({found[0][1]})"


def read_csv(path: str | Path, *, sample_rate: float | None = None,
             time_column: str | int | None = None, strain_column: str | int | None = None,
             units: str | None = None, encoding: str | None = None,
             skip_rows: int | None = None) -> RawRecord:
    """Read a delimited text record (module docstring for the layout rules).

    Parameters
    ----------
    path
        The file.
    sample_rate
        [Hz]; given with a time column, the two must agree to 0.1 %.
    time_column, strain_column
        Header name or 1-based index (needed with more than two columns).
    units
        Unit of the strain column (``um/m``, ``mm/m``, ``m/m``, ``ue``, ...): required when
        the header gives none.
    encoding
        Text encoding; None: detected (:mod:`chisel.damping.csvtable`).
    skip_rows
        Lines of the file before the header (or first data row); None: found.

    Returns
    -------
    RawRecord
        Its ``notes`` say what was detected (encoding, preamble lines skipped, a rate from
        the preamble). Any bad input raises ``ValueError`` naming the file.
    """
    source = str(path)
    try:
        check_csv_options(units=units, encoding=encoding, skip_rows=skip_rows)
    except ValueError as err:
        raise fail(source, str(err)) from None
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        raise fail(source, f"cannot read ({err})") from None
    text, used = decode(source, data, encoding)
    table = parse_table(source, text, skip_rows=skip_rows)
    notes = _table_notes(table, used, skip_rows)
    if table.data.shape[0] < MIN_SAMPLES:
        raise fail(source, f"{table.data.shape[0]} samples; at least {MIN_SAMPLES} are needed")
    found = preamble_rates(table.preamble) if sample_rate is None else []
    hint = sample_rate if sample_rate is not None else (found[0][0] if found else None)
    tk, sk = _choose(source, table.header, table.data, time_column, strain_column, hint)
    scale, unit_note = _strain_scale(source, table.header, sk, units)
    samples = table.data[:, sk] * scale
    rate, t0, rate_note = _timing(source, table, tk, sample_rate, found)
    check_samples(source, samples, rate)
    return RawRecord(source=source, samples=samples, sample_rate=rate, start_time=t0,
                     notes=tuple(n for n in (*notes, rate_note, unit_note) if n))


def _timing(source: str, table: Table, tk: int | None, sample_rate: float | None,
            found: list[tuple[float, str]]) -> tuple[float, float, str]:
    """(sample rate [Hz], start time [s], note): from time column ``tk`` (checked against
    ``sample_rate``), else ``sample_rate``, else the preamble's (noted)."""
    if tk is None:
        if sample_rate is not None:
            return sample_rate, 0.0, ""
        rate, note = _preamble_rate(source, found)  # _choose found no time column and a rate
        return rate, 0.0, note
    t = table.data[:, tk] * _time_scale(source, table.header, tk)
    rate = sample_rate_from_time(source, t)
    if sample_rate is not None and abs(sample_rate / rate - 1.0) > 1e-3:
        raise fail(source, f"--fs {sample_rate} Hz disagrees with the time column "
                           f"({rate:.6g} Hz)")
    return rate, float(t[0]), ""


def _says_strain(ch) -> bool:
    unit = canonical(str(ch.properties.get("unit_string", "")))
    return "strain" in ch.name.lower() or unit in set(STRAIN_UNITS) - {"-"}


def _pick(source: str, tdms, group: str | None, channel: str | None):
    """(group, channel, note) chosen by name, or the one channel that says strain."""
    groups = [g for g in tdms.groups() if g.channels()]
    if group is not None and group not in [g.name for g in groups]:
        raise fail(source, f"no group {group!r}; available: "
                           f"{', '.join(g.name for g in groups) or 'none'}")
    groups = [g for g in groups if group is None or g.name == group]
    every = [(g, c) for g in groups for c in g.channels()]
    if channel is not None:
        hit = [(g, c) for g, c in every if c.name == channel]
        if len(hit) != 1:
            have = ", ".join(f"{g.name}/{c.name}" for g, c in every) or "none"
            raise fail(source, f"no channel {channel!r}; available: {have}" if not hit else
                       f"channel {channel!r} in several groups: choose one with --group")
        return (*hit[0], "")
    if len(every) == 1:
        return (*every[0], "")
    strain = [(g, c) for g, c in every if _says_strain(c)]
    have = ", ".join(f"{g.name}/{c.name}" for g, c in every) or "none"
    if len(strain) != 1:
        raise fail(source, f"{len(every)} channels ({have}), {len(strain)} of them say strain:"
                           f" choose one with --channel (and --group)")
    g, c = strain[0]
    return g, c, f"channel {g.name}/{c.name} chosen: the only one that says strain ({have})"


def read_tdms(path: str | Path, *, group: str | None = None, channel: str | None = None,
              sample_rate: float | None = None) -> RawRecord:
    """Read one channel of a LabVIEW TDMS file (npTDMS); sample rate from ``wf_increment``."""
    from nptdms import TdmsFile

    source = str(path)
    try:
        tdms = TdmsFile.read(str(path))
    except Exception as err:  # npTDMS raises several types for a damaged file
        raise fail(source, f"not a readable TDMS file ({type(err).__name__}: {err})") from None
    grp, ch, note = _pick(source, tdms, group, channel)
    label = f"{source} [{grp.name}/{ch.name}]"
    increment = ch.properties.get("wf_increment")
    if increment is None and sample_rate is None:
        raise fail(label, "no wf_increment: give --fs HZ")
    if increment is not None and not float(increment) > 0:
        raise fail(label, f"wf_increment is {increment}: the sample interval must be > 0 s")
    rate = sample_rate if increment is None else 1.0 / float(increment)
    if sample_rate is not None and abs(sample_rate / rate - 1.0) > 1e-3:
        raise fail(label, f"--fs {sample_rate} Hz disagrees with wf_increment ({rate:.6g} Hz)")
    raw = ch[:]
    if raw.dtype.kind not in "biuf":
        raise fail(label, f"channel holds {raw.dtype} values, not numbers")
    unit = str(ch.properties.get("unit_string", "")).strip()
    scale = strain_factor(unit) or 1.0
    samples = np.asarray(raw, float) * scale
    check_samples(label, samples, rate)
    start = float(ch.properties.get("wf_start_offset", 0.0))
    return RawRecord(source=label, samples=samples, sample_rate=rate, start_time=start,
                     notes=(note,) if note else ())
