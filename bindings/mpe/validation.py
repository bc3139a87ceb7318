"""Validation: run a case, compare it with the reference the project computes
itself (mpe.reference), and write figures, an error table and metrics.

validate(case) measures free-surface profiles at chosen times and the case's
gauge series, and compares both with linear theory for the same bed shape
and motion (method.md section 10); second_order=True compares the profiles
with second-order theory too (the paper's Table 2). Depending on the motion it adds:
- translating near the critical speed (0.8 <= Fr <= 1.2): the leading
  upstream crest tracked in time, its speed against KdV's sqrt(gh)(1 + a/2h);
- oscillating: gauge spectra (forcing frequency and harmonics) and the
  radiated wavelength against omega^2 = g k tanh(k h).
Errors are relative to h (crests and troughs, as the paper's tables) and to
the bed amplitude A (whole profiles).
"""
from __future__ import annotations

import functools
import json
import math
import time as _time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _core
from . import plot
from . import reference as ref
from .potential_flow import fully_nonlinear_moving_bed
from .plot import _figure
from .io import GaugeSeries
from .progress import ProgressBar

__all__ = ["Measured", "simulate", "linear_reference", "second_order_reference", "nonlinear_reference", "validate",
           "body_amplitude"]


# --------------------------------------------------------------------------
# The case's bed, for the theory
# --------------------------------------------------------------------------
def _body(case):
    if len(case.bodies) != 1:
        raise ValueError(f"validation needs exactly one body (the case has {len(case.bodies)})")
    return case.bodies[0]


def body_amplitude(case) -> float:
    """The bed deformation's height A (m): the shape's amplitude or height."""
    p = _body(case)["shape_params"]
    return float(p.get("amplitude", p.get("height", 0.0)))


def _key(body, kind, **extra):
    return json.dumps({k: body[k] for k in (kind, kind + "_params")} | extra, sort_keys=True, default=str)


def reference_shape(case, truncated=False):
    """The case's bed shape in mpe.reference; `truncated`: the Gaussian cut
    at l0/2 as the plug-in builds it (the bed the particles actually see).
    Built once per shape."""
    return _shape(_key(_body(case), "shape"), case.l0 if truncated else None)


def reference_motion(case):
    """The case's motion in mpe.reference: the closed forms where they exist,
    else the core's own plug-in evaluated point by point, with its breaks.
    Built once per motion."""
    return _motion(_key(_body(case), "motion", base_dir=case.base_dir))


@functools.lru_cache(maxsize=32)
def _shape(key, l0):
    d = json.loads(key)
    t, p = d["shape"], d["shape_params"]
    if t == "gaussian":
        A, beta = float(p["amplitude"]), float(p["beta"])
        if l0 is None:
            return ref.gaussian(A, beta)
        hw = math.sqrt(math.log(2 * A / l0) / beta)

        def truncated(s):
            return np.where(np.abs(s) <= hw, A * np.exp(-beta * np.square(s)), 0.0)

        truncated.half_width = hw  # F(k) by quadrature over the support
        return truncated
    if t == "semi_ellipse":
        return ref.semi_ellipse(float(p["length"]), float(p["height"]))
    if t == "block":
        return ref.block(float(p["length"]), float(p["height"]))
    raise ValueError(f"no reference for bed shape '{t}' (known: gaussian, semi_ellipse, block)")


@functools.lru_cache(maxsize=32)
def _motion(key):
    d = json.loads(key)
    t, p = d["motion"], d["motion_params"]
    if t == "instantaneous" and "distance" not in p:
        return ref.instantaneous(float(p["speed"]))
    if t == "oscillating":
        period = float(p["period"]) if "period" in p else 2 * math.pi / float(p["omega"])
        return ref.oscillating(float(p["amplitude"]), period, float(p.get("phase", 0.0)))
    if t.startswith("python:"):
        raise ValueError("a motion written in Python has no reference here: pass it to "
                         "mpe.reference.linear_moving_bed yourself")
    m = _core.make_motion(t, p, d["base_dir"])
    return ref.Motion(np.vectorize(m.displacement, otypes=[float]), np.vectorize(m.velocity, otypes=[float]),
                      breaks=m.breaks(), name=t)


def linear_reference(case, x, t, *, truncated=False):
    """Linear-theory elevation eta (m) at x (m) and time t (s) for the case's
    body; `truncated`: the Gaussian cut at l0/2 as the plug-in builds it."""
    b = _body(case)
    return ref.linear_moving_bed(np.asarray(x, float), float(t),
                                 shape=reference_shape(case, truncated),
                                 h=case.depth, x_c=b["x_center"], motion=reference_motion(case),
                                 g=case.g)


