"""Reading a run directory: the VTK series, the gauges and the run record.

A run directory (written by ``mpe run`` or ``mpe.run``) holds
``particles.pvd`` with its ``particles_NNNNNN.vtp`` frames, ``gauges.csv``
when the case has gauges, and ``run.json``. Frames are read through pyvista
(pip's VTK); nothing here touches the core's VTK objects, only files and
numpy arrays cross between the two.
"""
from __future__ import annotations

import csv
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

__all__ = ["Run", "GaugeSeries", "open_run", "read_gauges"]


class GaugeSeries:
    """Gauge elevations eta (m) against time t (s); NaN where a gauge had no
    reading. ``series["X0"]`` is one gauge's column, ``series.t`` the times."""

    def __init__(self, t, names, elevations):
        self.t = np.asarray(t, dtype=float)
        self.names = list(names)
        self.elevations = np.asarray(elevations, dtype=float).reshape(len(self.t), len(self.names))

    def __getitem__(self, name):
        try:
            return self.elevations[:, self.names.index(name)]
        except ValueError:
            raise KeyError(f"no gauge named {name!r} (gauges: {', '.join(self.names)})") from None

    def __len__(self):
        return len(self.t)

    def __repr__(self):
        return f"GaugeSeries({len(self.t)} samples of {', '.join(self.names) or 'no gauges'})"

    def to_dict(self):
        return {"t": self.t, **{n: self[n] for n in self.names}}

    def to_pandas(self):
        """A pandas DataFrame indexed by t (pandas is not a dependency of mpe)."""
        try:
            import pandas as pd
        except ImportError:  # pragma: no cover - depends on the environment
            raise ImportError("GaugeSeries.to_pandas needs pandas; the numpy arrays "
                              "are .t and .elevations") from None
        return pd.DataFrame(self.elevations, index=pd.Index(self.t, name="t"), columns=self.names)


def read_gauges(path) -> GaugeSeries:
    """Read a ``gauges.csv`` (t, then one column per gauge; empty = no reading)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:1] != ["t"]:
        raise ValueError(f"{path}: not a gauge table (its header must start with 't')")
    names = rows[0][1:]
    data = np.full((len(rows) - 1, len(names) + 1), math.nan)
    for i, row in enumerate(rows[1:]):
        # A run stopped mid-write can leave a short last row: keep what it has.
        for j, cell in enumerate(row[: len(names) + 1]):
            if cell:
                data[i, j] = float(cell)
    return GaugeSeries(data[:, 0], names, data[:, 1:])


class Run:
    """A run directory. ``len(run)`` frames at ``run.times`` (s); ``run.frame(i)``
    is a pyvista PolyData, ``run.arrays(i)`` its arrays as numpy;
    ``run.gauges`` the gauge series; ``run.info`` the run record (dict)."""

    def __init__(self, path):
        self.path = Path(path)
        if not self.path.is_dir():
            raise FileNotFoundError(f"no run directory at '{self.path}'")
        record = self.path / "run.json"
        self.info = json.loads(record.read_text()) if record.exists() else {}
        pvd = self.path / "particles.pvd"
        if not pvd.exists():
            raise FileNotFoundError(f"'{self.path}' holds no particles.pvd: not a run directory")
        sets = ET.parse(pvd).getroot().iter("DataSet")
        entries = [(float(d.get("timestep")), d.get("file")) for d in sets]
        self.times = np.array([t for t, _ in entries])
        self.files = [self.path / f for _, f in entries]

    def __len__(self):
        return len(self.files)

    def __repr__(self):
        return f"Run('{self.path}', {len(self)} frames, t = {self.times[-1] if len(self) else 0:.4g} s)"

    @property
    def depth(self) -> float:
        """Still-water depth h (m) from the run record."""
        return float(self.info["depth"])

    @property
    def g(self) -> float:
        return float(self.info.get("physics", {}).get("g", 9.81))

    @property
    def l0(self) -> float:
        return float(self.info["l0"])

    @property
    def gauges(self) -> GaugeSeries:
        f = self.path / "gauges.csv"
        if not f.exists():
            raise FileNotFoundError(f"'{self.path}' has no gauges.csv (the case defines no gauges)")
        return read_gauges(f)

    def frame(self, index=-1):
        """Frame `index` (negative counts from the end) as a pyvista PolyData."""
        import pyvista as pv

        return pv.read(self.files[self._index(index)])

    def arrays(self, index=-1) -> dict:
        """Frame `index` as numpy arrays: 'positions' (N, 2) in m, then every
        point field written ('velocity' (N, 2), 'pressure', 'kind', ...)."""
        mesh = self.frame(index)
        out = {"positions": np.asarray(mesh.points)[:, :2].copy()}
        for name in mesh.point_data.keys():
            a = np.asarray(mesh.point_data[name])
            out[name] = a[:, :2].copy() if a.ndim == 2 and a.shape[1] == 3 else a.copy()
        return out

    def array(self, name, index=-1):
        a = self.arrays(index)
        if name not in a:
            raise KeyError(f"frame has no array {name!r} (arrays: {', '.join(a)})")
        return a[name]

    def _index(self, index):
        n = len(self.files)
        if not -n <= index < n:
            raise IndexError(f"frame {index} out of range: the run has {n} frames (0..{n - 1})")
        return index % n


def open_run(path) -> Run:
    """Open a run directory written by ``mpe run`` or ``mpe.run``."""
    return Run(path)
