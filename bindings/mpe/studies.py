"""The validation studies (docs/validation.md), each a set of validate() runs
of a shipped case with overrides, summarised in tables and figures.

python -m mpe studies [--only NAME ...] [--docs DIR] [--coarse]

--coarse runs the small versions the test suite runs (seconds to a minute
each) into a scratch directory; the full studies take about 2.5 hours on 2
cores and rewrite docs/validation.md with its figures.
"""
from __future__ import annotations

import datetime
import hashlib
import json
import math
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from . import _core
from .validation import (body_amplitude, markdown_table, nonlinear_table, profile_table, second_order_table,
                         validate)

# l0 of study 1 as fractions of h = 0.2 m (A = 0.005 m is h/40: the bed
# deforms, so even A < l0 is carried).
SMALL_RESOLUTIONS = {"full": [20, 30, 40, 60], "coarse": [20, 30]}
LEE_FR = ["101", "082", "089"]
# Lee: a flume cut to 5.6 m and 6 s (the gauges at 49.3 h and 70 h have seen
# the bump pass; nothing has come back from the walls).
LEE_CUT = {"full": ["scene.tank.length=5.6", "time.end=6.0"],
           "coarse": ["scene.l0=0.004", "scene.tank.length=4.0", "time.end=2.6"]}
def _stab(*tables):
    return "stabiliser=[" + ",".join("{" + t + "}" for t in tables) + "]"


AV = 'type="artificial_viscosity",alpha='


def acoustic_relaxation(depth):
    """Overrides for the acoustic relaxation, 10 h/c damped at 0.3 h/c (the
    default without a rigid body until 2026-12-21), for a scene of this depth
    whose bodies move slower than sqrt(gh), so that c = 5 sqrt(gh) at the
    default sound-speed factor. The coarse level relaxes
    so, at a tenth of the default's cost (20 sqrt(h/g): three times the
    coarse study 1's run), which the test suite's time cannot spare; the
    rest state itself is tests/test_rest_state.cpp's."""
    c = 5 * math.sqrt(9.81 * depth)
    return [f"scene.settle_time={10 * depth / c!r}", f"scene.settle_damping={0.3 * depth / c!r}"]


GAUSSIAN_ACOUSTIC = acoustic_relaxation(0.2)  # studies 1, 2 and 5 (U = 1 m/s, Fr = 0.71)
STILL_COARSE = acoustic_relaxation(0.04)  # the still-water tank


# Study 5: one choice of the method changed at a time (the stabilisers are study 6's).
SENSITIVITY = [
    ("defaults", []),
    ("square lattice", ["scene.lattice=square"]),
    ("no relaxation before t = 0", ["scene.settle_time=0"]),
    ("relaxation 1 s instead of 20 √(h/g)", ["scene.settle_time=1.0"]),
    # the acoustic relaxation, the default over a deforming bed until
    # 2026-12-21: it leaves the gravity modes the fill rings to the run
    # (README, "The rest state")
    ("acoustic relaxation, 10 h/c damped at 0.3 h/c", GAUSSIAN_ACOUSTIC),
    ("free surface: number density only", ['free_surface.type="number_density"']),
    # the paper's minimum pressure (method.md §4) at full weight: its push on
    # an uneven spacing is what water at rest over the bump leans on
    ("minimum-pressure weight 1 (the paper's)", ["physics.min_pressure_weight=1"]),
    ("sound speed factor 10", ["physics.sound_speed_factor=10"]),
    ("r_e = 4.0 l0", ["scene.re_over_l0=4.0"]),
    ("rigid body instead of a deforming bed", ['body.0.mode="rigid"']),
]
MICHELE_T = [1.05, 4.2, 6.3]

# Study 1's scene at the coarse level: the flume from x = 0 (not -1 m) to
# 3.5 m and the run to T = 4.2, where the upstream wall is still too far to
# matter at these resolutions, relaxed acoustically (acoustic_relaxation).
SMALL_COARSE = ["scene.tank.x0=0.0", "scene.tank.length=3.5", "gauge.3.x=3.0", "time.end=0.6"] + GAUSSIAN_ACOUSTIC
SMALL_COARSE_T = [1.05, 4.2]
# Study 2's target: |MPE - second order| of crests and troughs, in h, at the
# paper's resolution (the paper's MPE reaches 0.002-0.006 h, its Table 2).
MICHELE_TARGET = 0.003


# One change applied to every case of every study, after the study's own
# overrides (`python -m mpe studies --set KEY=VALUE`): the controlled run of
# the whole set, e.g. another time scheme. Empty for the documented studies.
OVERRIDES: list = []


def _case(source, name, overrides):
    return _core.load_case(str(source / "cases" / f"{name}.toml"), list(overrides) + OVERRIDES)


def _validate(case, out_dir, reuse, **kw):
    """validate(); with `reuse`, from the measurements an earlier run of the
    same case and l0 left in out_dir (metrics and figures are recomputed).
    The commit the simulation ran at is kept beside its measurements
    (measured_at.txt) and returned as "measured_at", for the section's stamp."""
    saved, stamp = Path(out_dir) / "measured.npz", Path(out_dir) / "measured_at.txt"
    before = saved.stat().st_mtime_ns if saved.exists() else None
    m = validate(case, out_dir, reuse=reuse, **kw)
    fresh = saved.stat().st_mtime_ns != before
    if fresh or not stamp.exists():
        stamp.write_text(_provenance(Path(case.base_dir)) if fresh else "an earlier run")
    m["measured_at"] = stamp.read_text().strip()
    return m


def _measured_at(results):
    """The "measured_at" stamps anywhere in a study's results."""
    if isinstance(results, dict):
        found = {results["measured_at"]} if isinstance(results.get("measured_at"), str) else set()
        return found.union(*(_measured_at(v) for v in results.values()))
    if isinstance(results, list):
        return set().union(*(_measured_at(v) for v in results))
    return set()


def _order(l0, err):
    """Observed order p of err ~ l0^p, least squares in log-log."""
    if len(l0) < 2:
        return math.nan
    return float(np.polyfit(np.log(l0), np.log(err), 1)[0])


