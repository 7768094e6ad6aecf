"""The cost of the multiplier fit over one session's strokes, and its closed-form parts.

``SessionCost`` holds the measured windows of the used strokes as the cost sees them (taken
at the fit rate, band-passed, cut to the cost windows) and evaluates the predictor on them:
the grip and wrist cost of every stroke, the cost curves over a grid of the total damping
multiplier, the least squares over the nonlinear parameters, and the wrist's linear
coefficients (gain and phase) solved in closed form.

Notes
-----
The wrist prediction is ``a y + b H[y]``: y the predicted wrist signal as filtered for the
cost, H[y] its quadrature (``predict.filters.quadrature``), ``a = g cos(phi)`` and
``b = g sin(phi)`` for a gain g and a transmission phase phi. Both are linear, so they are
solved for at every evaluation (variable projection): per stroke with the decay objective
(each stroke its own amplitudes), else once for the session. Every sum over the wrist window
therefore comes in five, <y,y>, <y,m>, <H,H>, <y,H>, <H,m> (over <m,m>, m the measured
wrist): the keys ``wrist_pp``, ``wrist_pm``, ``wrist_hh``, ``wrist_ph``, ``wrist_hm``.
Residuals are ``(p - m) / ||m||`` per stroke, weighted by the stroke's weight (1, or its
share of the signal energy in the cost window with the decay objective).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares, minimize_scalar
from scipy.signal import sosfiltfilt

from ident.frf import PASSBAND_FRACTION
from predict.filters import bandpass_sos, quadrature
from predict.validation.options import BOUNDS, FitError
from predict.validation.strokes import StrokeError, StrokeSet


def parabolic_min(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Minimum of each row of y (on the common abscissa x) refined by a parabola through the
    best grid point and its neighbours; returns (x_min, at_edge).

    Parameters
    ----------
    x : numpy.ndarray (n_grid,)
        The abscissa, evenly spaced, at least 3 points.
    y : numpy.ndarray (n_rows, n_grid)
        The values (a 1-D array is one row).

    Returns
    -------
    x_min : numpy.ndarray (n_rows,)
        Each row's minimum, moved by at most one grid step from the best point; the grid point
        itself where it is at an edge.
    at_edge : numpy.ndarray of bool (n_rows,)
        True where the best grid point is the first or the last.
    """
    y = np.atleast_2d(y)
    j = np.argmin(y, axis=1)
    at_edge = (j == 0) | (j == x.size - 1)
    jc = np.clip(j, 1, x.size - 2)
    rows = np.arange(y.shape[0])
    y0, y1, y2 = y[rows, jc - 1], y[rows, jc], y[rows, jc + 1]
    h = x[1] - x[0]
    den = y0 - 2 * y1 + y2
    with np.errstate(invalid="ignore", divide="ignore"):
        step = np.where(den > 0, 0.5 * h * (y0 - y2) / den, 0.0)
    step = np.clip(step, -h, h)
    x_min = np.where(at_edge, x[j], x[jc] + step)
    return x_min, at_edge


