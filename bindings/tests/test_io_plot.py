"""Reading runs back (mpe.io), pictures (mpe.plot, python -m mpe plot), the
progress bar, and the two VTKs (the core's Debian 9.1, pyvista's pip wheel)
living in one process."""
import io
import os
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import mpe
import mpe.io
import mpe.plot

SOURCE = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2]))


def bump_case(t_end=0.06):
    """A 0.4 m tank with an oscillating bump and two gauges: about 1,500 particles."""
    c = mpe.Case()
    c.name = "bump"
    c.depth = 0.04
    c.l0 = 0.004
    c.add_tank(0.0, 0.4, 0.08)
    c.add_body(0.2, "semi_ellipse", {"length": 0.06, "height": 0.016}, "oscillating",
               {"amplitude": 0.01, "period": 0.4})
    c.add_gauge("near", 0.26)
    c.add_gauge("far", 0.34)
    c.t_end = t_end
    c.output_interval = 0.02
    return c


@pytest.fixture(scope="module")
def bump_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bump") / "run"
    summary = mpe.run(bump_case(), out, threads=1, progress=False)
    return out, summary


def png_size(path):
    head = Path(path).read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def distinct_colours(path):
    import matplotlib.image

    img = matplotlib.image.imread(path)[..., :3]
    return len(np.unique((img.reshape(-1, 3) * 255).astype(np.uint8), axis=0))


def test_run_arrays_equal_what_the_vtk_files_hold(bump_run):
    out, summary = bump_run
    run = mpe.open_run(out)
    assert len(run) == run.info["frames"] == 4  # t = 0, 0.02, 0.04, 0.06
    assert np.allclose(run.times, [0, 0.02, 0.04, 0.06], atol=summary["dt"])

    sim = mpe.Simulation(bump_case())
    sim.step(summary["steps"])
    last = run.arrays(-1)
    # Points and fields are written as float64 (uint8 for the flags): bit-equal.
    assert np.array_equal(last["positions"], sim.positions)
    assert np.array_equal(last["velocity"], sim.velocities)
    assert np.array_equal(last["pressure"], sim.pressure)
    assert np.array_equal(last["number_density"], sim.number_density)
    assert np.array_equal(last["kind"], sim.kind)
    assert np.array_equal(last["free_surface"], sim.free_surface)

    # gauges.csv holds 9 significant digits; the scripted run's series is the same.
    g, s = run.gauges, sim.gauges
    assert g.names == s.names == ["near", "far"]
    assert len(g) == len(s) == summary["steps"] + 1
    assert np.allclose(g.t, s.t, rtol=1e-8, atol=0)
    assert np.array_equal(np.isnan(g.elevations), np.isnan(s.elevations))
    assert np.allclose(g.elevations, s.elevations, rtol=1e-8, atol=1e-12, equal_nan=True)
    assert np.nanmax(np.abs(g["near"])) > 1e-5  # the bump made a wave at the gauge
    assert run.info["name"] == "bump" and run.depth == 0.04


def test_gauge_series_api():
    sim = mpe.Simulation(bump_case())
    assert len(sim.gauges) == 1 and sim.gauges.t[0] == 0.0  # the reference sample
    # eta from h: the filled, relaxed start reads h within a small part of l0
    assert np.all(np.abs(sim.gauges.elevations[0]) < 0.1 * 0.004)
    sim.advance(0.01)
    series = sim.gauges
    assert len(series) == sim.steps + 1
    assert series.to_dict().keys() == {"t", "near", "far"}
    with pytest.raises(KeyError, match="near, far"):
        series["middle"]


def test_io_names_what_is_missing(tmp_path, bump_run):
    with pytest.raises(FileNotFoundError, match="no run directory"):
        mpe.open_run(tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError, match="particles.pvd"):
        mpe.open_run(tmp_path)
    run = mpe.open_run(bump_run[0])
    with pytest.raises(IndexError, match="4 frames"):
        run.frame(4)
    with pytest.raises(KeyError, match="pressure"):
        run.array("density")


def test_gauge_plot_is_a_png_of_the_requested_size(tmp_path, bump_run):
    run = mpe.open_run(bump_run[0])
    f = tmp_path / "g.png"
    fig = mpe.plot.gauges(run, f, size=(800, 600))
    assert png_size(f) == (800, 600)
    assert len(fig.axes) == 2
    assert distinct_colours(f) > 20  # lines, labels, antialiasing: not a blank page
    # From a scripted run's series, with the depth given.
    sim = mpe.Simulation(bump_case())
    sim.step(20)
    mpe.plot.gauges(sim.gauges, tmp_path / "s.png", depth=0.04, names=["far"], size=(640, 300))
    assert png_size(tmp_path / "s.png") == (640, 300)
    with pytest.raises(ValueError, match="depth="):
        mpe.plot.gauges(sim.gauges)