def study_small_gaussian(source, out, level, threads=None, progress=None, reuse=False):
    """Study 1: the error against linear theory (the issue's measure) and
    against second-order theory, which differs from linear by 0.03 A at
    T = 6.3 here (A/h = 0.025 near resonance): linear theory stops being a
    reference for errors below that."""
    base = _case(source, "gaussian_small", [])
    h, A = base.depth, body_amplitude(base)
    runs = []
    extra = [] if level == "full" else SMALL_COARSE
    T = MICHELE_T if level == "full" else SMALL_COARSE_T
    for n in SMALL_RESOLUTIONS[level]:
        case = _case(source, "gaussian_small", [f"scene.l0={h / n!r}"] + extra)
        m = _validate(case, out / f"small_h{n}", reuse, T=T, threads=threads, progress=progress,
                     label=f"A = 0.005 m, l0 = h/{n}", second_order=True)
        runs.append((n, m))
    l0 = [h / n for n, _ in runs]
    full = [m["max_error_over_A"] for _, m in runs]
    second = [m["max_error_over_A_second_order"] for _, m in runs]
    exact = [m["max_error_over_A_nonlinear"] for _, m in runs]
    rms = [max(r["rms_error_over_A"] for r in m["profiles"]) for _, m in runs]
    summary = {"l0": l0, "max_error_over_A": full, "rms_error_over_A": rms,
               "max_error_over_A_second_order": second, "max_error_over_A_nonlinear": exact,
               "order": _order(l0, full), "order_rms": _order(l0, rms), "order_second_order": _order(l0, second),
               "order_nonlinear": _order(l0, exact),
               "runs": {f"h/{n}": m for n, m in runs}}
    rows = [[f"h/{n}", f"{A / (h / n):.2f}", f"{m['run']['particles']['total']:,}",
             f"{m['run']['wall_seconds']:.0f}", f"{m['max_error_over_A']:.3f}", f"{e:.3f}", f"{e2:.3f}",
             f"{e3:.3f}"]
            + [f"{r['max_error_over_A']:.3f} / {r['max_error_over_A_second_order']:.3f} / "
               f"{r['max_error_over_A_nonlinear']:.3f}" for r in m["profiles"]]
            for (n, m), e, e2, e3 in zip(runs, rms, second, exact)]
    table = markdown_table(["l0", "A / l0", "particles", "wall s", "max err / A", "rms err / A (worst T)",
                            "max err / A, second order", "max err / A, fully nonlinear"]
                           + [f"max err / A at T = {t}, linear / second order / nonlinear" for t in T], rows)
    _plot_convergence(np.array(l0) / h, full, rms, second, exact, summary["order"], out / "small_convergence.png")
    table += (f"\nObserved order of the error against l0 (least squares over the resolutions): "
              f"{summary['order']:.2f} for the max, {summary['order_rms']:.2f} for the rms against linear "
              f"theory; {summary['order_second_order']:.2f} for the max against second-order theory, "
              f"{summary['order_nonlinear']:.2f} against fully nonlinear potential flow "
              f"(`mpe.potential_flow`).\n")
    return summary, table


