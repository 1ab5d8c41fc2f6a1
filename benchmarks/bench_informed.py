"""Benchmark: the informed rod against certified 3D frequencies on solids it was not tuned to.

For every solid (the drawing chisel, the nominal solid, the stepped and uniform cylinders,
and the STEP family of :mod:`chisel_family`), prints

* the certified 3D axial frequencies ± their bars (:mod:`references`: computed once at
  ``--rtol``, kept as JSON);
* the sliced rod (areas sliced on the solid) and the informed rod, each with its gap
  f_3D/f_1D − 1;
* the term-by-term split of the sliced rod's gap: the frequency change of each term added
  (lateral inertia, each region with a sliding bottom, the clamp) and what remains;
* the wall time of building and slicing the solid (the slice cache then keeps it), and of one
  design with every region cached.

Then the median and worst |gap| over all solids and modes, and how many lie within
``--target`` (0.2 %) plus their bar. ``--checks`` adds: each 3D region solved again at
h = 3 mm (mesh dependence), the stepped cylinder's round regions solved by the 3D slab path
(against the axisymmetric one), and every region's compliance lumped at its jumps instead of
spread (the placement). ``--json F`` writes every number.

Run (one core): ``OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
CHISEL_CACHE=... .venv/bin/python benchmarks/bench_informed.py [--checks] [--json F]``.
References missing from the cache are computed first (minutes each) unless
``--no-compute``, which skips those solids.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from chisel_family import FAMILY  # the script's own folder
from references import PARAMETRIC, certified_reference, source_of


def _slicing_seconds(source: Any) -> float:
    """The seconds the source's solid takes to build and slice (the slice cache bypassed)."""
    from chisel.geometry.slicing import sliced_profile

    start = time.perf_counter()
    sliced_profile(source.shape, source.length_mm)
    return time.perf_counter() - start


def _pct(values: Any) -> str:
    return " ".join(f"{100 * v:+7.3f}" for v in values)


def _material() -> dict[str, float]:
    from chisel.geometry import ChiselParams

    p = ChiselParams()
    return {"youngs_modulus": p.youngs_modulus_pa, "density": p.density_kg_m3,
            "poisson_ratio": p.poisson_ratio}


