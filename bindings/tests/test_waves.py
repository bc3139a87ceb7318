"""Initial waves in a flat tank (mpe.waves): the placed surface, the
seiche's period against linear theory, the study's table."""
import math

import numpy as np
import pytest

import mpe
from mpe import waves
from mpe import reference as ref

H = 0.04


def test_a_placed_solitary_wave_holds_its_profile_and_speed():
    l0 = H / 10
    sim = mpe.Simulation(waves.flat_tank(H, l0, 40 * H, 0.1))
    a, x0 = 0.3 * H, 20 * H
    waves.solitary_wave(sim, H, a, x0)
    xs = np.linspace(12 * H, 28 * H, 65)
    read = np.array(sim.surface_levels(list(xs))) - H
    kdv = ref.solitary_wave_profile(xs, 0.0, a=a, h=H, x0=x0)
    # the gauges read the placed surface to a tenth of a spacing
    assert np.max(np.abs(read - kdv)) < 0.1 * l0
    u = np.array(sim.velocities)[np.asarray(sim.kind) == 0, 0]
    c = ref.solitary_wave_speed(a, H, order=2)
    assert u.max() == pytest.approx(c * a / (H + a), rel=0.02)  # under the crest
    with pytest.raises(ValueError, match="one row per fluid particle"):
        sim.place_fluid(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="'velocities' must be an"):
        sim.place_fluid(np.array(sim.positions)[np.asarray(sim.kind) == 0], np.zeros(4))


def test_the_seiche_runs_at_the_speed_of_linear_theory():
    # h/10, k h = 0.25, 1.5 periods: measured +1.3 % against incompressible
    # linear theory (+2.4 % against the compressible one at c = 5 sqrt(gh)),
    # falling at about first order in l0 (+1.0 % at h/20, study 8); the band
    # is that figure +- 1 %, which a change of gravity's or the pressure
    # gradient's scale by 2 % leaves.
    r = waves.seiche_period(H, H / 10)
    assert 0.003 < r["error"] < 0.023
    assert r["omega_compressible"] < r["omega_linear"]
    assert r["amplitude_end"] == pytest.approx(0.1, abs=0.015)  # hardly damped
    assert waves.linear_omega(math.pi / 0.5, H, sound_speed=5 * math.sqrt(9.81 * H)) \
        == pytest.approx(waves.linear_omega(math.pi / 0.5, H) * (1 - 0.5 / 25), rel=0.002)


def test_the_predictor_corrector_step_damps_a_wave_at_first_order_in_dt_and_the_symplectic_one_does_not():
    # The pressure at r* (method.md §7) makes the step damp an oscillation at
    # the rate omega^2 dt / 2; the symplectic step (pressure at r^k) has no
    # such term. A seiche small enough to be linear (k h = 1, 0.02 h, h/10,
    # 3 periods): measured, the symplectic amplitude at Courant 0.6 is its
    # amplitude at 0.3 to 1e-4, and the predictor-corrector's falls below it
    # by the factor exp(-omega^2 dt t / 2) at t = 3 periods (0.9535 and 0.9087
    # measured, 0.9518 and 0.9060 predicted with linear theory's omega; the
    # mode runs 8 % faster than that here, which would move the prediction's
    # exponent by 17 %). At 0.1 h the wave is not linear (the mode 4 carries
    # a fifth of mode 1) and the symplectic amplitude then changes by 6 %
    # between Courant 0.30 and 0.32: that, not a rise with dt, is what the
    # earlier version of this test read at 0.6 (docs/validation_findings.md).
    om, c = waves.linear_omega(1 / H, H), 5 * math.sqrt(9.81 * H)
    amp = {}
    for scheme in ("predictor_corrector", "symplectic"):
        for courant in (0.3, 0.6):
            amp[scheme, courant] = waves.seiche_period(
                H, H / 10, length=math.pi * H, amplitude=0.02, periods=3,
                overrides=[f"time.courant={courant}", f'time.scheme="{scheme}"'])["amplitude_end"]
    assert amp["symplectic", 0.6] == pytest.approx(amp["symplectic", 0.3], rel=0.005)
    exponent = {k: -math.log(amp["predictor_corrector", k] / amp["symplectic", k]) for k in (0.3, 0.6)}
    assert exponent[0.6] / exponent[0.3] == pytest.approx(2, abs=0.2)  # first order in dt
    for courant, e in exponent.items():
        dt = courant * (H / 10) / c
        assert e == pytest.approx(om ** 2 * dt * 3 * (2 * math.pi / om) / 2, rel=0.25)
