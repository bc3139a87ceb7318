"""Coarse versions of validation studies 1 to 4 (python -m mpe studies
--coarse), with tolerances that fail when the physics breaks. How each was
chosen is stated next to it; the full studies are docs/validation.md."""
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mpe
from mpe import studies, validation

SOURCE = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return tmp_path_factory.mktemp("studies")


def test_small_gaussian_follows_linear_theory(out):
    summary, table = studies.study_small_gaussian(SOURCE, out, "coarse", progress=False)
    coarse, fine = summary["runs"]["h/20"], summary["runs"]["h/30"]
    for m in (coarse, fine):
        # Within 0.3 A of linear theory everywhere the waves are (MPE measured
        # 0.20-0.23 A at these resolutions, where A is 0.5-0.75 l0; a bed that
        # stood l0/2 too tall, or viscosity dragging the water along the
        # moving bed, gave 0.6-2.8 A). Convergence with l0 is the full study's.
        assert m["max_error_over_A"] < 0.3, m["profiles"]
        # Second order differs from linear by 0.01 A or less by T = 4.2 (the
        # coarse level's last time): the two errors nearly agree here.
        assert m["max_error_over_A_second_order"] == pytest.approx(m["max_error_over_A"], abs=0.03)
        for r in m["profiles"]:
            # Crest within 0.005 h (A/5) of linear theory (measured 0.001-0.0035 h).
            assert abs(r["crest_diff"]) < 0.005, r
            assert r["missing"] == 0  # every gauge along the profile could read
    assert (out / "small_h30" / "profiles.png").stat().st_size > 10_000
    saved = json.loads((out / "small_h30" / "metrics.json").read_text())
    assert saved["max_error_over_A"] == pytest.approx(fine["max_error_over_A"])
    assert "| h/20 |" in table and "Observed order" in table and "second-order theory" in table
    assert math.isfinite(summary["order_second_order"]) and math.isfinite(summary["order_nonlinear"])
    assert "fully nonlinear" in table


@pytest.fixture(scope="module")
def paper_gaussian(out):
    """Study 2 at the coarse level: cases/gaussian_michele_coarse.toml (h/10)
    through validate with second-order theory; one run of seconds, shared."""
    return studies.study_paper_gaussian(SOURCE, out, "coarse", progress=False)


def test_paper_gaussian_against_second_order_theory(paper_gaussian, out):
    m, table = paper_gaussian
    rows = m["profiles"]
    assert [r["T"] for r in rows] == pytest.approx(studies.MICHELE_T, abs=0.01)
    for r in rows:
        assert all(math.isfinite(r[f"{w}_{k}"]) for w in ("crest", "trough")
                   for k in ("mpe", "second_order", "diff_second_order"))
        # A/h = 0.225: the second-order crest stands above the linear one
        # (by 0.004-0.007 h at these times).
        assert r["crest_second_order"] > r["crest_linear"], r
        # Differences are MPE minus theory, in h; the linear ones as before.
        for w in ("crest", "trough"):
            assert r[f"{w}_diff_second_order"] == pytest.approx(r[f"{w}_mpe"] - r[f"{w}_second_order"])
            assert r[f"{w}_diff"] == pytest.approx(r[f"{w}_mpe"] - r[f"{w}_linear"])
    assert m["max_diff_second_order"] == pytest.approx(
        max(max(abs(r["crest_diff_second_order"]), abs(r["trough_diff_second_order"])) for r in rows))
    saved = json.loads((out / "paper_gaussian" / "metrics.json").read_text())
    assert saved["profiles"][-1]["trough_second_order"] == pytest.approx(rows[-1]["trough_second_order"])
    written = (out / "paper_gaussian" / "table.md").read_text()
    # the linear table, the Table 2 form, the fully nonlinear one, then (in
    # the study's table) the half amplitude: a row per T in each
    for text, tables in ((written, 3), (table, 4)):
        assert "2nd order" in text and "crest nonlinear" in text and text.count("| 6.30 |") == tables
    for r in rows:
        for w in ("crest", "trough"):
            assert r[f"{w}_diff_nonlinear"] == pytest.approx(r[f"{w}_mpe"] - r[f"{w}_nonlinear"])
    # Second-order theory and the fully nonlinear solution agree to 0.001 h
    # at T = 1.05 and part by 0.011 h at the T = 6.3 trough (the theory's
    # remainder; 0.0001 and 0.0110 h at the paper's resolution).
    first, last = rows[0], rows[-1]
    assert abs(first["crest_second_order"] - first["crest_nonlinear"]) < 0.001
    assert 0.008 < last["trough_nonlinear"] - last["trough_second_order"] < 0.015
    assert m["max_diff_nonlinear"] == pytest.approx(
        max(max(abs(r["crest_diff_nonlinear"]), abs(r["trough_diff_nonlinear"])) for r in rows))
    assert f"≤ {studies.MICHELE_TARGET:g} h" in table
    # The half-amplitude run beside it, and the exponent of A in the differences.
    half = m["half_amplitude"]
    assert half["A"] == pytest.approx(0.0225)
    assert [r["T"] for r in half["profiles"]] == pytest.approx(studies.MICHELE_T, abs=0.01)
    for r, q in zip(rows, half["profiles"]):
        # The second-order part scales as A^2: a quarter at half the amplitude
        # (measured at the paper's resolution: 1/4.0-1/4.4, extremum to extremum).
        for w in ("crest", "trough"):
            assert (q[f"{w}_second_order"] - q[f"{w}_linear"]) == pytest.approx(
                (r[f"{w}_second_order"] - r[f"{w}_linear"]) / 4, rel=0.15)
    assert "half the amplitude" in table
    assert studies.amplitude_exponent(0.008, -0.001) == pytest.approx(3.0)
    assert math.isnan(studies.amplitude_exponent(0.0, 0.001))