def _lumped(design: Any, source: Any, material: dict[str, float]) -> np.ndarray:
    """The informed rod's frequencies with each region's compliance lumped at its first jump
    (or the middle of its first feature) and the clamp's at the clamp face, instead of spread
    by their static ū − u₁ [Hz]."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.informed import SeriesCompliance, informed_rod
    from chisel.fem1d.rods import source_sliced_rod
    from chisel.studies.informed import series_compliance

    sliced = source.sliced

    def spring(name: str, where: float, total: float) -> SeriesCompliance:
        return SeriesCompliance(name=name, z=np.array([where - 1e-6, where + 1e-6]),
                                cumulative=np.array([0.0, total]))

    e, corrections = material["youngs_modulus"], []
    for result in design.regions:
        region = result.region
        inside = [z for z in sliced.jumps_m if region.z_lo < z < region.z_hi]
        lo, hi = next((f for f in region.features if f[1] > 0.0), region.features[0])
        sliding = series_compliance(result, youngs_modulus=e, clamped=False).total
        corrections.append(spring(region.name, inside[0] if inside else 0.5 * (lo + hi),
                                  sliding))
        if result.clamped is not None:
            clamped = series_compliance(result, youngs_modulus=e, clamped=True).total
            corrections.append(spring("clamp", 2e-6, clamped - sliding))
    base = source_sliced_rod(source)
    rod = informed_rod(base, polar_moment=sliced.polar_moment,
                       poisson_ratio=material["poisson_ratio"], corrections=corrections)
    return rod_modes(rod, 4).frequencies_hz


def bench_solid(name: str, args: argparse.Namespace) -> dict[str, Any] | None:
    """Every figure of one solid (None: no reference and ``--no-compute``)."""
    from chisel.studies.informed import InformedOptions, informed_design

    ref = certified_reference(name, rtol=args.rtol, compute=not args.no_compute)
    if ref is None:
        print(f"{name}: no certified reference at rtol {args.rtol:g} (skipped)")
        return None
    source = source_of(name)
    slicing_s = _slicing_seconds(source)
    material = _material()
    start = time.perf_counter()
    design = informed_design(source, options=InformedOptions(solid_h_mm=args.solid_h_mm))
    first_s = time.perf_counter() - start
    f3, e3 = np.array(ref.frequencies_hz), np.array(ref.errors_hz)
    out = {"solid": name, "f3d_hz": f3.tolist(), "f3d_error_hz": e3.tolist(),
           "sliced_hz": design.sliced_hz.tolist(), "informed_hz": design.informed_hz.tolist(),
           "gap_sliced": (f3 / design.sliced_hz - 1).tolist(),
           "gap_informed": (f3 / design.informed_hz - 1).tolist(),
           "bar_informed": (e3 / design.informed_hz).tolist(),
           "terms": [{"name": t.name, "rel_change": (t.frequencies_hz / p.frequencies_hz
                                                     - 1).tolist(),
                      "compliance_m_per_n": t.compliance_m_per_n}
                     for p, t in zip(design.terms[:-1], design.terms[1:], strict=True)],
           "regions": [{"name": r.region.name, "z_mm": [1e3 * r.region.z_lo, 1e3 * r.region.z_hi],
                        "method": r.method, "e_c_sliding": r.sliding.total,
                        "e_c_clamped": None if r.clamped is None else r.clamped.total,
                        "rod_flexibility": r.sliding.rod_flexibility, "dofs": r.sliding.dofs,
                        "solve_s": r.sliding.seconds, "computed": r.computed}
                       for r in design.regions],
           "slicing_s": slicing_s, "regions_s": first_s,
           "design_ms": 1e3 * design.seconds_per_design, "reference_s": ref.seconds,
           "reference_levels": [lv["dofs"] for lv in ref.levels]}
    if args.checks:
        out["checks"] = _checks(name, source, design, material, args)
    _print_solid(out)
    return out


def _checks(name: str, source: Any, design: Any, material: dict[str, float],
            args: argparse.Namespace) -> dict[str, Any]:
    """Mesh dependence, the 3D path on round regions, lumped placement."""
    from chisel.studies.informed import InformedOptions, informed_design

    shape, sliced = source.shape, source.sliced
    checks: dict[str, Any] = {"lumped_hz": _lumped(design, source, material).tolist()}
    if any(not r.region.round for r in design.regions):
        coarse = informed_design(source, options=InformedOptions(solid_h_mm=args.coarse_h_mm))
        checks["coarse_h_mm"] = args.coarse_h_mm
        checks["coarse_hz"] = coarse.informed_hz.tolist()
        checks["coarse_e_c"] = [r.sliding.total for r in coarse.regions]
    if name == "stepped_cylinder":
        from chisel.geometry.junctions import find_regions

        solid = tuple(replace(r, round=False) for r in find_regions(sliced))
        checks["solid_path"] = _solid_path(shape, sliced, solid, design, material, args)
    return checks


def _solid_path(shape: Any, sliced: Any, regions: Any, design: Any, material: dict[str, float],
                args: argparse.Namespace) -> dict[str, Any]:
    """The stepped cylinder's round regions solved on 3D slabs instead of meridians."""
    from chisel.fem3d.junction import solid_compliance
    from chisel.geometry.junctions import region_profile
    from chisel.studies.informed import slab_mesher

    out = []
    for region, axisymmetric in zip(regions, design.regions, strict=True):
        mesh = slab_mesher(shape, region, args.solid_h_mm)
        for clamped in (False, True) if region.clamped else (False,):
            c = solid_compliance(mesh(), poisson_ratio=material["poisson_ratio"],
                                 clamped=clamped, profile=region_profile(sliced.profile, region),
                                 fit_spacing=args.solid_h_mm * 1e-3)
            exact = axisymmetric.clamped if clamped else axisymmetric.sliding
            out.append({"region": region.name, "clamped": clamped, "solid": c.total,
                        "axisymmetric": exact.total, "dofs": c.dofs})
    return {"h_mm": args.solid_h_mm, "regions": out}