def second_order_reference(case, x, t):
    """Second-order elevation eta1 + eta2 (m) at x (m, 1-D) for the case's
    body (mpe.reference.second_order_moving_bed, the untruncated shape); t a
    time or a sequence (one integration, an array per time). Cached per case,
    x and times, so the table and the figure share one integration.

    It applies to a smooth bed shape moved horizontally and small against the
    depth: the Gaussian cases (a rigid one as the shape before the plug-in's
    cut; a semi-ellipse converges slowly). Not to a block, whose jump makes
    the bed term diverge (refused), nor near the critical speed (say
    0.8 <= Fr <= 1.2, Lee's cases), where the response is no longer small in
    A/h (linear theory grows without bound at Fr = 1) and solitons form, nor
    at large A/h or large strokes."""
    b = _check_second_order(case)
    x = np.ascontiguousarray(x, dtype=float).ravel()
    times = np.asarray(t, dtype=float)
    eta = _second_order(_key(b, "shape"), _key(b, "motion", base_dir=case.base_dir), case.depth,
                        float(b["x_center"]), case.g, x.tobytes(), tuple(np.atleast_1d(times).tolist()))
    return eta[0].copy() if times.ndim == 0 else eta.copy()


def _check_second_order(case):
    b = _body(case)
    if b["shape"] == "block":
        raise ValueError("no second-order reference for a block: its jump makes the bed term diverge")
    return b


@functools.lru_cache(maxsize=8)
def _second_order(shape_key, motion_key, h, x_c, g, x_bytes, times):
    return ref.second_order_moving_bed(np.frombuffer(x_bytes), list(times), shape=_shape(shape_key, None),
                                       h=h, x_c=x_c, motion=_motion(motion_key), g=g)


def nonlinear_reference(case, x, t):
    """Fully nonlinear potential-flow elevation (m) at x (m, 1-D) for the
    case's body in the case's tank (walls at the water's ends; the
    boundary-element solution of mpe.potential_flow); t a time or a sequence
    (one integration, an array per time). What the second-order theory
    approximates: no A/h expansion, so it holds at any amplitude the surface
    can carry without breaking. Elements of h / 20 or 2 l0, whichever is
    longer: its error, second order in their length (0.0008 A at h / 10 on
    study 2's scene at small amplitude), stays well below the particles'.
    Cached per case and times."""
    b = _check_second_order(case)
    times = np.asarray(t, dtype=float)
    x0, x1 = case_x_range(case)
    nodes = _nonlinear(_key(b, "shape"), _key(b, "motion", base_dir=case.base_dir), case.depth,
                       float(b["x_center"]), case.g, x0, x1, _nonlinear_dx(case),
                       tuple(np.atleast_1d(times).tolist()))
    x = np.asarray(x, dtype=float)
    eta = np.array([np.interp(x, xn, en) for xn, en in nodes])
    return eta[0] if times.ndim == 0 else eta


def _nonlinear_dx(case):
    return max(case.depth / 20, 2 * case.l0)


NONLINEAR_MAX_NODES = 3000   # points on the contour: about 3 s a stage on 2 cores, 0.7 GB of matrices


def nonlinear_applies(case) -> bool:
    """Whether nonlinear_reference is affordable for the case: its contour
    (bed and surface at the elements' length, the walls) within
    NONLINEAR_MAX_NODES points. Lee's 7.75 m flume at paper resolution is
    not (3,900 points); the Gaussians of studies 1 and 2 are (1,040 and
    1,240)."""
    x0, x1 = case_x_range(case)
    dx = _nonlinear_dx(case)
    return 2 * (x1 - x0) / dx + 2 * case.depth / dx <= NONLINEAR_MAX_NODES


@functools.lru_cache(maxsize=8)
def _nonlinear(shape_key, motion_key, h, x_c, g, x0, x1, dx, times):
    return fully_nonlinear_moving_bed(None, list(times), shape=_shape(shape_key, None), h=h, x_c=x_c,
                                      motion=_motion(motion_key), x0=x0, length=x1 - x0, g=g, dx=dx)


# --------------------------------------------------------------------------
# Measuring a run
# --------------------------------------------------------------------------
@dataclass
class Measured:
    """What simulate() measured: profiles eta (m) at x (m) at the actual times
    (whole steps, within dt of those asked), the gauges, run figures."""
    x: np.ndarray
    times: list = field(default_factory=list)
    profiles: list = field(default_factory=list)
    gauges: GaugeSeries = None
    run: dict = field(default_factory=dict)


def case_x_range(case):
    """x range of the case's water (m)."""
    if not case.fluid:
        raise ValueError("the case has no water")
    return min(f[0] for f in case.fluid), max(f[1] for f in case.fluid)


