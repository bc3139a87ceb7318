"""Reference solutions (mpe.reference): linear moving-bed theory against its
closed form and long-wave limits, method.md section 10 numbers, dispersion
relation, KdV solitary wave, profile helpers.
"""
import math

import numpy as np
import pytest

from mpe import reference as ref

G = 9.81
_trapz = getattr(np, "trapezoid", None) or np.trapz   # numpy < 2 has only trapz
# Michele et al. (2022) case, method.md section 10
MICHELE = dict(A=0.045, beta=7.3, h=0.2, u=1.0)


def michele_time(T):
    return T * math.sqrt(MICHELE["h"] / G)


# ---------------------------------------------------------------- linear theory
@pytest.mark.parametrize("T, crest_over_h", [(1.05, 0.047), (4.2, 0.113), (6.3, 0.146)])
def test_michele_linear_crests_match_method_md(T, crest_over_h):
    # method.md quotes the linear crests to 2-3 significant figures ("about"),
    # so 3 % is the rounding of 0.047 plus margin. Measured: 0.04651, 0.11292,
    # 0.14600.
    x = np.linspace(-3.0, 5.0, 3201)   # dx = 2.5 mm, crest width ~ 0.3 m
    eta = ref.linear_translating_gaussian(x, michele_time(T), x_c=0.0, **MICHELE)
    crest, x_crest, trough, _ = ref.crest_trough(x, eta)
    assert crest / MICHELE["h"] == pytest.approx(crest_over_h, rel=0.03)
    # the crest leads the bump (free wave ahead of it)
    assert x_crest > MICHELE["u"] * michele_time(T)


def test_closed_form_defaults_are_converged():
    # The default k_max (where |k F| / cosh kh < 1e-13 of its max, 28.4 1/m
    # here) and n_k against the k ~ 60 1/m, 2e4-point quadrature method.md
    # suggests: both spectrally accurate, so they agree to rounding (measured
    # 2e-15 A); 1e-9 A leaves room for platforms.
    t = michele_time(6.3)
    x = np.linspace(-3.0, 5.0, 801)
    a = ref.linear_translating_gaussian(x, t, x_c=0.0, **MICHELE)
    b = ref.linear_translating_gaussian(x, t, x_c=0.0, k_max=60.0, n_k=20000, **MICHELE)
    assert np.max(np.abs(a - b)) <= 1e-9 * MICHELE["A"]
    # and a quadrature too coarse in k does show (the check can fail):
    # n_k = 12 aliases the profile with period 2 pi / dk ~ 2.4 m, shorter than
    # the ~3 m the waves occupy
    c = ref.linear_translating_gaussian(x, t, x_c=0.0, n_k=12, **MICHELE)
    assert np.max(np.abs(c - a)) > 1e-3 * MICHELE["A"]


@pytest.mark.parametrize("T", [1.05, 6.3])
def test_general_moving_bed_matches_closed_form(T):
    # Same linear theory by two routes: tau quadrature of d_tau b_hat (general)
    # vs the closed-form tau integral. Off-origin x_c pins down that both
    # measure X from the INITIAL centre. Measured max diff ~ 1e-15 A; the tau
    # panels are converged to rounding, so 1e-6 A is generous (brief: 1e-3 A).
    A, beta, h, u = MICHELE["A"], MICHELE["beta"], MICHELE["h"], MICHELE["u"]
    x_c, t = 1.3, michele_time(T)
    x = np.linspace(-2.0, 5.0, 1401)
    closed = ref.linear_translating_gaussian(x, t, x_c=x_c, **MICHELE)
    general = ref.linear_moving_bed(
        x, t, shape=ref.gaussian(A, beta), h=h, x_c=x_c,
        displacement=lambda tau: u * tau, velocity=lambda tau: u + 0 * tau)
    assert np.max(np.abs(general - closed)) <= 1e-6 * A
    assert np.max(np.abs(closed)) > 0.2 * A   # not comparing two zeros


