"""Closed-form solutions the reference simulator is checked against (test_rig.py).

Nothing here calls the simulator: these are the oracles.
"""

import bisect
import math

import numpy as np
from scipy.optimize import brentq

import rig_model as rm


def _harmonics(voltage):
    """v = v0 + sum_k Re(z_k exp(i w_k t)) as (v0, [(z_k, w_k)]) for smooth voltages."""
    if isinstance(voltage, rm.Constant):
        return voltage.v0, []
    if isinstance(voltage, rm.Sine):
        return voltage.v0, [(-1j * voltage.v1, voltage.omega_v)]
    if isinstance(voltage, rm.Fourier):
        n = max(len(voltage.a), len(voltage.b))
        a = list(voltage.a) + [0.0] * (n - len(voltage.a))
        b = list(voltage.b) + [0.0] * (n - len(voltage.b))
        return voltage.v0, [(a[k] - 1j * b[k], (k + 1) * voltage.omega_v) for k in range(n)]
    raise TypeError(f"no harmonic form for {type(voltage).__name__}")


def stick_current(voltage, l, r, t0, c0, t):
    """c(t) solving l c' + r c = v(t), c(t0) = c0 (the stick phase, Eq. 12).

    Smooth voltages: c = c_p(t) + (c0 - c_p(t0)) exp(-r (t - t0) / l) with the
    particular c_p = v0 / r + sum_k Re(z_k exp(i w_k t) / (r + i l w_k)).
    Piecewise-linear: on each piece v = p + q t, c_p = (v(t) - l q / r) / r,
    chained through the knots.
    """
    t = np.atleast_1d(np.asarray(t, float))
    if isinstance(voltage, rm.PiecewiseLinear):
        return np.array([_stick_current_pwl(voltage, l, r, t0, c0, ti) for ti in t])
    v0, harm = _harmonics(voltage)

    def cp(tt):
        out = v0 / r + 0 * tt
        for z, w in harm:
            out = out + np.real(z * np.exp(1j * w * tt) / (r + 1j * l * w))
        return out
    return cp(t) + (c0 - cp(t0)) * np.exp(-r * (t - t0) / l)


def _pwl_slope(voltage, t):
    """dv/dt of a piecewise-linear voltage at a time t that is not a knot."""
    tm = voltage._reduce(t)
    ts, vs = voltage.times, voltage.values
    if tm <= ts[0] or tm >= ts[-1]:
        return 0.0
    j = bisect.bisect_right(ts, tm) - 1
    return (vs[j + 1] - vs[j]) / (ts[j + 1] - ts[j])


def _stick_current_pwl(voltage, l, r, t0, c0, t):
    knots = [t0] + voltage.kinks(t0, t) + [t]
    c = c0
    for a, b in zip(knots, knots[1:]):
        if b == a:
            continue
        q = _pwl_slope(voltage, 0.5 * (a + b))

        def cp(tt):
            return (voltage(tt) - l * q / r) / r
        c = cp(b) + (c - cp(a)) * math.exp(-r * (b - a) / l)
    return c


def first_exit(voltage, l, r, t0, c0, threshold, t_max, scan=2e-5, window=0.05):
    """First t in (t0, t_max] with |c(t)| = threshold, c from stick_current, or None.

    Scanned on a 2e-5 s grid window by window (a pair of crossings closer
    than that would be missed; the time scales of c are l/r = 0.6 ms and the
    voltage's), then refined by brentq to machine precision.
    """
    f = lambda tt: abs(stick_current(voltage, l, r, t0, c0, tt)[0]) - threshold
    a = t0
    while a < t_max:
        b = min(a + window, t_max)
        ts = np.linspace(a, b, max(2, int(round((b - a) / scan)) + 1))
        g = np.abs(stick_current(voltage, l, r, t0, c0, ts)) - threshold
        up = np.nonzero((g[:-1] < 0) & (g[1:] >= 0))[0]
        if len(up):
            j = up[0]
            return brentq(f, ts[j], ts[j + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps)
        a = b
    return None


def linear_motor(params, voltage, alpha0, omega0, c0, t):
    """(alpha, omega, c) at times t of the decoupled motor (d = 0 or m = 0):
    j_m w' = k_e c - b_m w, l c' = v - r c - k_e w, a linear system y' = A y + B v.

    y(t) = y_p(t) + e^{A t} (y0 - y_p(0)) (e^{A t} from A's eigenvectors), with y_p = -A^-1 B v0 +
    sum_k Re((i w_k - A)^-1 B z_k e^{i w_k t}); alpha = alpha0 + the integral of w.
    """
    p = params
    A = np.array([[-p.b_m / p.j_m, p.k_e / p.j_m], [-p.k_e / p.l, -p.r / p.l]])
    B = np.array([0.0, 1.0 / p.l])
    v0, harm = _harmonics(voltage)
    y_c = -np.linalg.solve(A, B * v0)
    res = [np.linalg.solve(1j * w * np.eye(2) - A, B * z) for z, w in harm]

    def yp(tt):
        out = y_c.copy()
        for u, (z, w) in zip(res, harm):
            out = out + np.real(u * np.exp(1j * w * tt))
        return out

    def int_yp(tt):            # integral of y_p over [0, tt]
        out = y_c * tt
        for u, (z, w) in zip(res, harm):
            out = out + np.real(u * (np.exp(1j * w * tt) - 1.0) / (1j * w))
        return out

    z0 = np.array([omega0, c0]) - yp(0.0)
    Ainv = np.linalg.inv(A)
    lam, V = np.linalg.eig(A)            # two real, distinct, negative eigenvalues
    Vinv = np.linalg.inv(V)
    out = []
    for tt in np.atleast_1d(t):
        E = np.real(V @ np.diag(np.exp(lam * tt)) @ Vinv)
        y = yp(tt) + E @ z0
        iy = int_yp(tt) + Ainv @ (E - np.eye(2)) @ z0
        out.append((alpha0 + iy[0], y[0], y[1]))
    return np.array(out)


def upper_threshold(params, voltage):
    """mu_upper = k_e (v0 / r + v1 / sqrt(r^2 + (l w_v)^2)) / (m g d): from
    alpha = pi/2 at rest the rig sticks for ever iff k_e max c <= mu m g d."""
    p = params
    amp = voltage.v1 / math.hypot(p.r, p.l * voltage.omega_v)
    return p.k_e * (voltage.v0 / p.r + amp) / (p.m * p.g * p.d)
