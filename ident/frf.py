"""Windows and frequency response functions of hammer hits.

Notes
-----
Time dependence e^{+i w t}; spectra are the one-sided ``numpy.fft.rfft`` of the windowed
records (``X(w) = sum_n x_n e^{-i w n dt}``), so an FRF sample is ``H(i w)`` of the Laplace
transfer function of docs/physics.rst. The response is the row (an accelerometer), the force the
column (the roving hammer's point). Estimators over the accepted hits of one point:

    H1 = G_fx / G_ff,   H2 = G_xx / G_xf,   coherence = ``|G_fx|^2 / (G_ff G_xx)``

with ``G_fx = sum conj(F) X`` (the conjugate on the force), ``G_ff = sum |F|^2``.

The exponential window ``exp(-t / tau)`` is applied to force and response alike, from the
start of the record. Because ``exp(-t/tau) = exp(-(t-u)/tau) exp(-u/tau)``, the windowed
response is exactly the windowed force convolved with the windowed impulse response
``h(t) exp(-t/tau)``: every pole's decay rate grows by ``1/tau`` and its residue is unchanged.
The FRF set keeps ``decay_rate_1_s = 1/tau`` so that later steps can undo it
(``sigma_true = sigma_measured - 1/tau``, see :func:`correct_poles`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

FRF_KINDS = {"receptance": 0, "mobility": 1, "accelerance": 2}
#: the fraction of the sample rate below which a channel is taken as clean of its acquisition's
#: anti-alias filter (a delta-sigma converter's pass band ends near 0.45 fs): no band, pole or
#: fit reaches above it
PASSBAND_FRACTION = 0.45
"""FRF kind -> power p of s in H_kind = s^p H_receptance."""


class FRFError(ValueError):
    """An FRF set or a window request that breaks a rule (names the argument and the value)."""


# ---------------------------------------------------------------------------- windows
def exponential_window(n_samples: int, fs_hz: float, tau_s: float) -> np.ndarray:
    """``exp(-t / tau_s)`` over ``t = n / fs_hz``, n = 0 .. n_samples-1 (starts at 1).

    The values of ``scipy.signal.windows.exponential(n_samples, center=0, tau=tau_s * fs_hz,
    sym=False)`` (whose ``tau`` is in samples and whose default ``sym=True`` is meant for
    filter design); computed here because importing ``scipy.signal`` alone takes more than a
    second, a large part of the time budget of ``wristshock ident``.
    (``tests/ident/test_frf.py`` checks the two agree.)

    Parameters
    ----------
    n_samples : int
        The record's length in samples.
    fs_hz : float
        The sample rate in Hz (> 0).
    tau_s : float
        The time constant in seconds (finite, > 0).

    Returns
    -------
    (n_samples,) ndarray of float
        The window, 1 at the first sample.

    Raises
    ------
    FRFError
        ``tau_s`` is not finite and > 0, or ``fs_hz`` is not > 0.
    """
    if not (np.isfinite(tau_s) and tau_s > 0):
        raise FRFError(f"tau_s must be finite and > 0, got {tau_s!r}")
    if fs_hz <= 0:
        raise FRFError(f"fs_hz must be > 0, got {fs_hz!r}")
    return np.exp(-np.arange(int(n_samples)) / (tau_s * fs_hz))


def force_window(n_samples: int, fs_hz: float, *, end_s: float, taper_s: float) -> np.ndarray:
    """The force window: 1 from the start of the record to ``end_s``, then a taper to 0.

    The taper is a half cosine over ``taper_s``, and the window is 0 after it: keeps the
    hammer pulse, removes the force channel's noise.

    Parameters
    ----------
    n_samples : int
        The record's length in samples.
    fs_hz : float
        The sample rate in Hz.
    end_s : float
        Where the taper begins, in seconds from the record's first sample (> 0).
    taper_s : float
        The taper's length in seconds (>= 0; 0: the window drops to 0 after ``end_s``).

    Returns
    -------
    (n_samples,) ndarray of float
        The window over ``t = n / fs_hz``, from 1 down to 0.

    Raises
    ------
    FRFError
        ``end_s`` is not > 0 or ``taper_s`` is negative.
    """
    if end_s <= 0 or taper_s < 0:
        raise FRFError(f"force window needs end_s > 0 and taper_s >= 0, got {end_s!r}, {taper_s!r}")
    t_s = np.arange(int(n_samples)) / fs_hz
    w = np.ones(int(n_samples))
    if taper_s > 0:
        x = np.clip((t_s - end_s) / taper_s, 0.0, 1.0)
        w = 0.5 * (1.0 + np.cos(np.pi * x))
    else:
        w[t_s > end_s] = 0.0
    return w


def correct_poles(poles: np.ndarray, decay_rate_1_s: float) -> np.ndarray:
    """Poles of the structure from poles of exponentially windowed data (``+1/tau`` on Re).

    Parameters
    ----------
    poles : array_like of complex
        Poles of the windowed data in rad/s, any shape.
    decay_rate_1_s : float
        The window's decay rate ``1/tau`` in 1/s (0 for no window).

    Returns
    -------
    ndarray of complex
        The structure's poles in rad/s, the shape of ``poles``: ``decay_rate_1_s`` added to
        each real part.
    """
    return np.asarray(poles, complex) + float(decay_rate_1_s)


def poles_to_f_zeta(poles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``lambda = -zeta w + i w sqrt(1 - zeta^2)`` -> (f_hz, zeta).

    Parameters
    ----------
    poles : array_like of complex
        Poles in rad/s, any shape (upper half plane for a positive damped frequency).

    Returns
    -------
    f_hz : ndarray of float
        Natural frequencies ``|lambda| / (2 pi)`` in Hz, the shape of ``poles``.
    zeta : ndarray of float
        Damping ratios ``-Re(lambda) / |lambda|`` (dimensionless; NaN for a pole at 0).
    """
    poles = np.asarray(poles, complex)
    omega = np.abs(poles)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -poles.real / omega
    return omega / (2 * np.pi), zeta


