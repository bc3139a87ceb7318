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
    # Grimshaw's third order against c^2/gh = 1 + e - e^2/20 - 3 e^3/70: the
    # difference is fourth order (halving e divides it by 16)
    def gap3(e):
        return abs(ref.solitary_wave_speed(e * h, h, order=3) / math.sqrt(G * h)
                   - math.sqrt(1 + e - e * e / 20 - 3 * e ** 3 / 70))
    assert gap3(0.1) / gap3(0.05) == pytest.approx(16, rel=0.1)
    assert ref.solitary_wave_speed(a, h, order=3) > ref.solitary_wave_speed(a, h, order=2)
    with pytest.raises(ValueError, match="order = 4"):
        ref.solitary_wave_speed(a, h, order=4)
    # The potential-flow solitary wave against the series c^2/gh = 1 + e -
    # e^2/20 - 3 e^3/70 (Fenton's to third order): the difference is fourth
    # order (halving e divides it by 16), and doubling the modes changes the
    # speed by less than 1e-7 at a/h = 0.5
    def gap_exact(e):
        return abs(ref.exact_solitary_froude(e) - math.sqrt(1 + e - e * e / 20 - 3 * e ** 3 / 70))
    assert gap_exact(0.1) / gap_exact(0.05) == pytest.approx(16, rel=0.1)
    assert ref.exact_solitary_froude(0.5, modes=200) == pytest.approx(ref.exact_solitary_froude(0.5), rel=1e-7)
    # at a/h = 0.5 between Laitone's and Grimshaw's, nearer Laitone's
    lai, third = (ref.solitary_wave_speed(0.5 * h, h, order=o) for o in (2, 3))
    exact = ref.solitary_wave_speed(0.5 * h, h, order="exact")
    assert lai < exact < third and exact - lai < third - exact
    with pytest.raises(ValueError, match="0 < e <= 0.7"):
        ref.exact_solitary_froude(0.8)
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


# ---------------------------------------------------------------- second order
MICHELE_T = (1.05, 4.2, 6.3)


def michele_second_order(A=MICHELE["A"], x=None, **kw):
    """(x, eta1, eta2) of the Michele case at the three times (one integration)."""
    x = np.linspace(-2.0, 4.0, 1201) if x is None else x   # X = -10..20 h
    e1, e2 = ref.second_order_moving_bed(
        x, [michele_time(T) for T in MICHELE_T], shape=ref.gaussian(A, MICHELE["beta"]),
        h=MICHELE["h"], x_c=0.0, motion=ref.instantaneous(MICHELE["u"]), parts=True, **kw)
    return x, e1, e2


def test_second_order_first_part_is_linear_theory():
    # eta1 is the linear theory by another route (periodic grid, Gauss panels
    # of the Duhamel integral vs the closed-form tau integral and a finer k
    # trapezoid): both spectrally accurate, measured 1.7e-15 A; 1e-9 A.
    A = MICHELE["A"]
    x, e1, e2 = michele_second_order()
    for T, a1 in zip(MICHELE_T, e1):
        lin = ref.linear_moving_bed(x, michele_time(T), shape=ref.gaussian(A, MICHELE["beta"]),
                                    h=MICHELE["h"], x_c=0.0, motion=ref.instantaneous(MICHELE["u"]))
        assert np.max(np.abs(a1 - lin)) <= 1e-9 * A
    # a scalar t gives the last row (other panel edges: measured 2e-16 A)
    s1, s2 = ref.second_order_moving_bed(
        x, michele_time(6.3), shape=ref.gaussian(A, MICHELE["beta"]), h=MICHELE["h"], x_c=0.0,
        motion=ref.instantaneous(MICHELE["u"]), parts=True)
    assert s1.shape == x.shape
    assert np.max(np.abs(s1 - e1[-1])) <= 1e-12 * A and np.max(np.abs(s2 - e2[-1])) <= 1e-12 * A
    both = ref.second_order_moving_bed(
        x, [0.0, michele_time(6.3)], shape=ref.gaussian(A, MICHELE["beta"]), h=MICHELE["h"],
        x_c=0.0, motion=ref.instantaneous(MICHELE["u"]))
    assert np.all(both[0] == 0)                  # still water before the start
    assert np.max(np.abs(both[1] - s1 - s2)) <= 1e-12 * A


