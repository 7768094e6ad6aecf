"""Comfort metrics: the ISO 5349-1 W_h weighting, weighted RMS, peak-to-peak."""

import numpy as np
import pytest
from scipy import signal

from predict import peak_to_peak, wh_rms, wh_sos, wh_weight
from predict.comfort import uniform_fs_hz

# ISO 5349-1:2001 "Mechanical vibration - Measurement and evaluation of human exposure to
# hand-transmitted vibration - Part 1: General requirements", Annex A, Table A.2: frequency
# weighting factors W_hi of the one-third octave bands (nominal centre frequency, Hz).
ISO_5349_1_TABLE_A2 = {
    8.0: 0.873, 10.0: 0.951, 12.5: 0.958, 16.0: 0.896, 20.0: 0.782, 25.0: 0.647, 31.5: 0.519,
    40.0: 0.411, 50.0: 0.324, 63.0: 0.256, 80.0: 0.202, 100.0: 0.160, 125.0: 0.127,
    160.0: 0.101, 200.0: 0.0799, 250.0: 0.0634, 315.0: 0.0503, 400.0: 0.0398, 500.0: 0.0314,
    630.0: 0.0245, 800.0: 0.0186, 1000.0: 0.0135,
}
# The table is computed at the exact band centres 10^(n/10) Hz (n = 9 ... 30) and rounded to
# three significant figures.
BAND = np.arange(9, 31)
EXACT_HZ = 10.0 ** (BAND / 10)
TABLE = np.array(list(ISO_5349_1_TABLE_A2.values()))


def test_analog_weighting_matches_the_iso_table():
    np.testing.assert_allclose(wh_weight(EXACT_HZ), TABLE, rtol=0.005)  # 3 significant figures


@pytest.mark.parametrize("fs_hz", [25_600.0, 51_200.0])
def test_digital_filter_matches_the_iso_table(fs_hz):
    _, h = signal.sosfreqz(wh_sos(fs_hz), worN=EXACT_HZ, fs=fs_hz)
    np.testing.assert_allclose(np.abs(h), TABLE, rtol=0.008)


def test_weighted_rms_of_a_sine_is_its_rms_times_the_weight():
    fs_hz = 25_600.0
    t = np.arange(int(2.0 * fs_hz)) / fs_hz
    x = 10.0 * np.sin(2 * np.pi * 100.0 * t)
    steady = slice(int(0.5 * fs_hz), None)  # past the 6.3 Hz high-pass transient
    from predict import wh_filter
    rms = np.sqrt(np.mean(wh_filter(x, fs_hz)[steady] ** 2))
    np.testing.assert_allclose(rms, 10.0 / np.sqrt(2) * 0.160, rtol=0.005)
    np.testing.assert_allclose(wh_rms(np.vstack([x, 2 * x]), fs_hz, axis=1)[1] /
                               wh_rms(x, fs_hz), 2.0, rtol=1e-12)


def test_peak_to_peak_and_time_axis():
    np.testing.assert_allclose(peak_to_peak([[1.0, -2.0, 3.0]]), [5.0])
    np.testing.assert_allclose(uniform_fs_hz(np.arange(10) / 51_200.0), 51_200.0)
    with pytest.raises(ValueError, match=r"t_s must be uniformly sampled"):
        uniform_fs_hz([0.0, 1e-4, 3e-4])
    with pytest.raises(ValueError, match=r"fs_hz must exceed 2 x 1258.9 Hz .* got 2000.0"):
        wh_sos(2000.0)
