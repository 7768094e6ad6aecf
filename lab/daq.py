"""The data-acquisition chain of the virtual lab: sensor noise, anti-alias filter, decimation,
full-scale clipping and 24-bit quantisation.

The physics modules compute the "analog" signals exactly on an oversampled grid
(``OVERSAMPLE`` times the recording's rate). This module then does what a delta-sigma DAQ
does: add the sensor's noise, low-pass with a steep linear-phase FIR (pass band to
0.45 fs, stop band from 0.55 fs, about 100 dB down), keep every ``OVERSAMPLE``-th sample,
clip at the channel's full scale and round to the 24-bit step 2 FS / 2^24. Like the
converters of real DAQs, the filter's constant group delay is compensated, so sample n is
the signal at n / fs for every channel.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.signal

OVERSAMPLE = 4
ADC_BITS = 24


@lru_cache(maxsize=4)
def anti_alias_taps(oversample: int = OVERSAMPLE) -> np.ndarray:
    """FIR taps (odd length) at the oversampled rate: pass to 0.45 fs, stop from 0.55 fs.

    Kaiser design for 100 dB stop-band attenuation (scipy.signal.kaiserord / firwin); fs is the
    rate after decimation, so the edges are 0.45 / oversample and 0.55 / oversample of the
    oversampled rate (in units of its sample rate, Nyquist = 0.5).

    Parameters
    ----------
    oversample : int, optional
        The oversampled rate over the recording's rate (default ``OVERSAMPLE``, 4).

    Returns
    -------
    ndarray, shape (n_taps,)
        The filter's taps, ``n_taps`` odd (a linear-phase filter with a group delay of
        ``(n_taps - 1) / 2`` samples); their sum is 1 (unit gain at 0 Hz).
    """
    width = 0.10 / oversample * 2  # transition width relative to the oversampled Nyquist
    numtaps, beta = scipy.signal.kaiserord(100.0, width)
    numtaps |= 1
    return scipy.signal.firwin(numtaps, 0.5 / oversample * 2, window=("kaiser", beta))


def lsb(full_scale: float, bits: int = ADC_BITS) -> float:
    """Quantisation step of a bipolar converter spanning -FS .. +FS.

    Parameters
    ----------
    full_scale : float
        The full scale FS, in the channel's unit.
    bits : int, optional
        The converter's resolution in bits (default ``ADC_BITS``, 24).

    Returns
    -------
    float
        The step 2 FS / 2^bits, in the channel's unit.
    """
    return 2.0 * full_scale / 2**bits


def digitise(analog: np.ndarray, *, full_scale: float, noise_rms: float,
             rng: np.random.Generator, oversample: int = OVERSAMPLE,
             hum_amplitude: float = 0.0, hum_hz: float = 50.0,
             fs_hz: float | None = None) -> np.ndarray:
    """One channel through the DAQ: noise, anti-alias FIR, decimation, clipping, quantisation.

    Parameters
    ----------
    analog : ndarray, shape (n,)
        The exact signal on the oversampled grid, in the channel's unit.
    full_scale : float
        The channel's full scale (same unit); samples are clipped to +-full_scale.
    noise_rms : float
        RMS of the sensor and amplifier noise in the recorded band, in the channel's unit
        (white, added on the oversampled grid with ``oversample`` times this variance so the
        band-limited output has about ``noise_rms``).
    rng : numpy.random.Generator
        The random generator (the session's seed makes the recording reproducible); the
        noise, then the hum's phase, are drawn from it.
    oversample : int, optional
        The oversampled rate over the recording's rate (default ``OVERSAMPLE``, 4).
    hum_amplitude : float, optional
        Amplitude of the mains pick-up added to the analog signal (accelerometer cables), in
        the channel's unit, with a random phase; 0 (the default) adds none.
    hum_hz : float, optional
        The mains frequency in Hz (default 50).
    fs_hz : float or None, optional
        The recording's rate in Hz, needed only for the hum (None will do when
        ``hum_amplitude`` is 0).

    Returns
    -------
    ndarray of float32, shape (ceil(n / oversample),)
        The samples at the recording's rate, in the channel's unit: multiples of the 24-bit
        step ``lsb(full_scale)`` within +-full_scale.
    """
    x = np.asarray(analog, float)
    noisy = x + rng.normal(0.0, noise_rms * np.sqrt(oversample), size=x.shape)
    if hum_amplitude:
        t = np.arange(len(x)) / (fs_hz * oversample)
        noisy += hum_amplitude * np.sin(2 * np.pi * hum_hz * t + rng.uniform(0, 2 * np.pi))
    dec = band_limit(noisy, oversample)
    step = lsb(full_scale)
    # the converter's codes run from -2^23 to 2^23 - 1; at or beyond full scale is an overload
    codes = np.clip(np.round(dec / step), -(2 ** (ADC_BITS - 1)), 2 ** (ADC_BITS - 1))
    out = codes * step
    out = np.clip(out, -full_scale, full_scale)
    return out.astype(np.float32)


def band_limit(analog: np.ndarray, oversample: int = OVERSAMPLE) -> np.ndarray:
    """What a noise-free converter records of ``analog``, at the recording's rate.

    The anti-alias FIR and the decimation of :func:`digitise`, without noise, clipping or
    quantisation: what a noise-free converter records of ``analog`` (oversampled grid), at the
    recording's rate. The filter's group delay is compensated, so output sample n is the
    band-limited signal at input sample n * oversample.

    Parameters
    ----------
    analog : ndarray, shape (n,)
        The exact signal on the oversampled grid, in any unit.
    oversample : int, optional
        The oversampled rate over the recording's rate (default ``OVERSAMPLE``, 4).

    Returns
    -------
    ndarray, shape (ceil(n / oversample),)
        The band-limited signal at the recording's rate (float64, same unit).
    """
    x = np.asarray(analog, float)
    taps = anti_alias_taps(oversample)
    delay = (len(taps) - 1) // 2
    filtered = scipy.signal.oaconvolve(x, taps, mode="full")[delay:delay + len(x)]
    return filtered[::oversample]
