"""The stability map's CI slice: python -m mpe stability --coarse runs the
dam break through its impact with the default and with no stabiliser as a
sweep, and writes the table and figure."""
import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

SOURCE = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def test_the_coarse_stability_map_finds_the_default_stable_and_no_stabiliser_not(tmp_path):
    out, docs = tmp_path / "map", tmp_path / "docs"
    cmd = [sys.executable, "-m", "mpe", "stability", "--coarse", "--out", str(out), "--docs", str(docs),
           "--source", str(SOURCE), "--threads", "1"]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout + run.stderr
    rows = {r["variant"]: r for r in csv.DictReader(open(out / "stability.csv"))}
    assert rows["default"]["status"] == "ok" and rows["default"]["outcome"] == "survived"
    assert float(rows["default"]["t_reached"]) == pytest.approx(0.3, abs=1e-3)
    # Measured: a pair 0.006 l0 apart at 0.238 s (0.184 s since the pair loops
    # went four at a time: round-off moves a run without a stabiliser's end,
    # not its kind); the default's closest is 0.13-0.21 l0.
    bare = rows["no stabiliser"]
    assert bare["outcome"] == "failed" and "neighbour" in bare["cause"]
    assert float(bare["t_reached"]) < 0.3
    assert float(bare["min_pair_distance"]) < 0.02 < float(rows["default"]["min_pair_distance"])
    text = (docs / "stability.md").read_text()
    assert "| dam_break | 0.005 m | ✓" in text
    assert f"**✗ {float(bare['t_reached']):.3f} s** pair collapse" in text
    assert (docs / "stability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_cell_that_fails_in_the_relaxation_is_shown_as_such():
    from mpe import stability
    row = {k: "" for k in stability.COLUMNS}
    row.update(status="ok", outcome="failed", t_reached=0.0, t_end=2.0, cause="in the relaxation: the run became "
               "unstable at t = 0.5 s (step 900): fluid particle 3 at (1, 0) m moved more than l0 in a step")
    assert stability._cell(row) == "**✗ in the relaxation** (jump > l0)"
    row.update(t_reached=0.8, cause="fluid particle 3 at (1, 0) m is compressed to n / n0 - 1 = 0.31",
               max_compression=0.31, min_pair_distance=0.2)
    assert stability._cell(row) == "**✗ 0.800 s** compressed (n/n0−1 0.31, pair 0.20 l0)"
