"""python -m mpe economy: the comparison of whole and economised scenes."""
import json

import pytest

import mpe
from mpe import economy


def bump_case():
    c = mpe.Case()
    c.name = "bump"
    c.depth, c.l0 = 0.04, 0.004
    c.add_tank(0.0, 3.0, 0.08)
    c.add_body(0.5, "semi_ellipse", {"length": 0.049, "height": 0.0065}, "instantaneous", {"speed": 0.4})
    c.add_gauge("g", 0.6)
    c.t_end, c.settle_time = 0.15, 0.02
    return c


def test_compare_runs_both_scenes_and_the_docs_keep_other_rows(tmp_path):
    c = bump_case()
    row = economy.compare(c, threads=1)
    assert c.trim and c.settle_cache  # the caller's case is left as it was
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
    assert "lee_fr101 at before" in text and "| bump |" in text


def test_unknown_cases_are_refused_with_the_choices():
    with pytest.raises(ValueError, match="gaussian_michele"):
        economy.run(cases=["nonesuch"])
