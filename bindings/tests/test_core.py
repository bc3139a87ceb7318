"""The Python face of the core: cases, registries, stepping, numpy views,
Python-defined motions, errors."""
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mpe

SOURCE = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def small_tank(l0=0.004, length=0.3):
    c = mpe.Case()
    c.depth = 0.04
    c.l0 = l0
    c.add_tank(0.0, length, 0.08)
    return c


def test_registries_list_every_concept_with_parameters():
    r = mpe.registries()
    motions = {e["name"]: e for e in r["seabed_motion"]}
    assert set(motions) == {"translating", "instantaneous", "oscillating", "tabulated"}
    assert {p["name"] for p in motions["oscillating"]["params"]} >= {"amplitude", "period", "phase"}
    assert {e["name"] for e in r["bed_shape"]} == {"semi_ellipse", "gaussian", "block"}
    assert "artificial_viscosity" in {e["name"] for e in r["stabiliser"]}


def test_load_case_with_overrides_matches_the_file():
    c = mpe.load_case(str(SOURCE / "cases" / "demo.toml"), ["time.end=0.2", "body.0.motion.speed=0.5"])
    assert c.name == "demo"
    assert c.t_end == 0.2
    assert c.bodies[0]["motion"] == "instantaneous"
    assert c.bodies[0]["motion_params"]["speed"] == 0.5
    assert c.gauges[0][0] == "x7.5h"


def test_scene_built_in_python_equals_the_toml_case():
    text = """
    [scene]
    depth = 0.04
    l0 = 0.004
    [scene.tank]
    length = 0.3
    wall_height = 0.08
    [[body]]
    x_center = 0.15
    [body.shape]
    type = "semi_ellipse"
    length = 0.05
    height = 0.012
    [body.motion]
    type = "oscillating"
    amplitude = 0.01
    period = 0.5
    [time]
    end = 0.1
    """
    a = mpe.Simulation(mpe.parse_case(text))
    c = small_tank()
    c.add_body(0.15, "semi_ellipse", {"length": 0.05, "height": 0.012}, "oscillating",
               {"amplitude": 0.01, "period": 0.5})
    b = mpe.Simulation(c)
    a.step(20)
    b.step(20)
    assert np.array_equal(a.positions, b.positions)
    assert np.array_equal(a.pressure, b.pressure)


def test_arrays_are_views_of_the_live_state():
    sim = mpe.Simulation(small_tank())
    n = sim.counts["total"]
    pos = sim.positions
    assert pos.shape == (n, 2) and pos.dtype == np.float64
    assert sim.velocities.shape == (n, 2)
    assert sim.kind.dtype == np.uint8 and sim.free_surface.dtype == np.uint8
    assert (sim.kind == 0).sum() == sim.counts["fluid"]
    assert not pos.flags.writeable
    before = pos.copy()
    sim.step(5)
    assert sim.steps == 5 and math.isclose(sim.time, 5 * sim.dt)
    # The view taken before stepping shows the new positions: no copy was made.
    assert not np.array_equal(pos, before)
    assert np.array_equal(pos, sim.positions)
    fluid = sim.kind == 0
    assert np.all(pos[fluid, 1] > 0)