def _plot_convergence(x, err_max, err_rms, err_second, err_exact, order, path):
    """Errors against x = l0 / h, log-log, with a first-order line."""
    from .plot import _figure

    fig = _figure(640, 440)
    ax = fig.subplots(1, 1)
    ax.loglog(x, err_max, "o-", color="k", label="max |η − η_lin| / A")
    ax.loglog(x, err_rms, "s--", color="tab:blue", label="rms / A (worst T)")
    ax.loglog(x, err_second, "^-", color="tab:green", label="max |η − η_2nd| / A")
    ax.loglog(x, err_exact, "v-", color="tab:purple", label="max |η − η_nl| / A (fully nonlinear)")
    ax.loglog(x, err_max[0] * (x / x[0]), ":", color="0.5", label="first order")
    ax.axhline(0.05, color="tab:red", lw=0.8, label="target 0.05 at h/40 (aim 0.02)")
    ax.set_xlabel("l0 / h")
    ax.set_ylabel("error / A")
    ax.set_title(f"Small-amplitude Gaussian: observed order {order:.2f}", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.savefig(path)


def study_paper_gaussian(source, out, level, threads=None, progress=None, reuse=False):
    paper = _case(source, "gaussian_michele", [])
    # coarse: the shipped h/10 variant (seconds), at the same three times
    name = "gaussian_michele" if level == "full" else "gaussian_michele_coarse"
    relax = [] if level == "full" else GAUSSIAN_ACOUSTIC
    case = _case(source, name, relax)
    A = body_amplitude(case)
    m = _validate(case, out / "paper_gaussian", reuse, T=MICHELE_T, threads=threads, progress=progress,
                 label=f"A = {A:g} m, l0 = {case.l0:g} m", second_order=True)
    # The same at half the amplitude: how the differences scale with A.
    half = _validate(_case(source, name, [f"body.0.shape.amplitude={A / 2!r}"] + relax), out / "paper_gaussian_half",
                     reuse, T=MICHELE_T, threads=threads, progress=progress,
                     label=f"A = {A / 2:g} m, l0 = {case.l0:g} m", second_order=True)
    m["half_amplitude"] = {"A": A / 2, "profiles": half["profiles"], "measured_at": half["measured_at"],
                           "max_diff_second_order": half["max_diff_second_order"],
                           "max_diff_nonlinear": half["max_diff_nonlinear"]}
    return m, paper_gaussian_table(m, paper.l0)


def amplitude_exponent(full, half):
    """p in |diff| ~ A^p from the differences at A and A/2 (nan if either is 0)."""
    if full == 0 or half == 0:
        return math.nan
    return math.log2(abs(full) / abs(half))


def paper_gaussian_table(m, paper_l0):
    """Study 2's tables: against linear theory, then against second-order
    theory in the form of the paper's Table 2 and against fully nonlinear
    potential flow, with the target (in h) at the paper's resolution
    `paper_l0` and whether this run meets it; then how the differences and
    the theory's own error scale with A (the run at half the amplitude)."""
    worst, exact = m["max_diff_second_order"], m["max_diff_nonlinear"]

    def verdict(x):
        if m["l0"] != paper_l0:
            return f"the target is for l0 = {paper_l0:g} m, not this resolution"
        return "met" if x <= MICHELE_TARGET else "**not met**"

    theory = max((abs(r[f"{w}_second_order"] - r[f"{w}_nonlinear"]), r["T"], w)
                 for r in m["profiles"] for w in ("crest", "trough"))
    text = (profile_table(m["profiles"])
            + "\nAgainst second-order theory (`mpe.reference.second_order_moving_bed`), "
              "the form of the paper's Table 2 (Δ = MPE − theory):\n\n"
            + second_order_table(m["profiles"])
            + f"\nTarget: |Δ crest| and |Δ trough| ≤ {MICHELE_TARGET:g} h against second order at the "
              f"paper's resolution (l0 = {paper_l0:g} m), where the paper's MPE reaches 0.002-0.006 h. "
              f"Here (l0 = {m['l0']:g} m) the largest is {worst:.4f} h: {verdict(worst)}.\n"
            + "\nAgainst fully nonlinear potential flow (`mpe.potential_flow`, a boundary-element "
              "solution in the case's tank, what the second-order theory approximates):\n\n"
            + nonlinear_table(m["profiles"])
            + f"\nThe largest |Δ| is {exact:.4f} h: {verdict(exact)} against the same bound. "
              f"Second-order theory itself differs from this solution by up to {theory[0]:.4f} h "
              f"(the {theory[2]} at T = {theory[1]:.2f}).\n")
    half = m.get("half_amplitude")
    if half:
        rows = []
        for r, q in zip(m["profiles"], half["profiles"]):
            row = [f"{r['T']:.2f}"]
            for w in ("crest", "trough"):
                d, d2 = r[f"{w}_diff_nonlinear"], q[f"{w}_diff_nonlinear"]
                e, e2 = (x[f"{w}_second_order"] - x[f"{w}_nonlinear"] for x in (r, q))
                row += [f"{d:+.4f}", f"{d2:+.4f}", f"{amplitude_exponent(d, d2):.1f}",
                        f"{e:+.4f}", f"{e2:+.4f}", f"{amplitude_exponent(e, e2):.1f}"]
            rows.append(row)
        text += ("\nThe same at half the amplitude (A = " + f"{half['A']:g}" + " m), Δ ~ A^p: MPE's "
                 "difference from the nonlinear solution, and the second-order theory's (its series' "
                 "remainder, which should scale as A³):\n\n"
                 + markdown_table(["T", "Δ crest, MPE, at A", "at A/2", "p", "Δ crest, 2nd order, at A",
                                   "at A/2", "p", "Δ trough, MPE, at A", "at A/2", "p",
                                   "Δ trough, 2nd order, at A", "at A/2", "p"], rows))
    return text


def study_lee(source, out, level, threads=None, progress=None, reuse=False):
    results, rows = {}, []
    for fr in LEE_FR if level == "full" else ["101"]:
        case = _case(source, f"lee_fr{fr}", LEE_CUT[level])
        m = _validate(case, out / f"lee_fr{fr}", reuse, threads=threads, progress=progress,
                     label=f"Lee et al., Fr = {int(fr) / 100:.2f}, l0 = {case.l0:g} m")
        results[fr] = m
        c = m["leading_crest"]
        hc = c["height_change"]
        rows.append([f"{c['Fr']:.2f}", f"{c['a_over_h']:.3f}",
                     f"{100 * hc['change']:+.1f} % ({hc['t0']:.1f}-{hc['t1']:.1f} s)", f"{c['speed']:.4f}",
                     f"{c['kdv_speed']:.4f}", f"{100 * c['speed_error']:+.2f} %",
                     f"{c['laitone_speed']:.4f}", f"{100 * c['speed_error_laitone']:+.2f} %", f"{c['body_speed']:.4f}"]
                    + [f"{g['gauge']}: {g['crest_mpe']:.3f} / {g['trough_mpe']:.3f}" for g in m["gauges"]])
    table = markdown_table(["Fr", "leading crest a/h", "height change", "crest speed (m/s)", "KdV speed (m/s)",
                            "speed error", "Laitone speed (m/s)", "error against Laitone",
                            "bump speed (m/s)", "gauges: crest / trough (η/h)"], rows)
    table += ("\nTargets (Fr = 1.01, paper resolution): the foremost crest loses at most 2 % of its "
              "height between 4.6 and 5.8 s, and its speed is within 1 % of Laitone's for its height.\n")
    return results, table


# Study 4: the shipped stroke (X0 = 0.5 h, strongly nonlinear) and a small
# one (X0 = 0.05 h) where linear theory applies to the radiated wave.
OSCILLATING = [("oscillating", "X0 = 0.5 h", []),
               ("oscillating_small", "X0 = 0.05 h", ["body.0.motion.amplitude=0.005"])]


def study_oscillating(source, out, level, threads=None, progress=None, reuse=False):
    over = [] if level == "full" else ["scene.l0=0.01", "time.end=5.0"]
    results, rows, tables = {}, [], ""
    for name, stroke, extra in OSCILLATING if level == "full" else OSCILLATING[:1]:
        case = _case(source, "oscillating_long", over + extra)
        m = _validate(case, out / name, reuse, T=[], threads=threads, progress=progress,
                      label=f"oscillating MSD, {stroke}, l0 = {case.l0:g} m")
        results[name] = m
        o = m["oscillation"]
        rows.append([stroke, f"{o['wavelength_mpe']:.4f}", f"{o['wavelength_dispersion']:.4f}",
                     f"{100 * o['wavelength_error']:+.2f} %", f"{100 * o['wavelength_error_vs_linear_fit']:+.2f} %",
                     f"{2 * math.pi / o['k_linear_fit']:.4f}"])
        spectra = [[g, *[f"{sp['peaks'][n]['frequency']:.3f} Hz: {sp['peaks'][n]['amplitude'] / case.depth:.2e}"
                         if n in sp["peaks"] else "-" for n in (1, 2, 3)]]
                   for g, sp in o["spectra"].items()]
        tables += (f"\nGauge spectra, {stroke}:\n\n"
                   + markdown_table(["gauge", "peak near f (amplitude/h)", "near 2f", "near 3f"], spectra))
    table = markdown_table(["stroke", "wavelength MPE (m)", "dispersion relation (m)", "error",
                            "against the same fit to linear theory", "the fit to linear theory (m)"], rows)
    table += ("\nTarget: the small stroke's wavelength within 1 % of the dispersion relation. The "
              "sinusoid fit over 1.25 wavelengths of a train still forming has an error of its own, "
              "which the same fit to linear theory measures.\n" + tables)
    return results, table


def study_sensitivity(source, out, level, threads=None, progress=None, reuse=False):
    n = 30 if level == "full" else 20
    extra = [] if level == "full" else SMALL_COARSE
    T = MICHELE_T if level == "full" else SMALL_COARSE_T
    variants = SENSITIVITY if level == "full" else SENSITIVITY[:2]
    results, rows = {}, []
    for i, (label, over) in enumerate(variants):
        case = _case(source, "gaussian_small", [f"scene.l0={0.2 / n!r}"] + extra + over)
        try:
            m = _validate(case, out / f"sensitivity_{i}", reuse, T=T, threads=threads, progress=progress,
                          label=f"{label} (h/{n})")
        except _core.CaseError as e:  # a variant the scene cannot hold is a finding too
            results[label] = {"refused": str(e)}
            rows.append([label, "refused: " + str(e).split(": ", 1)[-1]] + [""] * (len(T) + 1))
            continue
        results[label] = m
        rows.append([label, f"{m['max_error_over_A']:.3f}",
                     *[f"{r['crest_diff']:+.4f} / {r['trough_diff']:+.4f}" for r in m["profiles"]],
                     f"{m['run']['wall_seconds']:.0f}"])
    table = markdown_table(["variant", "max err / A"] + [f"Δ crest / Δ trough (h), T = {t}" for t in T]
                           + ["wall s"], rows)
    return results, table


# Study 6: each stabiliser and strength on the three measures at once. The
# wave measure is the highest crest within 0.5 m ahead of the bump at 1.0 and
# 1.4 s of the Lee Fr = 1.01 start (paper resolution, a 2 m flume): the wave
# still forming over the bump's front, cheap to run for every stabiliser; the
# soliton's decay over its whole run is study 3's.
FV = 'type="filtered_viscosity",coefficient='
# A variant that sets its own stabiliser list leaves out the default's wall
# stop (a fluid particle within l0/2 of a solid one), which at rest meets no
# pair and moved the coarse Lee case's gauges by 2.6e-9 m.
STABILISERS = [
    ("filtered viscosity 0.05 + artificial viscosity 0.02 on fluid pairs + wall stop (default)", []),
    # the minimum pressure at the paper's full weight (the default until it was halved)
    ("as default, minimum-pressure weight 1", ["physics.min_pressure_weight=1"]),
    ("filtered viscosity 0.05 alone", [_stab(FV + "0.05")]),
    ("filtered viscosity 0.02 alone", [_stab(FV + "0.02")]),
    ("filtered viscosity 0.1 alone", [_stab(FV + "0.1")]),
    ("plain viscosity 0.01, fluid pairs", [_stab('type="filtered_viscosity",form="plain",coefficient=0.01')]),
    ("artificial viscosity 0.1, minimum-pressure weight 1 (the former default)",
     [_stab(AV + "0.1"), "physics.min_pressure_weight=1"]),
    ("artificial viscosity 0.05", [_stab(AV + "0.05")]),
    ("artificial viscosity 0.02", [_stab(AV + "0.02")]),
    ("artificial viscosity 0.1, linear part removed", [_stab(AV + '0.1,reconstruction="linear"')]),
    ("bulk viscosity 0.05 + artificial viscosity 0.02",
     [_stab('type="bulk_viscosity",coefficient=0.05', AV + "0.02")]),
    ("particle shifting 0.01 + artificial viscosity 0.02", [_stab('type="shifting"', AV + "0.02")]),
    ("density diffusion 0.1 + artificial viscosity 0.02", [_stab('type="density_diffusion"', AV + "0.02")]),
    # the default pair until the soliton's decay was traced to the walls at
    # rest in the artificial viscosity's sum (a bed friction)
    ("as default, artificial viscosity with the walls at rest",
     [_stab(FV + "0.05", AV + '0.02,walls="fixed"')]),
    # the kernel that reads a crest's shape right (the Lee soliton within
    # 0.2 % of Laitone), with the repulsion it needs on the Lee case
    ("as default, Wendland C2 kernel + pair repulsion 0.5",
     ['kernel.type="wendland"', _stab(FV + "0.05", AV + '0.02,walls="slip"', 'type="pair_repulsion",threshold=0.5')]),
    # twice the sound speed: both viscosities scale with c (nu_a = 0.05 c r_e,
    # alpha c r_e), so k_c = 10 alone doubles them; halved, they are the default's
    ("as default at k_c = 10 (both viscosities doubled with c)", ["physics.sound_speed_factor=10"]),
    ("as default at k_c = 10, both viscosities held (filtered 0.025, artificial 0.01)",
     ["physics.sound_speed_factor=10",
      _stab(FV + "0.025", AV + '0.01,walls="slip"',
            'type="pair_repulsion",threshold=0.5,partners="solid",response="inelastic"')]),
]
STABILISER_TARGETS = {"vrms": 0.002, "vmax": 0.01, "eta": 0.05, "small": 0.05}


def still_water(case, *, every=0.05, threads=None):
    """Still water held for the case's duration: the worst fluid vrms and
    vmax (/ sqrt(g h)) and gauge |eta| (/ l0, from h) sampled every `every` s;
    None where the run failed."""
    if threads:
        _core.set_threads(int(threads))
    sim = _core.Simulation(case)
    sgh, water = math.sqrt(case.g * case.depth), None
    worst = {"vrms": 0.0, "vmax": 0.0, "eta": 0.0}
    xs = [x for _, x in case.gauges]
    try:
        while True:
            water = sim.kind == 0 if water is None else water
            v = np.linalg.norm(sim.velocities[water], axis=1)
            eta = np.asarray(sim.surface_levels(xs)) - case.depth
            worst["vrms"] = max(worst["vrms"], float(np.sqrt(np.mean(v * v))) / sgh)
            worst["vmax"] = max(worst["vmax"], float(v.max()) / sgh)
            worst["eta"] = max(worst["eta"], float(np.max(np.abs(eta))) / case.l0)
            if sim.time >= case.t_end - 1e-12:
                return worst
            sim.advance(min(every, case.t_end - sim.time))
    except _core.RunError as e:
        return {"failed": str(e)}


def soliton_crest(case, times, *, threads=None):
    """Height (/ h) and distance ahead of the bump (m) of the highest crest
    within 0.5 m ahead of a case's single translating body at each time."""
    if threads:
        _core.set_threads(int(threads))
    sim = _core.Simulation(case)
    b = case.bodies[0]
    motion = _core.make_motion(b["motion"], b["motion_params"], case.base_dir)
    out = []
    try:
        for t in times:
            sim.advance(t - sim.time)
            front = b["x_center"] + motion.displacement(sim.time)
            xs = np.arange(front, front + 0.5, case.l0)
            eta = (np.asarray(sim.surface_levels(xs)) - case.depth) / case.depth
            k = int(np.nanargmax(eta))
            out.append({"t": sim.time, "crest": float(eta[k]), "ahead": float(xs[k] - front)})
    except _core.RunError as e:
        return {"failed": str(e)}
    return out


def _with_overrides(overrides, fn, *args):
    """fn(*args) in a Dask worker, with this process's OVERRIDES (--set)."""
    global OVERRIDES
    OVERRIDES = list(overrides)
    return fn(*args)


def _in_parallel(calls, workers, threads, progress):
    """{name: fn(*args, ...)} for calls = {name: (fn, args)}, each fn
    taking threads and progress after args: in this process one after the
    other, or (workers > 1 and more than one call) as Dask tasks on a
    LocalCluster of that many processes, each with `threads` OpenMP threads
    (default 1) and no progress line. The records fn writes are the results:
    a sitting that stops keeps the calls already done."""
    if workers > 1 and len(calls) > 1:
        from dask.distributed import Client, LocalCluster
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            futures = {name: client.submit(_with_overrides, OVERRIDES, fn, *args, threads or 1, None,
                                           key=f"{fn.__name__}-{name}", pure=False)
                       for name, (fn, args) in calls.items()}
            return {name: fut.result() for name, fut in futures.items()}
    return {name: fn(*args, threads, progress) for name, (fn, args) in calls.items()}


# Study 6's records are rerun when their version is not this one: raise it when
# a change moves the figures (2: rigid bodies' layers reach down to l0/2).
STABILISER_RECORD_VERSION = 2


def _stabiliser_settings(level):
    full = level == "full"
    return {
        "full": full,
        "still_over": [] if full else ["time.end=0.5"],
        "still_relax": [] if full else STILL_COARSE,
        "n": 30 if full else 20,
        "small_extra": [] if full else SMALL_COARSE,
        "T": MICHELE_T if full else SMALL_COARSE_T,
        # the flume cut short, its gauges moved into it (soliton_crest reads the surface itself)
        "lee_over": (["scene.tank.length=2.0", "body.0.x_center=0.4", "time.end=1.4", "gauge.0.x=1.5",
                      "gauge.1.x=1.8"] if full else
                     ["scene.l0=0.004", "scene.tank.length=1.5", "body.0.x_center=0.4", "time.end=1.0",
                      "gauge.0.x=1.1", "gauge.1.x=1.3"]),
        "lee_times": [1.0, 1.4] if full else [0.6, 1.0],
    }


def stabiliser_record(source, out, level, i, label, over, path, reuse=False, threads=None, progress=None):
    """Run study 6's variant i (its still water, rest over a body, study 1 and
    the forming soliton) and write its record to `path`; returns the record.
    A top-level function so that a Dask worker can run it."""
    source, out, k = Path(source), Path(out), _stabiliser_settings(level)
    n = k["n"]
    r = {"still": still_water(_case(source, "still_water", k["still_over"] + k["still_relax"] + over),
                              threads=threads),
         "rest_body": still_water(_case(source, "rest_semi_ellipse", k["still_over"] + over), threads=threads)}
    try:
        m = _validate(_case(source, "gaussian_small", [f"scene.l0={0.2 / n!r}"] + k["small_extra"] + over),
                      out / f"stabiliser_{i}_small", reuse, T=k["T"], threads=threads, progress=progress,
                      label=f"{label} (h/{n})")
        r["small"] = m["max_error_over_A"]
    except _core.RunError as e:
        r["small"] = None
        r["small_failed"] = str(e)
    r["soliton"] = soliton_crest(_case(source, "lee_fr101", k["lee_over"] + over), k["lee_times"],
                                 threads=threads)
    r.update(label=label, overrides=over, version=STABILISER_RECORD_VERSION, measured_at=_provenance(source))
    Path(path).write_text(json.dumps(r, indent=1))
    return r


def study_stabilisers(source, out, level, threads=None, progress=None, reuse=False, records=None, workers=1):
    """Study 6. Each variant's figures are a record, records/stabiliser_<i>.json
    (records defaults to out), written as soon as the variant has run, with its
    overrides, the record version and the commit it ran at: the study takes
    hours, and with `reuse` a record whose overrides and version match is not
    run again, so the study can be finished over several sittings (the docs
    keep the records). workers > 1 runs the missing variants as Dask tasks
    (_in_parallel)."""
    from .sweep import check_workers
    check_workers(workers)
    records = Path(records or out)
    records.mkdir(parents=True, exist_ok=True)
    k = _stabiliser_settings(level)
    n, lee_times = k["n"], k["lee_times"]
    variants = STABILISERS if k["full"] else [STABILISERS[0], STABILISERS[6]]  # the default, the former default
    saved = {}
    for i, (label, over) in enumerate(variants):
        path = records / f"stabiliser_{i}.json"
        rec = json.loads(path.read_text()) if reuse and path.exists() else {}
        if rec.get("overrides") == over and rec.get("version") == STABILISER_RECORD_VERSION:
            saved[i] = rec
    missing = [(i, label, over) for i, (label, over) in enumerate(variants) if i not in saved]
    saved.update(_in_parallel({i: (stabiliser_record, (str(source), str(out), level, i, label, over,
                                                       str(records / f"stabiliser_{i}.json"), reuse))
                               for i, label, over in missing}, workers, threads, progress))
    results, rows = {}, []
    for i, (label, over) in enumerate(variants):
        r = saved[i]
        results[label] = r
        st, sol, rb = r["still"], r["soliton"], r["rest_body"]
        rows.append([label,
                     *(["failed"] * 3 if "failed" in st else
                       [f"{st['vrms']:.4f}", f"{st['vmax']:.4f}", f"{st['eta']:.3f}"]),
                     *(["failed"] * 2 if "failed" in rb else [f"{rb['vmax']:.4f}", f"{rb['eta']:.3f}"]),
                     "failed" if r["small"] is None else f"{r['small']:.3f}",
                     *(["failed"] * len(lee_times) if isinstance(sol, dict) else
                       [f"{c['crest']:.3f} ({c['ahead'] * 100:.1f} cm)" for c in sol])])
    t = STABILISER_TARGETS
    table = markdown_table(
        ["stabiliser", "still water: vrms / √(gh)", "vmax / √(gh)", "max abs(η) / l0",
         "at rest over a body: vmax / √(gh)", "max abs(η) / l0", f"study 1 max err / A (h/{n})"]
        + [f"Lee Fr 1.01: crest / h at {tt} s (ahead of the bump)" for tt in lee_times], rows)
    table += (f"\nTargets: still water vrms ≤ {t['vrms']}, vmax ≤ {t['vmax']}, |η| ≤ {t['eta']} l0 "
              f"(the 0.5 m × 0.04 m tank, 2 s), the same over a body (`cases/rest_semi_ellipse.toml`: the "
              f"rest tests' semi-ellipse held still at h = 0.03 m, 2 s); study 1 ≤ {t['small']} A at h/40 (here h/{n}). The Lee "
              "columns are the highest crest a few cm ahead of the bump, the wave still forming: what a "
              "stabiliser takes from the soliton over its run is study 3's height change (4.6-5.8 s).\n")
    _plot_stabilisers(results, lee_times, out / "stabilisers.png")
    return results, table


def _plot_stabilisers(results, lee_times, path):
    """Four panels, one bar per stabiliser: still-water vmax, |η| at rest
    over a body, study 1's error, the soliton's height at the last time."""
    from .plot import _figure

    labels = list(results)
    fig = _figure(1400, 120 + 28 * len(labels))
    axes = fig.subplots(1, 4, sharey=True)
    y = np.arange(len(labels))
    nan = float("nan")
    panels = [
        ([r["still"].get("vmax", nan) for r in results.values()], "still water vmax / √(gh)",
         STABILISER_TARGETS["vmax"], True),
        ([r["rest_body"].get("eta", nan) for r in results.values()], "at rest over a body: max |η| / l0",
         STABILISER_TARGETS["eta"], True),
        ([r["small"] if r["small"] is not None else nan for r in results.values()], "study 1 max err / A",
         STABILISER_TARGETS["small"], False),
        ([r["soliton"][-1]["crest"] if isinstance(r["soliton"], list) else nan for r in results.values()],
         f"Lee soliton crest / h at {lee_times[-1]} s (taller: less damped)", None, False),
    ]
    for ax, (vals, title, target, log) in zip(axes, panels):
        ax.barh(y, vals, color=["tab:green"] + ["0.6"] * (len(vals) - 1))
        if target:
            ax.axvline(target, color="tab:red", lw=0.8)
        if log:
            ax.set_xscale("log")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, axis="x")
    axes[0].set_yticks(y)
    axes[0].set_yticklabels(labels, fontsize=8)
    axes[0].invert_yaxis()
    fig.savefig(path)