def test_second_order_handles_oscillating_and_general_motions():
    # Oscillating MSD (u jumps to X0 w cos(phi) at t = 0): eta1 against the
    # Gauss-panel linear theory, measured 7e-16 A; 1e-9 A. eta2 of that case
    # is ~4 % of eta1 here (not comparing zeros).
    h, A = 0.2, 0.01
    x = np.linspace(-5.0, 5.0, 401)
    shape, mot = ref.gaussian(A, 20.0), ref.oscillating(0.03, 1.0, 0.4)
    e1, e2 = ref.second_order_moving_bed(x, [2.0, 4.0], shape=shape, h=h, x_c=0.0, motion=mot,
                                         parts=True)
    for t, a1, a2 in zip((2.0, 4.0), e1, e2):
        lin = ref.linear_moving_bed(x, t, shape=shape, h=h, x_c=0.0, motion=mot)
        assert np.max(np.abs(a1 - lin)) <= 1e-9 * A
        assert 0.01 * np.max(np.abs(a1)) < np.max(np.abs(a2)) < 0.1 * np.max(np.abs(a1))
    # a bare Motion of callables (no constant_speed) and a bare f(s) give the
    # instantaneous() / gaussian() answer: measured 9e-14 A and 4e-13 of
    # max|eta2| (numerical F(k)); 1e-9.
    A, beta, x_c, t = 0.02, 7.3, 0.3, 0.7
    fast = ref.instantaneous(0.8)
    a1, a2 = ref.second_order_moving_bed(x, t, shape=ref.gaussian(A, beta), h=h, x_c=x_c,
                                         motion=fast, parts=True)
    b1, b2 = ref.second_order_moving_bed(x, t, shape=lambda s: A * np.exp(-beta * s * s),
                                         half_width=2.1, h=h, x_c=x_c, parts=True,
                                         motion=ref.Motion(fast.displacement, fast.velocity))
    assert np.max(np.abs(a1 - b1)) <= 1e-9 * A
    assert np.max(np.abs(a2 - b2)) <= 1e-9 * np.max(np.abs(a2))


def test_second_order_defaults_are_converged():
    # Doubling the period, the grid or the panels, or raising k_max, changes
    # eta2 by rounding only (measured <= 1.4e-15 of max|eta2|); 1e-10. A grid
    # below the 2 k_max Nyquist (80 points instead of 200) aliases the
    # products and does show (measured 2 %).
    _, e1, e2 = michele_second_order()
    scale = np.max(np.abs(e2))
    for kw in (dict(length=20.0), dict(n_x=512), dict(n_panels=120), dict(k_max=40.0)):
        _, f1, f2 = michele_second_order(**kw)
        assert np.max(np.abs(f2 - e2)) <= 1e-10 * scale
    _, f1, f2 = michele_second_order(n_x=80)
    assert np.max(np.abs(f2 - e2)) > 1e-3 * scale


def test_second_order_part_scales_as_amplitude_squared():
    # eta1 is linear and eta2 a quadratic form of the first-order fields, and
    # neither the grid nor the panels depend on A (k_max is set relative to
    # max |k F|), so halving A halves eta1 and quarters eta2 to rounding
    # (measured exactly 0: halving is exact in binary); 1e-10. eta2 is not small at the paper's A/h = 0.225
    # (max|eta2| / max|eta1| = 0.44 at T = 6.3).
    _, e1, e2 = michele_second_order()
    _, h1, h2 = michele_second_order(A=MICHELE["A"] / 2)
    assert np.max(np.abs(2 * h1 - e1)) <= 1e-10 * np.max(np.abs(e1))
    assert np.max(np.abs(4 * h2 - e2)) <= 1e-10 * np.max(np.abs(e2))
    assert np.max(np.abs(e2[-1])) > 0.2 * np.max(np.abs(e1[-1]))


