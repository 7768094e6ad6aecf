"""A real hammer test nobody here made, from the command line with default hit settings.

The beam of ``tests/data/lvm_beam/acceleration.lvm`` (LabVIEW, 50 kHz, about 1 s, one hit of
a modal hammer recorded by a trigger 0.58 ms before it; provenance in
``tests/data/PROVENANCE.md``) goes through ``wristshock recordings import`` and
``wristshock ident``. Its modes are checked against an identification that is not ident's:
the H1 FRF of the whole record from ``scipy.signal.csd`` and ``welch``, peak-picking
(``scipy.signal.find_peaks`` on log |H|), then a local single-mode least-squares fit of each
peak (one pole pair, a constant and a linear residual term, ``scipy.optimize.least_squares``,
over four half-power bandwidths around the peak; started from the half-power bandwidth).
With each pole refined on its own band (``ident.refine``) the two agree to 1.4e-5 in
frequency and 0.7 % in damping on the first three modes (the global fit's estimates, before
the refinement, agreed to 2.9e-5 and 0.4 %). The fourth, 3671 Hz, whose decay is not quite
exponential (its envelope's log decrement gives 0.0021 over 20-80 ms after the hit and
0.0019 over 30-150 ms), differs by 7e-5 and 8 % (before: 4.6e-5 and 6 %); band 300-3900 Hz:

==========  ===========  ==========  ===========
ident f_hz  ident zeta   local f_hz  local zeta
==========  ===========  ==========  ===========
695.75      0.00457      695.76      0.00454
1898.06     0.00306      1898.09     0.00306
2777.59     0.00235      2777.57     0.00234
3670.72     0.00187      3670.98     0.00205
==========  ===========  ==========  ===========

ident also reports a fifth mode, at 2975.7 Hz, with a modal constant 1/700 of
the strongest: the FRF's phase steps there by 0.02 rad and its magnitude by under 1 %, which
peak-picking on the magnitude cannot see (a local fit started there gives 2973.5 Hz, zeta
0.0040). The test allows one such weak mode (a constant under 1 % of the strongest).

The band is chosen from the data: from 300 Hz (above the beam's suspension peaks, below
100 Hz) to where the hammer's force spectrum has fallen 6 dB below its level under 500 Hz
(about 3.9 kHz: above it the hammer excites the beam less and less).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.signal as ss
from scipy.optimize import least_squares

import recordings
from ident import HitSettings, ModalModel
from ident.hits import cut_records
from ident.identify import frfs_from_recording
from wristshock.cli import main

LVM = Path(__file__).parent.parent / "data" / "lvm_beam" / "acceleration.lvm"
FORCE, ACCEL = "Force (Trigger)", "Acceleration (Trigger)"
LOW_HZ = 300.0


def _import(out: Path) -> None:
    status = main(["recordings", "import", str(LVM), "-o", str(out), "--kind", "hammer_test",
                   "--racket", "BEAM", "--channel", f"{FORCE}=hammer:force:N:roving",
                   "--channel", f"{ACCEL}=P1:acceleration:g:P1", "--point", "P1=100,0,beam",
                   "--hit-point", "P1"])
    assert status == 0


@pytest.fixture(scope="module")
def beam(tmp_path_factory):
    """The recording, its force and acceleration (offset not removed) and the band."""
    out = tmp_path_factory.mktemp("beam") / "beam.mcap"
    _import(out)  # its notes (full scales estimated) are printed, not warned
    rec = recordings.read(out)
    _, force = rec.samples("/daq/hammer")
    _, accel = rec.samples("/daq/P1")
    return out, rec.fs_hz, force.astype(float), accel.astype(float), _band(force, rec.fs_hz)


def _band(force: np.ndarray, fs_hz: float) -> tuple[float, float]:
    """300 Hz to where the hit's force spectrum is 6 dB below its level under 500 Hz."""
    hit = force[:200] - np.median(force[:20])
    freq, p_ff = ss.welch(hit, fs=fs_hz, window="boxcar", nperseg=hit.size, nfft=8192,
                          detrend=False)
    level = p_ff[freq <= 500].mean()
    return LOW_HZ, float(np.floor(freq[np.argmax(p_ff < level / 10**0.6)] / 100) * 100)