def interp_rows(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``numpy.interp`` row by row: each row of ``fp`` at its own abscissa in ``x``.

    Parameters
    ----------
    x : float or array_like (n_rows,)
        One abscissa a row (a single value only serves the first row).
    xp : numpy.ndarray (n_grid,)
        The common abscissae of the rows, increasing.
    fp : numpy.ndarray (n_rows, n_grid)
        The values.

    Returns
    -------
    numpy.ndarray (n_rows,)
        Each row's value at its ``x``.
    """
    return np.array([np.interp(xi, xp, row) for xi, row in zip(np.atleast_1d(x), fp)])


def wrap_deg(x):
    """Angles in degrees wrapped to [-180, 180).

    Parameters
    ----------
    x : float or array_like
        Angles, degrees.

    Returns
    -------
    numpy.ndarray
        The same angles in [-180, 180), degrees, of the shape of ``x``.
    """
    return (np.asarray(x, float) + 180.0) % 360.0 - 180.0


def solve_two_columns(pp, ph, hh, pm, hm):
    """The two-column least squares ``m ~ a p + b h`` from the sums <p,p>, <p,h>, <h,h>,
    <p,m>, <h,m> (arrays, elementwise): returns (a, b, explained), ``explained`` the part
    of <m,m> the fit takes away (a <p,m> + b <h,m>). With h None (no phase), one column.

    Parameters
    ----------
    pp, ph, hh, pm, hm : float or array_like
        The sums, broadcasting together (normalised by <m,m> in the cost, so dimensionless);
        ``ph`` None (and then ``hh``, ``hm`` ignored) for the one column ``p``.

    Returns
    -------
    a, b : numpy.ndarray
        The coefficients: ``a`` 0 where <p,p> is 0, ``b`` 0 without ``h`` or where the
        columns are (nearly) collinear, and then ``a`` that of ``p`` alone.
    explained : numpy.ndarray
        ``a <p,m> + b <h,m>``.
    """
    pp = np.asarray(pp, float)
    if ph is None:
        with np.errstate(invalid="ignore", divide="ignore"):
            a = np.where(pp > 0, pm / np.where(pp > 0, pp, 1.0), 0.0)
        return a, np.zeros_like(a), a * pm
    det = pp * hh - ph * ph
    ok = (pp > 0) & (det > 1e-9 * pp * hh)
    safe = np.where(ok, det, 1.0)
    a = np.where(ok, (hh * pm - ph * hm) / safe, np.where(pp > 0, pm / np.where(pp > 0, pp, 1.0),
                                                           0.0))
    b = np.where(ok, (pp * hm - ph * pm) / safe, 0.0)
    return a, b, a * pm + b * hm


def gain_phase(a, b, phase: bool):
    """(gain, phase_deg) from the linear coefficients a = g cos(phi), b = g sin(phi): the
    gain >= 0 with the phase in [-180, 180), or without a phase the signed gain a.

    Parameters
    ----------
    a, b : float or array_like
        The coefficients of ``y`` and of its quadrature (:func:`solve_two_columns`).
    phase : bool
        Whether the phase is fitted; False: ``b`` is ignored.

    Returns
    -------
    gain : numpy.ndarray
        ``hypot(a, b)``, or ``a`` (signed) without a phase; dimensionless.
    phase_deg : numpy.ndarray
        ``atan2(b, a)`` in degrees, or 0 without a phase.
    """
    if not phase:
        return np.asarray(a, float), np.zeros_like(np.asarray(a, float))
    return np.hypot(a, b), np.degrees(np.arctan2(b, a))


class SessionCost:
    """The numerics shared by the grid, the least squares and the bootstrap (one session).

    Parameters
    ----------
    used : StrokeSet
        The used strokes only.
    predictor : predict.Predictor (or an object with its ``with_knobs`` and ``predict``)
        Evaluated with the wrist gain 1 and phase 0; the cost solves for those itself.
    step : int
        Every ``step``-th sample enters the cost (the fit rate).
    band_hz : (low, high) or None
        Measured and predicted signals are band-passed to it at the fit rate.
    max_total : float
        The largest total multiplier (hand-held x wrist) that keeps every damping ratio < 1.
    stroke_amplitude : bool
        Every stroke its own amplitude factors (solved for in closed form), so that the
        damping is fitted to the shape of the decay (the decay objective).
    grip_window_s, wrist_window_s : (start, end) or None
        The part of the window (s from the impact) that enters the grip and wrist costs.
    energy_weights : bool
        Weigh each stroke by its share of the signal energy in the cost window.
    wrist_gain, wrist_phase : bool
        Whether the session's wrist gain (and phase) are fitted.
    """

    _WRIST_KEYS = ("wrist_pp", "wrist_pm", "wrist_hh", "wrist_ph", "wrist_hm")

    def __init__(self, used: StrokeSet, predictor, *, step: int, band_hz, max_total: float,
                 stroke_amplitude: bool, grip_window_s, wrist_window_s, energy_weights: bool,
                 wrist_gain: bool, wrist_phase: bool):
        self.predictor = predictor
        self.max_total = max_total
        self.stroke_amplitude = stroke_amplitude
        self.phase = bool(wrist_phase)
        self.table = used.table
        self.t_s = used.t_s[::step]
        self.fs_fit = used.fs_hz / step
        self.sos = None
        measured_grip, measured_wrist = used.grip_m_s2[:, ::step], used.wrist_m_s2[:, ::step]
        self.raw_grip, self.raw_wrist = measured_grip, measured_wrist
        if band_hz is not None:
            lo, hi = float(band_hz[0]), float(band_hz[1])
            if not (0 <= lo < hi < PASSBAND_FRACTION * self.fs_fit):
                raise FitError(f"band_hz must satisfy 0 <= low < high < {PASSBAND_FRACTION:g} "
                               "x the fit rate "
                               f"{self.fs_fit:g} Hz, got {band_hz}")
            # measured and predicted go through the same steps: taken at the fit rate, then
            # filtered there (the same filter, the same edge handling). What the subsampling
            # folds down lies above the fit rate's Nyquist frequency, so it lands outside the
            # band (which is below 0.45 x the fit rate) and the filter removes it.
            self.sos = bandpass_sos((lo, hi), self.fs_fit)
            measured_grip = sosfiltfilt(self.sos, measured_grip, axis=1)
            measured_wrist = sosfiltfilt(self.sos, measured_wrist, axis=1)
        self.grip_keep = self._window_mask(grip_window_s)
        self.wrist_keep = self._window_mask(wrist_window_s)
        self.measured_grip = measured_grip[:, self.grip_keep]
        self.measured_wrist = measured_wrist[:, self.wrist_keep]
        self.grip_norm = np.sqrt(np.sum(self.measured_grip ** 2, axis=1))
        self.wrist_norm = np.sqrt(np.sum(self.measured_wrist ** 2, axis=1))
        self.energy_weights = energy_weights
        # per-stroke weights of the cost: 1 (each stroke counts the same), or its share of
        # the signal energy in the cost window (relative to the median stroke)
        self.grip_weight = self._weights(self.grip_norm ** 2)
        self.wrist_weight = self._weights(self.wrist_norm ** 2)
        if np.any(self.grip_norm == 0) or np.any(self.wrist_norm == 0):
            raise StrokeError("a used stroke has an all-zero grip or wrist window")
        self.fit_wrist_gain = wrist_gain
        self.calls = 0

    def _window_mask(self, window) -> np.ndarray:
        keep = np.ones(self.t_s.size, bool)
        if window is not None:
            keep = (self.t_s >= window[0]) & (self.t_s <= window[1])
            if keep.sum() < 16:
                raise FitError(f"cost window {window} keeps {keep.sum()} samples of the "
                               f"window {self.t_s[0]:g} to {self.t_s[-1]:g} s")
        return keep

    def raw_predictions(self, hand: float, wrist: float, arm: float,
                        fscale: float) -> tuple[np.ndarray, np.ndarray]:
        """The predictor's grip and wrist (no gain, no phase) on the fit's clock.

        Parameters
        ----------
        hand, wrist : float
            The hand-held and wrist damping multipliers.
        arm : float
            The arm's equivalent mass, kg.
        fscale : float
            The frequency scale.

        Returns
        -------
        grip_m_s2 : numpy.ndarray (n_strokes, n_t)
            The predicted grip, m/s^2, on ``t_s`` (every ``step``-th sample of the windows),
            unfiltered.
        wrist_m_s2 : numpy.ndarray (n_strokes, n_t)
            The predicted wrist, m/s^2.
        """
        self.calls += 1
        at = self.predictor.with_knobs(hand_multiplier=hand, wrist_multiplier=wrist,
                                       arm_mass_kg=arm, frequency_scale=fscale,
                                       wrist_gain=1.0, wrist_phase_deg=0.0)
        grip, wrist_m_s2 = at.predict(self.table["speed_m_s"].to_numpy(float),
                                      self.table["x_mm"].to_numpy(float),
                                      self.table["y_mm"].to_numpy(float), self.t_s)
        return np.asarray(grip, float), np.asarray(wrist_m_s2, float)

    def _weights(self, energy):
        if not self.energy_weights:
            return np.ones_like(energy)
        return energy / np.median(energy)

    def _quadrature(self, x):
        # x is already filtered as the cost wants it: the quadrature of x itself
        return quadrature(x, self.fs_fit, None)

    def predict(self, hand, wrist, arm, fscale=1.0):
        """Grip and wrist predictions as the cost sees them (filtered, in their windows),
        and the wrist's quadrature (None without a wrist phase).

        Parameters
        ----------
        hand, wrist : float
            The hand-held and wrist damping multipliers; clipped so that neither ``hand`` nor
            ``hand * wrist`` exceeds ``max_total``.
        arm : float
            The arm's equivalent mass, kg.
        fscale : float, optional
            The frequency scale (default 1).

        Returns
        -------
        grip_m_s2 : numpy.ndarray (n_strokes, n_grip)
            The grip, m/s^2, band-passed and cut to the grip's cost window.
        wrist_m_s2 : numpy.ndarray (n_strokes, n_wrist)
            The wrist, m/s^2, band-passed and cut to the wrist's cost window.
        quad_wrist : numpy.ndarray (n_strokes, n_wrist) or None
            The wrist's quadrature, m/s^2, or None without a wrist phase.
        """
        hand = min(hand, self.max_total)
        wrist = min(wrist, self.max_total / hand)  # keeps every damping ratio below 1
        grip, wr = self.raw_predictions(hand, wrist, arm, fscale)
        if self.sos is not None:
            grip = sosfiltfilt(self.sos, grip, axis=1)
            wr = sosfiltfilt(self.sos, wr, axis=1)
        quad_wrist = self._quadrature(wr)[:, self.wrist_keep] if self.phase else None
        return grip[:, self.grip_keep], wr[:, self.wrist_keep], quad_wrist

    @staticmethod
    def _free_amplitude_cost(p, m, norm2):
        """Per row: the cost with the row's own best amplitude c = <p,m>/<p,p>:
        1 - <p,m>^2 / (|p|^2 |m|^2), i.e. one minus the squared (uncentred) correlation.

        c may take either sign: the wrist sensor sits behind the wrist joint and the soft
        tissue, whose resonances lie below the first mode, so in that band it may well move
        against the handle."""
        pm = np.sum(p * m, axis=1)
        pp = np.sum(p * p, axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            explained = np.where(pp > 0, pm ** 2 / (pp * norm2), 0.0)
        return 1.0 - explained

    def _wrist_sums(self, pred_wrist, quad_wrist) -> dict:
        """Per stroke: the wrist sums of the module's class notes, over <m,m>."""
        n2 = self.wrist_norm ** 2
        out = {"wrist_pp": np.sum(pred_wrist * pred_wrist, axis=1) / n2,
               "wrist_pm": np.sum(pred_wrist * self.measured_wrist, axis=1) / n2}
        if quad_wrist is not None:
            out.update(wrist_hh=np.sum(quad_wrist * quad_wrist, axis=1) / n2,
                       wrist_ph=np.sum(pred_wrist * quad_wrist, axis=1) / n2,
                       wrist_hm=np.sum(quad_wrist * self.measured_wrist, axis=1) / n2)
        return out

    @staticmethod
    def _solve_sums(s: dict):
        if "wrist_hh" in s:
            return solve_two_columns(s["wrist_pp"], s["wrist_ph"], s["wrist_hh"], s["wrist_pm"],
                           s["wrist_hm"])
        return solve_two_columns(s["wrist_pp"], None, None, s["wrist_pm"], None)

    def wrist_free_cost(self, pred_wrist, quad_wrist) -> np.ndarray:
        """Per stroke: the normalised wrist cost with the stroke's own amplitude (and phase).

        Parameters
        ----------
        pred_wrist : numpy.ndarray (n_strokes, n_wrist)
            The predicted wrist as :meth:`predict` gives it, m/s^2.
        quad_wrist : numpy.ndarray (n_strokes, n_wrist) or None
            Its quadrature; None: amplitude only.

        Returns
        -------
        numpy.ndarray (n_strokes,)
            ``1 - explained`` (0 to 1, dimensionless), times the stroke's weight.
        """
        if quad_wrist is None:
            return self.wrist_weight * self._free_amplitude_cost(pred_wrist, self.measured_wrist, self.wrist_norm ** 2)
        _, _, explained = self._solve_sums(self._wrist_sums(pred_wrist, quad_wrist))
        return self.wrist_weight * (1.0 - explained)

    def grip_cost(self, pred_grip) -> np.ndarray:
        """Per stroke: the normalised grip cost ``||p - m||^2 / ||m||^2``, times its weight.

        With ``stroke_amplitude`` the stroke's own best amplitude is applied to ``p`` first,
        which leaves one minus the squared (uncentred) correlation.

        Parameters
        ----------
        pred_grip : numpy.ndarray (n_strokes, n_grip)
            The predicted grip as :meth:`predict` gives it, m/s^2.

        Returns
        -------
        numpy.ndarray (n_strokes,)
            The cost of each stroke (dimensionless).
        """
        if self.stroke_amplitude:
            return self.grip_weight * self._free_amplitude_cost(pred_grip, self.measured_grip, self.grip_norm ** 2)
        return self.grip_weight * np.sum((pred_grip - self.measured_grip) ** 2, axis=1) / self.grip_norm ** 2

    def amplitudes(self, pred_grip, pred_wrist, quad_wrist=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each stroke's best amplitude factor on the prediction (grip, wrist; signed without
        a wrist phase, else the wrist's is >= 0) and its wrist phase (degrees; 0 without).

        Parameters
        ----------
        pred_grip : numpy.ndarray (n_strokes, n_grip)
            The predicted grip as :meth:`predict` gives it, m/s^2.
        pred_wrist : numpy.ndarray (n_strokes, n_wrist)
            The predicted wrist, m/s^2.
        quad_wrist : numpy.ndarray (n_strokes, n_wrist), optional
            Its quadrature; None: no phase.

        Returns
        -------
        grip : numpy.ndarray (n_strokes,)
            The grip's factor (dimensionless).
        wrist : numpy.ndarray (n_strokes,)
            The wrist's factor (dimensionless).
        phase_deg : numpy.ndarray (n_strokes,)
            The wrist's phase, degrees.
        """
        pp = np.sum(pred_grip * pred_grip, axis=1)
        cg = np.sum(pred_grip * self.measured_grip, axis=1) / np.where(pp > 0, pp, 1.0)
        a, b, _ = self._solve_sums(self._wrist_sums(pred_wrist, quad_wrist))
        cw, phase = gain_phase(a, b, quad_wrist is not None)
        return cg, cw, phase

    def session_wrist(self, pred_wrist, quad_wrist, weights=None) -> tuple[float, float]:
        """The session's wrist gain and phase (degrees): least squares over every stroke's
        wrist window, each stroke's residual normalised by its measured norm and weighted as
        in the cost.

        Parameters
        ----------
        pred_wrist : numpy.ndarray (n_strokes, n_wrist)
            The predicted wrist as :meth:`predict` gives it, m/s^2.
        quad_wrist : numpy.ndarray (n_strokes, n_wrist) or None
            Its quadrature; None: a signed gain and no phase.
        weights : array_like (n_strokes,), optional
            Extra weights of the strokes (a bootstrap's counts); None: 1.

        Returns
        -------
        gain : float
            The wrist gain (dimensionless).
        phase_deg : float
            The wrist's phase, degrees (0 without ``quad_wrist``).
        """
        s = self._wrist_sums(pred_wrist, quad_wrist)
        w = self.wrist_weight if weights is None else self.wrist_weight * weights
        total = {k: np.sum(w * v) for k, v in s.items()}
        a, b, _ = self._solve_sums(total)
        gain, phase = gain_phase(a, b, quad_wrist is not None)
        return float(gain), float(phase)

    def curves(self, ln_grid, arm, fscale) -> dict:
        """The per-stroke cost terms along a grid of the total damping multiplier.

        The predictor runs at each hand-held multiplier ``exp(ln_grid[j])`` with the wrist
        multiplier 1, so that the wrist is damped by that same total.

        Parameters
        ----------
        ln_grid : numpy.ndarray (n_grid,)
            Natural logarithms of the total multiplier.
        arm : float
            The arm's equivalent mass, kg.
        fscale : float
            The frequency scale.

        Returns
        -------
        dict
            Each value (n_strokes, n_grid), weighted as in the cost: ``grip``
            (:meth:`grip_cost`), ``wrist_free`` (:meth:`wrist_free_cost`) and the wrist sums
            ``wrist_pp``, ``wrist_pm`` (and with a phase ``wrist_hh``, ``wrist_ph``,
            ``wrist_hm``; module notes).
        """
        n = self.measured_grip.shape[0]
        keys = self._WRIST_KEYS if self.phase else self._WRIST_KEYS[:2]
        out = {k: np.empty((n, ln_grid.size)) for k in ("grip", "wrist_free") + keys}
        for j, ln_g in enumerate(ln_grid):
            # wrist multiplier 1: the wrist is then damped by the same total multiplier
            pred_grip, pred_wrist, quad_wrist = self.predict(float(np.exp(ln_g)), 1.0, arm, fscale)
            out["grip"][:, j] = self.grip_cost(pred_grip)
            for k, v in self._wrist_sums(pred_wrist, quad_wrist).items():
                out[k][:, j] = self.wrist_weight * v
            out["wrist_free"][:, j] = self.wrist_free_cost(pred_wrist, quad_wrist)
        return out

    def frequency_search(self, params, *, span: float = 0.015, xatol: float = 2e-4) -> float:
        """The frequency scale that minimises the grip cost within ``span`` of the start.

        Parameters
        ----------
        params : dict
            ``hand_multiplier``, ``wrist_multiplier``, ``arm_mass_kg`` (kg) and the start's
            ``frequency_scale``.
        span : float, optional
            The search's half-width, a fraction of the start (default 1.5 %), within the knob's
            bounds.
        xatol : float, optional
            The tolerance on the scale, a fraction of the start.

        Returns
        -------
        float
            The frequency scale (bounded scalar search, ``scipy.optimize.minimize_scalar``).
        """
        s0 = float(params["frequency_scale"])
        lo = max(BOUNDS["frequency_scale"][0], s0 * (1 - span))
        hi = min(BOUNDS["frequency_scale"][1], s0 * (1 + span))

        def cost(scale):
            pred_grip, _, _ = self.predict(params["hand_multiplier"], params["wrist_multiplier"],
                                    params["arm_mass_kg"], float(scale))
            return float(np.sum(self.grip_cost(pred_grip)))

        result = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                                 options={"xatol": xatol * s0})
        return float(result.x)

    def settings_curves(self, ln_grid, arm, fscale, settings) -> list:
        """Cost curves (as ``curves``) for several analysis settings at once: ``settings`` is
        a list of (band_hz, start_s, wrist_start_s); the predictor runs once per grid point,
        the filtering (and the wrist's quadrature) and the window are applied afterwards for
        every setting.

        Parameters
        ----------
        ln_grid : numpy.ndarray (n_grid,)
            Natural logarithms of the total multiplier (as :meth:`curves`).
        arm : float
            The arm's equivalent mass, kg.
        fscale : float
            The frequency scale.
        settings : list of tuple
            ``(band_hz, start_s, wrist_start_s)``: the band (Hz) and the starts (s from the
            impact) of the grip's and the wrist's cost windows, each running to the window's end.

        Returns
        -------
        list of dict
            One a setting, in the order of ``settings``, as :meth:`curves` returns, the weights
            from each setting's own windows.

        Raises
        ------
        FitError
            A window keeps 16 samples or fewer.
        """
        raw_g, raw_w = [], []
        for ln_g in ln_grid:
            hand = min(float(np.exp(ln_g)), self.max_total)
            pred_grip, pred_wrist = self.raw_predictions(hand, 1.0, arm, fscale)
            raw_g.append(pred_grip)
            raw_w.append(pred_wrist)
        raw = {"grip": np.stack(raw_g, axis=1), "wrist": np.stack(raw_w, axis=1)}  # (n, grid, t)
        measured = {"grip": self.raw_grip, "wrist": self.raw_wrist}
        out = [None] * len(settings)
        by_band: dict = {}
        for i, (band, start, start_w) in enumerate(settings):
            by_band.setdefault(tuple(band), []).append((i, start, start_w))
        for band, items in by_band.items():
            sos = bandpass_sos(band, self.fs_fit)
            sums = {}
            for name in ("grip", "wrist"):
                p = sosfiltfilt(sos, raw[name], axis=-1)
                m = sosfiltfilt(sos, measured[name], axis=-1)[:, None, :]
                products = [p * p, p * m, np.broadcast_to(m * m, p.shape)]
                if name == "wrist" and self.phase:
                    h = self._quadrature(p)
                    products += [h * h, p * h, h * m]
                # sums over t >= start, for every start at once: reversed cumulative sums
                sums[name] = [np.cumsum(x[..., ::-1], axis=-1)[..., ::-1] for x in products]
            for i, start, start_w in items:
                k = int(np.searchsorted(self.t_s, start))
                kw = int(np.searchsorted(self.t_s, start_w))
                if max(k, kw) >= self.t_s.size - 16:
                    raise FitError(f"a cost window from {max(start, start_w)} s leaves too few "
                                   "samples")
                pp, pm, mm = (x[..., k] for x in sums["grip"])
                if self.stroke_amplitude:
                    grip = 1.0 - np.where(pp > 0, pm ** 2 / (pp * mm), 0.0)
                else:
                    grip = (pp - 2 * pm + mm) / mm
                wsum = [x[..., kw] for x in sums["wrist"]]
                wmm = wsum[2]
                s = {"wrist_pp": wsum[0] / wmm, "wrist_pm": wsum[1] / wmm}
                if self.phase:
                    s.update(wrist_hh=wsum[3] / wmm, wrist_ph=wsum[4] / wmm,
                             wrist_hm=wsum[5] / wmm)
                _, _, explained = self._solve_sums(s)
                wg = self._weights(mm[:, 0])[:, None]
                ww = self._weights(wmm[:, 0])[:, None]
                out[i] = {"grip": wg * grip, "wrist_free": ww * (1.0 - explained),
                          **{key: ww * v for key, v in s.items()}}
        return out

    def stroke_nrmse(self, params) -> np.ndarray:
        """Each stroke's grip NRMSE at these parameters, without the strokes' weights.

        Parameters
        ----------
        params : dict
            ``hand_multiplier``, ``wrist_multiplier``, ``arm_mass_kg`` (kg) and
            ``frequency_scale``.

        Returns
        -------
        numpy.ndarray (n_strokes,)
            ``||p - m|| / ||m||`` over the grip's cost window (with ``stroke_amplitude``, at
            the stroke's own best amplitude).
        """
        pred_grip, _, _ = self.predict(params["hand_multiplier"], params["wrist_multiplier"],
                                params["arm_mass_kg"], params["frequency_scale"])
        return np.sqrt(np.maximum(self.grip_cost(pred_grip) / self.grip_weight, 0.0))

    def _summed(self, curves, weights) -> dict:
        return {k: weights @ curves[k] for k in self._WRIST_KEYS if k in curves}

    def wrist_cost(self, curves, weights) -> np.ndarray:
        """The session's wrist cost along the grid, for each set of stroke weights.

        The wrist's amplitudes as the fit has them: each stroke its own (``stroke_amplitude``),
        or the session's best gain (and phase) when it is fitted, or the gain 1.

        Parameters
        ----------
        curves : dict
            :meth:`curves` (or one of :meth:`settings_curves`).
        weights : numpy.ndarray (n_rep, n_strokes)
            One row of stroke weights a replicate (ones for the fit, resampling counts for the
            bootstrap).

        Returns
        -------
        numpy.ndarray (n_rep, n_grid)
            The cost, up to a constant in each row.
        """
        if self.stroke_amplitude:
            return weights @ curves["wrist_free"]
        s = self._summed(curves, weights)
        total = weights.sum(axis=1, keepdims=True)
        if self.fit_wrist_gain:
            if self.phase:
                # the best (a, b) of the session; the cost at it is total - explained
                _, _, explained = self._solve_sums(s)
                return total - explained
            # the best gain is b/a; the cost at it is total - b^2/a (only for b > 0)
            a_w, b_w = s["wrist_pp"], s["wrist_pm"]
            return total - np.where(b_w > 0, b_w ** 2 / a_w, 0.0)
        return s["wrist_pp"] - 2 * s["wrist_pm"] + total

    def grid_estimates(self, ln_grid, curves, weights) -> dict:
        """The best total multipliers on the grid, and the wrist's gain and phase there.

        Parameters
        ----------
        ln_grid : numpy.ndarray (n_grid,)
            The grid of :meth:`curves`.
        curves : dict
            :meth:`curves` (or one of :meth:`settings_curves`).
        weights : numpy.ndarray (n_rep, n_strokes)
            As :meth:`wrist_cost`.

        Returns
        -------
        dict
            Each value (n_rep,): ``ln_a`` and ``ln_c``, the natural logarithms of the total
            multiplier that minimises the grip cost (the hand-held multiplier) and the wrist cost
            (hand-held times wrist), refined by :func:`parabolic_min`; ``edge_a`` and ``edge_c``
            (bool), where that minimum is at the grid's edge; ``gain`` and ``phase`` (degrees),
            the session's wrist coefficients at ``ln_c``.
        """
        ln_a, edge_a = parabolic_min(ln_grid, weights @ curves["grip"])
        ln_c, edge_c = parabolic_min(ln_grid, self.wrist_cost(curves, weights))
        s = {k: interp_rows(ln_c, ln_grid, v) for k, v in self._summed(curves, weights).items()}
        a, b, _ = self._solve_sums(s)
        gain, phase = gain_phase(a, b, self.phase)
        return {"ln_a": ln_a, "ln_c": ln_c, "edge_a": edge_a, "edge_c": edge_c, "gain": gain,
                "phase": phase}

    def least_squares(self, free, x0: dict, *, weights=None, max_nfev=None) -> dict:
        """Least squares over the nonlinear parameters ``free`` (log space); the wrist's
        linear coefficients (per stroke with ``stroke_amplitude``, else the session's gain
        and phase when they are fitted) are solved for at every evaluation (variable
        projection) and returned in ``params`` (``wrist_gain``, ``wrist_phase_deg``).

        Parameters
        ----------
        free : sequence of str
            The knobs searched (names of ``BOUNDS``: ``hand_multiplier``, ``wrist_multiplier``,
            ``arm_mass_kg``, ...), within their bounds.
        x0 : dict
            The start: every knob the predictor needs (``hand_multiplier``,
            ``wrist_multiplier``, ``arm_mass_kg`` in kg, ``frequency_scale``, ``wrist_gain``),
            those not in ``free`` held fixed.
        weights : array_like (n_strokes,), optional
            Weights of the strokes' residuals (a bootstrap's counts); None: 1.
        max_nfev : int, optional
            The evaluations allowed (``scipy.optimize.least_squares``); None: its default.

        Returns
        -------
        dict
            ``params`` (``x0`` with the fitted values, and ``wrist_gain`` and
            ``wrist_phase_deg`` when the session's are fitted), ``success``, ``message``,
            ``nfev`` and ``cost`` (half the sum of squared residuals).
        """
        fixed = dict(x0)
        sw = None if weights is None else np.sqrt(np.asarray(weights, float))[:, None]
        bw = None if weights is None else np.asarray(weights, float)

        def unpack(z):
            params = dict(fixed)
            params.update({k: float(np.exp(v)) for k, v in zip(free, z)})
            return params

        def wrist_prediction(p, pred_wrist, quad_wrist):
            if self.stroke_amplitude:
                a, b, _ = self._solve_sums(self._wrist_sums(pred_wrist, quad_wrist))
                return a[:, None] * pred_wrist + (0.0 if quad_wrist is None else b[:, None] * quad_wrist), None
            if self.fit_wrist_gain:
                s = self._wrist_sums(pred_wrist, quad_wrist)
                w = self.wrist_weight if bw is None else self.wrist_weight * bw
                a, b, _ = self._solve_sums({k: np.sum(w * v) for k, v in s.items()})
                return a * pred_wrist + (0.0 if quad_wrist is None else b * quad_wrist), (a, b)
            return p["wrist_gain"] * pred_wrist, None

        def residuals(z):
            p = unpack(z)
            pred_grip, pred_wrist, quad_wrist = self.predict(p["hand_multiplier"], p["wrist_multiplier"],
                                      p["arm_mass_kg"], p["frequency_scale"])
            if self.stroke_amplitude:
                # variable projection: each stroke's amplitudes are solved for, not searched
                cg, _, _ = self.amplitudes(pred_grip, pred_wrist, None)
                rg = (cg[:, None] * pred_grip - self.measured_grip) / self.grip_norm[:, None]
            else:
                rg = (pred_grip - self.measured_grip) / self.grip_norm[:, None]
            rw = (wrist_prediction(p, pred_wrist, quad_wrist)[0] - self.measured_wrist) / self.wrist_norm[:, None]
            rg = rg * np.sqrt(self.grip_weight)[:, None]
            rw = rw * np.sqrt(self.wrist_weight)[:, None]
            if sw is not None:
                rg, rw = rg * sw, rw * sw
            return np.concatenate([rg.ravel(), rw.ravel()])

        z0 = np.log([x0[k] for k in free])
        lo = np.log([BOUNDS[k][0] for k in free])
        hi = np.log([BOUNDS[k][1] for k in free])
        z0 = np.clip(z0, lo + 1e-9, hi - 1e-9)
        sol = least_squares(residuals, z0, bounds=(lo, hi), method="trf", x_scale=1.0,
                            diff_step=1e-4, xtol=1e-8, ftol=1e-10, max_nfev=max_nfev)
        params = unpack(sol.x)
        if self.fit_wrist_gain and not self.stroke_amplitude:
            _, pred_wrist, quad_wrist = self.predict(params["hand_multiplier"], params["wrist_multiplier"],
                                     params["arm_mass_kg"], params["frequency_scale"])
            a, b = wrist_prediction(params, pred_wrist, quad_wrist)[1]
            gain, phase = gain_phase(a, b, self.phase)
            params["wrist_gain"] = float(gain)
            params["wrist_phase_deg"] = float(phase)
        return {"params": params, "success": sol.success, "message": str(sol.message),
                "nfev": sol.nfev, "cost": sol.cost}
