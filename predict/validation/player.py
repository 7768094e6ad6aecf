"""Identifying a player's substructure from strokes of one racket or several.

Each session is a racket's strokes (``StrokeSet``, cut at the grip's onsets) with that racket's
free-free modes (``predict.held.RacketModes``, from its hammer test and racket record). One
player (``predict.player.PlayerParameters``) is fitted to every session at once: the grip,
wrist and elbow of each stroke predicted by the held racket (``predict.held.held_strokes``)
against the measured ones, by nonlinear least squares on the logarithms of the parameters
(every parameter stays positive, so the chain stays passive).

The cost: per stroke and signal, (predicted - measured) / ||measured|| over the window, so
that each stroke and signal weighs alike whatever its level (the sum of squares is the sum of
the squared NRMSEs). Timing: a stroke's impact time is refined on the training strokes by
cross-correlating its measured grip with the predicted one (``align_to_prediction``), twice:
at the start and after a first fit; the lag between the onset picker and the predictor's time
zero over the training strokes (median and robust scatter, ``PlayerFit.onset_offset_s``) is
what places a held-out stroke.

Intervals: the sandwich covariance of the log-parameters clustered by stroke
(``(J'J)^-1 (sum_s J_s' r_s r_s' J_s) (J'J)^-1``), since the samples of one stroke are not
independent but the strokes are; a parameter that the strokes do not determine gets a wide
interval, not a narrow one.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import scipy.optimize
from scipy.signal import sosfiltfilt, sosfreqz
from threadpoolctl import threadpool_limits

from predict.defaults import SIGNALS
from predict.filters import bandpass_sos
from predict.held import Coupling, RacketModes, fft_grid, held_strokes
from predict.player import Player, PlayerParameters
from predict.validation.compare import align_to_prediction
from predict.validation.options import FitError
from predict.validation.result import onset_alignment
from predict.validation.strokes import StrokeSet

#: the parameters' bounds for the search (SI; the ratios of the widest physical spans)
BOUND_FACTOR = 30.0
#: bounds of the mounts' damping ratios
MOUNT_ZETA_BOUNDS = (0.02, 1.2)
#: the least-squares search's budget, evaluations per parameter
MAX_NFEV_PER_PARAM = 12
#: the rate the fit compares waveforms at (Hz): the modes in the hammer test's band (up to
#: 1200 Hz) and the arm's lie below its low-pass (0.4 of it), and the cost of a prediction
#: grows with the samples
FIT_RATE_HZ = 3200.0
#: the zero-padding after a window in the fit (s): shorter than a prediction's
#: (``predict.held.TAIL_S``); what the racket's least damped modes then wrap round into the
#: window is 0.3 % of the grip and less of the wrist and elbow, and it halves the FFTs
FIT_TAIL_S = 0.3


@dataclass(frozen=True, eq=False)
class Session:
    """One racket's strokes and its modes."""

    strokes: StrokeSet
    modes: RacketModes

    @property
    def racket(self) -> str:
        return self.modes.racket.racket_id

    def predict(self, player: Player, strokes: StrokeSet | None = None) -> dict:
        """The held racket's signals for the session's strokes (or others) with this player.

        Parameters
        ----------
        player : predict.player.Player
            The player holding the racket.
        strokes : StrokeSet, optional
            The strokes predicted (their speeds, points, ``t_s`` and rate); None: the session's.

        Returns
        -------
        dict
            ``"grip"`` and the player's sensors -> acceleration (n_strokes, n_t), m/s^2
            (``predict.held.held_strokes``).
        """
        s = self.strokes if strokes is None else strokes
        table = s.table
        return held_strokes(self.modes, player, table["speed_m_s"].to_numpy(float),
                            table["x_mm"].to_numpy(float), table["y_mm"].to_numpy(float),
                            s.t_s, fs_hz=s.fs_hz).signals