def test_plain_callable_shape_matches_analytic_transform():
    # A bare f(s) goes through the numerical Fourier transform (trapezoid on
    # the support); for the smooth Gaussian that is spectrally accurate.
    # Measured ~1e-15 A; 1e-6 A.
    A, beta, h = 0.01, 7.3, 0.2
    x = np.linspace(-2.0, 4.0, 601)
    t = 0.8
    mot = ref.instantaneous(0.9)
    a = ref.linear_moving_bed(x, t, shape=ref.gaussian(A, beta), h=h, x_c=0.0, motion=mot)
    b = ref.linear_moving_bed(x, t, shape=lambda s: A * np.exp(-beta * s * s), half_width=2.0,
                              h=h, x_c=0.0, motion=mot)
    assert np.max(np.abs(a - b)) <= 1e-6 * A


def test_shallow_water_limit_amplitudes_and_positions():
    # Long bump: 1/sqrt(beta) = 2 m = 20 h, so kh ~ 0.05 over the spectrum:
    # dispersion corrects the long-wave amplitudes by O((kh)^2) and the
    # Airy spreading c0 h^2 t k^3 / 6 is ~0.02 rad at t = 30 s. 1 % bounds
    # both with margin. At t = 30 s the three waves are 15 m apart, versus a
    # bump half-width (f = 1e-3 A) of 5.3 m: separated. Measured ratios to
    # Fr^2/(Fr^2-1), Fr/(2(1-Fr)), -Fr/(2(1+Fr)): 0.9997, 0.9983, 0.9972.
    h, beta, Fr, t, A, x_c = 0.1, 0.25, 0.5, 30.0, 1e-3, 2.0
    c0 = math.sqrt(G * h)
    u = Fr * c0
    x = np.linspace(x_c - c0 * t - 15, x_c + c0 * t + 15, 6001)
    eta = ref.linear_translating_gaussian(x, t, A=A, beta=beta, h=h, u=u, x_c=x_c)
    bound, right, left = ref.shallow_water_amplitudes(Fr, A)
    assert bound < 0 < right and left < 0   # depression over a raised bed
    half = 0.5 * (c0 - u) * t
    xb, xr, xl = x_c + u * t, x_c + c0 * t, x_c - c0 * t
    _, _, b_min, b_at = ref.crest_trough(x, eta, (xb - half, xb + half))
    r_max, r_at, _, _ = ref.crest_trough(x, eta, (xr - half, xr + half))
    _, _, l_min, l_at = ref.crest_trough(x, eta, (xl - half, xl + half))
    assert b_min == pytest.approx(bound, rel=0.01)
    assert r_max == pytest.approx(right, rel=0.01)
    assert l_min == pytest.approx(left, rel=0.01)
    # Bound trough sits under the MOVED bump x_c + u t (measured offset 3 mm;
    # the grid is 5 mm; had X been measured from the moved centre it would be
    # at x_c + 2 u t, 15 m away). Free waves at +-c0 t, lagging by dispersion
    # (measured 0.07 m of 30 m travelled); 0.2 m = 0.1 bump e-folding widths.
    assert abs(b_at - xb) <= 0.01
    assert abs(r_at - xr) <= 0.2 and abs(l_at - xl) <= 0.2
    # midway between bound and right waves (>= 6 m = 3 e-folding widths from
    # each, Gaussian tail < 1e-4 A) the surface is back to still water
    gap = (x > xb + 0.8 * half) & (x < xb + 1.2 * half)
    assert np.max(np.abs(eta[gap])) < 1e-3 * A


def test_shallow_water_amplitudes_formula():
    # Exact values at Fr = 0.5; the three add to 0 (flat surface at t = 0).
    b, r, l = ref.shallow_water_amplitudes(0.5, 3.0)
    assert (b, r, l) == pytest.approx((-1.0, 1.5, -0.5), rel=1e-12)
    for Fr in (0.2, 0.71, 1.3):
        assert sum(ref.shallow_water_amplitudes(Fr, 1.0)) == pytest.approx(0.0, abs=1e-12)