# Study 7: every shipped case run to its end as shipped (no output written);
# the coarse level runs the coarse variants only.
def run_to_end(case, *, threads=None, chunk=0.1):
    """Step `case` to its end time: stable or the error that stopped it, the
    time reached, steps, particles, wall seconds and the fluid's vmax / sqrt(gh)."""
    if threads:
        _core.set_threads(int(threads))
    start = time.perf_counter()
    sim = _core.Simulation(case)
    r = {"t_end": case.t_end, "particles": sim.counts["total"], "stable": True}
    try:
        while sim.time < case.t_end - 1e-12:
            sim.advance(min(chunk, case.t_end - sim.time))
    except _core.RunError as e:
        r.update(stable=False, error=str(e))
    v = np.linalg.norm(sim.velocities[sim.kind == 0], axis=1)
    r.update(t_reached=sim.time, steps=sim.steps, wall_seconds=time.perf_counter() - start,
             vmax=float(v.max()) / math.sqrt(case.g * case.depth))
    return r


# Study 7's records are rerun when their version is not this one.
CASE_RECORD_VERSION = 1


def case_record(source, path, record, threads=None, progress=None):
    """Run the shipped case at `path` to its end (run_to_end) and write its
    record, with the case file's hash, the overrides, the record version and
    the commit it ran at, to `record`; returns the record. A top-level
    function so that a Dask worker can run it."""
    path = Path(path)
    r = run_to_end(_core.load_case(str(path), list(OVERRIDES)), threads=threads)
    r.update(case_sha256=hashlib.sha256(path.read_bytes()).hexdigest(), overrides=list(OVERRIDES),
             version=CASE_RECORD_VERSION, measured_at=_provenance(source))
    Path(record).parent.mkdir(parents=True, exist_ok=True)
    Path(record).write_text(json.dumps(r, indent=1))
    return r


