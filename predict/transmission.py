"""Low-order rational models of a transmission with several inputs, identified from strokes.

A ``Transmission`` maps inputs u_i(t) (the predicted contact force, its moments about the
racket's centre of gravity, the predicted grip acceleration ...) to one output y(t) (the grip,
wrist or elbow acceleration measured on a player) as a continuous-time linear system with
one denominator common to every input::

    Y(s) = sum_i H_i(s) U_i(s),   H_i(s) = d_i + sum_k r_ik / (s - p_k)

with real impulse responses (complex poles come with their conjugates, and so do their
residues). The poles are the hand-arm system's (and the racket's, as held), shared by every
path from an input to the output; the residues say how much each input drives each pole.

Identification (``identify_transmission``), from the strokes of a session:

1. the inputs' frequency responses to the output, by least squares over strokes at each
   frequency line (the multiple-input H1 estimate), with their multiple coherence;
2. the poles, from a global rational-fraction polynomial fit of those responses with one
   common denominator (``ident.rfp``, Richardson and Formenti), at ``n_poles``;
3. the residues and direct terms, by linear least squares on the time signals of all strokes,
   with the poles fixed (each regressor is an input convolved exactly with one pole's impulse
   response, ``pole_responses``), so that the fit is of the waveforms themselves, not of
   spectra of windows cut in the middle of a decay;
4. the poles refined by nonlinear least squares on the same waveforms, the residues solved
   at every step (variable projection; ``scipy.optimize.least_squares``).

Notes
-----
Time signals are rows (one stroke a row) on a uniform clock of ``fs_hz``, zero before the
impact. Responses are computed exactly for inputs that are linear between samples
(first-order hold): for a pole p, z[n+1] = e^{pT} z[n] + c0 u[n] + c1 u[n+1], c1 = I1 / T,
c0 = I0 - c1, I0 = (e^{pT} - 1)/p, I1 = (e^{pT} - 1 - pT)/p^2. The model is written for any
clock, so a transmission identified at a recording's rate applies at the predictor's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.optimize import least_squares
from scipy.signal import lfilter
from scipy.special import expit
from threadpoolctl import threadpool_limits

from ident.frf import PASSBAND_FRACTION

#: the largest damping ratio a pole of a transmission may have (beyond it a pair is two real
#: poles in all but name, and a nonlinear fit could wander there)
MAX_ZETA = 0.95
#: evaluations a parameter of the short refinement that screens the starts of the pole fit
SCREEN_NFEV = 8


class TransmissionError(ValueError):
    """A transmission that cannot be identified or applied: names the rule and the value."""


@dataclass(frozen=True, eq=False)  # holds arrays
class Transmission:
    """A continuous-time model with several inputs and one output (module notes).

    Attributes
    ----------
    inputs : tuple of str
        The inputs' names, in the order of ``residues``' rows.
    output : str
        What the model predicts (``grip_m_s2``, ``wrist_m_s2``, ``elbow_m_s2``).
    poles_rad_s : ndarray (n_poles,) complex
        Stable poles (negative real parts), each complex one with its conjugate.
    residues : ndarray (n_inputs, n_poles) complex
        Residues, conjugate where the poles are.
    direct : ndarray (n_inputs,)
        Direct (feed-through) terms.
    band_hz : (low, high)
        The band the poles were fitted in.
    quality : dict
        Figures of the fit: the training NRMSE and the multiple coherence in the band.
    """

    inputs: tuple
    output: str
    poles_rad_s: np.ndarray
    residues: np.ndarray
    direct: np.ndarray
    band_hz: tuple
    quality: dict

    def __post_init__(self) -> None:
        poles = np.asarray(self.poles_rad_s, complex)
        residues = np.atleast_2d(np.asarray(self.residues, complex))
        direct = np.asarray(self.direct, float)
        if residues.shape != (len(self.inputs), poles.size) or direct.shape != (len(self.inputs),):
            raise TransmissionError(
                f"residues must be ({len(self.inputs)}, {poles.size}) and direct "
                f"({len(self.inputs)},), got {residues.shape} and {direct.shape}")
        if np.any(poles.real >= 0):
            raise TransmissionError(f"every pole must be stable (real part < 0), got "
                                    f"{poles[poles.real >= 0]}")
        object.__setattr__(self, "poles_rad_s", poles)
        object.__setattr__(self, "residues", residues)
        object.__setattr__(self, "direct", direct)

    @property
    def n_poles(self) -> int:
        return int(self.poles_rad_s.size)

    @property
    def f_hz(self) -> np.ndarray:
        """Natural frequencies of the poles (Hz)."""
        return np.abs(self.poles_rad_s) / (2 * np.pi)

    @property
    def zeta(self) -> np.ndarray:
        """Damping ratios of the poles."""
        return -self.poles_rad_s.real / np.abs(self.poles_rad_s)

    def frequency_response(self, freq_hz) -> np.ndarray:
        """H_i(i 2 pi f), shape (n_inputs, n_freq).

        Parameters
        ----------
        freq_hz : array_like (n_freq,)
            Frequencies, Hz.

        Returns
        -------
        numpy.ndarray of complex, shape (n_inputs, n_freq)
            Each input's frequency response to the output, in the output's unit per the input's
            unit (e.g. (m/s^2)/N for ``force_n``), one row an input in the order of ``inputs``.
        """
        s = 2j * np.pi * np.asarray(freq_hz, float)
        return self.direct[:, None] + self.residues @ (1.0 / (s[None, :] - self.poles_rad_s[:, None]))

    def respond(self, inputs: dict, fs_hz: float) -> np.ndarray:
        """The output for ``inputs`` (name -> array, rows on a clock of ``fs_hz``).

        Parameters
        ----------
        inputs : dict
            Input name -> array (n_rows, n_samples) (a 1-D array is one row), on a uniform clock,
            zero before the impact; every name of ``self.inputs`` is needed, others are ignored.
        fs_hz : float
            The inputs' sample rate, Hz.

        Returns
        -------
        numpy.ndarray, shape (n_rows, n_samples)
            The modelled output (the unit of ``output``, m/s^2 for an acceleration).

        Raises
        ------
        TransmissionError
            An input of the model is missing from ``inputs``.
        """
        missing = [name for name in self.inputs if name not in inputs]
        if missing:
            raise TransmissionError(f"the transmission to {self.output} needs the inputs "
                                    f"{missing}")
        u = np.stack([np.atleast_2d(np.asarray(inputs[name], float)) for name in self.inputs])
        regressors = pole_responses(u, self.poles_rad_s, fs_hz)  # (n_in, n_poles, n, t)
        y = np.einsum("ik,iknt->nt", self.residues, regressors).real
        return y + np.einsum("i,int->nt", self.direct, u)

    # ---------------------------------------------------------------- file form
    def to_dict(self) -> dict:
        upper = self.poles_rad_s.imag >= 0
        return {
            "inputs": list(self.inputs), "output": self.output,
            "poles": [{"f_hz": float(f), "zeta": float(z), "real": p.real == 0 or p.imag == 0}
                      for f, z, p in zip(self.f_hz[upper], self.zeta[upper],
                                         self.poles_rad_s[upper])],
            "poles_rad_s": [[float(p.real), float(p.imag)] for p in self.poles_rad_s[upper]],
            "residues": [[[float(r.real), float(r.imag)] for r in row[upper]]
                         for row in self.residues],
            "direct": [float(d) for d in self.direct],
            "band_hz": [float(self.band_hz[0]), float(self.band_hz[1])],
            "quality": self.quality,
        }

    @classmethod
    def from_dict(cls, data: dict, *, where: str = "FIT.json") -> Transmission:
        """A transmission read back from its file form (:meth:`to_dict`, FIT.json's ``hand_arm``).

        Parameters
        ----------
        data : dict
            ``inputs``, ``output``, ``poles_rad_s`` and ``residues`` of the upper half plane (real
            and imaginary parts, rad/s; the conjugates are added), ``direct``, ``band_hz`` (Hz) and
            optionally ``quality``.
        where : str, optional
            The file's name (and the key) in messages.

        Returns
        -------
        Transmission
            The model, every complex pole with its conjugate.

        Raises
        ------
        TransmissionError
            A key is missing or a value is malformed.
        """
        try:
            upper = np.array([complex(re, im) for re, im in data["poles_rad_s"]])
            res_upper = np.array([[complex(re, im) for re, im in row] for row in data["residues"]])
            poles, residues = _with_conjugates(upper, res_upper)
            return cls(inputs=tuple(data["inputs"]), output=str(data["output"]),
                       poles_rad_s=poles, residues=residues,
                       direct=np.asarray(data["direct"], float),
                       band_hz=tuple(data["band_hz"]), quality=dict(data.get("quality", {})))
        except (KeyError, TypeError, ValueError) as exc:
            raise TransmissionError(f"{where}: a transmission model must have inputs, output, "
                                    f"poles_rad_s, residues, direct and band_hz: {exc}") from None


def _with_conjugates(upper: np.ndarray, residues_upper: np.ndarray):
    """The poles (and residues) of the upper half plane completed with their conjugates
    (real poles once)."""
    real = upper.imag == 0
    poles = np.concatenate([upper, np.conj(upper[~real])])
    residues = np.concatenate([residues_upper, np.conj(residues_upper[:, ~real])], axis=1)
    return poles, residues


# ---------------------------------------------------------------------- numerics
def pole_responses(u: np.ndarray, poles_rad_s: np.ndarray, fs_hz: float) -> np.ndarray:
    """Each input convolved with each pole's impulse response e^{p t}, exactly for inputs
    linear between samples (module notes): shape (n_inputs, n_poles, n_rows, n_samples),
    complex. ``u`` is (n_inputs, n_rows, n_samples).

    Parameters
    ----------
    u : numpy.ndarray (n_inputs, n_rows, n_samples)
        The inputs, one row a stroke, on a uniform clock.
    poles_rad_s : numpy.ndarray (n_poles,) complex
        The poles p, rad/s.
    fs_hz : float
        The clock's sample rate, Hz.

    Returns
    -------
    numpy.ndarray of complex, shape (n_inputs, n_poles, n_rows, n_samples)
        ``int e^{p (t - tau)} u(tau) dtau``, in the input's unit times s.
    """
    u = np.asarray(u, float)
    dt = 1.0 / float(fs_hz)
    out = np.empty((u.shape[0], poles_rad_s.size) + u.shape[1:], complex)
    for k, p in enumerate(np.asarray(poles_rad_s, complex)):
        e, _, _, c0, c1 = _hold_coefficients(p, dt)
        # z[n] = e z[n-1] + c1 u[n] + c0 u[n-1]: one first-order recursion (scipy's lfilter)
        out[:, k] = lfilter([c1, c0], [1.0, -e], u, axis=-1)
    return out


class _Hold(NamedTuple):
    """The first-order-hold recursion's coefficients of one pole (module notes)."""

    e: complex   # e^{p dt}
    i0: complex  # (e - 1) / p
    i1: complex  # (e - 1 - p dt) / p^2
    c0: complex  # i0 - c1
    c1: complex  # i1 / dt


def _hold_coefficients(p: complex, dt: float) -> _Hold:
    """The first-order-hold recursion's coefficients of pole ``p`` at step ``dt`` (module
    notes, :class:`_Hold`)."""
    e = np.exp(p * dt)
    i0 = (e - 1.0) / p
    i1 = (e - 1.0 - p * dt) / (p * p)
    c1 = i1 / dt
    return _Hold(e, i0, i1, i0 - c1, c1)


def pole_response_derivatives(u: np.ndarray, poles_rad_s: np.ndarray, fs_hz: float,
                              responses: np.ndarray) -> np.ndarray:
    """d/dp of each pole's responses ``responses`` (from ``pole_responses``, same shape), exact
    for the first-order-hold recursion: differentiating z[n] = e z[n-1] + c1 u[n] + c0 u[n-1]
    in p gives the same recursion driven by e' z[n-1] + c1' u[n] + c0' u[n-1].

    Parameters
    ----------
    u : numpy.ndarray (n_inputs, n_rows, n_samples)
        The inputs, as for :func:`pole_responses`.
    poles_rad_s : numpy.ndarray (n_poles,) complex
        The poles, rad/s.
    fs_hz : float
        The clock's sample rate, Hz.
    responses : numpy.ndarray of complex, (n_inputs, n_poles, n_rows, n_samples)
        :func:`pole_responses` of ``u`` and these poles.

    Returns
    -------
    numpy.ndarray of complex, shape of ``responses``
        The derivative of each response in its pole (the response's unit times s).
    """
    u = np.asarray(u, float)
    dt = 1.0 / float(fs_hz)
    out = np.empty_like(responses)
    for k, p in enumerate(np.asarray(poles_rad_s, complex)):
        e, i0, i1, _, _ = _hold_coefficients(p, dt)
        de = dt * e
        di0 = (de - i0) / p
        di1 = (de - dt) / (p * p) - 2.0 * i1 / p
        dc1 = di1 / dt
        dc0 = di0 - dc1
        out[:, k] = (lfilter([dc1, dc0], [1.0, -e], u, axis=-1)
                     + lfilter([0.0, de], [1.0, -e], responses[:, k], axis=-1))
    return out


def _real_design(regressors: np.ndarray, u: np.ndarray, poles: np.ndarray) -> tuple:
    """Real least-squares columns for the residues of the upper-half-plane poles (a complex
    pole's pair as 2 Re(r z): columns 2 Re z and -2 Im z for Re r and Im r) and the direct
    terms; ``regressors`` from ``pole_responses``."""
    cols, index = [], []
    for i in range(u.shape[0]):
        for k, p in enumerate(poles):
            z = regressors[i, k]
            if p.imag == 0:
                cols.append(z.real)
                index.append((i, k, "real"))
            else:
                cols += [2.0 * z.real, -2.0 * z.imag]
                index += [(i, k, "re"), (i, k, "im")]
        cols.append(u[i])
        index.append((i, None, "direct"))
    return np.stack([c.ravel() for c in cols], axis=1), index


def _solve_residues(u: np.ndarray, y: np.ndarray, upper: np.ndarray, fs_hz: float,
                    weights: np.ndarray) -> tuple:
    """Residues (n_inputs, n_upper) and direct terms by weighted linear least squares on the
    waveforms, the poles ``upper`` fixed; and the weighted residual vector."""
    fit = _LinearFit(u, y, upper, fs_hz, weights)
    residues = np.zeros((u.shape[0], upper.size), complex)
    direct = np.zeros(u.shape[0])
    for c, (i, k, part) in zip(fit.coef, fit.index):
        if part == "direct":
            direct[i] = c
        elif part == "im":
            residues[i, k] += 1j * c
        else:
            residues[i, k] += c
    return residues, direct, fit.resid


class _LinearFit:
    """The linear half of the variable projection at fixed poles ``upper``: the regressors,
    the design (columns as ``_real_design``), the weighted least-squares coefficients and the
    weighted residual ``resid = w (design @ coef - y)``, kept for the Jacobian."""

    def __init__(self, u, y, upper, fs_hz, weights):
        self.u, self.upper, self.fs_hz = u, upper, fs_hz
        self.regressors = pole_responses(u, upper, fs_hz)
        design, self.index = _real_design(self.regressors, u, upper)
        self.w = np.repeat(weights, y.shape[1])
        self.a = design * self.w[:, None]
        self.normal = _NormalEquations(self.a)
        self.coef = self.normal.least_squares(y.ravel() * self.w)
        self.resid = self.a @ self.coef - y.ravel() * self.w

    def jacobian(self, dp_dx: list) -> np.ndarray:
        """d resid / d x for parameters ``x`` of the poles, parameter j moving pole
        ``dp_dx[j][0]`` by ``dp_dx[j][1]`` (complex, per unit of x_j).

        The exact variable-projection derivative (Golub and Pereyra 1973): with A the weighted
        design, c its coefficients and r the residual, d r = P (dA c) - A^+T (dA^T r), P the
        projector off A's columns. dA is non-zero only in the moved pole's columns, from the
        derivative of its responses (``pole_response_derivatives``); one solve with the
        normal matrix serves every parameter. scipy's least_squares would otherwise difference
        the whole projection once a parameter.

        For a pair, whose columns are 2 Re z and -2 Im z with coefficients Re r and Im r,
        dA c = 2 Re(g sum_i r_i dz_i) and dA^T r has 2 Re(g dz_i . w r) and -2 Im(g dz_i . w r),
        g = dp/dx; a real pole's column is Re z."""
        u, upper = self.u, self.upper
        columns = {key: col for col, key in enumerate(self.index)}
        moved = sorted({k for k, _ in dp_dx})
        n_in = u.shape[0]
        dz = pole_response_derivatives(u, upper[moved], self.fs_hz, self.regressors[:, moved])
        dz = dz.reshape(n_in, len(moved), -1)
        q = dz @ (self.w * self.resid)                     # (n_in, n_moved): dz_i . w r
        v = np.empty((self.a.shape[0], len(dp_dx)))
        t = np.zeros((self.a.shape[1], len(dp_dx)))
        driven = {}                                         # pole -> sum_i r_i dz_i
        for j, (k, g) in enumerate(dp_dx):
            m = moved.index(k)
            if upper[k].imag == 0:
                cols = [columns[(i, k, "real")] for i in range(n_in)]
                if k not in driven:
                    driven[k] = self.coef[cols] @ dz[:, m]
                v[:, j] = (g * driven[k]).real
                t[cols, j] = (g * q[:, m]).real
            else:
                re = [columns[(i, k, "re")] for i in range(n_in)]
                im = [columns[(i, k, "im")] for i in range(n_in)]
                if k not in driven:
                    driven[k] = (self.coef[re] + 1j * self.coef[im]) @ dz[:, m]
                v[:, j] = 2.0 * (g * driven[k]).real
                t[re, j] = 2.0 * (g * q[:, m]).real
                t[im, j] = -2.0 * (g * q[:, m]).imag
        v *= self.w[:, None]
        return v - self.a @ self.normal.solve(self.a.T @ v + t)


class _NormalEquations:
    """The normal equations of a tall ``a`` (thousands of rows, tens of columns), column-scaled
    and factored once by Cholesky, which is several times faster than an SVD-based solver on
    this shape and called thousands of times by the pole refinement; where the scaled Gram
    matrix is too ill-conditioned for it (cond > 1e10: the normal equations square the
    condition number), the SVD solver for the least squares and the pseudo-inverse for the
    Jacobian's solve (which needs a direction, not digits)."""

    def __init__(self, a: np.ndarray):
        scale = np.sqrt(np.einsum("ij,ij->j", a, a))
        scale[scale == 0] = 1.0
        self.scale = scale
        self.scaled = a / scale
        self.gram = self.scaled.T @ self.scaled
        self.factor = None
        if np.linalg.cond(self.gram) < 1e10:
            try:
                self.factor = cho_factor(self.gram, check_finite=False)
            except np.linalg.LinAlgError:
                pass

    def least_squares(self, b: np.ndarray) -> np.ndarray:
        """argmin ||a x - b||."""
        if self.factor is not None:
            return cho_solve(self.factor, self.scaled.T @ b, check_finite=False) / self.scale
        return np.linalg.lstsq(self.scaled, b, rcond=None)[0] / self.scale

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """(a^T a)^+ rhs, for a matrix of right-hand sides."""
        scaled_rhs = rhs / self.scale[:, None]
        if self.factor is not None:
            x = cho_solve(self.factor, scaled_rhs, check_finite=False)
        else:
            x = np.linalg.pinv(self.gram, hermitian=True) @ scaled_rhs
        return x / self.scale[:, None]


def mimo_h1(u: np.ndarray, y: np.ndarray, fs_hz: float, band_hz) -> tuple:
    """The inputs' frequency responses to the output by least squares over rows at each line
    of the band (n_inputs, n_freq), the lines (Hz), and the multiple coherence (n_freq,).

    Parameters
    ----------
    u : numpy.ndarray (n_inputs, n_rows, n_samples)
        The inputs, one row a stroke.
    y : numpy.ndarray (n_rows, n_samples)
        The output, on the same clock.
    fs_hz : float
        The clock's sample rate, Hz.
    band_hz : sequence of float
        ``(low, high)``, Hz: the lines kept (0 Hz left out). The rows are zero-padded to twice
        their length, so the lines are ``fs_hz / (2 n_samples)`` apart.

    Returns
    -------
    h : numpy.ndarray of complex, shape (n_inputs, n_freq)
        The frequency responses, the output's unit per the input's.
    freq_hz : numpy.ndarray, shape (n_freq,)
        The lines, Hz.
    coherence : numpy.ndarray, shape (n_freq,)
        The multiple coherence: the fraction (0 to 1) of the output's power at each line that
        the inputs explain (0 where the output has none).
    """
    n = 2 * y.shape[-1]
    freq = np.fft.rfftfreq(n, 1.0 / fs_hz)
    keep = (freq >= band_hz[0]) & (freq <= band_hz[1]) & (freq > 0)
    spec_u = np.fft.rfft(u, n, axis=-1)[..., keep]     # (n_in, n_rows, n_freq)
    spec_y = np.fft.rfft(y, n, axis=-1)[..., keep]     # (n_rows, n_freq)
    a = np.transpose(spec_u, (2, 1, 0))                # (n_freq, n_rows, n_in)
    h = np.empty((keep.sum(), u.shape[0]), complex)
    coherence = np.empty(keep.sum())
    for f in range(a.shape[0]):
        h[f] = np.linalg.lstsq(a[f], spec_y[:, f], rcond=None)[0]
        fitted = a[f] @ h[f]
        power = np.sum(np.abs(spec_y[:, f]) ** 2)
        coherence[f] = np.sum(np.abs(fitted) ** 2) / power if power > 0 else 0.0
    return h.T, freq[keep], coherence


def identify_transmission(inputs: dict, output: np.ndarray, fs_hz: float, *,
                          output_name: str, n_poles: int, band_hz,
                          refine: bool = True) -> Transmission:
    """A ``Transmission`` from strokes (module notes).

    Parameters
    ----------
    inputs : dict name -> ndarray (n_strokes, n_samples)
        The inputs (``predict.handarm.INPUTS``), zero before the impact.
    output : ndarray (n_strokes, n_samples)
        The measured signal, on the same clock (zero-mean noise before the impact is fine).
    fs_hz : float
        The clock's sample rate, Hz.
    output_name : str
        The output's name (``grip_m_s2``, ``wrist_m_s2``, ``elbow_m_s2``).
    n_poles : int
        The model's order (number of poles, even: complex pairs).
    band_hz : (low, high)
        Where the poles are fitted (and the coherence reported), Hz.
    refine : bool
        Refine the poles on the waveforms (step 4).

    Returns
    -------
    Transmission
        The model, with ``quality`` holding the median training NRMSE over strokes, the
        median multiple coherence in the band and the number of strokes.

    Raises
    ------
    TransmissionError
        Inputs and output differ in shape, there are no more strokes than inputs, or
        ``n_poles`` is not an even number of at least 2.
    """
    names = tuple(inputs)
    u = np.stack([np.asarray(inputs[k], float) for k in names])
    y = np.asarray(output, float)
    if u.shape[1:] != y.shape:
        raise TransmissionError(f"inputs {u.shape[1:]} and output {y.shape} differ in shape")
    if y.shape[0] <= len(names):
        raise TransmissionError(f"{y.shape[0]} strokes cannot identify {len(names)} inputs' "
                                "responses: more strokes than inputs are needed")
    n_poles = int(n_poles)
    if n_poles < 2 or n_poles % 2:
        raise TransmissionError(f"n_poles must be an even number >= 2, got {n_poles}")
    # the least-squares problems here are small (thousands x tens): one BLAS thread solves
    # them in milliseconds, several threads fighting over two cores take a hundred times longer
    with threadpool_limits(1):
        return _identify(names, u, y, fs_hz, output_name, n_poles, band_hz, refine)


def _identify(names, u, y, fs_hz, output_name, n_poles, band_hz, refine) -> Transmission:
    from ident.frf import FRFSet
    from ident.rfp import build_system

    h, freq, coherence = mimo_h1(u, y, fs_hz, band_hz)
    frfs = FRFSet(freq_hz=freq, frf=h, responses=(output_name,) * len(names), points=names,
                  kind="accelerance")
    poles, _, _ = build_system(frfs, n_poles).solve(n_poles)
    # every stroke weighs the same (its residual over its own norm)
    weights = 1.0 / np.maximum(np.sqrt(np.sum(y * y, axis=1)), 1e-300)
    # three starts, the RFP's poles (completed from the grid where it found too few) and a
    # log-spaced grid over the band, lightly and heavily damped: the waveform fit is not
    # convex, and on a known system each start alone misses a pole in some cases
    # (tests/predict/test_transmission.py)
    starts = [_completed(_stable_upper(poles, band_hz, fs_hz), n_poles // 2, band_hz, fs_hz),
              _grid_poles(n_poles // 2, band_hz, fs_hz, zeta=0.05),
              _grid_poles(n_poles // 2, band_hz, fs_hz, zeta=0.3)]
    # Each start is refined a little (``SCREEN_NFEV`` evaluations a parameter) and only the
    # best goes on to convergence: the starts differ by which basin they fall into, and that
    # shows within a few iterations, while the full refinement costs most of the time.
    best = None
    for upper in starts:
        if refine:
            upper = _refine_poles(u, y, upper, fs_hz, weights, band_hz, nfev_per_param=SCREEN_NFEV)
        residues, direct, resid = _solve_residues(u, y, upper, fs_hz, weights)
        cost = float(resid @ resid)
        if best is None or cost < best[0]:
            best = (cost, upper, residues, direct, resid)
    if refine:
        upper = _refine_poles(u, y, best[1], fs_hz, weights, band_hz)
        residues, direct, resid = _solve_residues(u, y, upper, fs_hz, weights)
        if float(resid @ resid) <= best[0]:
            best = (float(resid @ resid), upper, residues, direct, resid)
    _, upper, residues, direct, resid = best
    poles_all, residues_all = _with_conjugates(upper, residues)
    nrmse = np.sqrt(np.sum(resid.reshape(y.shape) ** 2, axis=1))
    quality = {"nrmse_training_median": float(np.median(nrmse)),
               "coherence_median": float(np.median(coherence)),
               "n_strokes": int(y.shape[0])}
    return Transmission(inputs=names, output=output_name, poles_rad_s=poles_all,
                        residues=residues_all, direct=direct,
                        band_hz=(float(band_hz[0]), float(band_hz[1])), quality=quality)


def _stable_upper(poles: np.ndarray, band_hz, fs_hz: float) -> np.ndarray:
    """The fitted poles in the upper half plane (and the real ones) below 0.45 ``fs_hz``,
    made stable and at most ``MAX_ZETA`` damped: a pole in the right half plane is mirrored (its magnitude response
    is the same), one at the origin moved to the band's lower edge."""
    out = []
    for p in np.asarray(poles, complex):
        if (p.imag < 0 or abs(p) >= 2 * np.pi * PASSBAND_FRACTION * fs_hz
                or abs(p) < np.pi * band_hz[0]):
            continue
        if p.real >= 0:
            p = complex(-abs(p.real), p.imag) if p.real > 0 else complex(
                -2 * np.pi * band_hz[0], p.imag)
        out.append(_clip_damping(p))
    return np.array(out, complex)


def _grid_poles(n_pairs: int, band_hz, fs_hz: float, zeta: float) -> np.ndarray:
    """``n_pairs`` complex poles log-spaced over the band (below 0.45 fs), damping ``zeta``."""
    hi = min(float(band_hz[1]), 0.4 * fs_hz)
    lo = max(float(band_hz[0]), 1e-3)
    f = np.geomspace(2 * lo, hi / 2, n_pairs) if n_pairs > 1 else np.array([np.sqrt(lo * hi)])
    wn = 2 * np.pi * f
    return wn * complex(-zeta, np.sqrt(1 - zeta * zeta))


def _completed(upper: np.ndarray, n_pairs: int, band_hz, fs_hz: float) -> np.ndarray:
    """The RFP's complex poles, the most lightly damped first, completed from the grid to
    ``n_pairs`` (it may give real poles or poles outside the band instead)."""
    pairs = upper[upper.imag > 0]
    pairs = pairs[np.argsort(-pairs.real / np.abs(pairs))][:n_pairs]
    grid = _grid_poles(n_pairs, band_hz, fs_hz, zeta=0.2)
    return np.concatenate([pairs, grid[: n_pairs - pairs.size]])


def _clip_damping(p: complex) -> complex:
    if p.imag == 0:
        return p
    wn = abs(p)
    zeta = min(-p.real / wn, MAX_ZETA)
    return complex(-zeta * wn, wn * np.sqrt(1 - zeta * zeta))


def _refine_poles(u, y, upper, fs_hz, weights, band_hz, nfev_per_param: int = 40) -> np.ndarray:
    """The poles that minimise the waveform residual, the residues solved at each step
    (variable projection), in (log natural frequency, logit of the damping ratio)."""
    complex_ = upper.imag > 0

    def unpack(x):
        out = upper.copy()
        j = 0
        for k in range(upper.size):
            if complex_[k]:
                wn = np.exp(x[j])
                zeta = MAX_ZETA * expit(x[j + 1])  # the logistic, without overflow
                out[k] = complex(-zeta * wn, wn * np.sqrt(1 - zeta * zeta))
                j += 2
            else:
                out[k] = -np.exp(x[j])
                j += 1
        return out

    # natural frequencies stay below 0.45 fs: a pole above the Nyquist frequency would stand
    # for its alias at this clock and for something else at any other; and above half the
    # band's lower edge: a pole near 0 Hz fits the drift of a short window with huge,
    # cancelling residues that blow up on any other window
    log_wn_max = np.log(2 * np.pi * PASSBAND_FRACTION * fs_hz)
    log_wn_min = np.log(2 * np.pi * 0.5 * max(float(band_hz[0]), 1e-3))
    x0, lo, hi = [], [], []
    for p in upper:
        wn = float(np.clip(abs(p), np.exp(log_wn_min) * 1.01, np.exp(log_wn_max) * 0.99))
        if p.imag > 0:
            zeta = np.clip(-p.real / abs(p), 1e-4, MAX_ZETA * (1 - 1e-6))
            x0 += [np.log(wn), np.log(zeta / (MAX_ZETA - zeta))]
            lo += [log_wn_min, -np.inf]
            hi += [log_wn_max, np.inf]
        else:
            x0.append(np.log(wn))
            lo.append(log_wn_min)
            hi.append(log_wn_max)

    def dp_dx(x) -> list:
        """(pole, d p / d x_j) for each parameter: d p / d log wn = p; for a pair
        d p / d zeta = -wn (1 + i zeta / sqrt(1 - zeta^2)), d zeta / d x = zeta (1 - zeta / MAX_ZETA);
        a real pole -exp(x): d p / d x = p."""
        poles, out, j = unpack(x), [], 0
        for k in range(upper.size):
            out.append((k, poles[k]))
            if complex_[k]:
                wn = np.exp(x[j])
                zeta = MAX_ZETA * expit(x[j + 1])
                out.append((k, -wn * (1 + 1j * zeta / np.sqrt(1 - zeta * zeta))
                            * zeta * (1 - zeta / MAX_ZETA)))
                j += 2
            else:
                j += 1
        return out

    # scipy asks for the Jacobian at the point whose residual it has just computed: the
    # linear fit there is kept for it
    last: dict = {}

    def fit_at(x) -> _LinearFit:
        key = np.asarray(x, float).tobytes()
        if last.get("key") != key:
            last.update(key=key, fit=_LinearFit(u, y, unpack(x), fs_hz, weights))
        return last["fit"]

    def residual(x):
        return fit_at(x).resid

    def jacobian(x):
        return fit_at(x).jacobian(dp_dx(x))

    sol = least_squares(residual, np.array(x0), jac=jacobian, bounds=(lo, hi), method="trf",
                        x_scale=1.0, max_nfev=nfev_per_param * len(x0))
    return unpack(sol.x)
