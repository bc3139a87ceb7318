"""Fully nonlinear potential flow over a moving bed in a walled tank (numpy only).

The reference that second-order theory approximates: inviscid irrotational
flow with the exact free-surface conditions, solved by a boundary-element
method with Lagrangian surface nodes (the mixed Eulerian-Lagrangian scheme of
Longuet-Higgins & Cokelet 1976). Conventions as in :mod:`mpe.reference`: flat
bed y = 0, still surface y = h, the bed raised by ``f(x - x_c - X(t))``,
walls at ``x0`` and ``x0 + length`` (the tank of the case), water at rest for
t <= 0.

Each stage solves Laplace's equation for the velocity potential on the
closed contour bed -> right wall -> surface -> left wall (counter-clockwise,
straight elements with linear phi and dphi/dn; the element integrals of
ln r and its normal derivative in closed form, so near and singular
elements cost as much as far ones). Known: phi on the surface; dphi/dn on
the bed (its normal velocity, ``-b_t / sqrt(1 + b_x^2)``) and on the walls
(0). A corner is one collocation point with a flux on each side. The
surface nodes then move with the fluid, Dx/Dt = grad phi, and carry
Dphi/Dt = |grad phi|^2 / 2 - g (y - h) (Bernoulli with p = 0); classical RK4
in time. The tangential derivative along the surface is a fourth-order
difference in the node index. The corner nodes slide on the walls.
"""
import math

import numpy as np

G = 9.81


def _influence(px, py, nxt):
    """Influence matrices of the contour's straight elements (point j ->
    point nxt[j]) on its points: ``H[i, j]`` and ``G[i, j]`` for the start
    and end node of element j, the integrals of dG/dn and G = -ln(r) / 2 pi
    times the linear shape functions (closed form)."""
    ex, ey = px[nxt] - px, py[nxt] - py
    L = np.hypot(ex, ey)
    tx, ty = ex / L, ey / L                           # outward normal (ty, -tx): right of the tangent
    rx = px[None, :] - px[:, None]                    # from point i to point j
    ry = py[None, :] - py[:, None]
    r0 = rx * rx + ry * ry
    with np.errstate(divide="ignore"):
        l0 = np.log(np.where(r0 > 0, r0, 1.0))       # 0 log 0 = 0 below
    r1, l1 = np.roll(r0, -1, axis=1), np.roll(l0, -1, axis=1)   # nxt[j] = j + 1 (mod m)
    at = rx * tx + ry * ty                            # u at the start node
    dn = rx * ty - ry * tx                            # distance from the element's line
    u1 = at + L
    dn2 = dn * dn
    theta = np.arctan2(dn * L, at * u1 + dn2)         # int dn / r^2 du
    h_end = (0.5 * dn * (l1 - l0) - at * theta) / L   # int u dn / r^2 du, the N2 part
    k0 = 0.5 * (u1 * l1 - at * l0) - L + dn * theta   # int ln r du
    k1 = 0.25 * (r1 * l1 - r0 * l0 - u1 * u1 + at * at)  # int u ln r du
    g_end = (k1 - at * k0) / L
    c = -1.0 / (2 * math.pi)
    return c * (theta - h_end), c * h_end, c * (k0 - g_end), c * g_end


def _d_index(f):
    """df/dj along the node index, fourth order (one-sided at the ends)."""
    d = np.empty_like(f)
    d[2:-2] = (f[:-4] - 8 * f[1:-3] + 8 * f[3:-1] - f[4:]) / 12
    d[:2] = (-25 * f[:2] + 48 * f[1:3] - 36 * f[2:4] + 16 * f[3:5] - 3 * f[4:6]) / 12
    d[-2:] = (25 * f[-2:] - 48 * f[-3:-1] + 36 * f[-4:-2] - 16 * f[-5:-3] + 3 * f[-6:-4]) / 12
    return d


