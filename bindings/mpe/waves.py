"""Initial waves in a flat tank: the relaxed rest state of a Simulation
deformed into a given free surface, for the long-wave checks (a seiche's
period, a solitary wave's speed) that need no moving bed.

Each column of water keeps its volume (the Lagrangian map of a long wave):
the particles move sideways so that the water between any two of them keeps
its volume under the new surface, and up in proportion to the column's new
height, ``y -> y (h + eta(x)) / h``. Their areas are kept, so the number
density (and the pressure) starts where the rest state had it; the column
then finds its hydrostatic compression within a few h / c.
"""
from __future__ import annotations

import math

import numpy as np

from . import _core
from . import reference as ref


def place_surface(sim, h, eta, velocity=None, *, anchor="right", samples=200001):
    """Deform the fluid of `sim` (a flat tank of depth h, at rest) so that its
    surface is ``h + eta(x)``; `velocity(x, y)` (optional) gives the fluid
    velocities (u, v) at the new positions. The map keeps the volume between
    the `anchor` wall ("left" or "right") and each particle, so a surface
    that adds water (a solitary wave) leaves the other end of the tank short
    of it; a surface of zero mean (a seiche) leaves both walls in place."""
    if anchor not in ("left", "right"):
        raise ValueError(f"anchor = {anchor!r}: 'left' or 'right'")
    fluid = np.asarray(sim.kind) == 0
    r = np.array(sim.positions)[fluid]
    lo, hi = r[:, 0].min(), r[:, 0].max()
    x = np.linspace(lo, hi, samples)
    depth = h + np.asarray(eta(x), dtype=float)
    if np.any(depth <= 0):
        raise ValueError("the surface reaches the bed")
    volume = np.concatenate([[0.0], np.cumsum(0.5 * (depth[1:] + depth[:-1]) * np.diff(x))])
    if anchor == "left":
        x_new = np.interp(h * (r[:, 0] - lo), volume, x)
    else:
        from_right = volume[-1] - volume  # decreasing in x
        x_new = np.interp(-h * (hi - r[:, 0]), -from_right, x)
    y_new = r[:, 1] * (h + np.asarray(eta(x_new), dtype=float)) / h
    v = np.zeros_like(r) if velocity is None else np.column_stack(velocity(x_new, y_new))
    sim.place_fluid(np.column_stack([x_new, y_new]), v)


def solitary_wave(sim, h, a, x0, g=ref.G):
    """Put a solitary wave of amplitude a (m) with its crest at x0 (m),
    travelling towards +x, into the flat tank of `sim` (depth h): the KdV
    profile ``a sech^2(kappa (x - x0))``, kappa = sqrt(3 a / 4 h^3), with the
    long-wave velocities ``u = c eta / (h + eta)`` (depth-uniform) and ``v =
    -y du/dx``, c from Laitone's speed. That is not the exact solitary wave:
    it sheds a small dispersive tail over its first few depths of travel.
    The water the wave holds (2 a / kappa per unit width) is taken from the
    tank's left end, which leaves the left wall as a dam-break's depression
    that runs after the wave at sqrt(g h), slower than it."""
    kappa = math.sqrt(3 * a / (4 * h ** 3))
    c = ref.solitary_wave_speed(a, h, g, order=2)

    def eta(x):
        return a / np.cosh(kappa * (x - x0)) ** 2

    def velocity(x, y):
        e = eta(x)
        de = -2 * kappa * e * np.tanh(kappa * (x - x0))
        return c * e / (h + e), -y * c * h * de / (h + e) ** 2

    place_surface(sim, h, eta, velocity, anchor="right")


def seiche(sim, h, amplitude, length, x0=0.0, mode=1):
    """Put the standing wave ``amplitude cos(mode pi (x - x0) / length)`` at
    rest (its largest elevation) into the closed tank of `sim` that spans
    [x0, x0 + length] (depth h). Its period is 2 pi / omega with omega^2 =
    g k tanh(k h), k = mode pi / length."""
    k = mode * math.pi / length
    place_surface(sim, h, lambda x: amplitude * np.cos(k * (x - x0)), anchor="left")