def test_snapshot_is_a_png_of_the_requested_size(tmp_path, bump_run):
    f = mpe.plot.snapshot(bump_run[0], tmp_path / "p.png", field="pressure", size=(900, 300))
    assert png_size(f) == (900, 300)
    # White background, grey solids, a colour map over the fluid and a bar.
    assert distinct_colours(f) > 50
    f = mpe.plot.snapshot(bump_run[0], tmp_path / "w.png", frame=1, window=(0.1, 0.3))
    w, h = png_size(f)
    assert w == 1600 and 320 <= h <= 1400
    with pytest.raises(ValueError, match="velocity, pressure"):
        mpe.plot.snapshot(bump_run[0], tmp_path / "x.png", field="vorticity")


def test_python_m_mpe_plot_writes_its_pictures(tmp_path, bump_run):
    out = tmp_path / "pics"
    r = subprocess.run([sys.executable, "-m", "mpe", "plot", str(bump_run[0]), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert png_size(out / "gauges.png")[0] == 1000
    assert png_size(out / "diagnostics.png") == (1000, 900)
    assert distinct_colours(out / "diagnostics.png") > 5  # curves drawn, not a blank page
    assert png_size(out / "snapshot_velocity.png")[0] == 1600
    r = subprocess.run([sys.executable, "-m", "mpe", "plot", str(tmp_path / "missing")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no run directory" in r.stderr


TWO_VTKS = """
import sys
first, out = sys.argv[1], sys.argv[2]
if first == "core":
    import mpe, pyvista
else:
    import pyvista, mpe
import mpe.plot, vtk
c = mpe.load_case(sys.argv[3], ["time.end=0.004", "time.output_interval=0.002", "scene.settle_time=0"])
mpe.run(c, out, threads=1, progress=False)
mesh = pyvista.read(out + "/particles_000001.vtp")
mpe.plot.snapshot(out, out + "/s.png", size=(400, 200))
print(vtk.vtkVersion.GetVTKVersion(), mesh.n_points)
"""


@pytest.mark.parametrize("first", ["core", "pyvista"])
def test_the_two_vtks_share_a_process_in_either_order(tmp_path, first):
    r = subprocess.run([sys.executable, "-c", TWO_VTKS, first, str(tmp_path / "run"),
                        str(SOURCE / "cases" / "gaussian_michele_coarse.toml")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    version, points = r.stdout.split()
    assert not version.startswith("9.1")  # pyvista's VTK, not the core's
    assert int(points) == mpe.Simulation(mpe.load_case(  # (no relaxation: the counts are the fill's;
        # the same end time: the scene economy cuts the scene to what the gauges need by then)
        str(SOURCE / "cases" / "gaussian_michele_coarse.toml"),
        ["time.end=0.004", "scene.settle_time=0"])).counts["total"]
    assert png_size(tmp_path / "run" / "s.png") == (400, 200)


def test_progress_bar_shows_on_request_and_stays_quiet_in_a_pipe(tmp_path, capfd):
    mpe.run(bump_case(0.01), tmp_path / "a", threads=1, progress=True)
    err = capfd.readouterr().err
    assert "100.0%" in err and "t = 0.01" in err and err.endswith("\n")
    mpe.run(bump_case(0.01), tmp_path / "b", threads=1)  # stderr is not a terminal here
    assert capfd.readouterr().err == ""

    line = mpe.progress.format_progress({"time": 0.3, "t_end": 1.2, "step": 500,
                                         "particle_steps_per_second": 2.5e6, "eta_seconds": 75})
    assert line.startswith("[#######-") and " 25.0%" in line and "2.50 M" in line and "1:15" in line
    stream = io.StringIO()
    bar = mpe.ProgressBar(stream=stream, jupyter=False)
    bar({"time": 0.6, "t_end": 1.2, "step": 1, "eta_seconds": 1})
    bar.close()
    assert stream.getvalue().startswith("\r[") and "50.0%" in stream.getvalue()


def test_progress_bar_in_jupyter_updates_one_display(monkeypatch):
    display_module = pytest.importorskip("IPython.display")
    calls = []

    class Handle:
        def update(self, obj, raw):
            calls.append(("update", obj["text/plain"]))

    def display(obj, raw, display_id):
        calls.append(("display", obj["text/plain"]))
        return Handle()

    monkeypatch.setattr(display_module, "display", display)
    bar = mpe.ProgressBar(jupyter=True)
    for t in (0.3, 0.6):
        bar({"time": t, "t_end": 1.2, "step": 1, "eta_seconds": 1})
    bar.close()
    assert [c[0] for c in calls] == ["display", "update"]
    assert "50.0%" in calls[-1][1]
