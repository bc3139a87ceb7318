"""Pictures of a run: gauge series and diagnostics (matplotlib), particle
snapshots (pyvista).

Both draw off-screen and write PNGs; neither needs a display. Snapshots
render through EGL on Linux (Mesa's libEGL), with pip's VTK: the core's VTK
never meets it, only the run's files do.
"""
from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np

from .io import GaugeSeries, Run, open_run

if sys.platform.startswith("linux"):
    # Off-screen rendering without an X server; must be set before VTK makes
    # its first render window.
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")

__all__ = ["gauges", "diagnostics", "snapshot", "FIELDS"]

# field -> (colour-bar title, how to make a scalar from the frame's array)
FIELDS = {
    "velocity": ("|u| (m/s)", lambda a: np.linalg.norm(a, axis=1)),
    "pressure": ("p (Pa)", lambda a: a),
    "number_density": ("n", lambda a: a),
    "free_surface": ("free surface", lambda a: a.astype(float)),
}
_SOLID = (0.55, 0.55, 0.55)
_FROZEN = (0.75, 0.82, 0.9)  # water the scene economy froze (kind 4): pale, still water


def _as_run(run) -> Run:
    return run if isinstance(run, Run) else open_run(run)


def _figure(width_px, height_px):
    """A matplotlib Figure of exactly width_px x height_px, off-screen."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_px / 100, height_px / 100), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def gauges(source, path=None, *, depth=None, g=None, names=None, size=(1000, None), title=None,
           reference=None, reference_label="reference"):
    """Gauge series as eta/h against T = t sqrt(g/h), one panel per gauge.

    source: a run directory (or mpe.io.Run), or a GaugeSeries with `depth`
    (m) given (g defaults to 9.81 m/s^2). `names` picks gauges; `size` is the
    PNG's (width, height) in pixels, the height by default from the number of
    panels. reference: (t, eta) with eta (m) of shape (len(t), len(names)),
    drawn over each panel as `reference_label` (a theory, an experiment).
    Writes `path` if given; returns the matplotlib Figure.
    """
    if isinstance(source, GaugeSeries):
        if depth is None:
            raise ValueError("gauges(series, ...) needs depth= (the still-water depth h, m)")
        series, h, grav, label = source, float(depth), float(g or 9.81), title
    else:
        run = _as_run(source)
        series, h, grav = run.gauges, depth or run.depth, g or run.g
        label = title if title is not None else run.info.get("name", run.path.name)
    names = list(names) if names is not None else series.names
    if not names:
        raise ValueError("no gauges to plot")
    width, height = size
    fig = _figure(width, height or 120 + 170 * len(names))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    scale = math.sqrt(grav / h)
    for j, (ax, name) in enumerate(zip(axes, names)):
        ax.plot(series.t * scale, series[name] / h, lw=1.2, color="tab:blue", label="MPE")
        if reference is not None:
            t_ref, eta_ref = reference
            ax.plot(np.asarray(t_ref) * scale, np.asarray(eta_ref)[:, j] / h, lw=1.2, color="tab:red",
                    label=reference_label)
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set_ylabel(r"$\eta/h$")
        ax.text(0.01, 0.92, name, transform=ax.transAxes, va="top", fontsize=9)
        ax.grid(alpha=0.3)
    if reference is not None:
        axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel(r"$T = t\sqrt{g/h}$")
    if label:
        fig.suptitle(label, fontsize=11)
    if path is not None:
        fig.savefig(path)
    return fig


# diagnostics.csv's columns: (panel title, how to draw each column's series)
_DIAGNOSTICS = [
    ("energy (J/m): kinetic, potential and total − their start, elastic", None),
    ("volume / its start − 1", "volume"),
    ("max n/n0 − 1", "max_compression"),
    ("closest pair / l0", "min_pair_distance"),
    ("max fluid speed (m/s)", "max_speed"),
    ("particles on the surface / outside", None),
]


def diagnostics(run_dir, path=None, *, size=(1000, 900)):
    """diagnostics.csv of a run directory against t, one panel per quantity:
    the water's energies, its volume's change, the stability monitor's worst
    compression, closest pair and speed, the surface and outside counts.
    A run degrading before it fails shows here. Writes `path` if given;
    returns the matplotlib Figure."""
    run_dir = Path(run_dir)
    d = np.genfromtxt(run_dir / "diagnostics.csv", delimiter=",", names=True)
    d = np.atleast_1d(d)
    fig = _figure(*size)
    axes = fig.subplots(3, 2, sharex=True).ravel()
    t = d["t"]
    axes[0].plot(t, d["kinetic_energy"], label="kinetic")
    axes[0].plot(t, d["potential_energy"] - d["potential_energy"][0], label="potential − start")
    axes[0].plot(t, d["internal_energy"], label="elastic (EOS)")
    total = d["kinetic_energy"] + d["potential_energy"] + d["internal_energy"]
    axes[0].plot(t, total - total[0], "k--", label="total − start")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, d["volume"] / d["volume"][0] - 1.0)
    for ax, (title, column) in zip(axes[2:5], _DIAGNOSTICS[2:5]):
        ax.plot(t, d[column])
    axes[5].plot(t, d["free_surface"], label="surface")
    axes[5].plot(t, d["outside"], label="outside")
    axes[5].legend(fontsize=8)
    for ax, (title, _) in zip(axes, _DIAGNOSTICS):
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    from matplotlib.ticker import MaxNLocator

    for ax in axes[4:]:
        ax.set_xlabel("t (s)")
        ax.xaxis.set_major_locator(MaxNLocator(6))
    fig.suptitle(run_dir.name, fontsize=11)
    if path is not None:
        fig.savefig(path)
    return fig


def snapshot(run, path, *, frame=-1, field="velocity", window=None, size=None, clim=None,
             cmap="viridis"):
    """A PNG of one frame: fluid particles coloured by `field` (velocity
    magnitude, pressure, number_density or free_surface), solid particles
    grey, water the scene economy froze pale blue. `window` = (x0, x1) in m
    crops to part of the flume; `size` = (width, height) in pixels (default
    1600 wide, height from the aspect);
    `clim` = (low, high) fixes the colour range. Returns the path."""
    import pyvista as pv

    run = _as_run(run)
    if field not in FIELDS:
        raise ValueError(f"field {field!r} cannot be drawn (choose from {', '.join(FIELDS)})")
    mesh = run.frame(frame)
    if field not in mesh.point_data.keys():
        raise ValueError(f"frame {frame} of '{run.path}' has no {field!r} array "
                         f"(written: {', '.join(mesh.point_data.keys())}); add it to output.fields")
    if "kind" not in mesh.point_data.keys():
        raise ValueError(f"'{run.path}' was written without the 'kind' field: add it to output.fields")
    kind = np.asarray(mesh.point_data["kind"])
    pts = np.asarray(mesh.points)
    if window is not None:
        x0, x1 = window
        if not x1 > x0:
            raise ValueError(f"window = ({x0}, {x1}): x1 must be greater than x0")
        inside = (pts[:, 0] >= x0) & (pts[:, 0] <= x1)
    else:
        inside = np.ones(len(pts), bool)
    fluid = mesh.extract_points(inside & (kind == 0), adjacent_cells=False)
    solid = mesh.extract_points(inside & (kind != 0) & (kind != 4), adjacent_cells=False)
    frozen = mesh.extract_points(inside & (kind == 4), adjacent_cells=False)
    shown = pts[inside]
    if len(shown) == 0:
        raise ValueError(f"no particles in window {window}")
    xmin, ymin = shown[:, 0].min(), shown[:, 1].min()
    xmax, ymax = shown[:, 0].max(), shown[:, 1].max()
    dx, dy = max(xmax - xmin, 1e-9), max(ymax - ymin, 1e-9)

    # Layout: the particles in the top part of the image, the colour bar below.
    bar_px, margin = 110, 1.04
    if size is None:
        w = 1600
        h = int(min(max(w * dy / dx * margin + bar_px, 320), 1400))
    else:
        w, h = (int(v) for v in size)
    data_px = max(h - bar_px, 0.4 * h)
    # Vertical world span of the view: fits the particles' height into
    # data_px and their width into w, whichever is tighter.
    span = max(dy * margin * h / data_px, dx * margin * h / w)
    px_per_m = h / span

    pl = pv.Plotter(off_screen=True, window_size=(w, h))
    pl.set_background("white")
    point_px = max(1.0, 0.95 * run.l0 * px_per_m)
    title, to_scalar = FIELDS[field]
    if fluid.n_points:
        values = to_scalar(np.asarray(fluid.point_data[field]))
        pl.add_mesh(fluid, scalars=values, cmap=cmap, clim=clim, point_size=point_px,
                    style="points", render_points_as_spheres=False,
                    scalar_bar_args={"title": title, "vertical": False, "color": "black",
                                     "position_x": 0.25, "position_y": 0.02, "width": 0.5,
                                     "height": min(0.6, 70 / h), "fmt": "%.3g"})
    for part, colour in ((solid, _SOLID), (frozen, _FROZEN)):
        if part.n_points:
            pl.add_mesh(part, color=colour, point_size=point_px, style="points", render_points_as_spheres=False)
    t = float(run.times[frame])
    stamp = f"t = {t:.3f} s"
    if "depth" in run.info:
        stamp += f"   T = {t * math.sqrt(run.g / run.depth):.2f}"
    pl.add_text(f"{run.info.get('name', run.path.name)}   {stamp}", position="upper_left",
                font_size=10, color="black")
    cam = pl.camera
    cam.parallel_projection = True
    cam.parallel_scale = span / 2
    # Centre horizontally; put the particles' bottom just above the colour bar.
    yc = ymin - (h - data_px) / px_per_m + span / 2 - 0.5 * (data_px / px_per_m - dy)
    cam.focal_point = ((xmin + xmax) / 2, yc, 0.0)
    cam.position = ((xmin + xmax) / 2, yc, 1.0)
    cam.up = (0.0, 1.0, 0.0)
    pl.screenshot(str(path))
    pl.close()
    return Path(path)