def estimated_particle_steps(case):
    """A case's cost, roughly: its water's particles times the steps of its
    run and relaxation (auto: 20 sqrt(h / g)) at c = k_c sqrt(g h), or its own dt."""
    particles = sum((x1 - x0) * (y1 - y0) for x0, x1, y0, y1 in case.fluid) / case.l0 ** 2
    c = case.sound_speed_factor * math.sqrt(case.g * case.depth)
    dt = case.dt or case.courant * case.l0 / c
    settle_dt = case.settle_courant * case.l0 / c if case.settle_courant > 0 else dt
    settle = case.settle_time if case.settle_time >= 0 else 20 * math.sqrt(case.depth / case.g)
    return particles * (case.t_end / dt + settle / settle_dt)


def study_cases(source, out, level, threads=None, progress=None, reuse=False, records=None, workers=1):
    """Study 7: every shipped case to its end. A record per case,
    records/<case>.json (records defaults to out/cases), written as each
    case ends; with `reuse` a record of the same case file, overrides and
    record version is not run again, so the study (hours at full level)
    can be finished over several sittings. workers > 1 runs the missing
    cases as Dask tasks (_in_parallel)."""
    from .sweep import check_workers
    check_workers(workers)
    records = Path(records or Path(out) / "cases")
    files = sorted((Path(source) / "cases").glob("*.toml"))
    if level != "full":
        files = [f for f in files if f.stem.endswith("_coarse")]
    saved = {}
    for f in files:
        rec = records / f"{f.stem}.json"
        r = json.loads(rec.read_text()) if reuse and rec.exists() else {}
        if (r.get("case_sha256") == hashlib.sha256(f.read_bytes()).hexdigest()
                and r.get("overrides") == OVERRIDES and r.get("version") == CASE_RECORD_VERSION):
            saved[f.stem] = r
    # Cheapest first, so that a sitting cut short records as many cases as it can.
    missing = sorted((f for f in files if f.stem not in saved),
                     key=lambda f: estimated_particle_steps(_core.load_case(str(f), list(OVERRIDES))))
    saved.update(_in_parallel({f.stem: (case_record, (str(source), str(f), str(records / f"{f.stem}.json")))
                               for f in missing}, workers, threads, progress))
    results, rows = {}, []
    for f in files:
        r = results[f.stem] = saved[f.stem]
        rows.append([f.name, "yes" if r["stable"] else "**no**: " + r["error"], f"{r['t_reached']:.3f} / {r['t_end']:g}",
                     f"{r['particles']:,}", f"{r['steps']:,}", f"{r['vmax']:.3f}", f"{r['wall_seconds']:.0f}"])
    table = markdown_table(["case", "stable to its end", "t reached / end (s)", "particles", "steps",
                            "fluid vmax / √(gh) at the end", "wall s"], rows)
    return results, table