def test_scripted_steps_are_watched_by_the_stability_monitor():
    c = small_tank()
    sim = mpe.Simulation(c)
    sim.step(10)
    h = sim.health()
    # Still water: nothing outside, nothing non-finite, the fill's volume, packing near n0.
    assert h["outside"] == 0 and h["non_finite"] == 0
    assert math.isclose(h["volume"], 0.3 * 0.04, rel_tol=0.02)
    assert 0 < h["max_compression"] < 0.1 and 0.5 < h["min_pair_distance"] < 1.01
    assert 0 < h["surface"] < sim.counts["fluid"]
    # Its elastic energy: that of a hydrostatic column, rho g^2 h^3 L / (6 c^2),
    # less what the rows beside the bed and walls store (their n, and so p,
    # read low next to the unpacked wall lattice: 0.79 of it here, at l0 = h/10).
    column = 1000 * 9.81 ** 2 * 0.04 ** 3 * 0.3 / (6 * sim.sound_speed ** 2)
    assert 0.6 * column < h["internal_energy"] < 1.05 * column
    # A limit the state already breaks (the bed rows sit ~4 % above n0 at k_c = 5):
    # the next step raises, naming the cause, as a run stops with exit 1.
    c.monitor_max_compression = 0.001
    tight = mpe.Simulation(c)
    with pytest.raises(mpe.RunError, match=r"\(step 1\): fluid particle \d+ at .* compressed"):
        tight.step(5)
    assert tight.steps == 1


def test_surface_levels_are_the_gauges_readings_from_h():
    c = small_tank(l0=0.004, length=0.3)
    c.add_gauge("a", 0.1)
    c.add_gauge("b", 0.2)
    c.add_gauge("paper", 0.2, rule="top")   # the top centres + l0/2
    with pytest.raises(mpe.CaseError, match="volume, top"):
        c.add_gauge("bad", 0.2, rule="mass")
    sim = mpe.Simulation(c)
    water = sim.kind == 0
    # The fill's columns: whole rows of volumes close to l0^2.
    assert np.all(np.abs(sim.volumes[water] / c.l0 ** 2 - 1) < 0.05)
    # The rule reads the relaxed surface 0.04 l0 high; the gauges take it off.
    assert 0.01 * c.l0 < sim.gauge_offset < 0.08 * c.l0
    sim.step(20)
    levels = sim.surface_levels([0.1, 0.2])
    g = sim.gauges
    assert np.allclose(levels - c.depth, [g["a"][-1], g["b"][-1]], rtol=0, atol=1e-12)
    assert np.all(np.abs(levels - c.depth) < 0.05 * c.l0)   # at rest, at h
    assert abs(g["paper"][-1]) < 0.05 * c.l0
    own = mpe.WaveGauge("c", 0.1, c.l0, sim.gauge_offset)
    assert own.level(sim) == pytest.approx(levels[0], abs=1e-12)


class PythonOscillating(mpe.SeabedMotion):
    """X0 [sin(w t + phi) - sin(phi)], written like the built-in plug-in."""

    def __init__(self, amplitude, period, phase=0.0):
        super().__init__()
        self.X0, self.w, self.phi = amplitude, 2 * math.pi / period, phase

    def displacement(self, t):
        return 0.0 if t <= 0 else self.X0 * (math.sin(self.w * t + self.phi) - math.sin(self.phi))

    def velocity(self, t):
        return 0.0 if t <= 0 else self.X0 * self.w * math.cos(self.w * t + self.phi)

    def acceleration(self, t):
        return 0.0 if t <= 0 else -self.X0 * self.w ** 2 * math.sin(self.w * t + self.phi)

    def peak_speed(self):
        return abs(self.X0 * self.w)


def test_python_motion_gives_the_same_gauges_as_the_builtin():
    def gauges(motion, params):
        c = small_tank(length=0.4)
        c.add_body(0.2, "semi_ellipse", {"length": 0.06, "height": 0.016}, motion, params)
        sim = mpe.Simulation(c)
        g = mpe.WaveGauge("g", 0.3, c.l0)
        g.set_reference(g.level(sim))
        series = []
        for _ in range(40):
            sim.step(10)
            series.append(g.elevation(sim))
        return series

    builtin = gauges("oscillating", {"amplitude": 0.01, "period": 0.4, "phase": 0.3})
    python = gauges(PythonOscillating(0.01, 0.4, 0.3), {})
    assert builtin == python
    assert max(abs(e) for e in builtin if e is not None) > 1e-4  # the bump did make waves


