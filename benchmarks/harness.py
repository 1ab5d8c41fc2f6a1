"""What every benchmark here shares: child processes, their peak memory, medians, the load.

A benchmark measures each run in a fresh Python process (its script with ``--child ...``), so
the peak resident memory is the run's own (``VmHWM``, :func:`peak_mb`); :func:`median_runs`
repeats a run and keeps the median of every time and memory figure (keys ending ``_s`` or
``_mb``), because the 2-core machines here are shared and single runs are noisy;
:func:`load_line` states the machine's load beside the figures.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path


def peak_mb() -> float:
    """Peak resident memory of this process so far [MB] (``VmHWM``)."""
    text = Path("/proc/self/status").read_text()
    return int(text.split("VmHWM:")[1].split()[0]) / 1024.0


def spawn(script: str | Path, *args: str) -> dict:
    """Run ``script --child *args`` in a fresh process; its last stdout line, as JSON."""
    out = subprocess.run([sys.executable, str(script), "--child", *args], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def median_runs(script: str | Path, repeat: int, *args: str) -> dict:
    """:func:`spawn` ``repeat`` times: the last run, its times and memories the medians."""
    runs = [spawn(script, *args) for _ in range(repeat)]
    out = dict(runs[-1])
    for key, value in runs[-1].items():
        if key.endswith(("_s", "_mb")) and isinstance(value, int | float):
            out[key] = statistics.median(r[key] for r in runs)
    return out


def load_line(when: str) -> str:
    """The machine's load average, to print beside the figures measured ``when``."""
    one, five, _ = os.getloadavg()
    return (f"machine load {when}: {one:.1f} (1 min), {five:.1f} (5 min) on "
            f"{os.cpu_count()} cores: above about 0, other work makes the times indicative")
