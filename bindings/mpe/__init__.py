"""mpe: moving-seabed waves with the Moving Particle Explicit method.

The C++ core is mpe._core; this package re-exports it. Build a case from a
TOML file (load_case) or in code (Case), step it with Simulation, read the
particle arrays as numpy views.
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
    registries,
    run,
)

__all__ = [
    "Case", "CaseError", "RunError", "SeabedMotion", "Simulation", "WaveGauge",
    "load_case", "parse_case", "registries", "run",
]
