"""Comfort metrics of a shock: peak-to-peak (the paper's) and the ISO 5349-1 W_h weighted RMS.

Notes
-----
W_h (ISO 5349-1:2001 Annex A; exact parameters as in ISO 8041): band limiting by a
second-order Butterworth high-pass at ``f1 = 10^0.8 = 6.31 Hz`` and low-pass at
``f2 = 10^3.1 = 1258.9 Hz``, times the weighting ``(1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)``
with ``f3 = f4 = 100/(2 pi) = 15.915 Hz`` and ``Q4 = 0.64``. Each of the three stages is
mapped to the sample rate by scipy.signal.bilinear with its corner pre-warped; at 25.6 kHz and
above the digital response matches the analog one within 0.4 % from 8 Hz to 1 kHz (2 % at
10 kHz).

The weighted RMS is taken over the samples given (the predicted or measured window), filter
started at rest: a shock's RMS depends on the window length, so compare like with like.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import signal

F1_HZ = 10**0.8
F2_HZ = 10**3.1
F3_HZ = F4_HZ = 100.0 / (2 * np.pi)
Q4 = 0.64


def wh_analog_zpk() -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles (rad/s) and gain of the analog W_h (band limiting times weighting)."""
    w1, w2, w3, w4 = (2 * np.pi * f for f in (F1_HZ, F2_HZ, F3_HZ, F4_HZ))
    z_hp, p_hp, k_hp = signal.butter(2, w1, btype="highpass", analog=True, output="zpk")
    z_lp, p_lp, k_lp = signal.butter(2, w2, btype="lowpass", analog=True, output="zpk")
    # (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2) = (w4^2/w3) (s + w3) / (s^2 + s w4/Q4 + w4^2)
    z_w = np.array([-w3])
    p_w = np.roots([1.0, w4 / Q4, w4**2])
    k_w = w4**2 / w3
    return (np.concatenate([z_hp, z_lp, z_w]), np.concatenate([p_hp, p_lp, p_w]),
            float(k_hp * k_lp * k_w))


def wh_weight(freq_hz) -> np.ndarray:
    """``|W_h(f)|`` of the analog weighting (the values ISO 5349-1 tabulates).

    Parameters
    ----------
    freq_hz : float or array_like
        Frequencies, Hz.

    Returns
    -------
    numpy.ndarray
        The weighting's magnitude (dimensionless), of the shape of ``freq_hz``.
    """
    z, p, k = wh_analog_zpk()
    _, h = signal.freqs_zpk(z, p, k, worN=2 * np.pi * np.asarray(freq_hz, float))
    return np.abs(h)


def wh_sos(fs_hz: float) -> np.ndarray:
    """The W_h filter at sample rate ``fs_hz`` as second-order sections (a copy).

    Parameters
    ----------
    fs_hz : float
        Sample rate, Hz; above twice the upper band limit (2 x 1258.9 Hz).

    Returns
    -------
    numpy.ndarray, shape (3, 6)
        The sections, in the layout of ``scipy.signal.sosfilt``.

    Raises
    ------
    ValueError
        ``fs_hz`` is not finite or not above 2517.8 Hz.
    """
    return _wh_sos(float(fs_hz)).copy()


@functools.lru_cache(maxsize=16)
def _wh_sos(fs_hz: float) -> np.ndarray:
    """Each stage is pre-warped at its own corner frequency before the bilinear transform, so the
    corners land where ISO puts them even at modest sample rates.
    """
    if not (np.isfinite(fs_hz) and fs_hz > 2 * F2_HZ):
        raise ValueError(f"fs_hz must exceed 2 x {F2_HZ:.1f} Hz for the W_h filter, got {fs_hz!r}")
    # Pre-warp: the analog corner 2 fs tan(w / (2 fs)) maps to exactly w after the transform.
    w1, w2, w3, w4 = (2 * fs_hz * np.tan(np.pi * f / fs_hz) for f in (F1_HZ, F2_HZ, F3_HZ, F4_HZ))
    sections = []
    for b, a in (
        ([1.0, 0.0, 0.0], [1.0, np.sqrt(2) * w1, w1**2]),
        ([w2**2], [1.0, np.sqrt(2) * w2, w2**2]),
        ([w4**2 / w3, w4**2], [1.0, w4 / Q4, w4**2]),
    ):
        bz, az = signal.bilinear(b, a, fs=fs_hz)
        sections.append(signal.tf2sos(bz, az))
    return np.vstack(sections)


def wh_filter(accel_m_s2, fs_hz: float, axis: int = -1) -> np.ndarray:
    """Frequency-weighted acceleration a_hw(t) (filter starting at rest).

    Parameters
    ----------
    accel_m_s2 : array_like
        Acceleration, m/s^2, sampled uniformly along ``axis``.
    fs_hz : float
        Sample rate, Hz (:func:`wh_sos`).
    axis : int, optional
        The time axis (default the last).

    Returns
    -------
    numpy.ndarray
        The W_h weighted acceleration, m/s^2, of the shape of ``accel_m_s2``.
    """
    return signal.sosfilt(_wh_sos(float(fs_hz)).copy(), np.asarray(accel_m_s2, float), axis=axis)


def wh_rms(accel_m_s2, fs_hz: float, axis: int = -1) -> np.ndarray:
    """RMS of the W_h weighted acceleration over the samples given (m/s^2).

    Parameters
    ----------
    accel_m_s2 : array_like
        Acceleration, m/s^2, sampled uniformly along ``axis``.
    fs_hz : float
        Sample rate, Hz (:func:`wh_sos`).
    axis : int, optional
        The time axis (default the last).

    Returns
    -------
    numpy.ndarray
        The weighted RMS, m/s^2, of the shape of ``accel_m_s2`` without ``axis`` (a NumPy
        scalar for one signal).
    """
    weighted = np.moveaxis(wh_filter(accel_m_s2, fs_hz, axis=axis), axis, -1)
    return np.sqrt(np.einsum("...i,...i->...", weighted, weighted) / weighted.shape[-1])


def peak_to_peak(accel_m_s2, axis: int = -1) -> np.ndarray:
    """max - min over the shock (the paper's comfort measure).

    Parameters
    ----------
    accel_m_s2 : array_like
        Acceleration, m/s^2.
    axis : int, optional
        The time axis (default the last).

    Returns
    -------
    numpy.ndarray
        The peak-to-peak acceleration, m/s^2, of the shape of ``accel_m_s2`` without ``axis``.
    """
    return np.ptp(np.asarray(accel_m_s2, float), axis=axis)


def uniform_fs_hz(t_s) -> float:
    """Sample rate of a uniform time axis; an error if it is not uniform.

    Parameters
    ----------
    t_s : array_like (n_samples,)
        Sample times, s, increasing.

    Returns
    -------
    float
        ``1 / mean(diff(t_s))``, Hz.

    Raises
    ------
    ValueError
        Fewer than 2 samples, or steps that are not positive or that vary by more than 1e-6 of
        their mean.
    """
    t = np.asarray(t_s, float)
    if t.size < 2:
        raise ValueError(f"t_s needs at least 2 samples, got {t.size}")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * np.mean(dt):
        raise ValueError("t_s must be uniformly sampled for the W_h filter "
                         f"(steps from {dt.min():.6g} to {dt.max():.6g} s)")
    return 1.0 / float(np.mean(dt))