# Study 8: long waves in a flat tank, no bed motion: the seiche's period
# against linear theory (how fast MPE's long waves run, and what sets it) and
# a solitary wave's speed against Laitone's and the exact one.
LONG_WAVE_H = 0.04
LONG_WAVE_VARIANTS = [  # at h/20: one change each
    ("square lattice", ['scene.lattice="square"']),
    ("Wendland C2 kernel", ['kernel.type="wendland"']),
    ("k_c = 10", ["physics.sound_speed_factor=10"]),
]


def study_long_waves(source, out, level, threads=None, progress=None, reuse=False):
    from . import waves
    h = LONG_WAVE_H
    saved = out / "long_waves" / "runs.json"
    runs = json.loads(saved.read_text()) if reuse and saved.exists() else {}
    jobs = [("seiche", f"h/{n}", n, []) for n in ((10, 20, 40) if level == "full" else (10,))]
    if level == "full":
        jobs += [("seiche", f"h/20, {label}", 20, over) for label, over in LONG_WAVE_VARIANTS]
        jobs += [("solitary", "h/20", 20, []), ("solitary", "h/20, Wendland C2 kernel", 20, ['kernel.type="wendland"'])]
    for kind, label, n, over in jobs:
        key = f"{kind}: {label}"
        if key in runs:
            continue
        if kind == "seiche":
            runs[key] = waves.seiche_period(h, h / n, overrides=over + OVERRIDES, threads=threads)
        else:
            runs[key] = waves.solitary_wave_run(h, h / n, 0.5 * h, overrides=over + OVERRIDES, threads=threads)
        saved.parent.mkdir(parents=True, exist_ok=True)
        saved.write_text(json.dumps(runs, indent=1))
    seiche_rows = [[key.split(": ", 1)[1], f"{r['kh']:.3f}", f"{100 * r['error']:+.2f} %",
                    f"{100 * r['error_compressible']:+.2f} %", f"{r['amplitude_end']:.3f}", f"{r['particles']:,}"]
                   for key, r in runs.items() if key.startswith("seiche")]
    table = markdown_table(["seiche (h = 0.04 m, amplitude 0.1 h)", "k h", "ω against linear theory",
                            "against linear theory with the weak compressibility", "amplitude after 1.5 periods / h",
                            "particles"], seiche_rows)
    solitary_rows = [[key.split(": ", 1)[1], f"{r['a']:.3f}", f"{r['froude']:.4f}",
                      f"{100 * r['speed_error_laitone']:+.2f} %", f"{100 * r['speed_error_third_order']:+.2f} %",
                      f"{100 * r['speed_error_exact']:+.2f} %", f"{100 * r['height_change']:+.1f} %"]
                     for key, r in runs.items() if key.startswith("solitary")]
    if solitary_rows:
        table += "\n" + markdown_table(["solitary wave (a = 0.5 h at the start), 1-2 s", "a/h", "c / √(gh)",
                                        "against Laitone", "against third order", "against exact",
                                        "height change"], solitary_rows)
    table += ("\nThe seiche: `mpe.waves.seiche_period` (python -m mpe studies --only long_waves); the "
              "solitary wave: `mpe.waves.solitary_wave_run`, 100 h long, the crest 20 h from the left "
              "wall; exact: `mpe.reference.exact_solitary_froude`.\n")
    return runs, table


