"""The fully nonlinear potential-flow reference (mpe.potential_flow) against
the theories it must reduce to. Coarse elements (h / 5) keep each run to
about a second; study 2 uses h / 20."""
import numpy as np
import pytest

from mpe import reference as ref
from mpe.potential_flow import fully_nonlinear_moving_bed

H, BETA, U, T = 0.2, 7.3, 1.0, 0.6          # study 2's scene at T = 4.2
X = np.linspace(-1.0, 2.5, 351)


def run(A, x0=-1.5, length=5.0, dx=0.04, volume=False):
    return fully_nonlinear_moving_bed(X, T, shape=ref.gaussian(A, BETA), h=H, x_c=0.0,
                                      motion=ref.instantaneous(U), x0=x0, length=length, dx=dx,
                                      volume=volume)


def test_small_amplitude_is_linear_theory():
    # A / h = 0.0025: the nonlinear part is about 0.0015 A here (the 0.14 A
    # of A = 0.045 scaled by A). Walls 2 m or more from the window: their
    # reflection of the precursor reaches 0.002 A within 0.5 m of a wall.
    A = 0.0005
    eta = run(A, x0=-3.0, length=8.0)
    lin = ref.linear_moving_bed(X, T, shape=ref.gaussian(A, BETA), h=H, x_c=0.0,
                                motion=ref.instantaneous(U))
    assert np.max(np.abs(eta - lin)) / A < 0.005   # 0.0032 here, 0.0008 at h / 10: second order in dx


def test_departure_from_second_order_scales_as_amplitude_cubed():
    # What second-order theory leaves out is its series' remainder, O(A^3)
    # (measured p = 2.8 at these elements, 3.0 at h / 10); and it is small
    # against the second-order part itself while A / h <= 0.2.
    rest, part = [], []
    for A in (0.02, 0.04):
        eta = run(A)
        e1, e2 = ref.second_order_moving_bed(X, T, shape=ref.gaussian(A, BETA), h=H, x_c=0.0,
                                             motion=ref.instantaneous(U), parts=True)
        rest.append(np.max(np.abs(eta - e1 - e2)))
        part.append(np.max(np.abs(e2)))
    p = np.log2(rest[1] / rest[0])
    assert 2.5 <= p <= 3.5
    assert rest[1] < 0.3 * part[1]


def test_water_volume_is_conserved():
    # The bed translates: it displaces no net water. The discretisation's
    # error is about 3e-5 A x 1 m at these elements and falls as dx^2.
    A = 0.04
    _, dv = run(A, volume=True)
    assert abs(dv) < 1e-4 * A * 1.0
    _, fine = run(A, dx=0.02, volume=True)
    assert abs(fine) < 0.5 * abs(dv)


def test_times_must_increase():
    with pytest.raises(ValueError, match="increasing"):
        fully_nonlinear_moving_bed(X, [0.2, 0.1], shape=ref.gaussian(0.01, BETA), h=H, x_c=0.0,
                                   motion=ref.instantaneous(U), x0=-1.5, length=5.0, dx=0.04)


def test_validation_uses_it_where_affordable():
    # Lee's 7.75 m flume at paper resolution would be a 3,900-point contour:
    # validate leaves the nonlinear reference out there and says so.
    import os
    from pathlib import Path
    from mpe import _core, validation
    cases = Path(os.environ.get("MPE_SOURCE_DIR", Path(__file__).resolve().parents[2])) / "cases"
    assert validation.nonlinear_applies(_core.load_case(str(cases / "gaussian_michele.toml"), []))
    assert not validation.nonlinear_applies(_core.load_case(str(cases / "lee_fr101.toml"), []))