def test_reversed_motion_mirrors_the_response():
    # Symmetric bump, u -> -u: eta(x) -> eta(2 x_c - x). Rounding-level (1e-12 A).
    x_c = 0.7
    x = np.linspace(-3.0, 4.4, 741)   # symmetric about x_c
    t = michele_time(4.2)
    p = dict(MICHELE)
    fwd = ref.linear_translating_gaussian(x, t, x_c=x_c, **p)
    p["u"] = -p["u"]
    back = ref.linear_translating_gaussian(x, t, x_c=x_c, **p)
    assert np.max(np.abs(back - fwd[::-1])) <= 1e-12 * p["A"]
    assert np.max(np.abs(fwd - fwd[::-1])) > 0.1 * p["A"]  # the response is not symmetric
    assert np.all(ref.linear_translating_gaussian(x, 0.0, x_c=x_c, **p) == 0)


def test_rigid_translation_displaces_no_volume():
    # eta_hat(0, t) = b_hat(0, t) - b_hat(0, 0) = 0 for a rigid body, so
    # int eta dx = 0 once the x range holds every wave (block through the
    # non-Gaussian path). Measured 1e-9 of the body area; 1e-6. The surface
    # does move (|eta| > 10 % of the block height).
    L, hb, h = 0.3, 0.01, 0.1
    x = np.linspace(-6.0, 8.0, 3001)
    eta = ref.linear_moving_bed(x, 4.0, shape=ref.block(L, hb), h=h, x_c=0.5,
                                motion=ref.instantaneous(0.5))
    assert abs(_trapz(eta, x)) <= 1e-6 * L * hb
    assert np.max(np.abs(eta)) > 0.1 * hb


def test_shape_helpers_follow_plugin_conventions_and_transforms():
    L, b = 0.049, 0.0065
    se = ref.semi_ellipse(L, b)
    assert se(0.0) == pytest.approx(b)
    assert se(0.25 * L) == pytest.approx(b * math.sqrt(0.75))
    assert se(0.5 * L) == 0 and se(-0.6 * L) == 0
    # F(0) = area pi L b / 4 (rounding); against a fine trapezoid of f(s):
    # the sqrt edge makes that converge as ds^1.5, measured 4e-9 of F(0)
    # with 4e5 points, so 1e-7.
    assert se.fourier(np.array([0.0]))[0] == pytest.approx(math.pi * L * b / 4, rel=1e-12)
    k = np.linspace(0.0, 800.0, 41)
    quad = ref.shape_fourier(lambda s: se(s), k, half_width=L / 2, n=400001)
    assert np.max(np.abs(quad - se.fourier(k))) <= 1e-7 * math.pi * L * b / 4
    # block: f = height on |s| <= L/2; the jump makes the trapezoid O(ds):
    # measured 2e-6 of the area with 2e5 points, so 1e-5.
    blk = ref.block(0.1, 0.01)
    assert blk(0.05) == 0.01 and blk(0.051) == 0
    quad = ref.shape_fourier(lambda s: blk(s), k, half_width=0.06, n=200001)
    assert np.max(np.abs(quad - blk.fourier(k))) <= 1e-5 * 0.1 * 0.01
    gau = ref.gaussian(0.045, 7.3)
    assert gau(1.0) == pytest.approx(0.045 * math.exp(-7.3))
    assert gau.fourier(np.array([0.0]))[0].real == pytest.approx(0.045 * math.sqrt(math.pi / 7.3))


def test_motion_helpers_follow_plugin_conventions():
    X0, T, phi = 0.03, 1.5, 0.4
    m = ref.oscillating(X0, T, phi)
    w = 2 * math.pi / T
    t = np.linspace(0.01, 5.0, 500)
    assert np.allclose(m.displacement(t), X0 * (np.sin(w * t + phi) - math.sin(phi)), rtol=0, atol=1e-15)
    assert m.displacement(0.0) == 0 and m.velocity(-1.0) == 0
    assert m.velocity(1e-12) == pytest.approx(X0 * w * math.cos(phi))
    # u = dX/dt: central differences, error ~ X0 w^3 dt^2 / 6 ~ 1e-11
    d = 1e-5
    assert np.allclose((m.displacement(t + d) - m.displacement(t - d)) / (2 * d), m.velocity(t),
                       rtol=0, atol=1e-8)
    s = ref.instantaneous(-0.7)
    assert s.displacement(2.0) == pytest.approx(-1.4) and s.velocity(2.0) == -0.7
    assert s.displacement(0.0) == 0 and s.velocity(0.0) == 0