STUDIES = {
    "small_gaussian": ("1. Small-amplitude Gaussian against linear theory, convergence", study_small_gaussian),
    "paper_gaussian": ("2. The paper's Gaussian (A = 0.045 m)", study_paper_gaussian),
    "lee": ("3. Lee et al.'s sliding semi-ellipse: upstream solitons against KdV", study_lee),
    "oscillating": ("4. Oscillating MSD: spectrum and radiated wavelength", study_oscillating),
    "sensitivity": ("5. Sensitivity to the reconstructed choices (on study 1)", study_sensitivity),
    "stabilisers": ("6. The stabilisers: still water, study 1 and the soliton side by side", study_stabilisers),
    "cases": ("7. Every shipped case run to its end", study_cases),
    "long_waves": ("8. Long waves in a flat tank: a seiche's period and a solitary wave's speed", study_long_waves),
}


def run_studies(source, out, *, only=None, level="full", threads=None, progress=None, reuse=False,
                records=None, workers=1):
    """Run the studies into `out` (a directory per run); returns
    {name: (results, markdown table)} and writes out/<study>.json and .md.
    `records`: where studies 6 and 7 keep their per-variant and per-case
    records (records/<study>_<level>/; default: in out); `workers`: Dask
    processes running their variants or cases side by side."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    for name, (title, fn) in STUDIES.items():
        if only and name not in only:
            continue
        kw = ({"records": records and Path(records) / f"{name}_{level}", "workers": workers}
              if name in ("stabilisers", "cases") else {})
        results, table = fn(Path(source), out, level, threads=threads, progress=progress, reuse=reuse, **kw)
        done[name] = (results, table)
        (out / f"{name}.md").write_text(f"## {title}\n\n{table}")
        (out / f"{name}.json").write_text(json.dumps(results, indent=1, default=float))
    return done


def copy_figures(run_dir: Path, docs: Path, prefix: str):
    """The PNGs of a run directory into docs/validation/, prefixed."""
    (docs / "validation").mkdir(parents=True, exist_ok=True)
    names = []
    run_dir = Path(run_dir)
    for png in [run_dir] if run_dir.suffix == ".png" else sorted(run_dir.glob("*.png")):
        target = docs / "validation" / f"{prefix}_{png.name}"
        shutil.copyfile(png, target)
        names.append(target.name)
    return names


def _provenance(source) -> str:
    """The commit a study was run at ("+ uncommitted changes" when tracked
    files outside docs/ differ from it: the studies write their records and
    tables there) and the date, for its section's stamp."""
    def git(*a):
        try:
            return subprocess.run(["git", "-C", str(source), *a], capture_output=True, text=True,
                                  timeout=30).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    commit = git("rev-parse", "--short", "HEAD") or "unknown commit"
    if git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)docs"):
        commit += " + uncommitted changes"
    return f"{commit}, {datetime.date.today().isoformat()}"


