"""``chisel identify`` (damping from strain records) and ``chisel synth`` (synthetic records)."""

from __future__ import annotations

import argparse
import logging
import math
from functools import partial
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.report.output import atomic_path, format_table, print_json, save_figure

log = logging.getLogger(__name__)


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``identify`` and ``synth`` (their defaults read from the options they build)."""
    from chisel.damping.identify import IdentifyOptions
    from chisel.damping.synthetic import RecordSpec

    ident = partial(opts.default_of, IdentifyOptions)
    spec = partial(opts.default_of, RecordSpec)
    p = sub.add_parser("identify", parents=[common], help=summary("identify"),
                       description="Identify every stable mode of each record (stabilisation "
                                   "diagram, then a least-squares fit over every sample); with "
                                   "several files also one joint fit of all of them.",
                       epilog="exit status: 0 all files identified, 1 some failed (reported, "
                              "the rest identified), 2 all failed or a usage error")
    p.add_argument("files", nargs="+", type=Path, metavar="FILE",
                   help="strain records: CSV, TDMS or UFF dataset 58 (.uff/.unv)")
    p.add_argument("--modes", type=int, metavar="N",
                   help="report at most N modes, the lowest (default: every stable mode)")
    p.add_argument("--method",  # checked by IdentifyOptions
                   help="estimator reported: fit (the multi-mode time-domain fit), hilbert or "
                        f"logdec (default {ident('method')})")
    p.add_argument("--fs", type=float, metavar="HZ", help="sample rate of a strain-only CSV")
    p.add_argument("--group", help="TDMS group")
    p.add_argument("--channel", help="TDMS channel (default: the one channel that says strain)")
    p.add_argument("--time-column", metavar="NAME|K",
                   help="CSV time column, by header name or 1-based index")
    p.add_argument("--strain-column", metavar="NAME|K",
                   help="CSV strain column, by header name or 1-based index")
    p.add_argument("--units", metavar="UNIT",
                   help="CSV strain unit where the header gives none (or there is no header): "
                        "um/m, mm/m, m/m, ue, ...")
    p.add_argument("--encoding", metavar="NAME",
                   help="CSV text encoding, e.g. cp1252 (default: detected: UTF-8/16 by "
                        "byte-order mark, UTF-8, else cp1252)")
    p.add_argument("--skip-rows", type=int, metavar="N",
                   help="CSV lines before the header (default: found: the first line followed "
                        "by numeric rows of its width)")
    p.add_argument("--fmin", type=float, metavar="HZ",
                   help=f"lowest mode frequency searched (default {ident('f_min_hz'):g})")
    p.add_argument("--fmax", type=float, metavar="HZ",
                   help="highest mode searched (default: Nyquist; checked against it)")
    p.add_argument("--hum-hz", type=float, metavar="HZ",
                   help=f"mains frequency projected out, 0 for none (default {ident('hum_hz'):g})")
    p.add_argument("--plot", type=Path, metavar="OUT.png",
                   help="write the simulated-vs-measured overlay (paper Fig. 10)")
    p.add_argument("--plot-stab", type=Path, metavar="OUT.png",
                   help="write the stabilisation diagram (one per file with several files)")
    p.set_defaults(func=run_identify)

    s = sub.add_parser("synth", parents=[common], help=summary("synth"))
    s.add_argument("out", type=Path, metavar="OUT.csv|OUT.tdms|OUT.uff",
                   help="the record to write; its format by suffix")
    s.add_argument("--mode", nargs=3, type=float, action="append", metavar=("F_HZ", "XI", "AMP"),
                   help="a mode: natural frequency, damping ratio, amplitude (repeatable); "
                        "default: the paper's FDO1 replica")
    s.add_argument("--fs", type=float, metavar="HZ",
                   help=f"sample rate [Hz] (default {spec('sample_rate'):g})")
    s.add_argument("--duration-ms", type=float,
                   help=f"record length after the trigger [ms] (default "
                        f"{1e3 * spec('duration'):g})")
    s.add_argument("--pretrigger-ms", type=float,
                   help=f"record length before the impact [ms] (default "
                        f"{1e3 * spec('pretrigger'):g})")
    s.add_argument("--snr-db", type=float,
                   help=f"signal-to-noise ratio of the white noise added [dB] (default "
                        f"{spec('snr_db'):g})")
    s.add_argument("--bits", type=int, help=f"ADC resolution [bits] (default {spec('bits')})")
    s.add_argument("--full-scale", type=float, help="ADC range +-FS [strain] (clips above)")
    s.add_argument("--dc", type=float, help=f"DC offset [strain] (default {spec('dc_offset'):g})")
    s.add_argument("--hum", type=float,
                   help=f"{spec('hum_hz'):g} Hz hum amplitude [strain] (default "
                        f"{spec('hum_amplitude'):g})")
    s.add_argument("--seed", type=int, help=f"noise seed (default {spec('seed')})")
    s.set_defaults(func=run_synth)


def _options(args: argparse.Namespace):
    from chisel.damping.identify import IdentifyOptions
    from chisel.damping.readers import check_csv_options

    check_csv_options(units=args.units, encoding=args.encoding, skip_rows=args.skip_rows)

    if args.fs is not None and not args.fs > 0:
        raise ValueError(f"--fs must be > 0 Hz, got {args.fs}")
    given = {k: v for k, v in {"n_modes": args.modes, "method": args.method,
                               "f_min_hz": args.fmin, "f_max_hz": args.fmax}.items()
             if v is not None}
    if args.hum_hz is not None:
        given["hum_hz"] = args.hum_hz or None  # 0: no hum
    return IdentifyOptions(**given)


def _plot_path(base: Path, file: Path, several: bool) -> Path:
    tag = f"{file.stem}_{file.suffix.lstrip('.')}"
    return base.with_name(f"{base.stem}-{tag}{base.suffix}") if several else base


def _one(file: Path, args: argparse.Namespace, options, params: ChiselParams, several: bool):
    """Identify one file (and write its figures); raises on any bad input."""
    from chisel.damping.identify import identify
    from chisel.damping.records import load_record

    log.info("identifying %s", file)
    record = load_record(file, sample_rate=args.fs, group=args.group, channel=args.channel,
                         time_column=args.time_column, strain_column=args.strain_column,
                         units=args.units, encoding=args.encoding, skip_rows=args.skip_rows)
    for note in record.notes:
        log.info("%s", note)
    result = identify(record, options)
    for note in result.warnings:
        log.warning("%s: %s", file, note)
    data = result.to_dict()
    if args.plot_stab is not None:
        from chisel.studies.report.stabplot import stabilisation_figure

        path = save_figure(stabilisation_figure(result, title=file.name),
                           _plot_path(args.plot_stab, file, several), dpi=110)
        data["stabilisation"]["png"] = str(path)
    if args.plot is not None:
        if result.rayleigh is None:
            raise ValueError(f"{file}: the overlay needs alpha, beta: two modes or more")
        from chisel.studies.overlay import overlay, overlay_figure

        ov = overlay(record, result.rayleigh.coefficients, params)
        path = save_figure(overlay_figure(ov, title=f"{file.name}: measured vs simulated"),
                           _plot_path(args.plot, file, several), dpi=120)
        data["overlay"] = {**ov.to_dict(), "png": str(path)}
    return result, data


def run_identify(args: argparse.Namespace, params: ChiselParams) -> int:
    """Identify every file; a bad file is reported and does not stop the others.

    Exit status: 0 all identified, 1 some failed, 2 all failed (usage errors raise: 2).
    """
    options = _options(args)
    several = len(args.files) > 1
    results, objects, failed = [], [], []
    for file in args.files:
        try:
            result, data = _one(file, args, options, params, several)
        except Exception as err:  # a bad file of any kind is reported
            msg = str(err) if str(file) in str(err) else f"{file}: {type(err).__name__}: {err}"
            log.error("%s", msg)
            failed.append({"file": str(file), "error": msg})
            continue
        results.append(result)
        objects.append(data)
    out = _output(results, objects, failed, options, several, args.files[0])
    print_json(args, out) if args.json else print(identify_text(objects, out, failed))
    if not failed:
        return 0
    return 1 if results else 2


def _output(results, objects, failed, options, several: bool, first: Path) -> dict:
    """The JSON object: one file's, or records + summary + joint fit + failures."""
    from chisel.damping.identify import summarize

    if not several:
        return objects[0] if objects else {"file": str(first), "error": failed[0]["error"]}
    out = {"records": objects, "summary": summarize(results) if results else None,
           "joint": None, "failed": failed}
    if len(results) >= 2:
        from chisel.damping.joint import identify_joint

        try:
            out["joint"] = identify_joint(results, options).to_dict()
        except Exception as err:  # the per-record results stand without it
            log.error("joint fit: %s", err)
            out["joint"] = {"error": f"{type(err).__name__}: {err}"}
    return out