def test_oscillating_msd_radiates_waves_of_the_dispersion_wavelength():
    # Linear response to X = X0 sin(w t), T = 1 s, h = 0.2 m (kh = 1.04, so
    # neither limit holds: shallow sqrt(g h) T is 15 % longer, deep g T^2/2pi
    # 29 % longer). After 12 periods the wave field for 2 < |x| < 7 m is
    # periodic (front at c_g t ~ 11 m). Mean zero-crossing spacing = lambda/2:
    # measured 1.0013 (right) and 1.0006 (left) lambda; 1 % tolerance.
    h, T = 0.2, 1.0
    lam = ref.wavelength(T, h)
    assert abs(math.sqrt(G * h) * T / lam - 1) > 0.1 and abs(G * T * T / (2 * math.pi) / lam - 1) > 0.1
    x = np.linspace(-16.0, 16.0, 3201)
    eta = ref.linear_moving_bed(x, 12.0, shape=ref.gaussian(0.01, 20.0), h=h, x_c=0.0,
                                motion=ref.oscillating(0.03, T))
    for side in (1, -1):
        sel = (side * x > 2.0) & (side * x < 7.0)
        xs, es = x[sel], eta[sel]
        i = np.nonzero(np.sign(es[:-1]) != np.sign(es[1:]))[0]
        zc = xs[i] - es[i] * (xs[i + 1] - xs[i]) / (es[i + 1] - es[i])
        assert len(zc) >= 6
        assert 2 * np.mean(np.abs(np.diff(zc))) == pytest.approx(lam, rel=0.01)


# ---------------------------------------------------------------- dispersion
def test_dispersion_deep_and_shallow_limits():
    # deep (kh > 50): tanh = 1 to 1e-43, k = w^2/g to rounding;
    # shallow (kh ~ 1e-4): k = w / sqrt(g h) (1 + (kh)^2/6 + ...), 1e-8 bounds it.
    for w in (1.0, 6.0, 30.0):
        assert ref.dispersion_wavenumber(w, 200.0) == pytest.approx(w * w / G, rel=1e-12)
    for w, h in ((1e-3, 0.1), (1e-2, 1e-3)):
        k = ref.dispersion_wavenumber(w, h)
        assert k * h < 2e-4
        assert k == pytest.approx(w / math.sqrt(G * h), rel=1e-8)
    assert ref.dispersion_wavenumber(0.0, 1.0) == 0.0
    assert isinstance(ref.dispersion_wavenumber(2.0, 1.0), float)
    assert ref.wavelength(1.0, 200.0) == pytest.approx(G / (2 * math.pi), rel=1e-12)


def test_dispersion_round_trip_over_all_kh():
    # kh from 1e-5 to 1e3 and depths 1e-4..1e3 m: Newton converges to rounding
    # (measured 6e-16); 1e-12.
    rng = np.random.default_rng(7)
    h = 10 ** rng.uniform(-4, 3, 5000)
    kh = 10 ** rng.uniform(-5, 3, 5000)
    k = kh / h
    w = np.sqrt(G * k * np.tanh(kh))
    assert np.max(np.abs(ref.dispersion_wavenumber(w, h) / k - 1)) < 1e-12
    # wavelength of a period, and back: L = g T^2 / 2pi tanh(2 pi h / L)
    T = np.array([0.5, 1.0, 3.0, 10.0])
    lam = ref.wavelength(T, 0.2)
    assert np.allclose(lam, G * T ** 2 / (2 * np.pi) * np.tanh(2 * np.pi * 0.2 / lam), rtol=1e-12)