def test_paper_gaussian_docs_section_has_table_2(paper_gaussian, out, tmp_path):
    # run_studies on the fixture's measurements (reuse), then the page.
    studies.run_studies(SOURCE, out, only=["paper_gaussian"], level="coarse", reuse=True)
    page = studies.write_docs(out, tmp_path / "docs").read_text()
    section = page.split("## 2. ")[1].split("\n## ")[0]
    assert "Table 2" in section and f"≤ {studies.MICHELE_TARGET:g} h" in section
    assert section.count("| 4.20 |") == 4  # linear, Table 2, fully nonlinear, half amplitude
    assert (tmp_path / "docs" / "validation" / "paper_gaussian_profiles.png").stat().st_size > 10_000
    assert section.split("\n")[2].startswith("*Run at ")  # the commit and date it was run at
    # A later --only run of other studies keeps this section as it was, even
    # with this study's results still in `out` (only the studies just run are rendered).
    kept = tmp_path / "docs" / "validation" / "paper_gaussian.md"
    kept.write_text(kept.read_text() + "\nmarker of the earlier run\n")
    again = studies.write_docs(out, tmp_path / "docs", studies=[]).read_text()
    assert again.split("## 2. ")[1].split("\n## ")[0].strip() == section.strip() + "\n\nmarker of the earlier run"


def test_lee_leading_crest_travels_at_the_kdv_speed(out):
    results, table = studies.study_lee(SOURCE, out, "coarse", progress=False)
    c = results["101"]["leading_crest"]
    # At Fr = 1.01 an elevation forms on the bump's front and leads it. Its
    # speed against KdV's sqrt(gh)(1 + a/2h) for the measured a: within 4 %
    # (measured +0.2 %, and +2.2 % against Laitone's second-order speed; the
    # full study's target is 2 %; at h/10 and t < 2.6 s the crest is still
    # growing, which lags its speed behind the one of its amplitude).
    assert c["a_over_h"] > 0.1
    assert abs(c["speed_error"]) < 0.04, c
    assert c["speed"] > c["body_speed"]  # it outruns the bump
    # What the stabiliser takes from the soliton: at h/10 the crest is still
    # growing over the second half of the record (1.7-2.6 s), by +24.2 % with
    # the default stabiliser (+21.9 % with its artificial viscosity's walls at
    # rest in the sum, the default before) and +10.5 % with the former default
    # (artificial viscosity alpha = 0.1 alone, minimum-pressure weight 1); the
    # bound lies between them.
    assert c["height_change"]["change"] > 0.16, c["height_change"]
    assert (out / "lee_fr101" / "crest_track.png").exists()


