"""Progress and log output: plain lines as they happen off a terminal; other libraries quiet."""

from __future__ import annotations

import logging
import subprocess
import sys

from chisel.studies.cli.progress import progress_display


def test_converge_prints_one_progress_line_per_level_to_a_pipe(tmp_path):
    done = subprocess.run([sys.executable, "-m", "chisel", "converge", "--model", "1d",
                           "--levels", "3", "--out", str(tmp_path)],
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    lines = [x for x in done.stderr.splitlines() if x.startswith("1D convergence [")]
    assert [x.split("]")[0] for x in lines] == [f"1D convergence [{k}/3" for k in (1, 2, 3)]


def test_third_party_info_is_dropped_unless_verbose(capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False)
    for verbose in (False, True):
        with progress_display(True, verbose=verbose):
            logging.getLogger("skfem.assembly").info("Initializing CellBasis")
            logging.getLogger("skfem.assembly").warning("a real warning")
            logging.getLogger("chisel.studies.x").info("ours")
        err = capsys.readouterr().err.splitlines()
        assert ("Initializing CellBasis" in err) == verbose
        assert "a real warning" in err and "ours" in err
