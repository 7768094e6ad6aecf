"""The compiled loops of :mod:`ident.roots` (numba), in a module of their own.

Imported on the first root-finding call, so that a command that never fits a model does not
pay numba's import (about half a second); compiled once per installation and cached in
``__pycache__`` (``cache=True``; the first compilation takes a few seconds).
"""

import numba
import numpy as np

# starting points of the roots an order adds: on a circle of this radius (in the basis's own
# scaled variable, where the fitted band is |z| <= 1), turned off the real axis (a real
# polynomial's Newton steps from a real start never leave the real axis)
_START_RADIUS = 0.7
_START_TURN_RAD = 0.4
_EPS = float(np.finfo(float).eps)
_RESCALE = 1e150  # the recurrence grows like |z|^k far outside the band: rescale, keep ratios


@numba.njit(cache=True, error_model="numpy")
def _newton_step(alpha, inv_beta, gamma_prev, coefs, m, z):
    """``D(z) / D'(z)`` for ``D = sum_{k<=m} coefs[k] q_k`` (q_0 = 1: the ratio ignores the
    scale), and whether ``|D(z)|`` is at the level of its own rounding error (a bound of
    ``sum |coefs[k] q_k(z)|`` times ``2 (m + 1)`` units of round-off): then z is a root of a
    polynomial whose coefficients differ from these by round-off, and no step can do better."""
    q_prev = 0j
    q = 1.0 + 0j
    dq_prev = 0j
    dq = 0j
    p = coefs[0] * q
    dp = 0j
    size = abs(coefs[0])
    for k in range(m):
        q_next = ((z - alpha[k]) * q - gamma_prev[k] * q_prev) * inv_beta[k]
        dq_next = (q + (z - alpha[k]) * dq - gamma_prev[k] * dq_prev) * inv_beta[k]
        q_prev, q, dq_prev, dq = q, q_next, dq, dq_next
        p += coefs[k + 1] * q
        dp += coefs[k + 1] * dq
        size += abs(coefs[k + 1]) * (abs(q.real) + abs(q.imag))
        if abs(q.real) + abs(q.imag) > _RESCALE:
            s = 1.0 / _RESCALE
            q_prev *= s
            q *= s
            dq_prev *= s
            dq *= s
            p *= s
            dp *= s
            size *= s
    at_noise = abs(p.real) + abs(p.imag) <= 2.0 * (m + 1) * _EPS * size
    # p / dp by one real division (complex division's scaling is not needed here)
    return p * dp.conjugate() / (dp.real * dp.real + dp.imag * dp.imag), at_noise


@numba.njit(cache=True, error_model="numpy")
def aberth_orders(alpha, beta, gamma, coefs, orders, tol, max_iter, out, converged, sweeps):
    """All orders in sequence, each warm-started from the one before; see the module notes.

    ``coefs`` (n_orders, top+1) holds order i's coefficients in row i; the roots of order i go
    to ``out[sum(orders[:i]) : sum(orders[:i+1])]``.
    """
    top = orders.max()
    inv_beta = 1.0 / beta[:top]
    gamma_prev = np.zeros(top)  # gamma_{k-1} at step k
    gamma_prev[1:] = gamma[:top - 1]
    z = np.empty(top, np.complex128)
    done = np.empty(top, np.bool_)
    prev = 0
    pos = 0
    for io in range(orders.size):
        m = orders[io]
        c = coefs[io]
        if m < prev:  # not ascending: start afresh
            prev = 0
        n_new = m - prev
        for k in range(prev, m):
            angle = 2.0 * np.pi * (k - prev + 0.25) / n_new + _START_TURN_RAD
            z[k] = _START_RADIUS * np.exp(1j * angle)
        for k in range(m):
            done[k] = False
        left = m
        sweep = 0
        while left > 0 and sweep < max_iter:
            sweep += 1
            for i in range(m):
                if done[i]:
                    continue
                zi = z[i]
                ratio, at_noise = _newton_step(alpha, inv_beta, gamma_prev, c, m, zi)
                # Aberth's deflation: sum over the other roots of 1 / (z_i - z_j)
                s_re = 0.0
                s_im = 0.0
                for j in range(m):
                    if j != i:
                        w = zi - z[j]
                        inv = 1.0 / (w.real * w.real + w.imag * w.imag)
                        s_re += w.real * inv
                        s_im -= w.imag * inv
                t = 1.0 - ratio * complex(s_re, s_im)
                step = ratio * t.conjugate() / (t.real * t.real + t.imag * t.imag)
                z[i] = zi - step
                size = abs(zi.real) + abs(zi.imag)
                if at_noise or abs(step.real) + abs(step.imag) <= tol * size:
                    done[i] = True
                    left -= 1
        converged[io] = left == 0
        sweeps[io] = sweep
        out[pos:pos + m] = z[:m]
        pos += m
        prev = m