def _g(x: float, fmt: str) -> str:
    return "-" if x is None or not math.isfinite(x) else format(x, fmt)


def identify_text(objects: list[dict], out: dict, failed: list[dict]) -> str:
    """The human-readable form of ``chisel identify``."""
    parts = []
    for d in objects:
        r = d["record"]
        rows = [(m["mode"], _g(m["f_hz"], ".2f"), _g(m["fn_hz"], ".2f"), _g(m["xi"], ".5f"),
                 _g(m["xi_std"], ".2g"), m["method"], _g(m["fft_f_hz"], ".1f"),
                 *(_g(e["xi"], ".5f") if e else "-" for e in m["estimators"].values()))
                for m in d["modes"]]
        head = (f"{d['file']}: {r['samples']} samples, {r['length_s'] * 1e3:.4g} ms at "
                f"{r['sample_rate_hz']:.6g} Hz, noise {_g(r['noise_rms'], '.3g')}, "
                f"clipped: {r['clipped']}")
        names = list(d["modes"][0]["estimators"]) if d["modes"] else []
        table = format_table(("mode", "f* [Hz]", "fn [Hz]", "xi", "xi_std", "method",
                              "FFT f [Hz]", *[f"xi {n}" for n in names]), rows)
        ray = d["rayleigh"]
        text = f"{head}\n{table}"
        if ray:
            text += (f"\nRayleigh (least squares): alpha = {ray['alpha']:.5g} +- "
                     f"{ray['alpha_std']:.2g} 1/s, beta = {ray['beta']:.4g} +- "
                     f"{ray['beta_std']:.2g} s; eq. 1.2: alpha = {ray['eq_1_2']['alpha']:.5g}, "
                     f"beta = {ray['eq_1_2']['beta']:.4g}"
                     f"\nRayleigh test: {ray['test']['sentence']}")
        if "overlay" in d:
            text += f"\noverlay R^2 = {d['overlay']['r2']:.3f}: {d['overlay']['png']}"
        text += "".join(f"\nnote: {n}" for n in r.get("notes", []))
        text += "".join(f"\nwarning: {w}" for w in d.get("warnings", []))
        parts.append(text)
    if out.get("summary"):
        rows = [(m["mode"], _g(m["f_hz"]["mean"], ".2f"), _g(m["f_hz"]["std"], ".2g"),
                 _g(m["xi"]["mean"], ".5f"), _g(m["xi"]["std"], ".2g"))
                for m in out["summary"]["modes"]]
        parts.append("Summary over records\n" + format_table(
            ("mode", "f* mean", "f* std", "xi mean", "xi std"), rows))
    if out.get("joint") and "modes" in out["joint"]:
        parts.append(_joint_text(out["joint"]))
    parts += [f"FAILED {f['error']}" for f in failed]
    return "\n\n".join(parts)


