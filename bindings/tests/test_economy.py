"""python -m mpe economy: the comparison of whole and economised scenes."""
import json

import numpy as np
import pytest

import mpe
from mpe import economy


def tank_with_bump(name, depth, l0, length, bump_x, chord, height, speed, gauge_x, t_end):
    """A flat tank with walls twice the depth high, a semi-ellipse sliding from
    bump_x at `speed`, and one gauge "g"."""
    c = mpe.Case()
    c.name = name
    c.depth, c.l0 = depth, l0
    c.add_tank(0.0, length, 2 * depth)
    c.add_body(bump_x, "semi_ellipse", {"length": chord, "height": height}, "instantaneous", {"speed": speed})
    c.add_gauge("g", gauge_x)
    c.t_end = t_end
    return c


def bump_case():
    c = tank_with_bump("bump", 0.04, 0.004, 3.0, 0.5, 0.049, 0.0065, 0.4, 0.6, 0.15)
    c.settle_time = 0.02
    return c


def test_compare_runs_both_scenes_and_the_docs_keep_other_rows(tmp_path):
    c = bump_case()
    g = c.g
    row = economy.compare(c, threads=1, series=tmp_path / "bump.npz", control=True)
    assert c.trim and c.settle_cache and c.g == g  # the caller's case is left as it was
    saved = np.load(tmp_path / "bump.npz")
    assert list(saved["names"]) == ["g"] and saved["whole"].shape == saved["economised"].shape
    # The rounding control: a flow that does not break repeats itself under
    # a change of g of 1e-13 (its gauges part by rounding, not by waves).
    assert saved["control"].shape[1] == 1 and 0 <= row.control_diff_over_h < 1e-6
    assert np.nanmax(np.abs(saved["whole"] - saved["economised"])) == pytest.approx(row.gauge_diff_over_h * c.depth)
    assert row.particles < 0.5 * row.particles_whole and row.saved > 0.5
    assert row.whole == (0.0, 3.0) and 0 < row.modelled[0] < row.modelled[1] < 3.0
    assert row.peak_over_h > 0.02  # the bump's wave reaches the gauge (measured 0.052 h)
    assert row.gauge_diff_over_h < 0.005  # measured 4.1e-4 h
    assert row.worst_gauge == "g" and 0 < row.worst_time <= c.t_end + 1e-9
    row.measured_at = "test"
    old = economy.Row(**{**row.__dict__, "name": "lee_fr101", "measured_at": "before"})
    economy.write_docs([old], tmp_path, coarse=False, threads=1)
    economy.write_docs([row], tmp_path, coarse=False, threads=1)
    kept = json.loads((tmp_path / "economy_paper.json").read_text())
    assert [r["name"] for r in kept] == ["lee_fr101", "bump"]
    text = (tmp_path / "economy_paper.md").read_text()
    assert "lee_fr101 at before" in text and "| bump |" in text and "rounding control" in text
    assert f"| {row.control_diff_over_h:.1e} |" in text  # the other row has none: a dash


def test_unknown_cases_are_refused_with_the_choices():
    with pytest.raises(ValueError, match="gaussian_michele"):
        economy.run(cases=["nonesuch"])


def test_frozen_water_is_flagged_live_and_in_the_frames(tmp_path):
    """The long tank of tests/test_economy.cpp: water the gauge no longer
    needs freezes; sim.frozen flags it and the frames write it as kind 4."""
    c = tank_with_bump("long_tank", 0.1, 0.02, 10.0, 3.0, 0.2, 0.03, 0.5, 5.0, 2.0)
    c.settle_time, c.start = 0.0, "lattice"
    c.output_interval = c.t_end
    plan = mpe.plan_economy(c)["freezes"]
    assert len(plan) >= 2
    mpe._core.set_threads(1)  # a tank this small: more threads only wait on each other
    sim = mpe.Simulation(c)
    sim.advance(plan[1][0] + 0.05 - sim.time)
    frozen = sim.frozen.astype(bool)
    assert frozen.sum() > 50 and set(sim.kind[frozen]) <= {1, 2}
    assert not sim.frozen.flags.writeable
    mpe.run(c, tmp_path / "run", threads=1, progress=False)
    run = mpe.open_run(tmp_path / "run")
    kind = run.arrays(-1)["kind"]
    assert (kind == 4).sum() > frozen.sum()  # more froze by the end
    assert set(kind.tolist()) <= {0, 1, 2, 3, 4} and (kind == 0).sum() > 0