def test_errors_reach_python_with_the_core_message():
    with pytest.raises(mpe.CaseError, match="physics.nuu"):
        mpe.parse_case("[physics]\nnuu = 1\n[scene]\ndepth = 0.04\nl0 = 0.004\n[time]\nend = 1\n")
    c = small_tank()
    c.dt = 0.01
    with pytest.raises(mpe.CaseError, match="time.dt"):
        mpe.Simulation(c)
    c = small_tank()
    c.add_body(0.15, "semi_ellipse", {"length": 0.05, "height": 0.01}, "warp", {})
    with pytest.raises(mpe.CaseError, match="known: instantaneous, oscillating"):
        mpe.Simulation(c)
    assert issubclass(mpe.CaseError, ValueError)


def test_profile_times_the_phases_of_the_steps_since_the_relaxation():
    import time
    sim = mpe.Simulation(small_tank())
    assert sum(v for k, v in sim.profile.items() if k not in ("neighbour_builds", "list_refreshes")) == 0
    start = time.perf_counter()
    sim.step(20)
    wall = time.perf_counter() - start
    prof = sim.profile
    phases = [prof[k] for k in ("neighbours", "bodies", "viscosity", "density_surface", "pressure_gradient")]
    assert all(p >= 0 for p in phases) and prof["viscosity"] > 0 and prof["pressure_gradient"] > 0
    assert sum(phases) <= wall
    assert prof["neighbour_builds"] >= 1


def test_run_writes_the_output_and_reports_progress(tmp_path):
    c = small_tank()
    c.t_end = 0.01
    c.add_gauge("mid", 0.15)
    seen = []
    summary = mpe.run(c, str(tmp_path / "run"), threads=1, progress=seen.append)
    assert summary["steps"] > 0 and not summary["stopped"]
    for f in ("particles.pvd", "particles_000000.vtp", "gauges.csv", "run.json"):
        assert (tmp_path / "run" / f).exists()


def test_a_relaxed_scene_is_read_back_from_the_cache_with_the_same_numbers(tmp_path, monkeypatch):
    # Over a rigid body the relaxation is 20 sqrt(h / g); the second run,
    # another bed speed (below sqrt(g h)), reads it back and, bit for bit,
    # gives what a run relaxed afresh gives.
    import json

    monkeypatch.setenv("MPE_CACHE_DIR", str(tmp_path / "cache"))

    def case(speed, cache=True):
        c = small_tank(length=0.3)
        c.add_body(0.15, "semi_ellipse", {"length": 0.06, "height": 0.016}, "instantaneous", {"speed": speed})
        c.settle_time, c.settle_cache, c.t_end = 0.05, cache, 0.01
        c.add_gauge("g", 0.25)
        return c

    runs = {}
    for name, c in [("first", case(0.2)), ("again", case(0.25)), ("uncached", case(0.25, cache=False))]:
        mpe.run(c, str(tmp_path / name), threads=1, progress=False)
        runs[name] = json.loads((tmp_path / name / "run.json").read_text())["relaxed_from_cache"]
    assert runs == {"first": False, "again": True, "uncached": False}
    assert mpe.Simulation(case(0.2)).relaxed_from_cache
    assert (tmp_path / "again" / "gauges.csv").read_bytes() == (tmp_path / "uncached" / "gauges.csv").read_bytes()