def test_second_order_reduces_to_linear_as_amplitude_vanishes():
    # (eta - eta_lin) / A with eta_lin from linear_moving_bed: = eta2 / A (plus
    # quadrature noise ~1e-15) so it halves with A: ratio 2, measured to
    # 8e-14; 1e-6.
    h, beta, t = MICHELE["h"], MICHELE["beta"], michele_time(6.3)
    x = np.linspace(-2.0, 4.0, 601)
    mot = ref.instantaneous(MICHELE["u"])
    r = []
    for A in (0.01, 0.005, 0.0025):
        shape = ref.gaussian(A, beta)
        eta = ref.second_order_moving_bed(x, t, shape=shape, h=h, x_c=0.0, motion=mot)
        lin = ref.linear_moving_bed(x, t, shape=shape, h=h, x_c=0.0, motion=mot)
        r.append(np.max(np.abs(eta - lin)) / A)
    assert r[0] / r[1] == pytest.approx(2, rel=1e-6)
    assert r[1] / r[2] == pytest.approx(2, rel=1e-6)


def test_small_gaussian_crest_is_linear_plus_order_amplitude_squared():
    # A/h = 0.025: the crest exceeds the linear crest by c2 (A/h)^2 h, i.e. by
    # O(A/h) of itself. Expected size: the particle solver's nonlinear crest
    # at A/h = 0.225 is 7.5 % above linear at T = 6.3, so about 0.8 % here;
    # we check 0.2-2 % (measured 0.55, 0.61, 0.87 % at T = 6.3, 4.2, 1.05).
    # Quadratic: c2 = excess / ((A/h)^2 h) is the same at A/h = 0.0125 up to
    # O(A) (crest shift) and sampling (dx = 0.6 mm, crest width ~0.3 m):
    # measured within 0.25 %; 2 %. The excess is eta2 at the linear crest to
    # O(A^3): measured within 0.5 %; 2 %.
    h = MICHELE["h"]
    x = np.linspace(-2.0, 4.0, 10001)
    c2 = []
    for A in (0.025 * h, 0.0125 * h):
        _, e1, e2 = michele_second_order(A=A, x=x)
        row = []
        for a1, a2 in zip(e1, e2):
            lin, x_lin, _, _ = ref.crest_trough(x, a1)
            crest = ref.crest_trough(x, a1 + a2)[0]
            excess = crest - lin
            assert 0.002 * lin < excess < 0.02 * lin
            assert excess == pytest.approx(a2[np.argmax(a1)], rel=0.02)
            row.append(excess / ((A / h) ** 2 * h))
        c2.append(row)
    assert c2[0] == pytest.approx(c2[1], rel=0.02)


