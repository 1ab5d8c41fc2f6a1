"""Universal File Format (UFF/UNV) through pyuff: strain records (dataset 58) and modes (55).

Every file starts with dataset 164, units code 1 (SI: m, N, s, K). A record is one dataset 58
per channel: function type 1 (time response), even abscissa from ``abscissa_min`` with step
``abscissa_inc`` [s], ordinate of specific data type 3 (strain) labelled ``m/m``, response
node and direction (3 = +Z, the chisel's axis). Modes are dataset 2411 (the nodes [m]) and one
dataset 55 per mode: structural model (1), normal mode analysis (2), 3 DOF global translation
(data characteristic 2), displacement (specific data type 8), with the frequency [Hz], modal
mass and viscous damping ratio in record 8.

Precision is set by the format: pyuff writes ASCII 58 ordinates as ``%20.11e``, but the 58
header (``abscissa_inc``) and every number of 55 as ``%13.5e``, i.e. 6 significant digits.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from chisel.damping.units import STRAIN_UNITS_HELP, strain_factor
from numpy.typing import NDArray

SI_UNITS = 1  #: dataset 164 units code of SI (meter, newton, second)
TIME_RESPONSE = 1  #: dataset 58 function type of a time record
STRAIN, DISPLACEMENT, TIME, UNKNOWN, GENERAL = 3, 8, 17, 0, 1  #: UFF specific data types
NORMAL_MODES = 2  #: dataset 55 analysis type
TRANSLATION_3DOF = 2  #: dataset 55 data characteristic


def _strain_factor(label: str) -> float | None:
    """Factor to strain [-] of an ordinate's unit label: a strain unit of :mod:`.units`, or 1
    for none written (the data type says strain); None: not a strain unit."""
    return 1.0 if not label else strain_factor(label)


def _units() -> dict:
    import pyuff

    return pyuff.prepare_164(units_code=SI_UNITS, units_description="SI: m, N, s", temp_mode=2,
                             length=1.0, force=1.0, temp=1.0, temp_offset=273.15)


def _write(path: str | Path, datasets: list[dict]) -> Path:
    """A new UFF file holding ``datasets``, in order."""
    import pyuff

    path = Path(path)
    if path.exists():
        path.unlink()
    pyuff.UFF(str(path)).write_sets(datasets, mode="add")
    return path


def write_record_58(path: str | Path, strain: NDArray[np.float64], *, sample_rate: float,
                    start_time: float = 0.0, node: int = 1, description: str = "strain"
                    ) -> Path:
    """Write a strain record [-] sampled at ``sample_rate`` [Hz] as datasets 164 + 58."""
    import pyuff

    if not sample_rate > 0:
        raise ValueError(f"sample_rate must be > 0 Hz, got {sample_rate}")
    data = np.asarray(strain, float)
    record = pyuff.prepare_58(
        binary=0, id1=description[:80], id2="chisel", id3="NONE", id4="NONE", id5="NONE",
        func_type=TIME_RESPONSE, ver_num=0, load_case_id=0, rsp_ent_name="chisel",
        rsp_node=node, rsp_dir=3, ref_ent_name="NONE", ref_node=0, ref_dir=0,
        ord_data_type=4, num_pts=data.size, abscissa_spacing=1, abscissa_min=start_time,
        abscissa_inc=1.0 / sample_rate, z_axis_value=0.0,
        abscissa_spec_data_type=TIME, abscissa_len_unit_exp=0, abscissa_force_unit_exp=0,
        abscissa_temp_unit_exp=0, abscissa_axis_units_lab="s",
        ordinate_spec_data_type=STRAIN, ordinate_len_unit_exp=0, ordinate_force_unit_exp=0,
        ordinate_temp_unit_exp=0, ordinate_axis_units_lab="m/m",
        orddenom_spec_data_type=UNKNOWN, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0,
        orddenom_temp_unit_exp=0, orddenom_axis_units_lab="NONE",
        z_axis_spec_data_type=UNKNOWN, z_axis_len_unit_exp=0, z_axis_force_unit_exp=0,
        z_axis_temp_unit_exp=0, z_axis_axis_units_lab="NONE",
        data=data, x=start_time + np.arange(data.size) / sample_rate)
    return _write(path, [_units(), record])


@dataclass(frozen=True, kw_only=True)
class UffRecord:
    """One dataset 58 time record read back, in SI."""

    name: str  #: the channel's ``id1`` and response node/direction
    samples: NDArray[np.float64]  #: ordinate scaled to strain [-], (n,)
    sample_rate: float  #: 1 / abscissa_inc [Hz]
    start_time: float  #: abscissa_min [s]
    units: str  #: the ordinate's unit label as written


def _sets(path: Path, wanted: int) -> list[dict]:
    import pyuff

    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as err:  # pyuff raises bare Exceptions for a damaged file
        raise ValueError(f"{path}: not a readable UFF file ({type(err).__name__}: {err})") from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    return [s for s in sets if s.get("type") == wanted]


def _channel(s: dict) -> str:
    return f"{s['id1'].strip()} (node {s['rsp_node']}, dir {s['rsp_dir']})"


def read_record_58(path: str | Path, *, channel: str | None = None) -> UffRecord:
    """The time record of ``path`` (its only dataset 58, or the one whose ``id1`` is ``channel``).

    Raises
    ------
    ValueError
        If the file holds no (or, without ``channel``, several) time records, the record is not
        a time response, not evenly sampled or not a strain.
    """
    path = Path(path)
    records = _sets(path, 58)
    names = [_channel(s) for s in records]
    if channel is not None:
        records = [s for s in records if s["id1"].strip() == channel]
    if len(records) != 1:
        raise ValueError(f"{path}: {len(records)} matching dataset-58 records "
                         f"({'; '.join(names) or 'none'}): choose one with --channel ID1")
    s = records[0]
    if s["func_type"] != TIME_RESPONSE or s["abscissa_spec_data_type"] not in (TIME, UNKNOWN):
        raise ValueError(f"{path}: dataset 58 is function type {s['func_type']} over abscissa "
                         f"type {s['abscissa_spec_data_type']}; a time response (1, 17) is needed")
    label = str(s.get("ordinate_axis_units_lab", "")).strip()
    factor = _strain_factor(label)
    if s["ordinate_spec_data_type"] not in (STRAIN, GENERAL, UNKNOWN) or factor is None:
        raise ValueError(f"{path}: the ordinate is data type {s['ordinate_spec_data_type']} in "
                         f"{label!r}; a strain ({STRAIN}) in one of {STRAIN_UNITS_HELP}")
    if not s.get("abscissa_spacing", 1):
        raise ValueError(f"{path}: uneven abscissa; resample the record to a uniform time step")
    return UffRecord(name=_channel(s),
                     samples=np.real(np.asarray(s["data"], float)) * factor,
                     sample_rate=1.0 / float(s["abscissa_inc"]),
                     start_time=float(s["abscissa_min"]), units=label)


@dataclass(frozen=True, kw_only=True)
class UffModes:
    """Datasets 2411 and 55 read back."""

    node_ids: NDArray[np.int64]  #: (n_nodes,)
    coordinates_m: NDArray[np.float64]  #: (n_nodes, 3) [m]
    frequencies_hz: NDArray[np.float64]  #: (n_modes,)
    damping_ratios: NDArray[np.float64]  #: viscous ξ [-], (n_modes,)
    modal_masses: NDArray[np.float64]  #: (n_modes,)
    shapes: NDArray[np.float64]  #: translations at the nodes, (n_modes, n_nodes, 3)
    descriptions: tuple[str, ...]  #: each mode's ``id4``
    units_code: int  #: dataset 164 units code (1: SI)


def write_modes_55(path: str | Path, *, node_ids: NDArray[np.int64],
                   coordinates_m: NDArray[np.float64], frequencies_hz: NDArray[np.float64],
                   damping_ratios: NDArray[np.float64], shapes: NDArray[np.float64],
                   descriptions: tuple[str, ...], header: tuple[str, str, str]) -> Path:
    """Write datasets 164, 2411 (nodes [m]) and one 55 per mode (unit modal mass).

    ``shapes`` are (n_modes, n_nodes, 3) translations; ``header`` the ``id1``-``id3`` lines
    (80 characters each), ``descriptions`` each mode's ``id4``.
    """
    import pyuff

    ids, xyz = np.asarray(node_ids, np.int64), np.asarray(coordinates_m, float)
    shapes = np.asarray(shapes, float)
    if shapes.shape != (len(frequencies_hz), len(ids), 3) or xyz.shape != (len(ids), 3):
        raise ValueError(f"shapes {shapes.shape} and coordinates {xyz.shape} do not match "
                         f"{len(frequencies_hz)} modes at {len(ids)} nodes")
    nodes = pyuff.prepare_2411(node_nums=ids, def_cs=np.zeros(len(ids), int),
                               disp_cs=np.zeros(len(ids), int), color=np.ones(len(ids), int),
                               x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2])
    modes = [pyuff.prepare_55(
        id1=header[0][:80], id2=header[1][:80], id3=header[2][:80], id4=descriptions[k][:80],
        id5="units: m, Hz (dataset 164: SI)", model_type=1, analysis_type=NORMAL_MODES,
        data_ch=TRANSLATION_3DOF, spec_data_type=DISPLACEMENT, data_type=2, n_data_per_node=3,
        r1=shapes[k, :, 0], r2=shapes[k, :, 1], r3=shapes[k, :, 2], load_case=1, mode_n=k + 1,
        freq=float(frequencies_hz[k]), modal_m=1.0, modal_damp_vis=float(damping_ratios[k]),
        modal_damp_his=0.0, node_nums=ids) for k in range(len(frequencies_hz))]
    return _write(path, [_units(), nodes, *modes])


def read_modes_55(path: str | Path) -> UffModes:
    """The nodes (2411) and normal modes (55) of ``path``, modes in file order."""
    path = Path(path)
    units = _sets(path, 164)
    nodes = _sets(path, 2411)
    modes = [s for s in _sets(path, 55) if s["analysis_type"] == NORMAL_MODES]
    if not modes:
        raise ValueError(f"{path}: no dataset 55 of normal modes")
    ids = np.asarray(modes[0]["node_nums"], np.int64)
    xyz = np.full((len(ids), 3), np.nan)
    if nodes:
        where = {int(n): i for i, n in enumerate(nodes[0]["node_nums"])}
        rows = [where[int(n)] for n in ids]
        xyz = np.column_stack([np.asarray(nodes[0][c], float)[rows] for c in "xyz"])
    return UffModes(
        node_ids=ids, coordinates_m=xyz,
        frequencies_hz=np.array([float(s["freq"]) for s in modes]),
        damping_ratios=np.array([float(s["modal_damp_vis"]) for s in modes]),
        modal_masses=np.array([float(s["modal_m"]) for s in modes]),
        shapes=np.stack([np.column_stack([s["r1"], s["r2"], s["r3"]]) for s in modes]),
        descriptions=tuple(s["id4"].strip() for s in modes),
        units_code=int(units[0]["units_code"]) if units else 0)


def read_uff(path: str | Path, *, sample_rate: float | None = None, group: str | None = None,
             channel: str | None = None):
    """A :class:`chisel.damping.records.RawRecord` from the dataset 58 of ``path``
    (:func:`read_record_58`); ``sample_rate`` [Hz], if given, must agree with it to 0.1 %."""
    from chisel.damping.records import RawRecord, check_samples

    if group is not None:
        raise ValueError(f"{path}: --group applies to TDMS files only (UFF: --channel ID1)")
    record = read_record_58(path, channel=channel)
    if sample_rate is not None and abs(sample_rate / record.sample_rate - 1.0) > 1e-3:
        raise ValueError(f"{path}: --fs {sample_rate} Hz disagrees with the file's abscissa "
                         f"step ({record.sample_rate:.6g} Hz)")
    check_samples(record.name, record.samples, record.sample_rate)
    return RawRecord(source=f"{path} [{record.name}]", samples=record.samples,
                     sample_rate=record.sample_rate, start_time=record.start_time)


def write_synthetic_uff(path: str | Path, record) -> Path:
    """A :class:`chisel.damping.synthetic.SyntheticRecord` as dataset 58 (strain, SI)."""
    return write_record_58(path, record.strain, sample_rate=record.spec.sample_rate,
                           start_time=float(record.time[0]), description="chisel synth strain")
