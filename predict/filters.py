"""Zero-phase band-passes, the quadrature of a signal and a phase rotation.

One home for the filters that the validation and the fitted predictor share. All work on the
last axis (rows are strokes) and keep the input's shape.

Notes
-----
``bandpass`` is a 4th-order Butterworth in second-order sections run forwards and backwards
(``scipy.signal.sosfiltfilt``): zero phase, the magnitude response squared. A low edge of 0
makes it a low-pass at the high edge. ``quadrature`` is the imaginary part of the analytic
signal (``scipy.signal.hilbert``), so that for ``cos(w t)`` it gives ``sin(w t)``;
``phase_rotate`` with ``phi`` returns ``cos(phi) x + sin(phi) H[x]``: the content of ``x``
delayed in phase by ``phi`` at every frequency of the band.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, hilbert, sosfiltfilt

ORDER = 4


def bandpass_sos(band_hz, fs_hz: float) -> np.ndarray:
    """Second-order sections of the band-pass ``band_hz = (low, high)`` Hz at ``fs_hz``
    (a low-pass at ``high`` when ``low`` is 0).

    Parameters
    ----------
    band_hz : sequence of float
        ``(low, high)``, the band's edges, Hz.
    fs_hz : float
        Sample rate, Hz.

    Returns
    -------
    numpy.ndarray
        The order-4 Butterworth's sections (``scipy.signal.butter`` with ``output="sos"``).
    """
    lo, hi = float(band_hz[0]), float(band_hz[1])
    if lo == 0:
        return butter(ORDER, hi, btype="lowpass", fs=fs_hz, output="sos")
    return butter(ORDER, (lo, hi), btype="bandpass", fs=fs_hz, output="sos")


def bandpass(x, fs_hz: float, band_hz, *, axis: int = -1) -> np.ndarray:
    """``x`` filtered to ``band_hz`` with zero phase (module notes).

    Parameters
    ----------
    x : array_like
        The signal(s), sampled uniformly along ``axis``.
    fs_hz : float
        Sample rate, Hz.
    band_hz : sequence of float
        ``(low, high)``, Hz (:func:`bandpass_sos`).
    axis : int, optional
        The time axis (default the last).

    Returns
    -------
    numpy.ndarray
        The filtered signal(s), of the shape and unit of ``x``.
    """
    return sosfiltfilt(bandpass_sos(band_hz, fs_hz), np.asarray(x, float), axis=axis)


def quadrature(x, fs_hz: float, band_hz=None) -> np.ndarray:
    """The quadrature of each row of ``x``: the imaginary part of the analytic signal of ``x``
    band-passed to ``band_hz`` (None: of ``x`` itself). The rows are zero-padded to twice
    their length first, so that the FFT's wrap-around does not fold the end of a window
    onto its start.

    Parameters
    ----------
    x : array_like (..., n_samples)
        The signal(s), sampled uniformly along the last axis.
    fs_hz : float
        Sample rate, Hz (used only with ``band_hz``).
    band_hz : sequence of float, optional
        ``(low, high)``, Hz, the band-pass applied first (:func:`bandpass`); None: none.

    Returns
    -------
    numpy.ndarray
        ``H[x]``, of the shape and unit of ``x``.
    """
    x = np.asarray(x, float)
    if band_hz is not None:
        x = bandpass(x, fs_hz, band_hz)
    n = x.shape[-1]
    return np.imag(hilbert(x, N=2 * n, axis=-1))[..., :n]


def phase_rotate(x, phase_deg: float, fs_hz: float, band_hz=None) -> np.ndarray:
    """``cos(phi) x + sin(phi) H[x]`` (``quadrature``): ``x`` with its content in ``band_hz``
    delayed in phase by ``phi`` (what lies outside the band is scaled by cos(phi)).

    Parameters
    ----------
    x : array_like (..., n_samples)
        The signal(s), sampled uniformly along the last axis.
    phase_deg : float
        The phase delay ``phi``, degrees; 0 returns ``x`` unchanged (as a float array).
    fs_hz : float
        Sample rate, Hz.
    band_hz : sequence of float, optional
        ``(low, high)``, Hz, the band of the quadrature (:func:`quadrature`); None: the whole
        signal.

    Returns
    -------
    numpy.ndarray
        The rotated signal(s), of the shape and unit of ``x``.
    """
    phi = np.deg2rad(float(phase_deg))
    x = np.asarray(x, float)
    if phi == 0.0:
        return x
    return np.cos(phi) * x + np.sin(phi) * quadrature(x, fs_hz, band_hz)