def test_second_order_forcing_gives_stokes_bound_harmonic():
    # Surface terms in full depth: feed the forcing a linear progressive wave
    # eta1 = a cos(kx - wt), psi1 = (g a / w) sin(kx - wt), flat bed. The
    # particular response at (2k, 2w) of eta_t = kT Phi + S, Phi_t = -g eta + R
    # must be Stokes's second harmonic (k a^2 / 4) cosh kh (2 + cosh 2kh) /
    # sinh^3 kh. Exact algebra, rounding (measured 1e-15); 1e-10. It
    # discriminates: without the eta1 w1 and w1^2 terms the ratio is
    # 1.23 / 1.72 / 2.48 at kh = 0.5 / 1 / 3, without R 0.56 / 0.35 / 0.01.
    n, m, L, a = 32, 3, 2.0, 1e-3
    k = 2 * np.pi / L * np.arange(n // 2 + 1)
    for kh in (0.5, 1.0, 3.0):
        h = kh / k[m]
        w = math.sqrt(G * k[m] * math.tanh(kh))
        e1, p1, zero = (np.zeros((1, k.size), complex) for _ in range(3))
        e1[0, m], p1[0, m] = a * L / 2, G * a / w * L / 2j     # (1/L) sum convention
        S, R = (f[0] for f in ref._quadratic_forcing(e1, p1, zero, zero, k, h, n, L / n))
        assert np.max(np.abs(np.delete(S, 2 * m))) < 1e-12 * np.abs(S[2 * m])
        K = k[2 * m] * math.tanh(k[2 * m] * h)
        E = (K * R[2 * m] - 2j * w * S[2 * m]) / (G * K - 4 * w * w)
        stokes = k[m] * a * a / 4 * math.cosh(kh) * (2 + math.cosh(2 * kh)) / math.sinh(kh) ** 3
        assert 2 * E / L == pytest.approx(stokes, rel=1e-10)


def _shallow_water(A, beta, h, U, t_end, L=60.0, n=256, dt=0.02):
    """Fully nonlinear shallow-water equations over the bed A exp(-beta (x -
    U t)^2) started at t = 0: eta_t = b_t - ((h + eta - b) u)_x, u_t = -(u^2 / 2
    + g eta)_x; periodic pseudo-spectral (2/3 rule), classical RK4."""
    x = -L / 2 + L / n * np.arange(n)
    k = 2 * np.pi * np.fft.rfftfreq(n, L / n)
    ik = 1j * k * (k < 2 / 3 * k.max())

    def ddx(f):
        return np.fft.irfft(ik * np.fft.rfft(f), n)

    def rhs(t, eta, u):
        s = x - U * t
        b = A * np.exp(-beta * s * s)
        return 2 * beta * s * U * b - ddx((h + eta - b) * u), -ddx(0.5 * u * u + G * eta)

    eta, u = np.zeros(n), np.zeros(n)
    for i in range(int(round(t_end / dt))):
        t = i * dt
        k1 = rhs(t, eta, u)
        k2 = rhs(t + dt / 2, eta + dt / 2 * k1[0], u + dt / 2 * k1[1])
        k3 = rhs(t + dt / 2, eta + dt / 2 * k2[0], u + dt / 2 * k2[1])
        k4 = rhs(t + dt, eta + dt * k3[0], u + dt * k3[1])
        eta = eta + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        u = u + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return x, eta


def test_second_order_long_wave_limit_is_nonlinear_shallow_water():
    # Independent check of the bed term and the time integration: an
    # independent, fully nonlinear shallow-water solver (RK4, its own grid),
    # whose even part in A, (eta(A) + eta(-A)) / 2, is its eta2 + O(A^4).
    # Long Gaussians (kh ~ 0.1 and 0.05), Fr = 0.5, t = 6 s; the mismatch is
    # dispersion, O((kh)^2): measured 2.2 % and 0.35 % of max|eta2| (linear
    # parts: 0.56 % and 0.10 %); 3 % and 0.6 %. Discriminating: dropping the
    # bed term, the eta1 u1 flux or R_2 gives 70 %, 24 %, 20 %. Volume:
    # int eta2 dx = 0 over the whole period (measured 3e-17 of int|eta2|;
    # 1e-12), as it must: the rigid body displaces no net volume.
    h, A, t = 0.1, 0.002, 6.0
    U = 0.5 * math.sqrt(G * h)
    for beta, L, tol in ((0.25, 60.0, 0.03), (0.0625, 80.0, 0.006)):
        x, plus = _shallow_water(A, beta, h, U, t, L=L)
        _, minus = _shallow_water(-A, beta, h, U, t, L=L)
        e1, e2 = ref.second_order_moving_bed(x, t, shape=ref.gaussian(A, beta), h=h, x_c=0.0,
                                             motion=ref.instantaneous(U), parts=True)
        even = 0.5 * (plus + minus)
        assert np.max(np.abs(e2 - even)) <= tol * np.max(np.abs(e2))
        assert np.max(np.abs(e2)) > 0.2 * A * A / h          # not zeros: 0.89, 0.30
        assert abs(np.sum(e2)) <= 1e-12 * np.sum(np.abs(e2))


def print_michele_second_order_table():
    """Crest and trough of eta / h over X = -10..20 h, linear and second order,
    for the Michele et al. (2022) Gaussian (not a test: the numbers for the
    validation notes). ``python3 bindings/tests/test_reference.py``."""
    import time
    t0 = time.perf_counter()
    ref.second_order_moving_bed(
        np.linspace(-2.0, 4.0, 1201), michele_time(6.3), shape=ref.gaussian(MICHELE["A"], MICHELE["beta"]),
        h=MICHELE["h"], x_c=0.0, motion=ref.instantaneous(MICHELE["u"]))
    print(f"one profile at T = 6.3 (1201 points): {time.perf_counter() - t0:.3f} s")
    x, e1, e2 = michele_second_order()
    h = MICHELE["h"]
    print("   T   linear crest  trough   second-order crest  trough")
    for T, a1, a2 in zip(MICHELE_T, e1, e2):
        c1, _, t1, _ = ref.crest_trough(x, a1)
        c2, _, t2, _ = ref.crest_trough(x, a1 + a2)
        print(f"{T:5.2f}   {c1 / h:8.4f}  {t1 / h:8.4f}   {c2 / h:12.4f}  {t2 / h:10.4f}")


if __name__ == "__main__":
    print_michele_second_order_table()