def test_a_scene_does_not_depend_on_the_scenes_built_before_it_in_the_process(tmp_path, monkeypatch):
    # The fill's surface calibration is kept per process. Two tanks with the
    # same depth / l0 and the same numerics but another l0 (0.04 m at l0 /
    # 10 and 0.1 m at l0 / 10) once shared it: the second tank's fill then
    # moved by 2e-7 l0, enough for a breaking flow to take another course.
    monkeypatch.setenv("MPE_CACHE_DIR", str(tmp_path / "cache"))

    def tank(h):
        c = mpe.Case()
        c.depth, c.l0 = h, h / 10
        c.add_tank(0.0, 6 * h, 2 * h)
        return c

    script = ("import sys, numpy as np, mpe\n"
              "mpe._core.set_threads(1)\n"
              "c = mpe.Case(); c.depth, c.l0 = 0.1, 0.01; c.add_tank(0.0, 0.6, 0.2)\n"
              "np.save(sys.argv[1], np.array(mpe.Simulation(c).positions))\n")
    alone = tmp_path / "alone.npy"
    subprocess.run([sys.executable, "-c", script, str(alone)], check=True)
    mpe._core.set_threads(1)  # the same thread count: the relaxation's sums
    mpe.Simulation(tank(0.04))
    after = np.array(mpe.Simulation(tank(0.1)).positions)
    assert np.array_equal(after, np.load(alone))


def test_ctrl_c_stops_a_run_cleanly_and_keeps_the_series(tmp_path):
    import json
    import signal
    import time

    out = tmp_path / "run"
    script = (
        "import signal, sys, mpe\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        f"c = mpe.load_case({str(SOURCE / 'cases' / 'demo.toml')!r}, ['time.end=20', 'body.0.motion.speed=0.02', 'scene.settle_time=0.13'])\n"
        "try:\n"
        f"    mpe.run(c, {str(out)!r}, threads=1)\n"
        "except KeyboardInterrupt:\n"
        "    sys.exit(42)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], env=os.environ.copy())
    deadline = time.time() + 60
    while not (out / "particles_000000.vtp").exists() and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(1.5)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=60) == 42
    record = json.loads((out / "run.json").read_text())
    assert record["stopped"] and not record["failed"]
    # The series written so far is valid: every frame reads, the gauges too.
    run = mpe.open_run(out)
    assert len(run) == record["frames"] >= 2
    for i in range(len(run)):
        assert run.frame(i).n_points == record["particles"]["total"]
    assert len(run.gauges) >= len(run) and np.all(np.diff(run.gauges.t) > 0)


def test_ctrl_c_while_the_scene_relaxes_stops_at_once_and_writes_nothing(tmp_path):
    # The demo relaxes for 20 sqrt(h / g) before t = 0 (over a minute on one
    # thread); a Ctrl-C then raises KeyboardInterrupt within a few dozen steps,
    # from mpe.run and from Simulation alike, and no output directory is made.
    import signal
    import time

    for call in ("mpe.run(c, out, threads=1)", "mpe.Simulation(c)"):
        out = tmp_path / "run"
        script = (
            "import signal, sys, mpe\n"
            "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
            f"c = mpe.load_case({str(SOURCE / 'cases' / 'demo.toml')!r})\n"
            f"out = {str(out)!r}\n"
            "print('ready', flush=True)\n"
            "try:\n"
            f"    {call}\n"
            "except KeyboardInterrupt:\n"
            "    sys.exit(42)\n"
        )
        env = dict(os.environ, OMP_NUM_THREADS="1")
        proc = subprocess.Popen([sys.executable, "-c", script], env=env, stdout=subprocess.PIPE, text=True)
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(3)
        sent = time.time()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 42, call
        assert time.time() - sent < 15
        assert not out.exists()


def test_a_run_resumed_from_its_checkpoint_is_the_whole_run(tmp_path):
    def case(t_end):
        c = small_tank()
        c.settle_time = 0
        c.start = "lattice"
        c.t_end = t_end
        c.output_interval = 0.01
        c.add_gauge("mid", 0.15)
        return c

    mpe.run(case(0.03), tmp_path / "whole", threads=1, progress=False)
    first = mpe.run(case(0.015), tmp_path / "parts", threads=1, progress=False)
    assert first["resumed_from"] is None and first["checkpoints"] == 1
    again = mpe.run(case(0.03), tmp_path / "parts", threads=1, progress=False, resume=True)
    assert again["resumed_from"] == pytest.approx(0.015, abs=1e-3)
    assert (tmp_path / "whole" / "gauges.csv").read_bytes() == (tmp_path / "parts" / "gauges.csv").read_bytes()
    whole, parts = mpe.open_run(tmp_path / "whole"), mpe.open_run(tmp_path / "parts")
    assert np.array_equal(whole.frame(len(whole) - 1).points, parts.frame(len(parts) - 1).points)
    with pytest.raises(mpe.CaseError, match="another scene or numerics"):
        other = case(0.03)
        other.nu = 2e-6
        mpe.run(other, tmp_path / "parts", threads=1, progress=False, resume=True)