class _Tank:
    """The contour and its linear system for one state of the surface."""

    def __init__(self, *, shape, h, x_c, motion, x0, length, g, dx, wall_nodes):
        self.shape, self.h, self.x_c, self.motion, self.g = shape, h, x_c, motion, g
        n = max(8, int(round(length / dx)))
        self.xb = x0 + length * np.arange(n + 1) / n          # bed nodes, left to right
        self.nw = wall_nodes

    def bed(self, t):
        X, U = float(self.motion.displacement(t)), float(self.motion.velocity(t))
        s = self.xb - self.x_c - X
        e = 1e-6
        f = np.asarray(self.shape(s), dtype=float)
        fs = (np.asarray(self.shape(s + e), dtype=float) - np.asarray(self.shape(s - e), dtype=float)) / (2 * e)
        flux = fs * U / np.sqrt(1 + fs * fs)                # dphi/dn = -b_t / |(b_x, -1)|, b_t = -U f'
        return f, flux

    def solve(self, t, xs, ys, phis):
        """dphi/dn at the surface nodes (``xs`` from right to left, first and
        last on the walls) for surface potential ``phis``."""
        yb, qb = self.bed(t)
        nb, nw, ns = self.xb.size, self.nw, xs.size
        # right wall, bottom to top, and left wall, top to bottom (interior nodes)
        fr = np.arange(1, nw + 1) / (nw + 1)
        xr, yr = np.full(nw, self.xb[-1]), yb[-1] + fr * (ys[0] - yb[-1])
        xl, yl = np.full(nw, self.xb[0]), ys[-1] + fr * (yb[0] - ys[-1])
        px = np.concatenate([self.xb, xr, xs, xl])
        py = np.concatenate([yb, yr, ys, yl])
        m = px.size
        nxt = np.roll(np.arange(m), -1)
        hs, he, gs, ge = _influence(px, py, nxt)
        H = np.zeros((m, m))
        idx = np.arange(m)
        H[:, idx] += hs
        H[:, nxt] += he
        np.fill_diagonal(H, 0.0)
        np.fill_diagonal(H, -H.sum(axis=1))                # a constant phi carries no flux
        s0 = nb + nw                                       # first surface point
        surf = np.arange(s0, s0 + ns)
        surf_el = surf[:-1]                                # elements along the surface
        # known fluxes: the bed's on bed elements, 0 on the walls
        q_start = np.zeros(m)
        q_end = np.zeros(m)
        q_start[:nb - 1], q_end[:nb - 1] = qb[:-1], qb[1:]
        rhs_known = gs @ q_start + ge @ q_end
        neumann = np.setdiff1d(idx, surf)
        A = np.empty((m, m))
        A[:, :neumann.size] = H[:, neumann]
        Gsurf = np.zeros((m, ns))
        Gsurf[:, :-1] += gs[:, surf_el]
        Gsurf[:, 1:] += ge[:, surf_el]
        A[:, neumann.size:] = -Gsurf
        rhs = rhs_known - H[:, surf] @ phis
        sol = np.linalg.solve(A, rhs)
        return sol[neumann.size:]

    def rates(self, t, xs, ys, phis):
        q = self.solve(t, xs, ys, phis)
        dxj, dyj, dpj = _d_index(xs), _d_index(ys), _d_index(phis)
        ds = np.hypot(dxj, dyj)
        tx, ty = dxj / ds, dyj / ds
        nx, ny = ty, -tx
        ps = dpj / ds
        u = ps * tx + q * nx
        v = ps * ty + q * ny
        u[[0, -1]] = 0.0                                   # the corner nodes slide on the walls
        dphi = 0.5 * (u * u + v * v) - self.g * (ys - self.h)
        return u, v, dphi


def fully_nonlinear_moving_bed(x, t, *, shape, h, x_c, motion, x0, length, g=G,
                               dx=None, dt=None, wall_nodes=None, volume=False):
    """Free surface eta (m) at positions ``x`` and time ``t`` (or a sequence
    of times: an array per time, one integration) of fully nonlinear
    potential flow over a bed ``shape`` moved by ``motion`` (see
    :mod:`mpe.reference`) in a tank with walls at ``x0`` and ``x0 + length``.
    ``x=None`` returns the surface nodes instead, ``(x, eta)`` sorted by x,
    one pair per time.

    ``dx`` is the element length along bed and surface (default h / 20),
    ``dt`` the RK4 step (default sqrt(dx / g), about a quarter of the
    period of the shortest wave the surface elements carry, 2 dx long:
    inside RK4's stability limit, so no smoothing is needed), ``wall_nodes`` the
    interior nodes on each wall (default h / dx). ``volume=True`` also
    returns the water volume at each time minus the initial one (m^2), a
    check of the discretisation: the bed displaces none.
    """
    times = np.atleast_1d(np.asarray(t, dtype=float))
    dx = h / 20 if dx is None else float(dx)
    dt = math.sqrt(dx / g) if dt is None else float(dt)
    nw = int(round(h / dx)) if wall_nodes is None else int(wall_nodes)
    tank = _Tank(shape=shape, h=h, x_c=x_c, motion=motion, x0=x0, length=length, g=g,
                 dx=dx, wall_nodes=nw)
    xs = tank.xb[::-1].copy()                               # surface, right to left
    ys = np.full(xs.size, float(h))
    phis = np.zeros(xs.size)

    def vol(xs, ys, time):
        yb, _ = tank.bed(time)
        top = -np.trapezoid(ys, xs)                            # xs decreases
        return top - np.trapezoid(yb, tank.xb)

    v0 = vol(xs, ys, 0.0)
    if np.any(np.diff(times) < 0) or times[0] < 0:
        raise ValueError("times must be increasing and >= 0")
    # Steps end at the motion's breaks too (a ramp of 1 ms is not sampled
    # by a step of 30 ms), and the motion is read inside each step: the
    # first stage just after its start, the last just before its end.
    breaks = [float(b) for b in motion.breaks if 0 < float(b) < times[-1]]
    stops = sorted(set(breaks) | set(times.tolist()))
    out, dvol = [], []
    now, eps = 0.0, 1e-12
    for stop in stops:
        steps = int(math.ceil((stop - now) / dt - 1e-9))
        step = (stop - now) / steps if steps else 0.0
        for _ in range(steps):
            k1 = tank.rates(now + eps, xs, ys, phis)
            k2 = tank.rates(now + step / 2, xs + step / 2 * k1[0], ys + step / 2 * k1[1], phis + step / 2 * k1[2])
            k3 = tank.rates(now + step / 2, xs + step / 2 * k2[0], ys + step / 2 * k2[1], phis + step / 2 * k2[2])
            k4 = tank.rates(now + step - eps, xs + step * k3[0], ys + step * k3[1], phis + step * k3[2])
            xs = xs + step / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            ys = ys + step / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            phis = phis + step / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            now += step
        now = stop
        for _ in range(int(np.sum(times == stop))):
            order = np.argsort(xs)
            xo, eo = xs[order], ys[order] - h
            out.append((xo, eo) if x is None else np.interp(np.asarray(x, dtype=float), xo, eo))
            dvol.append(vol(xs, ys, now) - v0)
    eta = out if x is None else np.array(out)
    if np.ndim(t) == 0:
        eta, dvol = eta[0], dvol[0]
    return (eta, np.array(dvol)) if volume else eta