def _h1_whole_record(force, accel, fs_hz):
    """H1 = P_fa / P_ff of the whole record, one segment, no window (the response has decayed
    by far more than 100 dB at its end)."""
    force = force - np.median(force[:20])
    freq, p_fa = ss.csd(force, accel, fs=fs_hz, window="boxcar", nperseg=force.size,
                        detrend=False)
    _, p_ff = ss.welch(force, fs=fs_hz, window="boxcar", nperseg=force.size, detrend=False)
    return freq, p_fa / p_ff


def _local_fit(freq, h1, f_peak, zeta_half_power):
    """One pole pair with a constant and a linear residual fitted near a peak: (f_hz, zeta)."""
    near = np.abs(freq - f_peak) <= 4 * zeta_half_power * f_peak + 3 * (freq[1] - freq[0])
    s, h = 2j * np.pi * freq[near], h1[near]
    w0 = 2 * np.pi * f_peak

    def model(p):
        f_hz, zeta, r_re, r_im, c_re, c_im, d_re, d_im = p
        wn = 2 * np.pi * f_hz
        lam = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
        r = r_re + 1j * r_im  # accelerance: s^2 times a receptance pole pair
        return (s**2 * (r / (s - lam) + np.conj(r) / (s - np.conj(lam)))
                + (c_re + 1j * c_im) + (d_re + 1j * d_im) * (s / (1j * w0) - 1))

    r0 = -h1[np.argmin(np.abs(freq - f_peak))] * zeta_half_power / w0
    p0 = [f_peak, zeta_half_power, r0.real, r0.imag, 0, 0, 0, 0]
    fit = least_squares(lambda p: np.concatenate([(model(p) - h).real, (model(p) - h).imag]),
                        p0, x_scale="jac")
    return float(fit.x[0]), float(fit.x[1])


def independent_modes(force, accel, fs_hz, band):
    """Peak-picking and half-power bandwidths, refined by local single-mode fits."""
    freq, h1 = _h1_whole_record(force, accel, fs_hz)
    inside = np.flatnonzero((freq >= band[0]) & (freq <= band[1]))
    mag = np.abs(h1)
    # a peak 40 % above its surroundings (the weakest mode stands 1.8 times above them, the
    # strongest ripple of the noise 1.2 times)
    peaks, _ = ss.find_peaks(np.log10(mag[inside]), prominence=0.15)
    modes = []
    for p in inside[peaks]:
        half = mag[p] / np.sqrt(2)
        lo, hi = p, p
        while mag[lo] > half:
            lo -= 1
        while mag[hi] > half:
            hi += 1
        f1 = np.interp(half, [mag[lo], mag[lo + 1]], [freq[lo], freq[lo + 1]])
        f2 = np.interp(half, [mag[hi], mag[hi - 1]], [freq[hi], freq[hi - 1]])
        modes.append(_local_fit(freq, h1, freq[p], (f2 - f1) / (2 * freq[p])))
    return np.array(modes)


@pytest.fixture(scope="module")
def ident_cli(beam, tmp_path_factory):
    """``wristshock ident`` of the beam, default hit settings, the band from the data."""
    path, _, _, _, band = beam
    out = tmp_path_factory.mktemp("beam_model") / "beam.json"
    with warnings.catch_warnings():
        # the command prints its warnings (the short pre-trigger, no intervals from one
        # hit); MODEL.json keeps the hits' notes, which the test reads
        warnings.simplefilter("ignore")
        status = main(["ident", str(path), "-o", str(out), "--band", str(band[0]),
                       str(band[1]), "--no-progress"])
    assert status == 0
    return ModalModel.load(out)


def test_the_band_chosen_from_the_data():
    # the force spectrum's -6 dB point of the real hit, not a number typed in
    rec_force = _read_lvm_force()
    assert _band(rec_force, 50000.0) == (300.0, 3900.0)


def _read_lvm_force() -> np.ndarray:
    from recordings.importers import read_source

    return read_source(LVM).column(FORCE).values


