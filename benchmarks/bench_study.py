"""Benchmark: what the default study, the quick study and ``chisel compare`` cost.

Each run is a fresh ``chisel`` process under GNU time (wall, CPU, peak resident memory), from
empty caches (a new mesh cache and output directory per run); ``compare`` also runs a second
time on the mesh cache its first run filled. For the studies the per-step figures come from
``results.json`` (``meta.costs``: wall, CPU of the process and its peak memory at the step's
end). Medians of ``--repeat`` runs (default 3) are printed beside the targets of the
performance issue, with the machine's load before and after (other work makes the times
indicative only).

Run: ``.venv/bin/python benchmarks/bench_study.py [--repeat 3] [--only study quick compare]
[--json FILE]`` (about 10 min with the defaults on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from harness import load_line

CHISEL = [sys.executable, "-m", "chisel"]
#: (what, target wall [s], target peak [GB]) of the performance issue
TARGETS = {"study": (180.0, 2.5), "quick": (15.0, None), "compare cold": (60.0, None),
           "compare cached": (15.0, None)}


def timed(args: list[str]) -> dict:
    """Run ``chisel *args`` under GNU time: wall, user + system CPU [s], peak RSS [GB]."""
    proc = subprocess.run(["/usr/bin/time", "-f", "%e %U %S %M", *CHISEL, *args],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"chisel {' '.join(args)} failed:\n{proc.stderr[-2000:]}")
    wall, user, system, peak_kb = proc.stderr.strip().splitlines()[-1].split()
    return {"wall_s": float(wall), "cpu_s": float(user) + float(system),
            "peak_gb": int(peak_kb) / 1e6}


def study_run(quick: bool) -> dict:
    """One study from empty caches: totals and ``meta.costs``."""
    with tempfile.TemporaryDirectory(prefix="bench-study-") as tmp:
        out, meshes = Path(tmp) / "out", Path(tmp) / "meshes"
        run = timed(["study", "--quiet", "--out", str(out), "--mesh-cache", str(meshes),
                     *(["--quick"] if quick else [])])
        costs = json.loads((out / "results.json").read_text())["meta"]["costs"]
    return run | {"steps": {c["name"]: c for c in costs}}


def compare_runs() -> tuple[dict, dict]:
    """``chisel compare`` from an empty mesh cache, then again with it filled."""
    tmp = Path(tempfile.mkdtemp(prefix="bench-compare-"))
    try:
        args = ["compare", "--json", "--quiet", "--mesh-cache", str(tmp / "meshes")]
        return timed(args), timed(args)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _median(runs: list[dict]) -> dict:
    out = {k: statistics.median(r[k] for r in runs) for k in ("wall_s", "cpu_s", "peak_gb")}
    if "steps" in runs[0]:
        out["steps"] = {name: {k: statistics.median(r["steps"][name][k] for r in runs)
                               for k in ("wall_s", "cpu_s", "peak_rss_gb")}
                        for name in runs[0]["steps"]}
    return out


def _print(name: str, m: dict) -> None:
    wall_target, peak_target = TARGETS[name]
    peak = "" if peak_target is None else f" (target <= {peak_target:g} GB)"
    print(f"{name:<15} wall {m['wall_s']:7.1f} s (target <= {wall_target:g} s)  "
          f"CPU {m['cpu_s']:7.1f} s  peak {m['peak_gb']:5.2f} GB{peak}")
    for step, c in m.get("steps", {}).items():
        print(f"    {step:<13} wall {c['wall_s']:7.1f} s  CPU {c['cpu_s']:7.1f} s  "
              f"peak so far {c['peak_rss_gb']:5.2f} GB")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per figure (median)")
    parser.add_argument("--only", nargs="+", choices=("study", "quick", "compare"),
                        default=["study", "quick", "compare"], help="what to run")
    parser.add_argument("--json", type=Path, help="also write the medians as JSON")
    args = parser.parse_args()
    print(load_line("before"))
    medians: dict[str, dict] = {}
    if "quick" in args.only:
        medians["quick"] = _median([study_run(True) for _ in range(args.repeat)])
    if "compare" in args.only:
        pairs = [compare_runs() for _ in range(args.repeat)]
        medians["compare cold"] = _median([p[0] for p in pairs])
        medians["compare cached"] = _median([p[1] for p in pairs])
    if "study" in args.only:
        medians["study"] = _median([study_run(False) for _ in range(args.repeat)])
    print(f"medians of {args.repeat} run(s), each from empty caches:")
    for name, m in medians.items():
        _print(name, m)
    print(load_line("after"))
    if args.json:
        args.json.write_text(json.dumps(medians, indent=1))


if __name__ == "__main__":
    main()