def fit_frequency(t, y, omega_guess, spread=0.1, n=4001):
    """The angular frequency of ``A cos(omega t) + B sin(omega t) + C`` that
    fits the samples (t, y) best in least squares, searched within
    ``omega_guess (1 +- spread)``; NaN samples are left out."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    t, y = t[ok], y[ok]
    best, best_w = math.inf, math.nan
    for w in np.linspace(omega_guess * (1 - spread), omega_guess * (1 + spread), n):
        m = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
        coef = np.linalg.lstsq(m, y, rcond=None)[0]
        res = float(((m @ coef - y) ** 2).sum())
        if res < best:
            best, best_w = res, w
    return best_w


def flat_tank(h, l0, length, t_end, overrides=()):
    """A closed flat tank of depth h and the given length (m), no gauges."""
    text = (f'name = "flat_tank"\n[scene]\ndepth = {h!r}\nl0 = {l0!r}\n'
            f'[scene.tank]\nx0 = 0.0\nlength = {length!r}\nwall_height = {3 * h!r}\n'
            f'[time]\nend = {t_end!r}\noutput_interval = 0\n')
    return _core.parse_case(text, list(overrides))


def linear_omega(k, h, g=ref.G, sound_speed=None):
    """omega of a linear wave of wavenumber k on depth h; with `sound_speed`
    c, that of a compressible fluid (the weak compressibility of MPE):
    omega^2 = g m tanh(m h), m^2 = k^2 - omega^2 / c^2, lower than the
    incompressible one by about g h / 2 c^2 in the long-wave limit (2 % at
    c = 5 sqrt(g h))."""
    om = float(ref._omega(k, h, g))
    if sound_speed is None:
        return om
    lo, hi = 0.5 * om, om
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        m = math.sqrt(max(k * k - mid * mid / sound_speed ** 2, 1e-300))
        lo, hi = (lo, mid) if mid * mid > g * m * math.tanh(m * h) else (mid, hi)
    return 0.5 * (lo + hi)


def seiche_period(h, l0, *, length=None, amplitude=0.1, periods=1.5, overrides=(), threads=None):
    """The fundamental seiche of a closed flat tank (length 12.5 h by default,
    k h = 0.25), started from rest at an elevation of `amplitude` h at the
    walls: its angular frequency from the mode's amplitude (a least-squares
    fit of the surface, read at 64 points, to the modes 0-7 of the tank),
    against linear theory with and without the weak compressibility."""
    if threads:
        _core.set_threads(int(threads))
    length = 12.5 * h if length is None else length
    k = math.pi / length
    om = linear_omega(k, h)
    case = flat_tank(h, l0, length, periods * 2 * math.pi / om, overrides)
    sim = _core.Simulation(case)
    seiche(sim, h, amplitude * h, length)
    xs = length * (0.02 + 0.96 * (np.arange(64) + 0.5) / 64)
    modes = np.cos(np.outer(xs, k * np.arange(8)))
    t, mode = [], []
    while sim.time < case.t_end - 1e-12:
        eta = np.array(sim.surface_levels(list(xs))) - h
        ok = np.isfinite(eta)
        t.append(sim.time)
        mode.append(float(np.linalg.lstsq(modes[ok], eta[ok], rcond=None)[0][1]))
        sim.step()
    omega = fit_frequency(t, mode, om)
    om_c = linear_omega(k, h, case.g, sim.sound_speed)
    return {"h": h, "l0": l0, "kh": k * h, "omega": omega, "omega_linear": om, "omega_compressible": om_c,
            "error": omega / om - 1, "error_compressible": omega / om_c - 1,
            "amplitude_end": float(np.nanmax(np.abs(mode[-len(mode) // 4:])) / h), "steps": sim.steps,
            "particles": sim.counts["total"]}


def solitary_wave_run(h, l0, a, *, length=100, start=20, t_end=2.0, window=(1.0, 2.0), overrides=(),
                      threads=None, every=0.02):
    """A solitary wave of amplitude a (m) put into a flat tank `length` depths
    long with its crest `start` depths from the left wall, run to t_end: the
    crest's position (the centroid of the wave above half its height) and
    height every `every` s; its speed by least squares over `window` (s),
    against Laitone's, Grimshaw's and the exact speed for the mean height
    there."""
    if threads:
        _core.set_threads(int(threads))
    case = flat_tank(h, l0, length * h, t_end, overrides)
    sim = _core.Simulation(case)
    x0 = start * h
    solitary_wave(sim, h, a, x0, case.g)
    c = ref.solitary_wave_speed(a, h, case.g, order=2)
    xs = np.arange(0.5 * h, (length - 0.5) * h, l0 / 4)
    ts, xc, amp = [], [], []
    nxt = 0.0
    while sim.time < t_end - 1e-12:
        if sim.time >= nxt - 1e-12:
            eta = np.nan_to_num(np.array(sim.surface_levels(list(xs))) - h)
            near = np.abs(xs - x0 - c * sim.time) < 8 * h  # clear of the left wall's depression
            smooth = np.convolve(np.where(near, eta, 0.0), np.ones(9) / 9, mode="same")
            top = smooth.max()
            above = near & (smooth > 0.5 * top)
            wgt = smooth[above] - 0.5 * top
            ts.append(sim.time), xc.append(float((xs[above] * wgt).sum() / wgt.sum())), amp.append(float(top))
            nxt += every
        sim.step()
    ts, xc, amp = map(np.array, (ts, xc, amp))
    late = (ts >= window[0]) & (ts <= window[1])
    speed = float(np.polyfit(ts[late], xc[late], 1)[0])
    am = float(amp[late].mean())
    out = {"h": h, "l0": l0, "a_start": a / h, "a": am / h, "speed": speed,
           "froude": speed / math.sqrt(case.g * h), "height_change": float(amp[late][-1] / amp[late][0] - 1),
           "steps": sim.steps, "particles": sim.counts["total"]}
    for name, order in (("laitone", 2), ("third_order", 3), ("exact", "exact")):
        ref_speed = ref.solitary_wave_speed(am, h, case.g, order=order)
        out[f"speed_error_{name}"] = speed / ref_speed - 1
    return out