def test_long_calls_let_other_python_threads_run():
    # Relaxing, stepping and running hand back the GIL, so that a thread
    # beside them runs (a Dask worker's heartbeat: holding the GIL for
    # minutes got study 6's workers restarted, their work lost).
    import threading
    import time

    ticks, stop = [], threading.Event()

    def beat():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.01)

    c = small_tank()
    c.settle_time, c.settle_cache = 0.3, False  # relaxed here, not read back
    t = threading.Thread(target=beat)
    t.start()
    try:
        start = time.perf_counter()
        sim = mpe.Simulation(c)  # the relaxation: one call
        built = time.perf_counter()
        sim.advance(0.2)
        done = time.perf_counter()
    finally:
        stop.set()
        t.join()
    for a, b in ((start, built), (built, done)):
        inside = [x for x in ticks if a < x < b]
        # a beat every 10 ms (and no gap of a second) while the call runs
        assert len(inside) > 0.3 * (b - a) / 0.01 and np.max(np.diff([a] + inside + [b])) < 1.0, (b - a, len(inside))


def bump_tank():
    """A 3 m tank with Lee's bump started at 0.4 m/s from 0.5 m, a gauge at 1 m, 0.6 s."""
    c = small_tank(l0=0.004, length=3.0)
    c.add_body(0.5, "semi_ellipse", {"length": 0.049, "height": 0.0065}, "instantaneous", {"speed": 0.4})
    c.add_gauge("g", 1.0)
    c.t_end = 0.6
    c.settle_time = 0.02
    return c


def test_the_scene_economy_cuts_what_no_wave_brings_back_to_a_gauge():
    c = bump_tank()
    plan = mpe.plan_economy(c)
    assert plan["trimmed"] and plan["full_x"] == (0.0, 3.0)
    cg = 1.5 * math.sqrt(c.g * c.depth)
    # the right cut: from the bump's nose at t = 0 to it and back to the gauge takes the run
    assert plan["modelled_x"][1] == pytest.approx(0.5 * (0.5245 + 1.0 + cg * 0.6) + 2 * 3.1 * c.l0, abs=2 * c.l0)
    assert plan["modelled_x"][0] == pytest.approx(0.4755 - 4 * c.depth, abs=2 * c.l0)  # 4 h behind its tail
    sim = mpe.Simulation(c)  # built and relaxed, not run
    assert sim.economy["modelled_x"] == plan["modelled_x"]
    assert sim.counts["total"] < 0.6 * sim.economy["particles_full"]
    assert sim.positions[:, 0].max() < plan["modelled_x"][1] + 9 * c.l0  # the cut wall is the last solid

    c.trim = False
    assert not mpe.plan_economy(c)["trimmed"]
    c.trim = True
    c.keep = [0.0, 2.5]  # a range measured besides the gauges is kept
    assert mpe.plan_economy(c)["modelled_x"][1] > 2.5


def test_profiles_measured_by_validation_keep_their_range():
    from mpe import validation
    c = bump_tank()
    c.t_end = 0.02
    m = validation.simulate(c, times=[0.01], x=np.array([0.2, 2.8]))
    assert np.all(np.isfinite(m.profiles[0]))  # 2.8 m is beyond the gauges' cut, and still water
    assert c.keep == []  # the caller's case is left as it was