def test_oscillating_msd_radiates_the_dispersion_relation_wavelength(out):
    results, table = studies.study_oscillating(SOURCE, out, "coarse", progress=False)
    o = results["oscillating"]["oscillation"]
    # The same sinusoid fit applied to linear theory recovers the dispersion
    # relation's k within 3 % over t = 3-5 s: the fit's floor on a wave train
    # still forming. MPE at h/10 against that fit: +4.6 % measured (+5.0 %
    # with the minimum pressure at full weight, +4.1 % before the gradient
    # weighted volumes; +3.4 % with sound speed factor
    # 10, so about 2 % is the weak compressibility); the bound 6 %. The full
    # study's small stroke at h/20 targets 1 %.
    assert o["k_linear_fit"] == pytest.approx(o["k_dispersion"], rel=0.03)
    assert abs(o["wavelength_error_vs_linear_fit"]) < 0.06, o
    for name, s in o["spectra"].items():
        # The strongest line is the forcing frequency (5 s record: 0.2 Hz bins).
        f, a = np.array(s["f"]), np.array(s["amplitude"])
        assert abs(f[np.argmax(a)] - o["frequency"]) <= 0.2, name
    assert (out / "oscillating" / "spectra.png").exists()


def test_smoothing_removes_a_proud_particle_not_a_wave():
    x = np.arange(0, 2, 0.0025)
    wave = 0.01 * np.sin(2 * np.pi * x / 0.5)
    spiky = wave.copy()
    spiky[400] += 0.004  # one surface particle standing 0.4 l0 proud
    # Without the spike the wave passes within 1e-3 of its amplitude; with it,
    # the median steps at most one sample along the slope (3 % of the amplitude
    # where the wave is steepest), against the spike's 40 %.
    assert np.max(np.abs(validation.smooth(wave) - wave)) < 1e-5
    assert np.max(np.abs(validation.smooth(spiky) - wave)) < 4e-4


def test_reference_motion_is_the_plugins_own():
    c = mpe.load_case(str(SOURCE / "cases" / "gaussian_small.toml"))
    motion = validation.reference_motion(c)
    t = np.array([0.0, 5e-4, 1e-3, 0.5])
    assert np.allclose(motion.displacement(t), [0, 0.5 * 1e3 * 25e-8, 5e-4, 0.4995])
    assert np.allclose(motion.velocity(t), [0, 0.5, 1.0, 1.0])
    assert motion.breaks == pytest.approx((1e-3,))  # the ramp's end, from the plug-in


