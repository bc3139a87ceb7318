"""python -m mpe sweep: a grid of runs as Dask tasks on a LocalCluster, one CSV."""
import csv
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("dask.distributed")

from mpe import sweep  # noqa: E402

SOURCE = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CASE = SOURCE / "cases" / "lee_fr101_coarse.toml"
SHORT = ["time.end=0.1", "time.output_interval=0", "scene.settle_time=0"]  # the machinery, not the physics


def test_grid_takes_every_combination():
    points = sweep.grid([CASE], [0.004, 0.005], ["time.end=0.1", "physics.gamma=7", "physics.gamma=5"])
    assert len(points) == 4  # 2 l0 x 2 gamma, time.end fixed
    assert {tuple(p["overrides"]) for p in points} == {
        ("time.end=0.1", f"physics.gamma={g}", f"scene.l0={l0!r}") for g in ("7", "5") for l0 in (0.004, 0.005)}
    with pytest.raises(ValueError, match="not KEY=VALUE"):
        sweep.grid([CASE], [], ["time.end"])


def test_two_point_sweep_on_a_local_cluster(tmp_path):
    out = tmp_path / "sweep"
    cmd = [sys.executable, "-m", "mpe", "sweep", str(CASE), "--l0", "0.004", "0.005", "--out", str(out),
           "--threads", "1"] + [a for s in SHORT for a in ("--set", s)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert list(rows[0]) == sweep.COLUMNS
    assert sorted(float(r["l0"]) for r in rows) == [0.004, 0.005]
    for r in rows:
        particles, steps = int(r["particles"]), int(r["steps"])
        # 0.1 s at dt = 0.3 l0 / c, c = 5 x 0.6327 m/s: 263 steps at 0.004 m, 210 at 0.005
        assert steps == pytest.approx(0.1 / (0.3 * float(r["l0"]) / (5 * 0.6327)), rel=0.02)
        assert int(r["particle_steps"]) == particles * steps
        assert float(r["wall_seconds"]) > 0
        assert math.isfinite(float(r["max_error_over_A"]))
    # The finer point has more particles.
    by_l0 = {float(r["l0"]): int(r["particles"]) for r in rows}
    assert by_l0[0.004] > 1.4 * by_l0[0.005]

    # Run again: the finished points are read back, not run again.
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("*/row.json")}
    assert len(stamps) == 2
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    assert "2 already done, 0 to run" in again.stdout
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert list(csv.DictReader(open(out / "results.csv"))) == rows

    # A bad point is a row with its error, and the sweep goes on.
    bad = subprocess.run(cmd + ["--set", "physics.gamma=0.5"], capture_output=True, text=True, timeout=600)
    assert bad.returncode == 1, bad.stderr
    rows = list(csv.DictReader(open(out / "results.csv")))
    assert [r["status"] for r in rows] == ["error", "error"]
    assert all("physics.gamma" in r["error"] and "[1, 20]" in r["error"] for r in rows)


def test_speed_accuracy_grid_and_chart(tmp_path):
    points = sweep.speed_accuracy_points(SOURCE)
    # four resolutions of each study for each of four variants
    assert len(points) == 32
    for study in ("small_gaussian", "lee_fr101"):
        for variant in ("default", "former default", "default, Courant 0.5", "default, sound speed 10 √(gh)"):
            assert sum(p["study"] == study and p["variant"] == variant for p in points) == 4
    assert len({sweep.point_id(p) for p in points}) == 32
    # The chart from rows as the sweep writes them (one failed point, one without the metric).
    small_h = {0.2 / n for n in (20, 25, 30, 40)}  # gaussian_small: h = 0.2 m
    lee_h = {0.04 / n for n in (8, 10, 40 / 3, 16)}  # lee_fr101: h = 0.04 m
    l0s = {p["study"]: set() for p in points}
    for p in points:
        l0s[p["study"]].add(float(p["overrides"][-1].split("=")[1]))
    assert sorted(l0s["small_gaussian"]) == pytest.approx(sorted(small_h))
    assert sorted(l0s["lee_fr101"]) == pytest.approx(sorted(lee_h))
    rows = []
    for p in points:
        l0 = float(p["overrides"][-1].split("=")[1])
        depth = 0.2 if p["study"] == "small_gaussian" else 0.04
        rows.append({"study": p["study"], "variant": p["variant"], "status": "ok", "l0_over_h": l0 / depth,
                     "wall_seconds": 0.01 * (depth / l0) ** 3, "particle_steps": 1e3 * (depth / l0) ** 3,
                     "max_error_over_A": 0.1 * l0 / depth if p["study"] == "small_gaussian" else "",
                     "crest_speed_error_laitone": 0.01 if p["study"] == "lee_fr101" else ""})
    rows[0]["status"] = "error"
    path = sweep.plot_speed_accuracy(rows, tmp_path / "chart.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_case_without_a_body_is_run_to_its_end(tmp_path):
    # No reference to validate against: the point is run (mpe.run) and its
    # row has the cost only.
    point = {"case": str(SOURCE / "cases" / "still_water.toml"),
             "overrides": ["time.end=0.005", "scene.tank.length=0.1", "gauge.1.x=0.05", "gauge.2.x=0.08"]}
    row = sweep.run_point(point, tmp_path, 1)
    assert row["status"] == "ok", row["error"]
    assert row["particles"] > 0 and row["steps"] > 0 and row["dt"] > 0
    assert row["particle_steps"] == row["particles"] * row["steps"]
    assert row["max_error_over_A"] == ""
    assert (tmp_path / row["id"] / "run" / "run.json").exists()
