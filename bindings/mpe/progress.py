"""The default progress display of mpe.run: a bar on a terminal, an updating
line in Jupyter, nothing when output goes to a file or a pipe."""
from __future__ import annotations

import sys


def _in_jupyter() -> bool:
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    ip = shell.get_ipython()
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


def _clock(seconds: float) -> str:
    s = int(round(max(seconds, 0.0)))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def format_progress(p: dict, width: int = 30) -> str:
    """One line: bar, percentage of simulated time, t / t_end, speed, time left."""
    t_end = p["t_end"]
    frac = min(max(p["time"] / t_end, 0.0), 1.0) if t_end > 0 else 1.0
    filled = int(frac * width)
    bar = "#" * filled + "-" * (width - filled)
    rate = p.get("particle_steps_per_second", 0.0)
    if p.get("relaxing"):
        return (f"[{bar}] {100 * frac:5.1f}%  relaxing before t = 0: {p['time']:.4g}/{t_end:.4g} s  "
                f"left {_clock(p.get('eta_seconds', 0.0))}")
    return (f"[{bar}] {100 * frac:5.1f}%  t = {p['time']:.4g}/{t_end:.4g} s  "
            f"step {p['step']}  {rate / 1e6:.2f} M particle-steps/s  "
            f"left {_clock(p.get('eta_seconds', 0.0))}")


class ProgressBar:
    """Callable for mpe.run's progress reports. ``stream`` defaults to stderr;
    in Jupyter it updates a display in place."""

    def __init__(self, stream=None, jupyter=None):
        self.stream = stream if stream is not None else sys.stderr
        self.jupyter = _in_jupyter() if jupyter is None else jupyter
        self._handle = None
        self._last = None

    @staticmethod
    def wanted(stream=None) -> bool:
        """Show a bar by default only where someone watches: a terminal or Jupyter."""
        stream = stream if stream is not None else sys.stderr
        return _in_jupyter() or bool(getattr(stream, "isatty", lambda: False)())

    def __call__(self, p: dict):
        self._last = p
        line = format_progress(p)
        if self.jupyter:
            from IPython.display import display

            if self._handle is None:
                self._handle = display({"text/plain": line}, raw=True, display_id=True)
            else:
                self._handle.update({"text/plain": line}, raw=True)
        else:
            self.stream.write("\r" + line)
            self.stream.flush()

    def close(self, summary=None, t_end=None):
        """Draw the run's final state from its summary (if given), end the line."""
        if summary is not None:
            last = dict(self._last or {})
            last.update(time=summary["t_end"], t_end=t_end if t_end else summary["t_end"],
                        step=summary["steps"], eta_seconds=0.0, particle_steps_per_second=0.0)
            if summary["wall_seconds"] > 0:
                last["particle_steps_per_second"] = (summary["particles"] * summary["steps"]
                                                     / summary["wall_seconds"])
            self(last)
        if self._last is not None and not self.jupyter:
            self.stream.write("\n")
            self.stream.flush()