def _print_solid(o: dict[str, Any]) -> None:
    f3, e3 = np.array(o["f3d_hz"]), np.array(o["f3d_error_hz"])
    print(f"\n== {o['solid']}  (slicing {o['slicing_s']:.1f} s, regions {o['regions_s']:.1f} s, "
          f"one design cached {o['design_ms']:.1f} ms; 3D levels {o['reference_levels']})")
    print("  mode          3D [Hz] ± bar     sliced [Hz]   gap %    informed [Hz]  gap %")
    for k in range(len(f3)):
        print(f"  {k + 1:4d} {f3[k]:14.2f} ± {e3[k]:5.2f} ({100 * e3[k] / f3[k]:.3f} %)"
              f" {o['sliced_hz'][k]:11.2f} {100 * o['gap_sliced'][k]:+7.3f}"
              f" {o['informed_hz'][k]:13.2f} {100 * o['gap_informed'][k]:+7.3f}")
    print("  split of the sliced rod's gap, % per mode (each term's f change; remainder = gap):")
    for t in o["terms"]:
        c = t["compliance_m_per_n"]
        extra = f"   C = {c:+.3e} m/N" if c else ""
        print(f"    {t['name']:22s} {_pct(t['rel_change'])}{extra}")
    print(f"    {'remainder':22s} {_pct(o['gap_informed'])}")
    for r in o["regions"]:
        clamped = "" if r["e_c_clamped"] is None else f", clamped {r['e_c_clamped']:+.4f}"
        print(f"    region {r['name']:18s} {r['z_mm'][0]:6.1f}-{r['z_mm'][1]:6.1f} mm "
              f"{r['method']:12s} E·C sliding {r['e_c_sliding']:+.4f}{clamped} 1/m "
              f"({100 * r['e_c_sliding'] / r['rod_flexibility']:+.2f} % of its rod), "
              f"{r['dofs']} dofs, {r['solve_s']:.1f} s")
    checks = o.get("checks")
    if checks:
        lumped = np.array(checks["lumped_hz"])
        print(f"    lumped at the jumps: gap {_pct(f3 / lumped - 1)}")
        if "coarse_hz" in checks:
            coarse = np.array(checks["coarse_hz"])
            print(f"    regions at h = {checks['coarse_h_mm']:g} mm: gap {_pct(f3 / coarse - 1)} "
                  f"(E·C {', '.join(f'{x:+.3f}' for x in checks['coarse_e_c'])})")
        for r in checks.get("solid_path", {}).get("regions", []):
            off = 100 * (r["solid"] / r["axisymmetric"] - 1)
            print(f"    3D slab path, {r['region']} (clamped {r['clamped']}): E·C {r['solid']:+.4f}"
                  f" vs axisymmetric {r['axisymmetric']:+.4f} ({off:+.2f} %)")


def _summary(rows: list[dict[str, Any]], target: float) -> dict[str, Any]:
    informed = np.abs(np.concatenate([r["gap_informed"] for r in rows]))
    sliced = np.abs(np.concatenate([r["gap_sliced"] for r in rows]))
    bars = np.concatenate([r["bar_informed"] for r in rows])
    within = int(np.sum(informed <= target + bars))
    costs = np.array([r["design_ms"] for r in rows])
    worst = max(rows, key=lambda r: np.max(np.abs(r["gap_informed"])))
    out = {"median_gap_informed": float(np.median(informed)),
           "worst_gap_informed": float(informed.max()), "worst_solid": worst["solid"],
           "median_gap_sliced": float(np.median(sliced)), "worst_gap_sliced": float(sliced.max()),
           "within_target": within, "values": int(informed.size), "target": target,
           "design_ms_median": float(np.median(costs)), "design_ms_max": float(costs.max())}
    print(f"\n== all {len(rows)} solids, {informed.size} frequencies")
    print(f"  sliced rod:   median |gap| {100 * out['median_gap_sliced']:.3f} %, worst "
          f"{100 * out['worst_gap_sliced']:.3f} %")
    print(f"  informed rod: median |gap| {100 * out['median_gap_informed']:.3f} % (target "
          f"<= 0.1 %), worst {100 * out['worst_gap_informed']:.3f} % ({worst['solid']}); "
          f"{within}/{informed.size} within {100 * target:g} % + bar")
    print(f"  one design with its regions cached: median {out['design_ms_median']:.1f} ms, "
          f"worst {out['design_ms_max']:.1f} ms (target <= 20 ms)")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--solids", nargs="*", default=[*PARAMETRIC, *FAMILY])
    parser.add_argument("--rtol", type=float, default=5e-4, help="certified references' rtol")
    parser.add_argument("--solid-h-mm", type=float, default=2.12,
                        help="graded slab mesh size of the non-round regions [mm]")
    parser.add_argument("--coarse-h-mm", type=float, default=3.0,
                        help="--checks: the coarser slab mesh [mm]")
    parser.add_argument("--target", type=float, default=2e-3)
    parser.add_argument("--checks", action="store_true")
    parser.add_argument("--no-compute", action="store_true",
                        help="skip solids whose reference is not cached")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--verbose", action="store_true")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(asctime)s %(name)s %(message)s")
    rows = [r for r in (bench_solid(name, args) for name in args.solids) if r is not None]
    if not rows:
        return 1
    summary = _summary(rows, args.target)
    if args.json:
        args.json.write_text(json.dumps({"solids": rows, "summary": summary}, indent=1,
                                        default=lambda x: None if x is None else float(x)))
    return 0 if math.isfinite(summary["worst_gap_informed"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
