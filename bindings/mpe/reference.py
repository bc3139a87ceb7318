"""Reference solutions the project computes itself (numpy only).

Everything is SI (m, s); ``g`` defaults to 9.81 m/s^2. The still water depth is
``h``, the flat bed is ``y = 0`` and ``eta`` is the free-surface elevation above
``y = h``. The bed is raised by ``b(x, t) = f(x - x_c - X(t))``, where ``f`` is
the body shape (height in m at distance ``s`` from the body centre), ``x_c``
the initial body centre and ``X(t)`` the body displacement with ``X(0) = 0``
(the body is at rest before ``t = 0``).

Linear (Hammack-type) theory, method.md section 10: with
``omega^2 = g k tanh(k h)`` and ``b_hat(k, t) = F(k) exp(-i k (x_c + X(t)))``,
``F(k) = int f(s) exp(-i k s) ds``::

    eta_hat(k, t) = int_0^t [d_tau b_hat(k, tau) / cosh(k h)] cos(omega (t - tau)) dtau
    eta(x, t)     = (1 / 2 pi) int eta_hat(k, t) exp(i k x) dk

Contents
  * linear_translating_gaussian: the closed form for a Gaussian started
    impulsively to constant speed (method.md section 10);
  * linear_moving_bed: any shape, any motion history (quadrature in tau and k);
  * second_order_moving_bed: the same to second order in the bed amplitude
    (perturbation of the potential-flow problem, pseudo-spectral in x, exact
    per-mode rotation plus Gauss quadrature in time); the problem without
    the expansion, in a walled tank, is mpe.potential_flow's;
  * shapes gaussian / semi_ellipse / block and motions instantaneous /
    oscillating with the conventions of the C++ plug-ins;
  * shallow_water_amplitudes: long-wave limit of the translating-bed response;
  * dispersion_wavenumber, wavelength: linear dispersion relation;
  * solitary_wave_speed (KdV, Laitone's second order, Grimshaw's third, and
    exact_solitary_froude, the potential-flow solitary wave), solitary_wave_profile (KdV);
  * crest_trough: extrema of a profile in a window (validation tables).

Quadrature notes. The k integrand, extended to k < 0 by Hermitian symmetry, is
smooth (omega(k) = k c(k) is odd and analytic), so the trapezoid rule on
``[0, k_max]`` with half weight at ``k = 0`` is spectrally accurate; its only
error is aliasing: the result is periodic in x with period ``2 pi / dk``, so the
default ``dk`` makes that period well beyond the evaluated x range plus the
region the waves can have reached (``sqrt(g h) t``, the largest linear group
speed, or the body travel, plus the body half-width). ``k_max`` is where
``|k F(k)| / cosh(k h)`` has fallen below ``1e-13`` of its maximum.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = [
    "BedShape", "Motion",
    "gaussian", "semi_ellipse", "block", "shape_fourier",
    "instantaneous", "oscillating",
    "linear_translating_gaussian", "linear_moving_bed", "second_order_moving_bed",
    "shallow_water_amplitudes",
    "dispersion_wavenumber", "wavelength",
    "solitary_wave_speed", "solitary_wave_profile",
    "crest_trough",
]

G = 9.81
_KMAX_TOL = 1e-13       # relative size of |k F| / cosh(kh) at the k cut-off
_CHUNK = 2_000_000      # largest temporary array (elements) in the quadratures


# --------------------------------------------------------------------------
# Bed shapes
# --------------------------------------------------------------------------
class BedShape:
    """A bed shape: ``shape(s)`` is the height (m) at distance ``s`` from the
    body centre; ``half_width`` bounds its support; ``fourier(k)`` returns
    ``F(k) = int f(s) exp(-i k s) ds`` (analytic or accurate quadrature)."""

    def __init__(self, height, half_width, fourier, name="shape"):
        self._height = height
        self.half_width = float(half_width)
        self._fourier = fourier
        self.name = name

    def __call__(self, s):
        return self._height(np.asarray(s, dtype=float))

    def fourier(self, k):
        return self._fourier(np.asarray(k, dtype=float))

    def __repr__(self):
        return f"<BedShape {self.name}>"


def gaussian(amplitude, beta):
    """Gaussian hump ``f(s) = A exp(-beta s^2)`` (Michele et al. 2022).

    ``F(k) = A sqrt(pi / beta) exp(-k^2 / (4 beta))``. Unlike the C++ plug-in,
    which truncates the body where ``f < l0 / 2``, this one is not truncated.
    """
    A, beta = float(amplitude), float(beta)
    if beta <= 0:
        raise ValueError("beta must be > 0")
    return BedShape(lambda s: A * np.exp(-beta * s * s),
                    math.sqrt(math.log(1e13) / beta),   # f < 1e-13 A beyond
                    lambda k: (A * math.sqrt(math.pi / beta)
                               * np.exp(-k * k / (4 * beta))).astype(complex),
                    f"gaussian(A={A:g}, beta={beta:g})")


def semi_ellipse(length, height):
    """Semi-elliptical bump ``f(s) = height sqrt(1 - (2 s / length)^2)`` for
    ``|s| < length / 2`` (Lee, Yates & Wu 1989; the C++ ``semi_ellipse``).

    ``F(k) = pi a b J1(k a) / (k a)`` with ``a = length / 2``, evaluated as
    ``a b int_{-pi/2}^{pi/2} cos^2(th) exp(-i k a sin th) dth`` (substitution
    ``s = a sin th``): a smooth periodic integrand, so the trapezoid rule on
    enough points is exact to rounding."""
    a, b = 0.5 * float(length), float(height)
    if a <= 0 or b <= 0:
        raise ValueError("length and height must be > 0")

    def f(s):
        q = 2 * s / float(length)
        return np.where(np.abs(q) < 1, b * np.sqrt(np.clip(1 - q * q, 0, None)), 0.0)

    def F(k):
        k = np.asarray(k, dtype=float)
        n = int(max(64, 2 * np.max(np.abs(k), initial=0.0) * a + 64))
        th = (np.arange(2 * n) + 0.5) * (math.pi / (2 * n)) - 0.5 * math.pi  # midpoints
        w = a * b * (math.pi / (2 * n)) * np.cos(th) ** 2
        # the integrand over th in [-pi/2, pi/2] extends to a smooth
        # pi-periodic one (cos^2 and sin are continued by symmetry), so the
        # midpoint rule converges spectrally. Only the real part survives.
        out = np.empty(k.shape, dtype=complex)
        flat, res = k.ravel(), out.ravel()
        step = max(1, _CHUNK // th.size)
        for i in range(0, flat.size, step):
            kk = flat[i:i + step, None]
            res[i:i + step] = (w * np.cos(kk * a * np.sin(th))).sum(axis=1)
        return out

    return BedShape(f, a, F, f"semi_ellipse(L={2 * a:g}, b={b:g})")


def block(length, height):
    """Rectangular block ``f(s) = height`` for ``|s| <= length / 2`` (the C++
    ``block``). ``F(k) = 2 height sin(k L / 2) / k``."""
    w, hb = 0.5 * float(length), float(height)
    if w <= 0 or hb <= 0:
        raise ValueError("length and height must be > 0")
    return BedShape(lambda s: np.where(np.abs(s) <= w, hb, 0.0), w,
                    lambda k: (2 * hb * w * np.sinc(k * w / math.pi)).astype(complex),
                    f"block(L={2 * w:g}, h={hb:g})")


def shape_fourier(shape, k, half_width=None, n=None):
    """``F(k) = int f(s) exp(-i k s) ds`` of a bed shape.

    Uses ``shape.fourier`` if the shape has one, otherwise the trapezoid rule
    on ``n`` points over ``[-half_width, half_width]`` (``half_width`` from the
    shape or the argument). The default ``n`` puts at least 20 points per
    wavelength of the largest ``k`` and at least 4001 points; a shape with a
    jump or a kink converges only as ``O(ds^2)`` then."""
    k = np.asarray(k, dtype=float)
    if hasattr(shape, "fourier"):
        return np.asarray(shape.fourier(k), dtype=complex)
    hw = half_width if half_width is not None else getattr(shape, "half_width", None)
    if hw is None:
        raise ValueError("a plain callable shape needs half_width")
    kmax = float(np.max(np.abs(k), initial=0.0))
    if n is None:
        n = int(max(4001, math.ceil(2 * hw * kmax * 20 / (2 * math.pi)) + 1))
    s = np.linspace(-hw, hw, n)
    w = np.full(n, s[1] - s[0])
    w[[0, -1]] *= 0.5
    fw = np.asarray(shape(s), dtype=float) * w
    out = np.empty(k.shape, dtype=complex)
    flat, res = k.ravel(), out.ravel()
    step = max(1, _CHUNK // n)
    for i in range(0, flat.size, step):
        res[i:i + step] = np.exp(-1j * flat[i:i + step, None] * s) @ fw
    return out


# --------------------------------------------------------------------------
# Motions
# --------------------------------------------------------------------------
class Motion:
    """A motion law: ``displacement(t)`` = X(t) (m), ``velocity(t)`` = u(t)
    (m/s), both 0 for ``t <= 0``; ``breaks`` lists the times where the motion is
    not smooth; ``timescale`` is a time over which it changes appreciably;
    ``constant_speed`` = U marks u = U H(t) for all t, whose time integral
    :func:`linear_moving_bed` then takes in closed form."""

    def __init__(self, displacement, velocity, breaks=(), timescale=None, name="motion",
                 constant_speed=None):
        self.displacement = displacement
        self.velocity = velocity
        self.breaks = tuple(breaks)
        self.timescale = timescale
        self.name = name
        self.constant_speed = constant_speed

    def __repr__(self):
        return f"<Motion {self.name}>"


def instantaneous(speed):
    """Impulsive start to constant speed U: ``X = U t``, ``u = U`` for t > 0."""
    U = float(speed)
    return Motion(lambda t: np.where(np.asarray(t) > 0, U * np.asarray(t, dtype=float), 0.0),
                  lambda t: np.where(np.asarray(t) > 0, U, 0.0),
                  name=f"instantaneous(U={U:g})", constant_speed=U)


def oscillating(amplitude, period, phase=0.0):
    """Oscillating MSD (the C++ ``oscillating``):
    ``X(t) = X0 [sin(w t + phi) - sin(phi)]``, ``w = 2 pi / period``, for t > 0,
    so ``X(0) = 0`` and ``u(0+) = X0 w cos(phi)``."""
    X0, w, phi = float(amplitude), 2 * math.pi / float(period), float(phase)

    def X(t):
        t = np.asarray(t, dtype=float)
        return np.where(t > 0, X0 * (np.sin(w * t + phi) - math.sin(phi)), 0.0)

    def u(t):
        t = np.asarray(t, dtype=float)
        return np.where(t > 0, X0 * w * np.cos(w * t + phi), 0.0)

    return Motion(X, u, timescale=1.0 / w, name=f"oscillating(X0={X0:g}, T={period:g}, phi={phi:g})")


# --------------------------------------------------------------------------
# Linear theory
# --------------------------------------------------------------------------
def _omega(k, h, g):
    return np.sqrt(g * k * np.tanh(k * h))


def _sech(z):
    z = np.abs(z)
    e = np.exp(-z)
    return 2 * e / (1 + e * e)


def _kmax_from_envelope(envelope, k_hi):
    """Largest k at which envelope(k) >= _KMAX_TOL * max(envelope) on [0, k_hi]."""
    k = np.linspace(0.0, k_hi, 2001)
    e = np.abs(envelope(k))
    big = np.nonzero(e >= _KMAX_TOL * e.max())[0]
    return float(k[min(big[-1] + 1, k.size - 1)]) if big.size else float(k_hi)


def _n_k(k_max, x_extent):
    """Trapezoid points so that the x period 2 pi / dk is >= 2 x_extent."""
    dk = 2 * math.pi / (2.0 * x_extent)
    return int(max(257, math.ceil(k_max / dk) + 1))


def _trapezoid_k(k_max, n_k):
    k = np.linspace(0.0, k_max, n_k)
    w = np.full(n_k, k[1] - k[0])
    w[[0, -1]] *= 0.5
    return k, w


def linear_translating_gaussian(x, t, *, A, beta, h, u, x_c, g=G, k_max=None, n_k=None):
    """Linear free surface eta(x) (m) at time t over a Gaussian bed
    ``A exp(-beta (x - x_c - u t)^2)`` started from rest at t = 0 to speed u.

    Closed form of method.md section 10, with ``X = x - x_c`` measured from the
    INITIAL bump centre::

        eta = (u t / 2 pi) int_0^inf [k F / cosh kh] {
                  sin(kX + (omega - k u) t/2) sinc((omega + k u) t/2)
                + sin(kX - (omega + k u) t/2) sinc((k u - omega) t/2) } dk

    ``F(k) = A sqrt(pi / beta) exp(-k^2 / 4 beta)``. Trapezoid rule in k; the
    defaults for ``k_max`` and ``n_k`` adapt to beta, h, t and the x range (see
    the module notes). Returns zeros for ``t <= 0``.
    """
    x = np.asarray(x, dtype=float)
    if t <= 0 or u == 0:
        return np.zeros_like(x)
    c0 = math.sqrt(g * h)
    if k_max is None:
        k_max = _kmax_from_envelope(
            lambda k: k * np.exp(-k * k / (4 * beta)) * _sech(k * h),
            math.sqrt(4 * beta * math.log(1e15)) + 1.0)
    hw = math.sqrt(math.log(1e13) / beta)
    X = x - x_c
    if n_k is None:
        reach = max(c0, abs(u)) * t + hw + 10 * h
        n_k = _n_k(k_max, np.max(np.abs(X), initial=0.0) + reach)
    k, wk = _trapezoid_k(k_max, n_k)
    om = _omega(k, h, g)
    amp = wk * k * A * math.sqrt(math.pi / beta) * np.exp(-k * k / (4 * beta)) * _sech(k * h)
    p1, s1 = (om - k * u) * t / 2, amp * np.sinc((om + k * u) * t / (2 * math.pi))
    p2, s2 = -(om + k * u) * t / 2, amp * np.sinc((k * u - om) * t / (2 * math.pi))
    out = np.empty(X.shape)
    flat, res = X.ravel(), out.ravel()
    step = max(1, _CHUNK // n_k)
    for i in range(0, flat.size, step):
        kx = flat[i:i + step, None] * k
        res[i:i + step] = np.sin(kx + p1) @ s1 + np.sin(kx + p2) @ s2
    return out * (u * t / (2 * math.pi))


def _gauss_panels(t, n_panels, breaks=()):
    """Composite 8-point Gauss-Legendre nodes and weights on [0, t]."""
    edges = np.linspace(0.0, t, n_panels + 1)
    extra = [b for b in breaks if 0 < b < t]
    if extra:
        edges = np.unique(np.concatenate([edges, extra]))
    xg, wg = np.polynomial.legendre.leggauss(8)
    a, b = edges[:-1, None], edges[1:, None]
    nodes = 0.5 * (a + b) + 0.5 * (b - a) * xg
    weights = 0.5 * (b - a) * wg
    return nodes.ravel(), weights.ravel()


def linear_moving_bed(x, t, *, shape, h, x_c, displacement=None, velocity=None, motion=None,
                      g=G, half_width=None, k_max=None, n_k=None, n_panels=None,
                      breaks=None, timescale=None):
    """Linear free surface eta(x) (m) at time t over a bed ``shape`` moved
    rigidly by ``X(tau)`` from its initial centre ``x_c`` (at rest for tau <= 0).

    ``eta_hat(k, t) = -i k F(k) / cosh(kh) e^{-i k x_c}
    int_0^t u(tau) e^{-i k X(tau)} cos(omega (t - tau)) dtau`` (the bed time
    derivative of method.md section 10 written out), and
    ``eta = (1/pi) Re int_0^inf eta_hat e^{i k x} dk`` (real bed: Hermitian).

    shape: a :class:`BedShape` (``gaussian``, ``semi_ellipse``, ``block``) or a
        callable f(s) with ``half_width`` given; F(k) by quadrature then.
    displacement, velocity: callables X(tau), u(tau) (X(0) = 0, u = dX/dtau),
        or ``motion`` = a :class:`Motion` (``instantaneous``, ``oscillating``).
    The tau integral is exact for a motion with ``constant_speed``
    (``instantaneous``); otherwise it uses 8-point Gauss-Legendre panels
    (nodes avoid the impulsive start at tau = 0); the default panel count keeps the largest
    phase rate ``omega(k_max) + k_max max|u|`` below 2 rad per panel and puts
    at least 8 panels per ``timescale`` of the motion; ``breaks`` are times
    where the motion is not smooth (panel edges are put there).
    """
    x = np.asarray(x, dtype=float)
    speed = None
    if motion is not None:
        if displacement is None and velocity is None:
            speed = getattr(motion, "constant_speed", None)
        displacement = displacement or motion.displacement
        velocity = velocity or motion.velocity
        breaks = motion.breaks if breaks is None else breaks
        timescale = motion.timescale if timescale is None else timescale
    if displacement is None or velocity is None:
        raise ValueError("give displacement and velocity, or motion")
    breaks = () if breaks is None else breaks
    if t <= 0:
        return np.zeros_like(x)
    c0 = math.sqrt(g * h)
    hw = half_width if half_width is not None else getattr(shape, "half_width", None)
    if hw is None:
        raise ValueError("a plain callable shape needs half_width")

    def F(k):
        return shape_fourier(shape, k, half_width=hw)

    if k_max is None:
        k_hi = math.log(2 / _KMAX_TOL) / h     # 1/cosh(kh) alone is below tol
        k_max = _kmax_from_envelope(lambda k: k * np.abs(F(k)) * _sech(k * h), k_hi)
    # motion sampled on a fine grid: travel, speed range
    ts = np.linspace(0.0, t, 4097)[1:]
    Xs = np.asarray(displacement(ts), dtype=float) * np.ones_like(ts)
    us = np.asarray(velocity(ts), dtype=float) * np.ones_like(ts)
    travel, umax = float(np.max(np.abs(Xs), initial=0.0)), float(np.max(np.abs(us), initial=0.0))
    if umax == 0:
        return np.zeros_like(x)
    X = x - x_c
    if n_k is None:
        reach = max(c0 * t, travel) + hw + 10 * h
        n_k = _n_k(k_max, np.max(np.abs(X), initial=0.0) + reach)
    k, wk = _trapezoid_k(k_max, n_k)
    om = _omega(k, h, g)
    if speed is not None:
        I = _constant_speed_integral(k, om, speed, t)
    else:
        I = _tau_quadrature(k, om, t, displacement, velocity, k_max, umax, h, g,
                            n_panels, timescale, breaks)
    coef = wk * (-1j) * k * F(k) * _sech(k * h) * I / math.pi
    out = np.empty(X.shape)
    flat, res = X.ravel(), out.ravel()
    step = max(1, _CHUNK // n_k)
    for i in range(0, flat.size, step):
        res[i:i + step] = (np.exp(1j * flat[i:i + step, None] * k) @ coef).real
    return out


def _constant_speed_integral(k, om, U, t):
    """I(k) = int_0^t U e^{-i k U tau} cos(omega (t - tau)) dtau in closed form
    (the sinc form of method.md section 10): cos z = (e^{iz} + e^{-iz}) / 2 and
    int_0^t e^{-i a tau} dtau = t e^{-i a t / 2} sinc(a t / 2)."""
    def int_exp(a):
        return t * np.exp(-0.5j * a * t) * np.sinc(a * t / (2 * math.pi))
    return 0.5 * U * (np.exp(1j * om * t) * int_exp(k * U + om) + np.exp(-1j * om * t) * int_exp(k * U - om))


def _tau_quadrature(k, om, t, displacement, velocity, k_max, umax, h, g, n_panels, timescale, breaks):
    """I(k) = int_0^t u e^{-i k X} cos(omega (t - tau)) dtau by Gauss panels."""
    if n_panels is None:
        rate = float(_omega(k_max, h, g)) + k_max * umax
        n_panels = int(max(16, math.ceil(rate * t / 2.0)))
        if timescale:
            n_panels = max(n_panels, int(math.ceil(8 * t / timescale)))
    tau, wt = _gauss_panels(t, n_panels, breaks)
    Xt = np.asarray(displacement(tau), dtype=float) * np.ones_like(tau)
    ut = np.asarray(velocity(tau), dtype=float) * np.ones_like(tau) * wt
    I = np.empty(k.size, dtype=complex)
    step = max(1, _CHUNK // tau.size)
    for i in range(0, k.size, step):   # chunked over k
        kk, oo = k[i:i + step, None], om[i:i + step, None]
        I[i:i + step] = (np.exp(-1j * kk * Xt) * np.cos(oo * (t - tau))) @ ut
    return I


def shallow_water_amplitudes(Fr, A):
    """Long-wave (kh -> 0) amplitudes of the linear response to a bed bump of
    height A started impulsively to Froude number ``Fr = u / sqrt(g h)``.

    Returns ``(bound, right, left)``: the bound wave over the body
    ``Fr^2 / (Fr^2 - 1) A`` (a depression for Fr < 1), the free wave ahead
    ``Fr / (2 (1 - Fr)) A`` and the free wave behind ``-Fr / (2 (1 + Fr)) A``
    (for u > 0; they sum to zero, as the surface starts flat). Each wave has the
    bed profile's shape. From ``eta_tt - g h eta_xx = b_tt`` with ``eta = 0``,
    ``eta_t = b_t`` at t = 0+. Singular at Fr = 1.
    """
    Fr = float(Fr)
    return (Fr * Fr / (Fr * Fr - 1) * A, Fr / (2 * (1 - Fr)) * A, -Fr / (2 * (1 + Fr)) * A)


# --------------------------------------------------------------------------
# Second-order theory
# --------------------------------------------------------------------------
def second_order_moving_bed(x, t, *, shape, h, x_c, motion, g=G, parts=False,
                            half_width=None, k_max=None, length=None, n_x=None,
                            n_panels=None, breaks=None, timescale=None):
    """Free surface to second order in the bed amplitude, ``eta = eta1 + eta2``
    (m), over a bed ``shape`` moved rigidly by ``motion`` (a :class:`Motion`)
    from its initial centre ``x_c``, the water at rest for t <= 0.

    Problem: inviscid irrotational flow, phi harmonic in b < y < h + eta; bed
    ``phi_y = b_t + b_x phi_x`` on y = b; surface ``eta_t + phi_x eta_x = phi_y``
    and ``phi_t + |grad phi|^2 / 2 + g eta = 0`` (p = 0) on y = h + eta. With
    ``phi = phi1 + phi2``, ``eta = eta1 + eta2`` (order n in b) and the
    conditions Taylor-expanded about y = 0 and y = h (``phi1_yy = -phi1_xx``)::

        order 1: phi1_y(0) = b_t,  eta1_t = phi1_y(h),  phi1_t(h) = -g eta1
        order 2: phi2_y(0) = (b phi1_x(0))_x,  eta2_t = phi2_y(h) - (eta1 phi1_x(h))_x,
                 phi2_t(h) + eta1 phi1_yt(h) + |grad phi1|^2(h) / 2 + g eta2 = 0

    Fourier in x: ``phi_hat = alpha cosh ky + beta sinh(ky) / k`` with the bed
    flux beta, so ``phi_y(h) = k T psi + beta / cosh kh`` (``psi = phi_hat(h)``,
    ``T = tanh kh``) and ``phi1_x(0) = i k psi1 / cosh kh - i T b_t_hat``. The
    second order carries ``Phi2 = psi2 + eta1 w1``, the second-order part of
    phi(h + eta), instead of psi2: with ``u1 = phi1_x(h)``, ``w1 = phi1_y(h) =
    eta1_t`` the term eta1 phi1_yt(h) drops out (its b_tt is a delta at an
    impulsive start and needs the acceleration otherwise), leaving per mode::

        eta_n_t = k T Phi_n + S_n,   Phi_n_t = -g eta_n + R_n
        S_1 = b_t_hat / cosh kh,     R_1 = 0
        S_2 = i k FT[b phi1_x(0)] / cosh kh - k T FT[eta1 w1] - i k FT[eta1 u1]
        R_2 = FT[(w1^2 - u1^2) / 2]

    S_2 carries a factor k (x derivatives) and k T Phi vanishes at k = 0, so
    ``int eta2 dx = 0``: the rigid body displaces no net volume, exactly, at
    every order. Neglected: viscosity,
    surface tension, O(b^3). A bed with a jump (``block``) makes b_x a delta
    and the bed term diverge logarithmically with ``k_max``; a semi-ellipse
    converges, slowly.

    Numerics. Each forcing is known from the order below, so each mode is
    advanced exactly: the rotation at omega plus the Duhamel integral of the
    forcing on 8-point Gauss-Legendre panels (at most 2 rad of the fastest
    phase ``omega(2 k_max) + 2 (omega(k_max) + k_max max|u|)``, at least 8 per
    ``timescale``; edges at 0, the output times and ``breaks``). First-order
    values at the nodes come from Gauss nodes on [panel start, node], i.e. the
    linear theory of :func:`linear_moving_bed`. The surface starts flat with
    psi = 0 at t = 0+ (an impulse cannot change phi where p = 0), so a jump of
    u at t = 0 only needs no node there. Quadratic products are taken on a
    periodic grid of period ``length`` (default: the x range and the region
    the waves, ``sqrt(g h) t``, and the body can have reached, plus 20 h on
    each side), first-order fields cut at ``k_max`` (where ``k |F(k)|`` falls
    below 1e-13 of its maximum, at most where sech(kh) does), and grid
    Nyquist above ``2 k_max``, so the products are alias-free (padding, no
    truncation). ``n_x`` overrides the grid size, ``n_panels`` the panels.

    t: a time (returns eta at x) or a sequence (returns an array per time,
    one integration). ``parts=True`` returns ``(eta1, eta2)``.
    """
    x = np.asarray(x, dtype=float)
    times = np.asarray(t, dtype=float)
    scalar = times.ndim == 0
    times = np.atleast_1d(times)
    zeros = np.zeros(times.shape + x.shape)
    tmax = float(np.max(times, initial=0.0))
    disp, vel = motion.displacement, motion.velocity
    breaks = motion.breaks if breaks is None else breaks
    timescale = motion.timescale if timescale is None else timescale
    hw = half_width if half_width is not None else getattr(shape, "half_width", None)
    if hw is None:
        raise ValueError("a plain callable shape needs half_width")
    ts = np.linspace(0.0, max(tmax, 0.0), 4097)[1:]
    Xs = np.asarray(disp(ts), dtype=float) * np.ones_like(ts)
    umax = float(np.max(np.abs(np.asarray(vel(ts), dtype=float) * np.ones_like(ts)), initial=0.0))

    def done(e1, e2):
        e1, e2 = (e[0] for e in (e1, e2)) if scalar else (e1, e2)
        return (e1, e2) if parts else e1 + e2

    if tmax <= 0 or umax == 0:
        return done(zeros, zeros.copy())

    def F(k):
        return shape_fourier(shape, k, half_width=hw)

    if k_max is None:
        k_max = _kmax_from_envelope(lambda k: k * np.abs(F(k)), math.log(2 / _KMAX_TOL) / h)
    c0 = math.sqrt(g * h)
    if length is None:
        lo = min(float(np.min(x, initial=x_c)), x_c + float(Xs.min()) - c0 * tmax - hw)
        hi = max(float(np.max(x, initial=x_c)), x_c + float(Xs.max()) + c0 * tmax + hw)
        length = hi - lo + 40 * h
    if n_x is None:
        n_x = _fft_size(2 * k_max * length / math.pi + 4)
    n, dx = int(n_x), length / n_x
    k = 2 * math.pi / length * np.arange(n // 2 + 1)
    om = _omega(k, h, g)
    sech = _sech(k * h)
    Fk = np.where(k <= k_max, F(k), 0.0) * np.exp(-1j * k * x_c)

    def bed(tau):   # b_hat, b_t_hat at times tau (any shape) -> (..., modes)
        Xt = np.asarray(disp(tau), dtype=float) * np.ones_like(tau)
        ut = np.asarray(vel(tau), dtype=float) * np.ones_like(tau)
        b = Fk * np.exp(-1j * k * Xt[..., None])
        return b, -1j * k * ut[..., None] * b

    def rotate(dt, e, p):   # exact free evolution: e_t = k T p, p_t = -g e
        c, s = np.cos(om * dt), np.sin(om * dt)
        return c * e + (om / g) * s * p, c * p - g * dt * np.sinc(om * dt / math.pi) * e

    xg, wg = np.polynomial.legendre.leggauss(8)

    def first_order(e, p, a, tau):   # state at a -> state at the times tau
        d = tau - a
        s = a + 0.5 * d[:, None] * (1 + xg)
        _, bt = bed(s)
        f = bt * sech * (0.5 * d[:, None] * wg)[..., None]
        lag = (tau[:, None] - s)[..., None]
        e_free, p_free = rotate(d[:, None], e, p)
        return (e_free + (np.cos(om * lag) * f).sum(axis=1),
                p_free - (g * lag * np.sinc(om * lag / math.pi) * f).sum(axis=1))

    if n_panels is None:
        rate = float(_omega(2 * k_max, h, g) + 2 * (_omega(k_max, h, g) + k_max * umax))
        n_panels = int(max(16, math.ceil(rate * tmax / 2.0)))
        if timescale:
            n_panels = max(n_panels, int(math.ceil(8 * tmax / timescale)))
    out_t = np.unique(times[times > 0])
    edges = np.unique(np.concatenate([np.linspace(0.0, tmax, n_panels + 1), out_t,
                                      [b for b in breaks if 0 < b < tmax]]))
    e1 = p1 = e2 = p2 = np.zeros(k.size, dtype=complex)
    saved = {}
    for a, b in zip(edges[:-1], edges[1:]):
        tau = 0.5 * (a + b) + 0.5 * (b - a) * xg
        E1, P1 = first_order(e1, p1, a, np.append(tau, b))
        bh, bth = bed(tau)
        S, R = _quadratic_forcing(E1[:-1], P1[:-1], bh, bth, k, h, n, dx)
        wS, wR = rotate((b - tau)[:, None], S * (0.5 * (b - a) * wg)[:, None],
                        R * (0.5 * (b - a) * wg)[:, None])
        e2, p2 = rotate(b - a, e2, p2)
        e1, p1, e2, p2 = E1[-1], P1[-1], e2 + wS.sum(axis=0), p2 + wR.sum(axis=0)
        if b in out_t:
            saved[b] = (e1, e2)
    # eta(x) = (1 / L) sum over all modes = (2 / L) Re sum_{k >= 0} w eta_hat e^{ikx}
    wk = np.full(k.size, 2.0 / length)
    wk[0] *= 0.5
    if n % 2 == 0:
        wk[-1] *= 0.5
    coef = np.array([saved[s][i] * wk for s in out_t for i in (0, 1)]).T
    vals = np.empty(x.shape + (coef.shape[1],))
    flat, res = x.ravel(), vals.reshape(-1, coef.shape[1])
    step = max(1, _CHUNK // k.size)
    for i in range(0, flat.size, step):
        res[i:i + step] = (np.exp(1j * flat[i:i + step, None] * k) @ coef).real
    e1s, e2s = zeros, zeros.copy()
    for j, s in enumerate(times):
        if s > 0:
            m = int(np.searchsorted(out_t, s))
            e1s[j], e2s[j] = vals[..., 2 * m], vals[..., 2 * m + 1]
    return done(e1s, e2s)


def _quadratic_forcing(e1, p1, b, bt, k, h, n, dx):
    """Second-order forcing ``(S_2, R_2)`` of :func:`second_order_moving_bed`
    from first-order Fourier amplitudes eta1, psi1 and the bed b_hat, b_t_hat
    (continuous-transform convention, rows = instants), by products on the
    periodic grid of n points, spacing dx: alias-free, hence exact, when the
    inputs vanish above k_max and the grid Nyquist exceeds 2 k_max."""
    sech, kT, ik = _sech(k * h), k * np.tanh(k * h), 1j * k

    def grid(f):
        return np.fft.irfft(f, n, axis=-1) / dx

    def hat(f):
        return np.fft.rfft(f, axis=-1) * dx

    eta1, u1 = grid(e1), grid(ik * p1)
    w1 = grid(kT * p1 + sech * bt)
    ub = grid(ik * sech * p1 - 1j * np.tanh(k * h) * bt)
    S = ik * sech * hat(grid(b) * ub) - kT * hat(eta1 * w1) - ik * hat(eta1 * u1)
    return S, hat(0.5 * (w1 * w1 - u1 * u1))


def _fft_size(n_min):
    """Smallest even 5-smooth integer >= n_min (fast FFT sizes)."""
    n = max(8, int(math.ceil(n_min)))
    n += n % 2
    while True:
        m = n
        for p in (2, 3, 5):
            while m % p == 0:
                m //= p
        if m == 1:
            return n
        n += 2


# --------------------------------------------------------------------------
# Dispersion relation
# --------------------------------------------------------------------------
def dispersion_wavenumber(omega, h, g=G):
    """Wavenumber k (1/m) with ``omega^2 = g k tanh(k h)``, vectorised.

    Newton on ``y tanh y = omega^2 h / g`` (y = k h) from Eckart's
    approximation; converges to rounding for every kh. ``omega = 0`` gives 0;
    the sign of omega is ignored.
    """
    om = np.abs(np.asarray(omega, dtype=float))
    K = om * om * h / g
    with np.errstate(divide="ignore", invalid="ignore"):
        y = np.where(K > 0, K / np.sqrt(np.tanh(np.maximum(K, 1e-300))), 0.0)
        y = np.where(K < 1e-8, np.sqrt(K), y)    # shallow: y^2 ~ K
        for _ in range(50):
            th = np.tanh(y)
            s = _sech(y)
            fp = th + y * s * s
            dy = np.where(fp > 0, (y * th - K) / np.where(fp > 0, fp, 1.0), 0.0)
            y = np.maximum(y - dy, 0.5 * y)
            if np.all(np.abs(dy) <= 1e-15 * np.maximum(y, 1e-300)):
                break
    k = y / h
    return float(k) if np.ndim(k) == 0 else k


def wavelength(period, h, g=G):
    """Linear wavelength (m) of waves of the given period (s) in depth h."""
    return 2 * np.pi / dispersion_wavenumber(2 * np.pi / np.asarray(period, dtype=float), h, g)


# --------------------------------------------------------------------------
# KdV solitary wave
# --------------------------------------------------------------------------
def solitary_wave_speed(a, h, g=G, order=1):
    """Solitary wave speed for amplitude a, with e = a / h: order 1 is KdV's
    ``sqrt(g h) (1 + e / 2)``; order 2 is Laitone's (1960) second
    approximation ``sqrt(g h) (1 + e / 2 - 3 e^2 / 20)`` (c^2 / gh = 1 + e -
    e^2 / 20 to that order), which KdV overestimates by about 0.15 e^2 of
    sqrt(g h): 2 % at a/h = 0.4; order 3 is Grimshaw's (1971) third
    approximation, which adds ``3 e^3 / 56`` (c^2 / gh = 1 + e - e^2 / 20 -
    3 e^3 / 70), 0.6 % above Laitone's at a/h = 0.5; ``order="exact"`` solves
    the potential-flow problem itself (:func:`exact_solitary_froude`): 0.29 %
    above Laitone's and 0.33 % below Grimshaw's at a/h = 0.52."""
    e = a / h
    if order == "exact":
        return math.sqrt(g * h) * exact_solitary_froude(e)
    terms = {1: 1 + e / 2, 2: 1 + e / 2 - 3 * e * e / 20, 3: 1 + e / 2 - 3 * e * e / 20 + 3 * e ** 3 / 56}
    if order not in terms:
        raise ValueError(f"order = {order}: 1 (KdV), 2 (Laitone), 3 (Grimshaw) or 'exact'")
    return math.sqrt(g * h) * terms[order]


_froude_cache: dict = {}


def exact_solitary_froude(e, *, modes=100):
    """Froude number c / sqrt(g h) of the steady solitary wave of amplitude
    e = a / h in potential flow (no approximation in e), for 0 < e <= 0.7.

    Rienecker & Fenton's (1981) Fourier method on a periodic wave long enough
    that its trough is still water: a period of 25 / kappa depths, kappa =
    sqrt(3 e / 4), where the tail, which falls as exp(-2 kappa x), is 1e-11
    of a at half the period. In the
    wave's frame the stream function is ``B0 y + sum_j B_j sinh(j k y) /
    cosh(j k) cos(j k x)`` (depth and g scaled to 1), and Newton's method
    makes the surface a streamline on which Bernoulli's constant holds at
    ``modes + 1`` points over half a period, with the mean depth and the
    height given. The height is continued from small amplitude and adjusted
    until the crest stands e above the trough's depth; the speed is the
    bed's velocity under the trough, over the square root of that depth.
    Converged to 1e-7 in the speed at the default (checked against twice the
    modes)."""
    if not 0 < e <= 0.7:
        raise ValueError(f"e = a/h = {e}: the exact solitary wave is computed for 0 < e <= 0.7")
    key = (round(float(e), 10), modes)
    if key in _froude_cache:
        return _froude_cache[key]
    n = modes
    period = 25 / math.sqrt(0.75 * e)
    k = 2 * math.pi / period
    x = np.arange(n + 1) * period / (2 * n)
    kj = k * np.arange(1, n + 1)
    cos_m, sin_m = np.cos(np.outer(x, kj)), np.sin(np.outer(x, kj))
    trap = np.ones(n + 1)
    trap[0] = trap[-1] = 0.5
    damp = 1 + np.exp(-2 * kj)

    def flow(eta, b0, b):
        # sinh(k_j y) / cosh(k_j) and cosh(k_j y) / cosh(k_j) without overflow
        up, down = np.exp(kj * (eta[:, None] - 1)), np.exp(-kj * (eta[:, None] + 1))
        sh, ch = (up - down) / damp, (up + down) / damp
        return b0 * eta + (sh * cos_m) @ b, b0 + (kj * ch * cos_m) @ b, (kj * sh * sin_m) @ b, sh, ch

    def residual(z, height):
        eta, b0, b, q, r = z[:n + 1], z[n + 1], z[n + 2:2 * n + 2], z[2 * n + 2], z[2 * n + 3]
        psi, u, v, _, _ = flow(eta, b0, b)
        return np.concatenate([psi - q, 0.5 * (u * u + v * v) + eta - r,
                               [trap @ eta / n - 1, eta[0] - eta[-1] - height]])

    def solve(z, height):
        rows = np.arange(n + 1)
        for _ in range(40):
            res = residual(z, height)
            if np.abs(res).max() < 1e-12:
                return z
            eta, b0, b = z[:n + 1], z[n + 1], z[n + 2:2 * n + 2]
            _, u, v, sh, ch = flow(eta, b0, b)
            psi_b, u_b, v_b = sh * cos_m, kj * ch * cos_m, kj * sh * sin_m
            jac = np.zeros((res.size, z.size))
            # Point m's two equations depend on eta_m alone among the surface
            # heights: one shift of them all gives the diagonal.
            step = 1e-7
            shifted = residual(np.concatenate([eta + step, z[n + 1:]]), height)
            jac[rows, rows] = (shifted[:n + 1] - res[:n + 1]) / step
            jac[n + 1 + rows, rows] = (shifted[n + 1:2 * n + 2] - res[n + 1:2 * n + 2]) / step
            jac[:n + 1, n + 1], jac[n + 1:2 * n + 2, n + 1] = eta, u
            jac[:n + 1, n + 2:2 * n + 2] = psi_b
            jac[n + 1:2 * n + 2, n + 2:2 * n + 2] = u[:, None] * u_b + v[:, None] * v_b
            jac[:n + 1, 2 * n + 2], jac[n + 1:2 * n + 2, 2 * n + 3] = -1, -1
            jac[2 * n + 2, :n + 1] = trap / n
            jac[2 * n + 3, 0], jac[2 * n + 3, n] = 1, -1
            z = z + np.linalg.solve(jac, -res)
        raise RuntimeError(f"exact_solitary_froude: Newton did not converge at e = {e}")

    def amplitude(z):
        return (z[0] - z[n]) / z[n]

    # Start from a low KdV wave, then raise the height.
    a0 = 0.05
    kappa = math.sqrt(0.75 * a0)
    trough = 1 - 2 * a0 / kappa / period
    eta = trough + a0 / np.cosh(kappa * x) ** 2
    c = math.sqrt(trough) * (1 + a0 / 2)
    psi0, _, _, sh, _ = flow(eta, -c, np.zeros(n))
    b = np.linalg.lstsq(sh * cos_m, -c * trough - psi0, rcond=None)[0]
    _, u, v, _, _ = flow(eta, -c, b)
    z = np.concatenate([eta, [-c], b, [-c * trough, np.mean(0.5 * (u * u + v * v) + eta)]])
    heights = list(np.arange(a0, 0.97 * e, 0.05)) + [0.97 * e]
    for height in heights:
        z = solve(z, height)
    h1, e1 = heights[-1], amplitude(z)
    h2 = h1 * e / e1
    z = solve(z, h2)
    for _ in range(8):  # secant on the height for the amplitude
        e2 = amplitude(z)
        if abs(e2 - e) < 1e-11:
            break
        h1, e1, h2 = h2, e2, h2 + (e - e2) * (h2 - h1) / (e2 - e1)
        z = solve(z, h2)
    bed_velocity = z[n + 1] + (kj / np.cosh(kj) * np.cos(kj * x[-1])) @ z[n + 2:2 * n + 2]
    froude = float(-bed_velocity / math.sqrt(z[n]))
    _froude_cache[key] = froude
    return froude


def solitary_wave_profile(x, t, *, a, h, x0, g=G):
    """KdV solitary wave ``a sech^2(sqrt(3 a / (4 h^3)) (x - x0 - c t))``, c from
    :func:`solitary_wave_speed`; the crest is at ``x0`` at t = 0."""
    x = np.asarray(x, dtype=float)
    kappa = math.sqrt(3 * a / (4 * h ** 3))
    return a * _sech(kappa * (x - x0 - solitary_wave_speed(a, h, g) * t)) ** 2


# --------------------------------------------------------------------------
# Profiles
# --------------------------------------------------------------------------
def crest_trough(x, eta, window=None):
    """``(max, x at max, min, x at min)`` of the samples ``eta(x)`` with
    ``window[0] <= x <= window[1]`` (all samples if window is None). Sample
    values, no interpolation between samples."""
    x, eta = np.asarray(x, dtype=float), np.asarray(eta, dtype=float)
    sel = np.ones(x.shape, bool) if window is None else (x >= window[0]) & (x <= window[1])
    if not sel.any():
        raise ValueError("no samples in the window")
    xs, es = x[sel], eta[sel]
    i, j = int(np.argmax(es)), int(np.argmin(es))
    return float(es[i]), float(xs[i]), float(es[j]), float(xs[j])