def simulate(case, times=(), x=None, *, threads=None, progress=None) -> Measured:
    """Run `case` to its end with a Simulation, measuring the surface profile
    eta(x) above the still-water level h (the gauges' rule, NaN where it
    cannot read) at x (default: the water's extent every l0/2) at each of
    `times` (s)."""
    if threads:
        _core.set_threads(int(threads))
    x0, x1 = case_x_range(case)
    if x is None:
        x = np.arange(x0 + case.l0, x1 - case.l0, case.l0 / 2)
    x = np.asarray(x, float)
    targets = sorted(float(t) for t in times if 0 <= t <= case.t_end)
    start = _time.perf_counter()
    keep = case.keep
    if targets and x.size:  # the profiles are measured too: the scene economy keeps them
        lo, hi = keep if keep else (np.inf, -np.inf)
        case.keep = [float(min(x.min(), lo)), float(max(x.max(), hi))]
    try:
        sim = _core.Simulation(case)
    finally:
        case.keep = keep
    setup = _time.perf_counter() - start  # scene, fill and relaxation
    bar = ProgressBar() if (progress or (progress is None and ProgressBar.wanted())) else None
    out = Measured(x=x)
    chunk = max(case.t_end / 200, 1e-9)
    loop = _time.perf_counter()

    def advance_to(t_goal):
        while sim.time < t_goal - 1e-12:
            sim.advance(min(chunk, t_goal - sim.time))
            if bar:
                wall = _time.perf_counter() - loop
                bar({"time": sim.time, "t_end": case.t_end, "step": sim.steps,
                     "particle_steps_per_second": sim.counts["total"] * sim.steps / max(wall, 1e-9),
                     "eta_seconds": wall * (case.t_end - sim.time) / max(sim.time, 1e-12)})

    for t in targets:
        advance_to(t)
        out.times.append(sim.time)
        out.profiles.append(sim.surface_levels(x) - case.depth)  # eta from h, as the gauges read it
    advance_to(case.t_end)
    wall = _time.perf_counter() - loop
    if bar:
        bar.close()
    out.gauges = sim.gauges
    n = sim.counts
    out.run = {"particles": n, "steps": sim.steps, "dt": sim.dt, "t_end": sim.time,
               "setup_seconds": setup, "wall_seconds": wall,
               "us_per_particle_step_wall": wall * 1e6 / max(n["total"] * sim.steps, 1),
               "profile": sim.profile}
    return out


def save_measured(path, case, m: Measured):
    g = m.gauges
    np.savez_compressed(path, case=case.name, l0=case.l0, x=m.x, times=np.array(m.times),
                        profiles=np.array(m.profiles).reshape(len(m.times), len(m.x)),
                        gauge_t=g.t, gauge_names=np.array(g.names, dtype=str),
                        gauge_eta=g.elevations, run=json.dumps(m.run))


def load_measured(path, case):
    """A saved Measured of the same case and l0, or None."""
    path = Path(path)
    if not path.exists():
        return None
    d = np.load(path)
    if str(d["case"]) != case.name or float(d["l0"]) != case.l0:
        return None
    return Measured(x=d["x"], times=list(d["times"]), profiles=list(d["profiles"]),
                    gauges=GaugeSeries(d["gauge_t"], [str(n) for n in d["gauge_names"]], d["gauge_eta"]),
                    run=json.loads(str(d["run"])))