@dataclass(frozen=True, eq=False)
class _Decimated:
    """A session's windows at the fit's rate: low-passed with zero phase, every k-th sample;
    ``predict`` applies the same low-pass to the prediction."""

    session: Session
    t_s: np.ndarray
    fs_hz: float
    signals: dict
    gain: object
    _cache: dict = field(default_factory=dict)

    @property
    def racket(self) -> str:
        return self.session.racket

    @classmethod
    def of(cls, session: Session, rate_hz: float) -> _Decimated:
        s = session.strokes
        step = max(1, int(s.fs_hz // rate_hz))
        fs_out = s.fs_hz / step
        sos = bandpass_sos((0.0, 0.4 * fs_out), s.fs_hz)

        last: dict = {}

        def gain(freq_hz):
            # the fit asks at the same FFT grid every evaluation: the response is kept
            freq_hz = np.asarray(freq_hz, float)
            key = freq_hz.tobytes()
            if last.get("key") != key:
                last.update(key=key, gain=np.abs(sosfreqz(sos, worN=freq_hz, fs=s.fs_hz)[1]) ** 2)
            return last["gain"]

        signals = {name: sosfiltfilt(sos, np.nan_to_num(x), axis=-1)[:, ::step]
                   + np.where(np.all(np.isfinite(x), axis=1, keepdims=True), 0.0, np.nan)
                   for name, x in s.signals.items()}
        return cls(session, s.t_s[::step], fs_out, signals, gain)

    def predict(self, player: Player) -> dict:
        table = self.session.strokes.table
        x, y = table["x_mm"].to_numpy(float), table["y_mm"].to_numpy(float)
        if "coupling" not in self._cache:
            self._cache["coupling"] = Coupling.of(self.session.modes, x, y,
                                                  fft_grid(self.t_s, self.fs_hz, FIT_TAIL_S)[1])
        return held_strokes(self.session.modes, player, table["speed_m_s"].to_numpy(float),
                            x, y, self.t_s, fs_hz=self.fs_hz, gain=self.gain,
                            coupling=self._cache["coupling"], tail_s=FIT_TAIL_S).signals


def session_of(strokes: StrokeSet, modes: RacketModes) -> Session:
    """The used strokes of a set that the racket's modes cover (on the face, in the measured
    area); the others are left out (they keep their reasons in the StrokeSet).

    Parameters
    ----------
    strokes : StrokeSet
        A racket's strokes.
    modes : predict.held.RacketModes
        That racket's free-free modes.

    Returns
    -------
    Session
        The strokes kept and the modes.
    """
    table = strokes.table
    x, y = table["x_mm"].to_numpy(float), table["y_mm"].to_numpy(float)
    ok = strokes.used & np.asarray(modes.racket.on_face(x, y), bool) \
        & np.asarray(modes.faces.inside(x, y), bool)
    return Session(strokes.select(ok), modes)


@dataclass(frozen=True, eq=False)
class PlayerFit:
    """A player identified from sessions: the player, the sessions as aligned, the timing."""

    player: Player
    sessions: tuple
    onset_offset_s: float
    onset_sd_s: float
    cost: float
    nrmse_in_sample: dict = field(default_factory=dict)  # racket -> signal -> median


def _bounds(start: PlayerParameters) -> tuple[np.ndarray, np.ndarray]:
    names = PlayerParameters.names()
    x0 = np.log(start.vector())
    lo = x0 - np.log(BOUND_FACTOR)
    hi = x0 + np.log(BOUND_FACTOR)
    for i, n in enumerate(names):
        if n.endswith("mount_zeta"):
            lo[i], hi[i] = np.log(MOUNT_ZETA_BOUNDS[0]), np.log(MOUNT_ZETA_BOUNDS[1])
    return lo, hi


def _signals_of(session, signals) -> list:
    have = session.signals if isinstance(session, _Decimated) else session.strokes.signals
    return [s for s in signals if s in have]


def _residual_blocks(data, player: Player, signals) -> list:
    """Per session (``_Decimated``), stroke and signal the normalised residual (n_t,)
    (module notes)."""
    blocks = []
    for session in data:
        predicted = session.predict(player)
        for name in _signals_of(session, signals):
            if name not in predicted:
                continue
            measured = session.signals[name]
            for i, norm in _finite_rows(session, name):
                blocks.append(((session.racket, i), (predicted[name][i] - measured[i]) / norm))
    return blocks


def _finite_rows(session: _Decimated, name: str) -> list:
    """The rows of a session's measured signal without a gap, with their norms (>= 1e-12):
    the same at every evaluation of a fit, so kept with the session."""
    key = ("finite_rows", name)
    if key not in session._cache:
        measured = session.signals[name]
        session._cache[key] = [(i, max(np.linalg.norm(measured[i]), 1e-12))
                               for i in range(measured.shape[0])
                               if np.all(np.isfinite(measured[i]))]
    return session._cache[key]


def _aligned(sessions, player: Player) -> tuple:
    out = []
    for session in sessions:
        grip = session.predict(player)["grip"]
        out.append(Session(align_to_prediction(session.strokes, grip), session.modes))
    return tuple(out)


def _covariance(jac: np.ndarray, res: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """Sandwich covariance clustered by ``groups`` (module notes)."""
    bread = np.linalg.pinv(jac.T @ jac)
    meat = np.zeros_like(bread)
    for g in np.unique(groups):
        sel = groups == g
        s = jac[sel].T @ res[sel]
        meat += np.outer(s, s)
    return bread @ meat @ bread


def fit_player(sessions, *, start: PlayerParameters | None = None, signals=SIGNALS,
               name: str = "player", rounds: int = 2, rate_hz: float = FIT_RATE_HZ,
               progress=None) -> PlayerFit:
    """Fit one player to every session (module notes); ``start`` is the search's start
    (default ``PlayerParameters()``: a generic adult hand and arm).

    Parameters
    ----------
    sessions : iterable of Session
        One a racket (:func:`session_of`), each with at least 3 strokes.
    start : PlayerParameters, optional
        The search's start; the bounds are 1/30 to 30 times it (the mounts' damping ratios
        ``MOUNT_ZETA_BOUNDS``).
    signals : sequence of str, optional
        The signals compared (default grip, wrist and elbow); the elbow only when every
        session has it.
    name : str, optional
        The player's label.
    rounds : int, optional
        Rounds of alignment and fit (default 2: the impact times are refined on the start's
        prediction, then on the first round's).
    rate_hz : float, optional
        The rate the waveforms are compared at, Hz (default ``FIT_RATE_HZ``).
    progress : callable, optional
        Called with a message (str) at each round.

    Returns
    -------
    PlayerFit
        The player (its ``ci95``, ``covariance_log`` and ``fitted_on`` with the in-sample
        NRMSEs), the sessions as aligned, the onset offset and its scatter (s), and the final
        cost.

    Raises
    ------
    FitError
        No session, or a session with fewer than 3 strokes.
    """
    sessions = tuple(sessions)
    if not sessions:
        raise FitError("a player is fitted on at least one session of strokes")
    for s in sessions:
        if s.strokes.n_strokes < 3:
            raise FitError(f"{s.strokes.path}: {s.strokes.n_strokes} usable strokes; a player "
                           "needs at least 3 a session")
    has_elbow = all("elbow" in s.strokes.signals for s in sessions) and "elbow" in signals
    signals = tuple(sig for sig in signals if sig != "elbow" or has_elbow)
    start = start or PlayerParameters()
    names = PlayerParameters.names()
    lo, hi = _bounds(start)
    x = np.clip(np.log(start.vector()), lo + 1e-9, hi - 1e-9)

    def player_of(xv) -> Player:
        return Player(PlayerParameters.from_vector(np.exp(xv)), name=name, has_elbow=has_elbow)

    groups_cache = {}

    def residual(xv) -> np.ndarray:
        blocks = _residual_blocks(data, player_of(xv), signals)
        groups_cache["keys"] = [k for k, _ in blocks]
        groups_cache["sizes"] = [b.size for _, b in blocks]
        return np.concatenate([b for _, b in blocks]) / np.sqrt(len(blocks))

    work = sessions
    solution = None
    for r in range(rounds):
        work = _aligned(sessions if r == 0 else work, player_of(x))
        data = [_Decimated.of(s, rate_hz) for s in work]
        if progress:
            progress(f"fitting the player, round {r + 1} of {rounds}")
        # one BLAS thread: the Jacobian's SVD at each step (tall: strokes x samples rows, 19
        # columns) and the chain's small solves gain nothing from more, and with two threads
        # the fit took 67 s of CPU for 43 s of wall time, 39 s of both with one
        with warnings.catch_warnings(), threadpool_limits(1):
            warnings.simplefilter("ignore", RuntimeWarning)
            solution = scipy.optimize.least_squares(
                residual, x, bounds=(lo, hi), x_scale=1.0, diff_step=1e-3,
                max_nfev=MAX_NFEV_PER_PARAM * len(x), method="trf")
        x = solution.x
    res = residual(x)
    keys = groups_cache["keys"]
    sizes = groups_cache["sizes"]
    stroke_ids = {k: i for i, k in enumerate(dict.fromkeys(keys))}
    groups = np.repeat([stroke_ids[k] for k in keys], sizes)
    cov = _covariance(solution.jac, res, groups)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    values = np.exp(x)
    # a parameter the strokes do not constrain (a huge sd on its logarithm) gets the search's
    # bounds as its interval: what the fit allowed, not an overflow to infinity
    ci_lo = np.exp(np.clip(x - 1.96 * sd, lo, x))
    ci_hi = np.exp(np.clip(x + 1.96 * sd, x, hi))
    ci95 = {n: (float(ci_lo[i]), float(ci_hi[i])) for i, n in enumerate(names)}
    offset, scatter = onset_alignment(pd.concat([s.strokes.table for s in work]))
    player = Player(PlayerParameters.from_vector(values), name=name, ci95=ci95,
                    covariance_log=cov, has_elbow=has_elbow,
                    fitted_on=fitted_on(work, signals, offset, scatter))
    figures = in_sample(work, player, signals)
    # the in-sample figures travel with the player (PLAYER.json ``fitted_on``): what a
    # scoring of other strokes is compared with
    player = dataclasses.replace(player, fitted_on={**player.fitted_on,
                                                    "nrmse_in_sample": figures})
    return PlayerFit(player=player, sessions=work, onset_offset_s=offset, onset_sd_s=scatter,
                     cost=float(solution.cost), nrmse_in_sample=figures)


def in_sample(sessions, player: Player, signals=SIGNALS) -> dict:
    """Per racket and signal the median NRMSE of the player on these (aligned) strokes.

    Parameters
    ----------
    sessions : iterable of Session
        The sessions, at their full rate.
    player : predict.player.Player
        The player.
    signals : sequence of str, optional
        The signals scored, where both the strokes and the player have them.

    Returns
    -------
    dict
        Racket id -> signal -> median of ``||p - m|| / ||m||`` over the strokes with a
        complete window.
    """
    out = {}
    for s in sessions:
        predicted = s.predict(player)
        figures = {}
        for name in _signals_of(s, signals):
            if name not in predicted:
                continue
            m = s.strokes.signals[name]
            ok = np.all(np.isfinite(m), axis=1)
            nrmse = (np.linalg.norm(predicted[name][ok] - m[ok], axis=1)
                     / np.linalg.norm(m[ok], axis=1))
            figures[name] = float(np.median(nrmse))
        out[s.racket] = figures
    return out


def fitted_on(sessions, signals, offset: float, scatter: float) -> dict:
    """What a player was fitted on: sessions, the ranges it covers, the timing.

    Parameters
    ----------
    sessions : sequence of Session
        The sessions fitted, as aligned.
    signals : sequence of str
        The signals compared.
    offset, scatter : float
        The lag between the onset picker and the predictor's time zero over the strokes, and
        its robust scatter, s.

    Returns
    -------
    dict
        ``sessions`` (source, racket, ``strokes_used``), ``signals``, ``ranges`` (``[min,
        max]`` of ``speed_m_s``, ``x_from_face_centre_mm``, ``y_mm``, ``racket_mass_kg``,
        ``racket_I_GY_kg_m2``, ``racket_length_mm``) and ``timing`` (``onset_offset_s``,
        ``onset_sd_s``).
    """
    rows = []
    speeds, xs, ys = [], [], []
    masses, inertias, lengths = [], [], []
    for s in sessions:
        t = s.strokes.table
        rows.append({"source": s.strokes.path, "racket": s.racket,
                     "strokes_used": int(s.strokes.n_strokes)})
        speeds += list(t["speed_m_s"].astype(float))
        # impact points relative to the face centre (mm), the racket's own frame
        xs += list(t["x_mm"].astype(float) - s.modes.racket.face_centre_mm)
        ys += list(t["y_mm"].astype(float))
        masses.append(s.modes.racket.mass_kg)
        inertias.append(s.modes.racket.I_GY_kg_m2)
        lengths.append(float(s.modes.racket.length_mm))
    return {
        "sessions": rows,
        "signals": list(signals),
        "ranges": {"speed_m_s": [min(speeds), max(speeds)],
                   "x_from_face_centre_mm": [min(xs), max(xs)],
                   "y_mm": [min(ys), max(ys)],
                   "racket_mass_kg": [min(masses), max(masses)],
                   "racket_I_GY_kg_m2": [min(inertias), max(inertias)],
                   "racket_length_mm": [min(lengths), max(lengths)]},
        "timing": {"onset_offset_s": offset, "onset_sd_s": scatter},
    }