# ---------------------------------------------------------------- KdV
def test_solitary_wave_speed_and_profile():
    a, h, x0, t = 0.008, 0.04, 1.0, 0.7
    c = ref.solitary_wave_speed(a, h)
    assert c == pytest.approx(math.sqrt(G * h) * 1.1, rel=1e-14)   # a/h = 0.2
    # Laitone's c^2/gh = 1 + e - e^2/20 expanded to second order in e: the
    # difference from its square root is third order (halving e divides it
    # by 8; a wrong e^2 coefficient would leave a factor of 4)
    def gap(e):
        return abs(ref.solitary_wave_speed(e * h, h, order=2) / math.sqrt(G * h) - math.sqrt(1 + e - e * e / 20))
    assert gap(0.1) / gap(0.05) == pytest.approx(8, rel=0.1)
    assert ref.solitary_wave_speed(a, h, order=2) < c
    with pytest.raises(ValueError, match="order = 3"):
        ref.solitary_wave_speed(a, h, order=3)
    kappa = math.sqrt(3 * a / (4 * h ** 3))
    x = np.linspace(x0 + c * t - 1.0, x0 + c * t + 1.0, 200001)   # dx = 1e-5 m
    eta = ref.solitary_wave_profile(x, t, a=a, h=h, x0=x0)
    crest, x_crest, trough, _ = ref.crest_trough(x, eta)
    assert crest == pytest.approx(a, rel=1e-9)                 # sampled within dx of the crest
    assert x_crest == pytest.approx(x0 + c * t, abs=1e-5)
    assert trough >= 0 and trough < 1e-6 * a                  # decays to still water
    # half amplitude at +-acosh(sqrt 2)/kappa from the crest (exact)
    half = math.acosh(math.sqrt(2)) / kappa
    at = ref.solitary_wave_profile(np.array([x0 + c * t - half, x0 + c * t + half]), t, a=a, h=h, x0=x0)
    assert at == pytest.approx([a / 2, a / 2], rel=1e-12)
    # volume int a sech^2 = 2 a / kappa (trapezoid, rounding-level)
    assert _trapz(eta, x) == pytest.approx(2 * a / kappa, rel=1e-8)


# ---------------------------------------------------------------- helpers
def test_crest_trough_window():
    # separated narrow bumps (overlap < 1e-10): exact sample extrema
    x = np.linspace(0.0, 10.0, 1001)
    bump = lambda c: np.exp(-10 * (x - c) ** 2)
    eta = bump(2.0) - 0.7 * bump(4.5) + 0.5 * bump(7.0) - 0.2 * bump(9.0)
    assert ref.crest_trough(x, eta) == pytest.approx((1.0, 2.0, -0.7, 4.5), abs=1e-9)
    assert ref.crest_trough(x, eta, (6.0, 10.0)) == pytest.approx((0.5, 7.0, -0.2, 9.0), abs=1e-9)
    with pytest.raises(ValueError):
        ref.crest_trough(x, eta, (11.0, 12.0))


def test_constant_speed_closed_form_matches_tau_quadrature():
    # instantaneous() takes the tau integral in closed form; the same motion
    # given as bare callables goes through the Gauss panels. A semi-ellipse
    # (slow F(k) decay, k_max in the thousands) is the hard case for both.
    # Measured 4e-16 A; 1e-8 A.
    shape, h, t = ref.semi_ellipse(0.049, 0.0065), 0.04, 0.9
    x = np.linspace(0.0, 1.2, 241)
    mot = ref.instantaneous(0.63)
    fast = ref.linear_moving_bed(x, t, shape=shape, h=h, x_c=0.3, motion=mot)
    slow = ref.linear_moving_bed(x, t, shape=shape, h=h, x_c=0.3,
                                 displacement=mot.displacement, velocity=mot.velocity)
    assert np.max(np.abs(fast - slow)) <= 1e-8 * 0.0065
    assert np.max(np.abs(fast)) > 0.2 * 0.0065