def f_zeta_to_poles(f_hz: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Upper-half-plane poles ``lambda = -zeta w + i w sqrt(1 - zeta^2)``, ``w = 2 pi f_hz``.

    Parameters
    ----------
    f_hz : array_like of float
        Natural frequencies in Hz.
    zeta : array_like of float
        Damping ratios (dimensionless, 0 <= zeta < 1), broadcast against ``f_hz``.

    Returns
    -------
    ndarray of complex
        The poles in rad/s, the broadcast shape of ``f_hz`` and ``zeta``.
    """
    omega = 2 * np.pi * np.asarray(f_hz, float)
    zeta = np.asarray(zeta, float)
    return -zeta * omega + 1j * omega * np.sqrt(1 - zeta**2)


# ---------------------------------------------------------------------------- estimators
def frf_estimates(force_spec: np.ndarray, resp_spec: np.ndarray):
    """H1, H2 and coherence from stacked spectra.

    Parameters
    ----------
    force_spec : (n_hits, n_freq) array_like of complex
        The spectra of the hits' windowed force records (N), all at one point.
    resp_spec : (n_hits, n_resp, n_freq) array_like of complex
        The spectra of the same hits' windowed response records (m/s^2).

    Returns
    -------
    h1, h2 : (n_resp, n_freq) ndarray of complex
        The H1 and H2 estimates, in response unit per newton (m/s^2/N).
    coherence : (n_resp, n_freq) ndarray of float
        The coherence, from 0 to 1.

    Notes
    -----
    H2 and coherence are NaN where undefined.
    """
    force_spec = np.asarray(force_spec)
    resp_spec = np.asarray(resp_spec)
    g_ff = np.sum(np.abs(force_spec) ** 2, axis=0)
    g_fx = np.einsum("hf,hrf->rf", np.conj(force_spec), resp_spec)
    g_xx = np.sum(np.abs(resp_spec) ** 2, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        h1 = g_fx / g_ff
        h2 = g_xx / np.conj(g_fx)
        coherence = np.abs(g_fx) ** 2 / (g_ff * g_xx)
    return h1, h2, np.clip(coherence, 0.0, 1.0)


# ---------------------------------------------------------------------------- the FRF set
@dataclass(frozen=True)
class FRFSet:
    """Measured FRFs of one test on a common frequency axis.

    Attributes
    ----------
    freq_hz : (n_freq,) float, increasing, > 0 where fitted.
    frf : (n_frf, n_freq) complex, in SI units of ``kind`` (m/s^2/N for accelerance).
    responses, points : per FRF, the response (row) and the force point (column).
    kind : ``accelerance``, ``mobility`` or ``receptance``.
    coherence : (n_frf, n_freq) or None.
    decay_rate_1_s : 1/tau of the exponential window the data carries (0 for none).
    n_averages : per FRF, the number of hits averaged (0 when unknown, e.g. UFF input).
    h2 : (n_frf, n_freq) or None.
    meta : free-form metadata (source, estimator, windows).
    hit_spectra : optional (force (n_hits, n_freq), response (n_hits, n_resp, n_freq), hit
        point per hit, response names) for the bootstrap over hits; not compared.
    """

    freq_hz: np.ndarray
    frf: np.ndarray
    responses: tuple
    points: tuple
    kind: str = "accelerance"
    coherence: np.ndarray | None = None
    decay_rate_1_s: float = 0.0
    n_averages: tuple = ()
    h2: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    hit_spectra: tuple | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        freq = np.asarray(self.freq_hz, float)
        frf = np.atleast_2d(np.asarray(self.frf, complex))
        object.__setattr__(self, "freq_hz", freq)
        object.__setattr__(self, "frf", frf)
        object.__setattr__(self, "responses", tuple(str(r) for r in self.responses))
        object.__setattr__(self, "points", tuple(str(p) for p in self.points))
        if freq.ndim != 1 or frf.shape[1] != freq.size:
            raise FRFError(f"frf must have shape (n_frf, {freq.size}), got {frf.shape}")
        if freq.size > 1 and np.any(np.diff(freq) <= 0):
            raise FRFError("freq_hz must be strictly increasing")
        if len(self.responses) != frf.shape[0] or len(self.points) != frf.shape[0]:
            raise FRFError(
                f"responses and points need one entry per FRF ({frf.shape[0]}), got "
                f"{len(self.responses)} and {len(self.points)}"
            )
        if self.kind not in FRF_KINDS:
            raise FRFError(f"kind must be one of {sorted(FRF_KINDS)}, got {self.kind!r}")
        for name in ("coherence", "h2"):
            value = getattr(self, name)
            if value is not None:
                value = np.asarray(value)
                if value.shape != frf.shape:
                    raise FRFError(f"{name} must have the shape of frf {frf.shape}, got {value.shape}")
                object.__setattr__(self, name, value)
        if not (np.isfinite(self.decay_rate_1_s) and self.decay_rate_1_s >= 0):
            raise FRFError(f"decay_rate_1_s must be >= 0, got {self.decay_rate_1_s!r}")
        if not self.n_averages:
            object.__setattr__(self, "n_averages", tuple([0] * frf.shape[0]))

    @property
    def n_frf(self) -> int:
        return self.frf.shape[0]

    @property
    def power(self) -> int:
        """p in H_kind = s^p H_receptance."""
        return FRF_KINDS[self.kind]

    @property
    def labels(self) -> list[str]:
        return [f"{r}/{p}" for r, p in zip(self.responses, self.points)]

    def band(self, band_hz: tuple[float, float]) -> "FRFSet":
        """The lines with ``lo <= f <= hi`` (a new set).

        Parameters
        ----------
        band_hz : (float, float)
            ``(lo, hi)`` in Hz, both ends included.

        Returns
        -------
        FRFSet
            The set on those lines: ``frf``, ``coherence``, ``h2`` and the hits' spectra cut
            alike, everything else as it was.
        """
        lo, hi = float(band_hz[0]), float(band_hz[1])
        keep = (self.freq_hz >= lo) & (self.freq_hz <= hi)
        return replace(
            self,
            freq_hz=self.freq_hz[keep],
            frf=self.frf[:, keep],
            coherence=None if self.coherence is None else self.coherence[:, keep],
            h2=None if self.h2 is None else self.h2[:, keep],
            hit_spectra=None if self.hit_spectra is None else (
                self.hit_spectra[0][:, keep], self.hit_spectra[1][:, :, keep],
                self.hit_spectra[2], self.hit_spectra[3]),
        )

    def select(self, index) -> "FRFSet":
        """The FRFs at ``index`` (a new set).

        Parameters
        ----------
        index : array_like of int or bool
            Positions of the FRFs to keep, in the order wanted, or a mask of ``n_frf``
            booleans.

        Returns
        -------
        FRFSet
            Those FRFs with their responses, points, coherence, H2 and number of averages, on
            the same lines; ``hit_spectra`` is None.
        """
        index = np.asarray(index)
        if index.dtype == bool:
            index = np.flatnonzero(index)
        return replace(
            self,
            frf=self.frf[index],
            responses=tuple(self.responses[i] for i in index),
            points=tuple(self.points[i] for i in index),
            coherence=None if self.coherence is None else self.coherence[index],
            h2=None if self.h2 is None else self.h2[index],
            n_averages=tuple(self.n_averages[i] for i in index),
            hit_spectra=None,
        )

    def index(self, response: str, point: str) -> int:
        """The position of the FRF from force ``point`` to ``response``.

        Parameters
        ----------
        response : str
            The response (row) point id.
        point : str
            The force (column) point id.

        Returns
        -------
        int
            The FRF's row in ``frf`` (the first one, if the pair occurs twice).

        Raises
        ------
        FRFError
            The set has no such FRF.
        """
        for i, (r, p) in enumerate(zip(self.responses, self.points)):
            if r == response and p == point:
                return i
        raise FRFError(f"no FRF {response}/{point} in the set (have {self.labels})")


def frfs_from_hits(
    force_records: np.ndarray,
    response_records: np.ndarray,
    hit_points: list[str],
    response_names: list[str],
    fs_hz: float,
    *,
    tau_s: float | None,
    force_end_s: float,
    force_taper_s: float = 0.0,
    estimator: str = "H1",
    meta: dict | None = None,
) -> FRFSet:
    """One FRF per (response, point) from the accepted hits' records.

    Parameters
    ----------
    force_records : (n_hits, n_samples) array_like of float
        Force in N, each record starting at its pre-trigger.
    response_records : (n_hits, n_resp, n_samples) array_like of float
        Acceleration in m/s^2, the same records.
    hit_points : list of str
        The point id of each hit.
    response_names : list of str
        The name of each response channel, in the order of ``response_records``.
    fs_hz : float
        The sample rate in Hz.
    tau_s : float or None
        The exponential window's time constant in seconds (None: no window).
    force_end_s, force_taper_s : float
        The force window in seconds from the record's start (see :func:`force_window`);
        ``force_taper_s`` defaults to 0.
    estimator : {"H1", "H2"}, optional
        ``H1`` (default) or ``H2`` for the ``frf`` attribute; both are kept.
    meta : dict, optional
        Metadata to keep in the set's ``meta`` (the estimator, the windows, ``fs_hz`` and the
        record length are added).

    Returns
    -------
    FRFSet
        Accelerance (m/s^2/N) on the lines above 0 Hz of the records' ``rfft`` (the 0 Hz line
        is dropped), one FRF per point (in the order the points are first hit) and response,
        with coherence, H2, the number of hits averaged, ``decay_rate_1_s = 1 / tau_s`` (0
        without a window) and the hits' spectra for the bootstrap.

    Raises
    ------
    FRFError
        Records of the wrong dimensions, no hit, or an unknown ``estimator``.
    """
    force_records = np.asarray(force_records, float)
    response_records = np.asarray(response_records, float)
    if force_records.ndim != 2 or response_records.ndim != 3:
        raise FRFError("force_records must be (n_hits, n) and response_records (n_hits, n_resp, n)")
    n_hits, n = force_records.shape
    if n_hits == 0:
        raise FRFError("frfs_from_hits needs at least one accepted hit, got none")
    if estimator not in ("H1", "H2"):
        raise FRFError(f"estimator must be 'H1' or 'H2', got {estimator!r}")
    w_exp = np.ones(n) if tau_s is None else exponential_window(n, fs_hz, tau_s)
    w_force = force_window(n, fs_hz, end_s=force_end_s, taper_s=force_taper_s)
    f_spec = np.fft.rfft(force_records * (w_exp * w_force), axis=-1)
    x_spec = np.fft.rfft(response_records * w_exp, axis=-1)
    freq_hz = np.fft.rfftfreq(n, 1.0 / fs_hz)
    points_order = list(dict.fromkeys(hit_points))
    frf, h2, coh, rsp, pts, n_avg = [], [], [], [], [], []
    hit_points_arr = np.asarray(hit_points)
    for point in points_order:
        sel = hit_points_arr == point
        h1_p, h2_p, coh_p = frf_estimates(f_spec[sel], x_spec[sel])
        for r, name in enumerate(response_names):
            frf.append(h1_p[r] if estimator == "H1" else h2_p[r])
            h2.append(h2_p[r])
            coh.append(coh_p[r])
            rsp.append(name)
            pts.append(point)
            n_avg.append(int(sel.sum()))
    meta = dict(meta or {})
    meta.update(estimator=estimator, tau_s=tau_s, force_window_end_s=force_end_s,
                force_window_taper_s=force_taper_s, fs_hz=fs_hz, record_samples=n)
    # Drop the 0 Hz line: it is never fitted and a Laplace-domain basis has a root there.
    keep = freq_hz > 0
    return FRFSet(
        freq_hz=freq_hz[keep],
        frf=np.asarray(frf)[:, keep],
        responses=tuple(rsp),
        points=tuple(pts),
        kind="accelerance",
        coherence=np.asarray(coh)[:, keep],
        decay_rate_1_s=0.0 if tau_s is None else 1.0 / tau_s,
        n_averages=tuple(n_avg),
        h2=np.asarray(h2)[:, keep],
        meta=meta,
        hit_spectra=(f_spec[:, keep], x_spec[:, :, keep], tuple(hit_points), tuple(response_names)),
    )


def synthesize(
    freq_hz: np.ndarray,
    poles: np.ndarray,
    residues: np.ndarray,
    *,
    power: int = 0,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> np.ndarray:
    """FRFs from receptance pole-residue terms, in the kind ``s^power H``.

    Parameters
    ----------
    freq_hz : (n_freq,) array_like
        Frequencies in Hz, ``s = 2 i pi freq_hz``; complex values are allowed (an axis
        shifted off the imaginary one, e.g. by a window's decay rate).
    poles : (n_modes,) array_like of complex
        The poles in rad/s, upper half plane.
    residues : (n_frf, n_modes) array_like of complex
        Receptance residues R (``H = sum R/(s-lambda) + conj(R)/(s-conj(lambda))``), in
        1/(kg s).
    power : int, optional
        The kind: 0 receptance (default), 1 mobility, 2 accelerance.
    lower, upper : (n_frf,) array_like of float, optional
        Real coefficients of ``s^(power-2)`` and ``s^power`` (residual terms); None: no such
        term.

    Returns
    -------
    (n_frf, n_freq) ndarray of complex
        The FRFs ``s^power H`` in SI units of the kind (m/N, m/s/N or m/s^2/N).
    """
    s = 2j * np.pi * np.asarray(freq_hz)  # complex frequencies allowed (shifted axis)
    poles = np.asarray(poles, complex)
    residues = np.atleast_2d(np.asarray(residues, complex))
    h = residues @ (1.0 / (s[None, :] - poles[:, None])) + np.conj(residues) @ (
        1.0 / (s[None, :] - np.conj(poles)[:, None]))
    h = h * s**power
    if lower is not None:
        h = h + np.asarray(lower, float)[:, None] * s ** (power - 2)
    if upper is not None:
        h = h + np.asarray(upper, float)[:, None] * s**power
    return h


def modal_to_residues(f_hz, zeta, a_per_kg) -> tuple[np.ndarray, np.ndarray]:
    """Real modal constants A (n_frf, n_modes) -> (poles, receptance residues A/(2 i w_d)).

    Parameters
    ----------
    f_hz : (n_modes,) array_like of float
        Natural frequencies in Hz.
    zeta : (n_modes,) array_like of float
        Damping ratios (dimensionless).
    a_per_kg : (n_frf, n_modes) array_like of float
        Real modal constants in 1/kg.

    Returns
    -------
    poles : (n_modes,) ndarray of complex
        The poles in rad/s, upper half plane.
    residues : (n_frf, n_modes) ndarray of complex
        The receptance residues ``A / (2 i w_d)`` in 1/(kg s), for :func:`synthesize`.
    """
    poles = f_zeta_to_poles(f_hz, zeta)
    residues = np.asarray(a_per_kg, float) / (2j * poles.imag)
    return poles, residues