def smooth(eta, width=5):
    """Running median over `width` samples (profiles are sampled every l0/2,
    so 5 spans 2 l0): the surface of a particle method is rough at the
    particle scale, and a single surface particle standing proud of its
    neighbours is not a wave. NaNs are ignored."""
    eta = np.asarray(eta, float)
    half = width // 2
    pad = np.pad(eta, half, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(pad, width)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN windows stay NaN
        return np.nanmedian(windows, axis=1)


# --------------------------------------------------------------------------
# Comparing with the theory
# --------------------------------------------------------------------------
def _T(case, t):
    return t * math.sqrt(case.g / case.depth)


def _t(case, T):
    return T * math.sqrt(case.depth / case.g)


def wave_window(case, t):
    """Where waves made by the body can be at time t (m), inside the water and
    2 h clear of the walls: the body's travel plus sqrt(gh) t either side."""
    b = _body(case)
    w0, w1 = case_x_range(case)
    shape = reference_shape(case)
    X = float(np.asarray(reference_motion(case).displacement(np.array([t])))[0])
    reach = math.sqrt(case.g * case.depth) * t + shape.half_width + 5 * case.depth
    lo = b["x_center"] + min(X, 0.0) - reach
    hi = b["x_center"] + max(X, 0.0) + reach
    return max(lo, w0 + 2 * case.depth), min(hi, w1 - 2 * case.depth)


def compare_profiles(case, m: Measured, *, truncated=False, second_order=False):
    """One row per profile time: crest and trough (eta/h) of MPE and linear
    theory, their differences over h, and max |eta - eta_lin| / A, with the
    MPE profile smoothed over 2 l0 (smooth(); the raw maximum is kept too).
    second_order: the same against second-order theory in the `_second_order`
    keys (the paper's Table 2; see second_order_reference for where it holds)
    and against fully nonlinear potential flow in the `_nonlinear` keys."""
    A, h = body_amplitude(case), case.depth
    xc = _body(case)["x_center"]
    second = second_order_reference(case, m.x, m.times) if second_order else None
    exact = nonlinear_reference(case, m.x, m.times) if second_order and nonlinear_applies(case) else None
    rows = []
    for i, (t, eta) in enumerate(zip(m.times, m.profiles)):
        lo, hi = wave_window(case, t)
        sel = (m.x >= lo) & (m.x <= hi) & np.isfinite(eta)
        x, raw = m.x[sel], eta[sel]
        e = smooth(raw)
        lin = linear_reference(case, x, t, truncated=truncated)
        c_s, xc_s, t_s, xt_s = ref.crest_trough(x, e)
        c_l, xc_l, t_l, xt_l = ref.crest_trough(x, lin)
        rows.append({
            "T": _T(case, t), "t": t, "window": [lo, hi], "readings": int(sel.sum()),
            "missing": int(((m.x >= lo) & (m.x <= hi)).sum() - sel.sum()),
            "crest_mpe": c_s / h, "crest_linear": c_l / h, "crest_diff": (c_s - c_l) / h,
            "crest_X_mpe": (xc_s - xc) / h, "crest_X_linear": (xc_l - xc) / h,
            "trough_mpe": t_s / h, "trough_linear": t_l / h, "trough_diff": (t_s - t_l) / h,
            "max_error_over_A": float(np.max(np.abs(e - lin)) / A),
            "rms_error_over_A": float(np.sqrt(np.mean((e - lin) ** 2)) / A),
            "max_error_over_A_unsmoothed": float(np.max(np.abs(raw - lin)) / A),
        })
        if second is not None:
            two = second[i][sel]
            c_2, xc_2, t_2, _ = ref.crest_trough(x, two)
            rows[-1].update({
                "crest_second_order": c_2 / h, "crest_diff_second_order": (c_s - c_2) / h,
                "crest_X_second_order": (xc_2 - xc) / h,
                "trough_second_order": t_2 / h, "trough_diff_second_order": (t_s - t_2) / h,
                "max_error_over_A_second_order": float(np.max(np.abs(e - two)) / A),
            })
        if exact is not None:
            full = exact[i][sel]
            c_n, _, t_n, _ = ref.crest_trough(x, full)
            rows[-1].update({
                "crest_nonlinear": c_n / h, "crest_diff_nonlinear": (c_s - c_n) / h,
                "trough_nonlinear": t_n / h, "trough_diff_nonlinear": (t_s - t_n) / h,
                "max_error_over_A_nonlinear": float(np.max(np.abs(e - full)) / A),
            })
    return rows


def compare_gauges(case, m: Measured, *, samples=None):
    """Gauge series against linear theory at the gauges (theory on up to
    `samples` times: 400 where its time integral is closed-form, else 80):
    rows of crest/trough and max error per gauge, and the theory series for
    plotting."""
    g = m.gauges
    if not g.names:
        return [], None, None
    if samples is None:
        samples = 400 if getattr(reference_motion(case), "constant_speed", None) is not None else 80
    A, h = body_amplitude(case), case.depth
    xs = np.array([x for _, x in case.gauges])
    idx = np.unique(np.linspace(0, len(g.t) - 1, min(samples, len(g.t))).round().astype(int))
    t = g.t[idx]
    lin = np.array([linear_reference(case, xs, ti) for ti in t])  # (times, gauges)
    rows = []
    for j, name in enumerate(g.names):
        e = g[name][idx]
        ok = np.isfinite(e)
        rows.append({
            "gauge": name, "x": float(xs[j]), "X": float((xs[j] - _body(case)["x_center"]) / h),
            "crest_mpe": float(np.nanmax(e) / h), "crest_linear": float(lin[:, j].max() / h),
            "trough_mpe": float(np.nanmin(e) / h), "trough_linear": float(lin[:, j].min() / h),
            "max_error_over_A": float(np.max(np.abs(e[ok] - lin[ok, j])) / A) if ok.any() else math.nan,
        })
    return rows, t, lin


def _foremost_crest(x, eta, h):
    """Index of the crest farthest ahead: the last local maximum (over +-h)
    that reaches half the highest one. Behind it a train of solitons or an
    undular bore forms, whose crests may grow taller than the leading one."""
    w = max(1, int(round(h / (x[1] - x[0])))) if x.size > 1 else 1
    top = np.nanmax(eta)
    # not within w of the window's ends, where a rising flank looks like a crest
    for i in range(eta.size - 1 - w, w - 1, -1):
        if eta[i] >= 0.5 * top and eta[i] >= np.nanmax(eta[i - w:i + w + 1]):
            return i
    return int(np.nanargmax(eta))


# The accuracy issue's window for the Lee soliton's height (s).
CREST_WINDOW = (4.6, 5.8)


def height_change(t, a, t0, t1):
    """Relative change of a crest's height a(t) from t0 to t1, from a
    least-squares line through the samples in [t0, t1] (robust to a noisy
    sample): (a(t1) - a(t0)) / a(t0) of the line; with fewer than 3
    samples there, over the second half of the record instead. Returns
    {"t0", "t1", "change"}."""
    t, a = np.asarray(t, float), np.asarray(a, float)
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if sel.sum() < 3:
        sel = t >= t[len(t) // 2]
        t0, t1 = float(t[sel][0]), float(t[sel][-1])
    slope, icept = np.polyfit(t[sel], a[sel], 1)
    start = slope * t0 + icept
    return {"t0": float(t0), "t1": float(t1), "change": float(slope * (t1 - t0) / start)}


def track_leading_crest(case, m: Measured):
    """The leading crest ahead of the body in each profile: its position (m)
    and amplitude a (m), followed until it comes within 10 h of the end
    wall; the speed by a least-squares line over the second half of that
    record, against KdV's sqrt(gh) (1 + a / 2h) with the mean a (and
    Laitone's second-order speed, which holds better at a/h ~ 0.4,
    Grimshaw's third-order one and the potential-flow solitary wave's)."""
    b = _body(case)
    motion = reference_motion(case)
    half = reference_shape(case).half_width
    xs, amps, ts = [], [], []
    for t, eta in zip(m.times, m.profiles):
        X = float(np.asarray(motion.displacement(np.array([t])))[0])
        lo = b["x_center"] + X + half  # ahead of the body's front
        # Clear of the end wall: a solitary wave's front reaches 3/kappa ahead
        # of its crest (5 h at a/h = 0.4, 10 h at a/h = 0.1), and its
        # reflection would slow the crest down.
        hi = case_x_range(case)[1] - 10 * case.depth
        eta = smooth(eta)
        sel = (m.x > lo) & (m.x < hi) & np.isfinite(eta)
        if sel.sum() < 3:
            continue
        i = _foremost_crest(m.x[sel], eta[sel], case.depth)
        xs.append(float(m.x[sel][i]))
        amps.append(float(eta[sel][i]))
        ts.append(t)
    ts, xs, amps = np.array(ts), np.array(xs), np.array(amps)
    # The same crest until the track jumps back to the next one (the first
    # has left the window): track up to there.
    back = np.nonzero(np.diff(xs) < -2 * case.l0)[0]
    if back.size:
        ts, xs, amps = ts[:back[0] + 1], xs[:back[0] + 1], amps[:back[0] + 1]
    if len(ts) < 4:
        raise ValueError("too few profiles ahead of the body to track a crest")
    late = ts >= ts[len(ts) // 2]
    speed = float(np.polyfit(ts[late], xs[late], 1)[0])
    a = float(np.mean(amps[late]))
    kdv = ref.solitary_wave_speed(a, case.depth, case.g)
    laitone = ref.solitary_wave_speed(a, case.depth, case.g, order=2)
    third = ref.solitary_wave_speed(a, case.depth, case.g, order=3)
    exact = ref.solitary_wave_speed(a, case.depth, case.g, order="exact") if 0 < a / case.depth <= 0.7 else math.nan
    U = abs(float(np.asarray(motion.velocity(np.array([ts[-1]])))[0]))
    return {"t": ts.tolist(), "x": xs.tolist(), "a": amps.tolist(), "speed": speed,
            "height_change": height_change(ts, amps, *CREST_WINDOW),
            "a_mean": a, "a_over_h": a / case.depth, "kdv_speed": kdv,
            "speed_error": (speed - kdv) / kdv, "laitone_speed": laitone,
            "speed_error_laitone": (speed - laitone) / laitone, "third_order_speed": third,
            "speed_error_third_order": (speed - third) / third, "exact_speed": exact,
            "speed_error_exact": (speed - exact) / exact, "body_speed": U,
            "Fr": U / math.sqrt(case.g * case.depth)}


def spectrum(t, eta):
    """One-sided amplitude spectrum of a gauge record (Hann window, mean
    removed): frequencies (Hz) and amplitudes (m)."""
    ok = np.isfinite(eta)
    t, eta = t[ok], eta[ok]
    n = len(t)
    dt = (t[-1] - t[0]) / (n - 1)
    grid = t[0] + dt * np.arange(n)
    e = np.interp(grid, t, eta)
    w = np.hanning(n)
    spec = np.abs(np.fft.rfft((e - e.mean()) * w)) * 2 / w.sum()
    return np.fft.rfftfreq(n, dt), spec


def fit_wavelength(x, eta, k_guess):
    """Wavenumber k (1/m) of a sinusoid a sin(k x + phi) + c fitted to eta(x)
    by least squares, scanning k within 30 % of k_guess."""
    ok = np.isfinite(eta)
    x, eta = x[ok], eta[ok]
    best = (math.inf, k_guess)
    for k in np.linspace(0.7 * k_guess, 1.3 * k_guess, 1201):
        M = np.column_stack([np.sin(k * x), np.cos(k * x), np.ones_like(x)])
        coef = np.linalg.lstsq(M, eta, rcond=None)[0]
        r = float(np.sum((M @ coef - eta) ** 2))
        if r < best[0]:
            best = (r, float(k))
    return best[1]


def oscillation_analysis(case, m: Measured):
    """Gauge spectra at the forcing frequency and its harmonics; the radiated
    wavelength from sinusoid fits to the profiles on each side of the body
    (before reflections return), against the dispersion relation and
    against the same fit to linear theory."""
    b = _body(case)
    period = float(b["motion_params"]["period"])
    f0 = 1.0 / period
    k = float(ref.dispersion_wavenumber(2 * math.pi * f0, case.depth, case.g))
    g = m.gauges
    spectra = {}
    for name in g.names:
        f, s = spectrum(g.t, g[name])
        peaks = {}
        for n in (1, 2, 3):
            band = (f > (n - 0.25) * f0) & (f < (n + 0.25) * f0)
            if band.any():
                i = int(np.argmax(np.where(band, s, 0)))
                peaks[n] = {"frequency": float(f[i]), "amplitude": float(s[i])}
        spectra[name] = {"f": f.tolist(), "amplitude": s.tolist(), "peaks": peaks}
    fits = []
    half = reference_shape(case).half_width + float(b["motion_params"]["amplitude"])
    w0, w1 = case_x_range(case)
    lam = 2 * math.pi / k
    for t, eta in zip(m.times, m.profiles):
        # Half a wavelength clear of the body's reach (its near field), 1.25 long.
        for side, (lo, hi) in {"left": (b["x_center"] - half - 1.75 * lam, b["x_center"] - half - 0.5 * lam),
                               "right": (b["x_center"] + half + 0.5 * lam, b["x_center"] + half + 1.75 * lam)}.items():
            lo, hi = max(lo, w0 + case.depth), min(hi, w1 - case.depth)
            sel = (m.x >= lo) & (m.x <= hi)
            if hi - lo < 1.2 * lam:
                continue
            lin = linear_reference(case, m.x[sel], t)
            fits.append({"t": t, "side": side, "window": [lo, hi],
                         "k_mpe": fit_wavelength(m.x[sel], eta[sel], k),
                         "k_linear": fit_wavelength(m.x[sel], lin, k)})
    k_m = float(np.mean([f["k_mpe"] for f in fits])) if fits else math.nan
    k_l = float(np.mean([f["k_linear"] for f in fits])) if fits else math.nan
    return {"frequency": f0, "k_dispersion": k, "wavelength_dispersion": lam,
            "k_mpe": k_m, "wavelength_mpe": 2 * math.pi / k_m if fits else math.nan,
            "wavelength_error": (k / k_m - 1) if fits else math.nan,
            "wavelength_error_vs_linear_fit": (k_l / k_m - 1) if fits else math.nan,
            "k_linear_fit": k_l, "fits": fits, "spectra": spectra}


# --------------------------------------------------------------------------
# Figures and tables
# --------------------------------------------------------------------------
def plot_profiles(case, m: Measured, path, *, truncated_too=False, second_order=False, title=None):
    """eta/h against X = (x - x_c)/h at each profile time, MPE against linear
    theory (and second-order theory and fully nonlinear potential flow with
    `second_order`)."""
    h, xc = case.depth, _body(case)["x_center"]
    second = second_order_reference(case, m.x, m.times) if second_order else None
    exact = nonlinear_reference(case, m.x, m.times) if second_order and nonlinear_applies(case) else None
    fig = _figure(1000, 90 + 230 * len(m.times))
    axes = fig.subplots(len(m.times), 1, squeeze=False)[:, 0]
    for i, (ax, t, eta) in enumerate(zip(axes, m.times, m.profiles)):
        lo, hi = wave_window(case, t)
        sel = (m.x >= lo) & (m.x <= hi)
        X = (m.x[sel] - xc) / h
        ax.plot(X, eta[sel] / h, ".", ms=2.5, color="k", label="MPE")
        ax.plot(X, linear_reference(case, m.x[sel], t) / h, "-", color="tab:red", lw=1.4,
                label="linear theory")
        if truncated_too:
            ax.plot(X, linear_reference(case, m.x[sel], t, truncated=True) / h, "--",
                    color="tab:blue", lw=1.0, label="linear, bed truncated as built")
        if second is not None:
            ax.plot(X, second[i][sel] / h, "-", color="tab:green", lw=1.2, label="second-order theory")
        if exact is not None:
            ax.plot(X, exact[i][sel] / h, "--", color="tab:purple", lw=1.3, zorder=3,
                    label="fully nonlinear potential flow")
        ax.set_ylabel(r"$\eta/h$")
        ax.text(0.01, 0.92, f"T = {_T(case, t):.2f}", transform=ax.transAxes, va="top")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel(r"$X = (x - x_c)/h$")
    fig.suptitle(title or case.name, fontsize=11)
    fig.savefig(path)


def plot_crest_track(case, track, path, *, title=None):
    fig = _figure(1000, 420)
    ax1, ax2 = fig.subplots(1, 2)
    t = np.array(track["t"])
    ax1.plot(t, track["x"], ".", color="k", label="leading crest (MPE)")
    late = t >= t[len(t) // 2]
    x_late = np.array(track["x"])[late]
    ax1.plot(t[late], x_late[0] + track["kdv_speed"] * (t[late] - t[late][0]), "-", color="tab:red",
             label=f"KdV speed {track['kdv_speed']:.3f} m/s")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("x (m)")
    ax1.legend(fontsize=8)
    ax2.plot(t, np.array(track["a"]) / case.depth, ".", color="k")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("a/h")
    fig.suptitle(title or case.name, fontsize=11)
    fig.savefig(path)


def plot_spectra(case, osc, path, *, title=None):
    fig = _figure(1000, 380)
    ax = fig.subplots(1, 1)
    for name, s in osc["spectra"].items():
        ax.semilogy(s["f"], np.maximum(np.array(s["amplitude"]) / case.depth, 1e-7), lw=1.0, label=name)
    for n in (1, 2, 3):
        ax.axvline(n * osc["frequency"], color="0.6", lw=0.8, ls="--")
    ax.set_xlim(0, 4.5 * osc["frequency"])
    ax.set_xlabel("f (Hz)")
    ax.set_ylabel(r"amplitude / h")
    ax.legend(fontsize=8)
    fig.suptitle(title or f"{case.name}: gauge spectra (dashed: f, 2f, 3f)", fontsize=11)
    fig.savefig(path)


def markdown_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def profile_table(rows):
    """The paper's Tables 1-2 form: crest and trough of MPE and theory (eta/h)."""
    return markdown_table(
        ["T", "crest MPE", "crest linear", "Δ crest / h", "trough MPE", "trough linear",
         "Δ trough / h", "max abs(η − η_lin) / A"],
        [[f"{r['T']:.2f}", f"{r['crest_mpe']:.4f}", f"{r['crest_linear']:.4f}", f"{r['crest_diff']:+.4f}",
          f"{r['trough_mpe']:.4f}", f"{r['trough_linear']:.4f}", f"{r['trough_diff']:+.4f}",
          f"{r['max_error_over_A']:.3f}"] for r in rows])


def _reference_table(rows, key, name, symbol):
    """Crest and trough of MPE and a reference (eta/h), their differences
    (MPE - reference) over h and the max profile error, from the `_key`
    entries of compare_profiles' rows."""
    return markdown_table(
        ["T", "crest MPE", f"crest {name}", "Δ crest / h", "trough MPE", f"trough {name}",
         "Δ trough / h", f"max abs(η − {symbol}) / A"],
        [[f"{r['T']:.2f}", f"{r['crest_mpe']:.4f}", f"{r[f'crest_{key}']:.4f}",
          f"{r[f'crest_diff_{key}']:+.4f}", f"{r['trough_mpe']:.4f}", f"{r[f'trough_{key}']:.4f}",
          f"{r[f'trough_diff_{key}']:+.4f}", f"{r[f'max_error_over_A_{key}']:.3f}"] for r in rows])


def second_order_table(rows):
    """The paper's Table 2 form, against second-order theory."""
    return _reference_table(rows, "second_order", "2nd order", "η₂")


def nonlinear_table(rows):
    """The same form against fully nonlinear potential flow."""
    return _reference_table(rows, "nonlinear", "nonlinear", "η_nl")


def max_diff_second_order(rows, reference="second_order"):
    """Largest |Δ crest| or |Δ trough| against second-order theory (in h),
    or against the fully nonlinear solution (`reference="nonlinear"`)."""
    return max((max(abs(r[f"crest_diff_{reference}"]), abs(r[f"trough_diff_{reference}"])) for r in rows),
               default=math.nan)


# --------------------------------------------------------------------------
# One case
# --------------------------------------------------------------------------
def validate(case, out, *, T=None, profile_interval=None, threads=None, progress=None, label=None,
             reuse=False, second_order=False):
    """Run `case`, compare with its reference, write into `out`:
    profiles.png, gauges.png, (crest_track.png | spectra.png), table.md,
    metrics.json and measured.npz (the raw profiles and gauges). T: profile
    times as T = t sqrt(g/h) (default 3 evenly spaced to the end). reuse:
    take measured.npz of an earlier run of the same case and l0 instead of
    running again (to recompute metrics and figures). second_order: the
    profiles against second-order theory too (figure, the paper's Table 2 in
    table.md, the `_second_order` keys of the profile rows and
    `max_diff_second_order` in metrics.json; where it holds:
    second_order_reference). Returns the metrics."""
    b = _check_second_order(case) if second_order else _body(case)  # refuse before writing anything
    reference_shape(case)
    reference_motion(case)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    motion = b["motion"]
    U = float(b["motion_params"].get("speed", 0.0))
    Fr = abs(U) / math.sqrt(case.g * case.depth)
    transcritical = motion in ("translating", "instantaneous") and 0.8 <= Fr <= 1.2
    oscillating = motion == "oscillating"
    if T is None:
        T = [_T(case, case.t_end) * f for f in (1 / 3, 2 / 3, 1.0)]
    times = [_t(case, x) for x in T]
    extra = []
    if transcritical or oscillating:
        step = profile_interval or (case.t_end / 60 if transcritical else
                                    float(b["motion_params"]["period"]) / 4)
        start = case.t_end / 3 if transcritical else 0.6 * case.t_end
        extra = list(np.arange(start, case.t_end + 1e-9, step))
    wanted = sorted(t for t in set(times) | set(extra) if 0 <= t <= case.t_end)
    saved = out / "measured.npz"
    m = load_measured(saved, case) if reuse else None
    if m is None or len(m.times) != len(wanted):
        m = simulate(case, wanted, threads=threads, progress=progress)
        save_measured(saved, case, m)
    # Split the profiles: the ones asked for (for figures and tables) and the track.
    asked = sorted({int(np.argmin([abs(t - tt) for t in m.times])) for tt in times})
    shown = Measured(x=m.x, times=[m.times[i] for i in asked], profiles=[m.profiles[i] for i in asked],
                     gauges=m.gauges, run=m.run)
    truncated_too = b["shape"] == "gaussian" and b["mode"] == "rigid"  # cut where thinner than 3/4 l0
    name = label or case.name
    metrics = {"case": case.name, "label": name, "l0": case.l0, "depth": case.depth,
               "l0_over_h": case.l0 / case.depth, "A": body_amplitude(case), "Fr": Fr,
               "run": m.run, "profiles": compare_profiles(case, shown, second_order=second_order)}
    if truncated_too:
        metrics["profiles_truncated_bed"] = compare_profiles(case, shown, truncated=True)
    metrics["max_error_over_A"] = max((r["max_error_over_A"] for r in metrics["profiles"]), default=math.nan)
    exact = second_order and nonlinear_applies(case)  # compare_profiles added the _nonlinear keys
    if second_order:
        metrics["max_diff_second_order"] = max_diff_second_order(metrics["profiles"])
        metrics["max_error_over_A_second_order"] = max(r["max_error_over_A_second_order"]
                                                        for r in metrics["profiles"])
        if exact:
            metrics["max_diff_nonlinear"] = max_diff_second_order(metrics["profiles"], "nonlinear")
            metrics["max_error_over_A_nonlinear"] = max(r["max_error_over_A_nonlinear"]
                                                         for r in metrics["profiles"])
    if shown.times:
        plot_profiles(case, shown, out / "profiles.png", truncated_too=truncated_too,
                      second_order=second_order, title=name)
    gauge_rows, t_lin, lin = compare_gauges(case, m)
    metrics["gauges"] = gauge_rows
    if gauge_rows:
        plot.gauges(m.gauges, out / "gauges.png", depth=case.depth, g=case.g, title=name,
                    reference=None if lin is None else (t_lin, lin), reference_label="linear theory")
    if transcritical:
        metrics["leading_crest"] = track_leading_crest(case, m)
        plot_crest_track(case, metrics["leading_crest"], out / "crest_track.png", title=name)
    if oscillating:
        # The wave train within two wavelengths is established after about
        # 2 lambda / c_g: fit the last 40 % of the run.
        late = Measured(x=m.x, times=[t for t in m.times if t >= 0.6 * case.t_end],
                        profiles=[p for t, p in zip(m.times, m.profiles) if t >= 0.6 * case.t_end],
                        gauges=m.gauges)
        metrics["oscillation"] = oscillation_analysis(case, late)
        plot_spectra(case, metrics["oscillation"], out / "spectra.png", title=name)
    table = f"### {name}\n\n" + profile_table(metrics["profiles"])
    if second_order:
        table += "\nAgainst second-order theory (the paper's Table 2):\n\n" + second_order_table(metrics["profiles"])
        table += ("\nAgainst fully nonlinear potential flow:\n\n" + nonlinear_table(metrics["profiles"])
                  if exact else
                  "\nNo fully nonlinear reference: the tank's contour would need more than "
                  f"{NONLINEAR_MAX_NODES} points.\n")
    (out / "table.md").write_text(table)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=1, default=float))
    return metrics