def _joint_text(j: dict) -> str:
    """Joint f, ξ beside each record's own ξ, and the joint Rayleigh fit."""
    rows = [(m["mode"], _g(m["f_hz"], ".2f"), _g(m["xi"], ".5f"), _g(m["xi_std"], ".2g"),
             *(_g(p["xi"], ".5f") if p["xi"] is not None else "-" for p in m["per_record"]))
            for m in j["modes"]]
    names = [f"xi rec {k + 1}" for k in range(j["records"])]
    text = (f"Joint fit of {j['records']} records (shared f, xi)\n"
            + format_table(("mode", "f* [Hz]", "xi", "xi_std", *names), rows))
    ray = j["rayleigh"]
    if ray:
        text += (f"\nRayleigh (joint): alpha = {ray['alpha']:.5g} +- {ray['alpha_std']:.2g} 1/s,"
                 f" beta = {ray['beta']:.4g} +- {ray['beta_std']:.2g} s, correlation "
                 f"{ray['alpha_beta_correlation']:.2f}\nRayleigh test (joint): "
                 f"{ray['test']['sentence']}")
    return text


def run_synth(args: argparse.Namespace, params: ChiselParams) -> int:
    """Write a synthetic record; ``.tdms`` suffix: LabVIEW TDMS, else CSV."""
    from chisel.damping.synthetic import SyntheticMode, generate, write_csv, write_tdms
    from chisel.studies.overlay import paper_replica_spec

    ms = {"duration": args.duration_ms, "pretrigger": args.pretrigger_ms}
    given = {"sample_rate": args.fs, "snr_db": args.snr_db, "bits": args.bits,
             "full_scale": args.full_scale, "dc_offset": args.dc, "hum_amplitude": args.hum,
             "seed": args.seed} | {k: None if v is None else v * 1e-3 for k, v in ms.items()}
    fields = {k: v for k, v in given.items() if v is not None}
    if args.mode:
        from chisel.damping.synthetic import RecordSpec

        modes = tuple(SyntheticMode(frequency_hz=f, xi=x, amplitude=a) for f, x, a in args.mode)
        spec = RecordSpec(modes=modes, **fields)
    else:
        spec = paper_replica_spec(**fields)
    record = generate(spec)
    from chisel.damping.uff import write_synthetic_uff  # .uff/.unv: dataset 58

    writer = {".tdms": write_tdms, ".uff": write_synthetic_uff,
              ".unv": write_synthetic_uff}.get(args.out.suffix.lower(), write_csv)
    with atomic_path(args.out) as tmp:
        writer(tmp, record)
    summary = {"file": str(args.out), "samples": len(record.strain), "clipped": record.clipped,
               "modes": [{"fn_hz": m.frequency_hz, "f_hz": m.damped_frequency_hz, "xi": m.xi,
                          "amplitude": m.amplitude} for m in spec.modes]}
    if args.json:
        print_json(args, summary)
    else:
        print(f"wrote {args.out} ({len(record.strain)} samples)")
    return 0
