"""Exact responses of a modal model to half-sine force pulses (the virtual lab's engine).

Convention (docs/physics.rst section 1): mode k of the mass-normalised model obeys
``q_k'' + 2 zeta_k w_k q_k' + w_k^2 q_k = phi_jk f(t)`` for a force f at point j (+z), and the
acceleration at point i is ``a_i = sum_k phi_ik q_k''`` (+z). With the pole
``lam = -zeta w + i w_d`` the unit impulse response of the displacement is
``h(t) = Im(exp(lam t)) / w_d``, so the convolution with the half-sine
``f(t) = F0 sin(pi t / T)`` on ``0 <= t <= T`` has the closed form used here:

    I(u) = [(exp((i W - lam) u) - 1)/(i W - lam) - (exp((-i W - lam) u) - 1)/(-i W - lam)] / 2i
    q''(t) = f(t) + F0 / w_d Im(lam^2 exp(lam t) I(min(t, T)))          (W = pi / T)

This is exact at every sample: no time-stepping error and no aliasing of the model itself (the
DAQ's anti-alias filter is applied afterwards, see daq.py).
"""

from __future__ import annotations

import numpy as np

_BLOCK = 1024


def poles(f_hz: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """lam_k = -zeta w + i w sqrt(1 - zeta^2) (rad/s).

    Parameters
    ----------
    f_hz : array_like
        The modes' undamped natural frequencies, in Hz.
    zeta : array_like
        Their damping ratios (below 1), of the same shape.

    Returns
    -------
    ndarray of complex
        The poles in rad/s, of the shape of ``f_hz``.
    """
    w = 2 * np.pi * np.asarray(f_hz, float)
    z = np.asarray(zeta, float)
    return -z * w + 1j * w * np.sqrt(1 - z * z)


def _I(lam: np.ndarray, W: float, u: np.ndarray) -> np.ndarray:
    a = 1j * W - lam
    b = -1j * W - lam
    uu = u[:, None]
    return ((np.exp(a * uu) - 1) / a - (np.exp(b * uu) - 1) / b) / 2j


class BlockExp:
    """Table of exp(lam m dt), m < 1024, reused for every pulse of one modal model.

    Parameters
    ----------
    lam : array_like of complex, shape (n_modes,)
        The model's poles, in rad/s (:func:`poles`).
    dt_s : float
        The grid step, in seconds.
    """

    def __init__(self, lam: np.ndarray, dt_s: float):
        self.lam = np.asarray(lam, complex)
        self.dt_s = dt_s
        self.table = np.exp(np.outer(np.arange(_BLOCK) * dt_s, self.lam))  # (B, n_modes)
        self.step = np.exp(self.lam * _BLOCK * dt_s)


def half_sine_acceleration(be: BlockExp, gains: np.ndarray, t0_s: float, dur_s: float,
                           amp_n: float, n_len: int) -> tuple[int, np.ndarray]:
    """Acceleration at several sensors from one half-sine pulse, on the grid n * dt.

    Parameters
    ----------
    be : BlockExp
        Exponential table of the model's poles at the grid step dt.
    gains : ndarray, shape (n_modes, n_sensors)
        Products phi_ik phi_jk (1/kg) of each sensor i and the struck point j.
    t0_s : float
        The pulse's start, in seconds (on the grid's clock, sample 0 at 0).
    dur_s : float
        Its duration T, in seconds.
    amp_n : float
        Its peak force F0, in newtons.
    n_len : int
        Number of samples to compute from the first sample at or after t0.

    Returns
    -------
    n0 : int
        The first sample at or after ``t0_s``.
    accel : ndarray, shape (n_len, n_sensors)
        The accelerations (m/s^2, +z, the model at rest before the pulse) for samples
        n0 .. n0 + n_len - 1.
    """
    lam = be.lam
    dt = be.dt_s
    n0 = int(np.ceil(t0_s / dt - 1e-9))
    delta = n0 * dt - t0_s
    W = np.pi / dur_s
    wd = lam.imag
    IT = _I(lam, W, np.array([dur_s]))[0]
    # free decay after the pulse: a(t) = Im(sum_k c_k exp(lam_k t)), t = delta + m dt
    c = (amp_n * lam**2 * IT / wd * np.exp(lam * delta))[:, None] * gains  # (n_modes, n_s)
    n_blocks = -(-n_len // _BLOCK)
    g = be.step[None, :] ** np.arange(n_blocks)[:, None]  # (n_blocks, n_modes)
    n_s = gains.shape[1]
    coef = (g[:, :, None] * c[None, :, :])  # (n_blocks, n_modes, n_s)
    coef = coef.transpose(1, 0, 2).reshape(len(lam), n_blocks * n_s)
    vals = (be.table @ coef).imag.reshape(_BLOCK, n_blocks, n_s)
    acc = vals.transpose(1, 0, 2).reshape(n_blocks * _BLOCK, n_s)[:n_len]
    # during the pulse: the exact formula with I(t)
    m_T = min(n_len, int(np.floor((dur_s - delta) / dt)) + 1)
    if m_T > 0:
        t = delta + np.arange(m_T) * dt
        It = _I(lam, W, t)
        f = amp_n * np.sin(W * t)
        q2 = f[:, None] + (amp_n * (lam**2)[None, :] * np.exp(np.outer(t, lam)) * It).imag / wd
        acc[:m_T] = q2 @ gains
    return n0, acc


def half_sine_force(t0_s: float, dur_s: float, amp_n: float, dt_s: float,
                    n_len: int) -> tuple[int, np.ndarray]:
    """The pulse itself on the same grid: (n0, force) with force of length n_len.

    Parameters
    ----------
    t0_s : float
        The pulse's start, in seconds (sample 0 at 0).
    dur_s : float
        Its duration, in seconds.
    amp_n : float
        Its peak force, in newtons.
    dt_s : float
        The grid step, in seconds.
    n_len : int
        Number of samples to compute.

    Returns
    -------
    n0 : int
        The first sample at or after ``t0_s``.
    force : ndarray, shape (n_len,)
        ``amp_n sin(pi t / dur_s)`` in newtons at the samples n0 .. n0 + n_len - 1 (t from
        the pulse's start), 0 after the pulse.
    """
    n0 = int(np.ceil(t0_s / dt_s - 1e-9))
    t = n0 * dt_s - t0_s + np.arange(n_len) * dt_s
    return n0, np.where(t <= dur_s, amp_n * np.sin(np.pi * np.clip(t, 0, dur_s) / dur_s), 0.0)