def test_validate_command_refuses_a_case_it_cannot_compare(tmp_path):
    r = subprocess.run([sys.executable, "-m", "mpe", "validate", str(SOURCE / "cases" / "still_water.toml"),
                        "--out", str(tmp_path / "v")], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "exactly one body" in r.stderr
    assert not (tmp_path / "v").exists()  # nothing half-written


def test_studies_with_a_change_apply_it_to_every_case_and_keep_it_out_of_the_docs(tmp_path, monkeypatch):
    monkeypatch.setattr(studies, "OVERRIDES", ["time.courant=0.5", 'time.scheme="symplectic"'])
    # after the study's own overrides, so that it reaches every run
    c = studies._case(SOURCE, "lee_fr101", studies.LEE_CUT["coarse"])
    assert (c.courant, c.scheme, c.l0) == (0.5, "symplectic", 0.004)
    for extra in ([], ["--docs", str(tmp_path / "docs")]):
        r = subprocess.run([sys.executable, "-m", "mpe", "studies", "--only", "long_waves", "--set",
                            "time.courant=0.5", *extra], capture_output=True, text=True, timeout=60,
                           cwd=tmp_path)
        assert r.returncode == 2 and "--set: give --out" in r.stderr, r.stderr
    assert not any(tmp_path.iterdir())  # nothing run, nothing written


def test_stabilisers_side_by_side(out):
    # Study 6 at the coarse level: the default and the former default
    # (artificial viscosity 0.1 alone, minimum-pressure weight 1) on still
    # water and at rest over a body (0.5 s), study 1 (h/20) and the coarse
    # Lee soliton (l0 = 0.004 m, 1 s); the two variants as two Dask workers.
    results, table = studies.study_stabilisers(SOURCE, out, "coarse", threads=1, reuse=True, workers=2)
    default, former = results.values()
    for r in (default, former):
        # Still water within the accuracy targets (measured over 2 s in the
        # full study; 0.5 s here): vrms 0.002, vmax 0.01 sqrt(gh), 0.05 l0.
        assert r["still"]["vrms"] < 0.002 and r["still"]["vmax"] < 0.01 and r["still"]["eta"] < 0.05, r
        assert r["small"] < 0.3  # as study 1's own coarse bound
        # At rest over the semi-ellipse (0.5 s, after the relaxation over a
        # rigid body): measured 0.031 / 0.059 l0, vmax 0.0033 / 0.0086
        # sqrt(gh); the bounds are 1.5 times the former default's, and the
        # default meets the targets (below).
        assert r["rest_body"]["eta"] < 0.09 and r["rest_body"]["vmax"] < 0.013, r
        # The wave ahead of the bump forms: at l0 = h/10 it is still the bow
        # wave over the bump at 1 s (0.255 h default, 0.282 h alpha = 0.1
        # measured); which stabiliser takes less from the soliton shows only
        # at paper resolution (the full study).
        assert r["soliton"][-1]["crest"] > 0.2, r
    rest = default["rest_body"]
    assert rest["vrms"] < 0.002 and rest["vmax"] < 0.01 and rest["eta"] < 0.05, rest
    assert table.count("\n|") >= 3 and (out / "stabilisers.png").stat().st_size > 10_000
    # The records carry the run over sittings: read back, not rerun.
    records = sorted(out.glob("stabiliser_*.json"))
    stamps = [p.stat().st_mtime_ns for p in records]
    assert len(records) == 2 and all(json.loads(p.read_text())["version"] == studies.STABILISER_RECORD_VERSION
                                     for p in records)
    again, table_again = studies.study_stabilisers(SOURCE, out, "coarse", reuse=True, workers=2)
    assert table_again == table and [p.stat().st_mtime_ns for p in records] == stamps


def test_shipped_coarse_cases_run_to_their_end(tmp_path):
    # Study 7's coarse level without the Lee case (the Lee study's coarse
    # test runs the same scene), as two Dask workers: each run reaches its
    # end time stably, its water slower than the long-wave speed (measured
    # 0.23 and 0.32 sqrt(gh) at the end; a run that blows up moves particles
    # at many times that).
    names = ("gaussian_michele_coarse", "oscillating_coarse")
    (tmp_path / "cases").mkdir()
    for name in names:
        shutil.copy(SOURCE / "cases" / f"{name}.toml", tmp_path / "cases")
    records = tmp_path / "records"
    results, table = studies.study_cases(tmp_path, tmp_path / "out", "coarse", threads=1, reuse=True,
                                         records=records, workers=2)
    assert list(results) == list(names) and table.count("| yes |") == 2, table
    for name, r in results.items():
        case = mpe.load_case(str(SOURCE / "cases" / f"{name}.toml"))
        assert r["stable"] and case.t_end - 1e-9 <= r["t_reached"] < case.t_end + 1e-3, r
        assert r["steps"] > 100 and 0.05 < r["vmax"] < 1.0, r
    # The records carry the study over sittings: read back, not rerun. Each
    # keeps its case file's hash, so that a changed case is run again.
    stamps = {p.name: p.stat().st_mtime_ns for p in records.glob("*.json")}
    assert sorted(stamps) == [f"{n}.json" for n in names]
    again, table_again = studies.study_cases(tmp_path, tmp_path / "out", "coarse", reuse=True, records=records)
    assert table_again == table and {p.name: p.stat().st_mtime_ns for p in records.glob("*.json")} == stamps
    r = json.loads((records / f"{names[0]}.json").read_text())
    assert r["case_sha256"] == hashlib.sha256((SOURCE / "cases" / f"{names[0]}.toml").read_bytes()).hexdigest()


def test_cases_study_runs_the_cheapest_first_and_gives_dask_workers_the_set_values(tmp_path, monkeypatch):
    # The order a sitting runs the missing cases in: by estimated
    # particle-steps, so the paper-resolution Lee cases (about 4e9 each)
    # come last and every *_coarse case before any paper-resolution one.
    shipped = sorted((SOURCE / "cases").glob("*.toml"),
                     key=lambda f: studies.estimated_particle_steps(mpe.load_case(str(f))))
    stems = [f.stem for f in shipped]
    assert set(stems[-3:]) == {"lee_fr082", "lee_fr089", "lee_fr101"}, stems
    assert max(stems.index(s) for s in stems if s.endswith("_coarse")) < stems.index("gaussian_michele"), stems
    # `studies --set` with --workers: the change reaches the Dask workers'
    # runs (they import mpe.studies afresh, with no OVERRIDES of their own).
    monkeypatch.setattr(studies, "OVERRIDES", ["time.end=0.05"])
    names = ("gaussian_michele_coarse", "oscillating_coarse")
    (tmp_path / "cases").mkdir()
    for name in names:
        shutil.copy(SOURCE / "cases" / f"{name}.toml", tmp_path / "cases")
    results, _ = studies.study_cases(tmp_path, tmp_path / "out", "coarse", threads=1, records=tmp_path / "r",
                                     workers=2)
    for r in results.values():
        assert r["overrides"] == ["time.end=0.05"] and r["t_end"] == 0.05 and r["t_reached"] < 0.06, r