@pytest.mark.slow
def test_ident_finds_the_modes_peak_picking_and_local_fits_find(beam, ident_cli):
    _, fs_hz, force, accel, band = beam
    model = ident_cli
    # one hit, used: its 0.58 ms pre-trigger is what the record has, and the 0.38 N "hit" at
    # 0.98 s (0.1 N above the force's offset of 0.28 N) is noise under the trigger
    assert model.quality["hits"]["detected"] == 1, model.quality["hits"]
    assert model.quality["hits"]["used"] == 1, model.quality["hits"]
    assert any("0.58 ms of data before the trigger" in n
               for n in model.quality["hits"]["notes"]), model.quality["hits"]
    reference = independent_modes(force, accel, fs_hz, band)
    assert len(reference) == 4, reference
    # each mode peak-picking finds, ident finds
    match = [int(np.argmin(np.abs(model.f_hz - f))) for f in reference[:, 0]]
    np.testing.assert_allclose(model.f_hz[match], reference[:, 0], rtol=2e-4,
                               err_msg="ident's frequencies against the local fits'")
    np.testing.assert_allclose(model.zeta[match], reference[:, 1], rtol=0.10,
                               err_msg="ident's damping ratios against the local fits'")
    # and what else it reports is weak: under 1 % of the strongest modal constant
    a_kg = np.abs(model.constants("P1").loc["P1"].to_numpy(float))
    others = sorted(set(range(model.n_modes)) - set(match))
    assert np.all(a_kg[others] < 0.01 * a_kg.max()), (model.f_hz, a_kg)
    assert len(others) <= 1, model.f_hz


def test_the_frfs_agree_with_scipy_on_the_same_cut_records(beam):
    """H1 and coherence of ident's records, windowed as the FRF set's metadata says, against
    scipy.signal.csd and welch (one segment, no window of scipy's own): the same numbers."""
    path, fs_hz, force, accel, band = beam
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the short pre-trigger's note
        frfs, table, _, _ = frfs_from_recording(recordings.read(path),
                                                hit_settings=HitSettings())
    f_rec, a_rec, used = cut_records(table, force, {"P1": accel})
    assert len(used) == 1
    n = f_rec.shape[1]
    tau_s = frfs.meta["tau_s"]
    end_s = frfs.meta["force_window_end_s"]
    taper_s = frfs.meta["force_window_taper_s"]
    w_exp = ss.windows.exponential(n, center=0, tau=tau_s * fs_hz, sym=False)
    t_s = np.arange(n) / fs_hz
    w_force = np.where(t_s <= end_s, 1.0, np.where(
        t_s >= end_s + taper_s, 0.0, 0.5 * (1 + np.cos(np.pi * (t_s - end_s) / taper_s))))
    x_f, x_a = f_rec[0] * w_exp * w_force, a_rec[0, 0] * w_exp
    freq, p_fa = ss.csd(x_f, x_a, fs=fs_hz, window="boxcar", nperseg=n, detrend=False)
    _, p_ff = ss.welch(x_f, fs=fs_hz, window="boxcar", nperseg=n, detrend=False)
    _, p_aa = ss.welch(x_a, fs=fs_hz, window="boxcar", nperseg=n, detrend=False)
    lines = np.isin(freq, frfs.freq_hz)
    np.testing.assert_allclose(freq[lines], frfs.freq_hz, rtol=1e-12)
    k = frfs.index("P1", "P1")
    h1 = p_fa[lines] / p_ff[lines]
    np.testing.assert_allclose(frfs.frf[k], h1, rtol=1e-8, atol=1e-10 * np.abs(h1).max())
    # one hit: the coherence of a single average is 1 at every line, in both computations
    coherence = np.abs(p_fa[lines]) ** 2 / (p_ff[lines] * p_aa[lines])
    np.testing.assert_allclose(frfs.coherence[k], coherence, atol=1e-9)
    np.testing.assert_allclose(frfs.coherence[k], 1.0, atol=1e-9)


@pytest.mark.filterwarnings("default::UserWarning")
def test_a_hit_rejected_is_said_with_its_reason_and_the_option(beam, tmp_path, capsys):
    path = beam[0]
    status = main(["ident", str(path), "-o", str(tmp_path / "m.json"), "--no-progress",
                   "--min-pretrigger", "0.001"])
    err = capsys.readouterr().err.strip()
    assert status == 2, err
    assert len(err.splitlines()) == 1, err
    assert "no driving point: no accepted hit at a response point ['P1']" in err, err
    assert ("point P1: hit 0 at 0.00058 s: short_pretrigger: 0.58 ms of data before its "
            "trigger (its data start there), less than --min-pretrigger 0.001 s") in err, err
    assert not (tmp_path / "m.json").exists()