def write_docs(out: Path, docs: Path, source: Path = Path("."), studies=None):
    """docs/validation.md: docs/validation_findings.md (hand-written) first,
    then a section per study in study order. The studies run into `out`
    (their <study>.json and .md) are rendered now, their tables and figures
    (PNG copies) kept under docs/validation/ as <study>.md with the commit
    and date they were run at; a study not in `out` keeps the section an
    earlier run left there. So `--only` regenerates its studies' sections
    and leaves the others as they were. `studies`: render only these (the
    ones just run), not every study an earlier run left in `out`."""
    out, docs = Path(out), Path(docs)
    done = {name: (json.loads((out / f"{name}.json").read_text()),
                   (out / f"{name}.md").read_text().split("\n", 2)[2])
            for name in STUDIES if (out / f"{name}.json").exists() and (studies is None or name in studies)}
    (docs / "validation").mkdir(parents=True, exist_ok=True)
    run_dirs = {
        # the convergence plot, then the finest two resolutions' profiles
        "small_gaussian": lambda r: [("small", out / "small_convergence.png")]
                                    + [(f"small_{k.replace('/', '')}", out / f"small_{k.replace('/', '')}"
                                        / "profiles.png") for k in list(r["runs"])[-2:]],
        "paper_gaussian": lambda r: [("paper_gaussian", out / "paper_gaussian")],
        "lee": lambda r: [(f"lee_fr{fr}", out / f"lee_fr{fr}") for fr in r],
        "oscillating": lambda r: [(name, out / name) for name in r],
        "sensitivity": lambda r: [],
        "stabilisers": lambda r: [("stabilisers", out / "stabilisers.png")],
        "cases": lambda r: [],
        "long_waves": lambda r: [],
    }
    stamp = _provenance(source)
    for name, (results, table) in done.items():
        earlier = sorted(_measured_at(results) - {stamp})
        note = f"; simulations reused from {' and '.join(earlier)}" if earlier else ""
        lines = [f"## {STUDIES[name][0]}", "", f"*Run at {stamp}{note}.*", "", table.strip(), ""]
        if name in ("paper_gaussian",):
            lines += ["Gauges:", "", _gauge_table(results), ""]
        if name == "lee":
            for fr, m in results.items():
                lines += [f"Gauges at Fr = {m['Fr']:.2f}:", "", _gauge_table(m), ""]
        for prefix, run_dir in run_dirs[name](results):
            for png in copy_figures(run_dir, docs, prefix):
                lines.append(f"![{prefix} {png}](validation/{png})")
            lines.append("")
        (docs / "validation" / f"{name}.md").write_text("\n".join(lines))
    lines = ["# Validation", "",
             "Generated by `python -m mpe studies --docs docs` (the full studies, about 3 hours on "
             "2 cores; `--only NAME ...` regenerates those studies' sections and keeps the others, "
             "each stamped with the commit it was run at); do not edit by hand: the discussion lives "
             "in `docs/validation_findings.md`, "
             "included below. Errors are relative to the still-water depth h (crests and troughs, "
             "the form of the paper's Tables 1 and 2) or to the bed amplitude A (whole profiles, "
             "max over the region the waves can have reached, 2 h clear of the walls). Linear "
             "theory is `mpe.reference.linear_moving_bed` for the same bed shape and motion; study 2 "
             "also compares with second-order theory, `mpe.reference.second_order_moving_bed`, and "
             "studies 1 and 2 with fully nonlinear potential flow, `mpe.potential_flow` (a "
             "boundary-element solution in the case's tank, walls included).", ""]
    findings = docs / "validation_findings.md"
    if findings.exists():
        lines += [findings.read_text().strip(), ""]
    for name in STUDIES:
        section = docs / "validation" / f"{name}.md"
        if section.exists():
            lines += [section.read_text().strip(), ""]
    (docs / "validation.md").write_text("\n".join(lines))
    return docs / "validation.md"


def _gauge_table(m):
    return markdown_table(
        ["gauge", "X = (x - x_c)/h", "crest MPE", "crest linear", "trough MPE", "trough linear",
         "max err / A"],
        [[g["gauge"], f"{g['X']:.1f}", f"{g['crest_mpe']:.4f}", f"{g['crest_linear']:.4f}",
          f"{g['trough_mpe']:.4f}", f"{g['trough_linear']:.4f}", f"{g['max_error_over_A']:.3f}"]
         for g in m["gauges"]]).strip()
