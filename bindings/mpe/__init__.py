"""mpe: moving-seabed waves with the Moving Particle Explicit method.

Build a case from a TOML file (load_case) or in code (Case); run it to its end
with run() (VTK series, gauges.csv, run.json), or step it with Simulation and
read the particle arrays as numpy views. mpe.io reads a run directory back,
mpe.plot draws its gauges and snapshots, mpe.reference holds the theory.
"""
from ._core import (  # noqa: F401
    Case,
    CaseError,
    RunError,
    SeabedMotion,
    Simulation,
    WaveGauge,
    load_case,
    parse_case,
    plan_economy,
    registries,
)
from ._core import _run
from .io import GaugeSeries, open_run
from .progress import ProgressBar

__all__ = [
    "Case", "CaseError", "RunError", "SeabedMotion", "Simulation", "WaveGauge",
    "GaugeSeries", "load_case", "open_run", "parse_case", "plan_economy", "registries", "run",
]


def run(case, out, threads=0, progress=None, resume=False):
    """Run `case` to its end time, writing the VTK series, gauges.csv,
    run.json and checkpoint.bin into the directory `out`; returns the run
    summary (dict).

    resume: continue the run in `out` from its checkpoint.bin (written at
    the end, when stopped, and at case.checkpoint_interval s of flow and
    case.checkpoint_wall_interval s of wall time): the same case, perhaps
    with a later t_end, gives the numbers of a run that never stopped, bit
    for bit at the same thread count; its frames and gauge rows up to the
    checkpoint are kept.

    progress: None shows a bar on a terminal or in Jupyter (nothing when
    output is redirected); True always shows it, False never; a callable gets
    a dict (relaxing, time, t_end, step, particle_steps_per_second,
    eta_seconds) about once a second; while the scene relaxes before t = 0,
    relaxing is True and time / t_end are the relaxation's. Ctrl-C stops the
    run after the current step, keeps what was written (run.json says
    "stopped") and raises KeyboardInterrupt; during the relaxation, before
    anything is written, it raises KeyboardInterrupt at once.
    """
    bar = None
    if callable(progress):
        callback = progress
    elif progress or (progress is None and ProgressBar.wanted()):
        bar = callback = ProgressBar()
    else:
        callback = None
    try:
        summary = _run(case, str(out), threads, callback, resume)
    except BaseException:
        if bar is not None:
            bar.close()  # keeps the last line drawn, ends it
        raise
    if bar is not None:
        bar.close(summary, case.t_end)
    return summary


def _gauges(self) -> GaugeSeries:
    """The case's gauges sampled so far: eta (m) against t (s), NaN = no reading."""
    return GaugeSeries(self._gauge_times, self.gauge_names, self._gauge_elevations)


Simulation.gauges = property(_gauges)
