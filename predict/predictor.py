"""The predictor as one object: a racket, its modal model, a method and the model's knobs.

``Predictor(racket, model, method=..., knobs=Knobs(...), hand_arm=...)`` answers
``.predict(speed_m_s, x_mm, y_mm, t_s)`` with the grip and wrist accelerations of many strokes
at once (``.signals(...)``: every signal it has, the elbow too where a hand-arm model has
one), and
``.covers(x_mm, y_mm)`` says where it can answer (on the face and inside the area the hammer
test measured). ``.with_knobs(...)`` gives the same predictor with other knobs; copies share
one cache of the model's face interpolation, which is slow to set up and the same for every
knob but the frequency scale.

Knobs (defaults in ``predict.defaults``)
----------------------------------------
- ``hand_multiplier`` a, ``wrist_multiplier`` b: modal damping ``zeta' = a zeta`` at the grip
  and ``zeta'' = b zeta'`` at the wrist (docs/physics.rst section 2);
- ``arm_mass_kg``: the arm's equivalent mass at the grip axis;
- ``frequency_scale``: every modal frequency times this (the racket held in the hand rings a
  little off its free-free frequencies, and an identified frequency is never exact);
- ``wrist_gain`` g and ``wrist_phase_deg`` phi: the wrist prediction is
  ``g (cos(phi) y + sin(phi) H[y])``, y the model's wrist waveform and H[y] its quadrature
  in ``wrist_phase_band_hz`` (``predict.filters.phase_rotate``; None: of the whole signal).
  The paper's model has g = 1 and phi = 0; a fit to measured strokes may free both.

Methods (``predict.defaults.METHODS``)
--------------------------------------
- ``kawazoe``: the paper's equation 2 as written (the wrist with its damping multiplied);
- ``convolution``: each mode driven by the force pulse exactly, the wrist as in the paper;
- ``handarm``: the convolution predictor for the racket, and the grip, wrist and elbow as the
  hand-arm transmissions identified from a session's strokes (``predict.handarm``) applied to
  its predicted excitation. It needs ``hand_arm``; it validates best on the racket whose
  strokes it was identified from (README, "Which method"), so it is the default wherever a
  fit with hand-arm models is given, and ``convolution`` is the default without one;
- ``player``: the racket's free-free modes coupled to a player's substructure
  (``predict.player``, ``predict.held``): the grip, wrist and elbow of any racket with a
  modal model and a racket record, for the player of PLAYER.json. It needs ``player``; the
  multipliers, frequency scale and wrist gain and phase do not apply (the held racket's
  damping and frequencies follow from the coupling), and it is the default wherever a player
  is given.

Notes
-----
Waveforms are in m/s^2, positive in the direction of the force on the racket, on the time
axis ``t_s`` (s, 0 at the start of contact); one row a stroke.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np

from ident.model import ModalModel
from predict import defaults
from predict.catalog import Racket
from predict.filters import phase_rotate
from predict.handarm import HandArm, batch_inputs
from predict.methods import Method
from predict.player import Player
from predict.shock import FaceModes
from predict.stroke import StrokeBatch, predict_strokes, time_axis


def _knob(default: float, fit_bounds: tuple[float, float]):
    """A knob's field: its default and the range a fit searches it in (``fit_bounds``)."""
    return dataclasses.field(default=default, metadata={"fit_bounds": fit_bounds})


@dataclass(frozen=True)
class Knobs:
    """The predictor's knobs (module notes); validated on construction.

    The six knobs are defined here once: their names (:data:`KNOB_NAMES`), defaults
    (``predict.defaults``) and the bounds a fit searches them in (:func:`fit_bounds`). The
    multiplier fit's state, its start values and its estimates carry these names; FIT.json
    stores the hand-held multiplier as ``hand_held_multiplier``
    (``predict.validation.result.FIT_KEY_OF``), and nothing else renames them.
    """

    hand_multiplier: float = _knob(defaults.HAND_MULTIPLIER, (0.05, 200.0))
    wrist_multiplier: float = _knob(defaults.WRIST_MULTIPLIER, (0.05, 200.0))
    arm_mass_kg: float = _knob(defaults.ARM_MASS_KG, (0.05, 10.0))
    frequency_scale: float = _knob(defaults.FREQUENCY_SCALE, (0.8, 1.25))
    wrist_gain: float = _knob(defaults.WRIST_GAIN, (1e-3, 1e3))
    wrist_phase_deg: float = _knob(defaults.WRIST_PHASE_DEG, (-180.0, 180.0))
    wrist_phase_band_hz: tuple | None = None

    def __post_init__(self) -> None:
        for name in ("hand_multiplier", "wrist_multiplier", "frequency_scale"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not (np.isfinite(self.arm_mass_kg) and self.arm_mass_kg >= 0):
            raise ValueError(f"arm_mass_kg must be finite and >= 0, got {self.arm_mass_kg!r}")
        for name in ("wrist_gain", "wrist_phase_deg"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite, got {getattr(self, name)!r}")
        band = self.wrist_phase_band_hz
        if band is not None:
            band = (float(band[0]), float(band[1]))
            if not 0 <= band[0] < band[1]:
                raise ValueError(f"wrist_phase_band_hz must satisfy 0 <= low < high, got {band}")
            object.__setattr__(self, "wrist_phase_band_hz", band)

    def values(self) -> dict:
        """The six knobs by name (:data:`KNOB_NAMES`), as floats."""
        return {name: float(getattr(self, name)) for name in KNOB_NAMES}

    def stroke_options(self) -> dict:
        """The knobs that ``predict.predict_strokes`` takes."""
        return {"hand_multiplier": float(self.hand_multiplier),
                "wrist_multiplier": float(self.wrist_multiplier),
                "arm_mass_kg": float(self.arm_mass_kg)}


#: the six knobs, in their order of definition (``wrist_phase_band_hz`` is a setting of the
#: phase, not a knob)
KNOB_NAMES = tuple(f.name for f in dataclasses.fields(Knobs) if "fit_bounds" in f.metadata)


def fit_bounds() -> dict:
    """Knob name -> the ``(low, high)`` a fit searches it in."""
    return {f.name: f.metadata["fit_bounds"] for f in dataclasses.fields(Knobs)
            if "fit_bounds" in f.metadata}


def scaled_model(model: ModalModel, frequency_scale: float) -> ModalModel:
    """The modal model with every frequency times ``frequency_scale`` (the model itself at 1).

    Parameters
    ----------
    model : ident.ModalModel
        The modal model as identified.
    frequency_scale : float
        The factor on every natural frequency (dimensionless).

    Returns
    -------
    ident.ModalModel
        A copy with the scaled ``f_hz`` (Hz), the rest shared; ``model`` itself when the scale
        is exactly 1.
    """
    if frequency_scale == 1.0:
        return model
    return dataclasses.replace(
        model, modes=model.modes.assign(f_hz=model.modes["f_hz"].to_numpy(float)
                                        * float(frequency_scale)))


class _FaceCache:
    """The model's face interpolation (``FaceModes``) and the model itself per frequency
    scale, shared by a predictor and its copies with other knobs.

    Setting up the interpolation takes most of a second and depends on the frequencies only
    through ``f_hz``, so a scaled entry is the base entry with its frequencies scaled. A fit
    asks for the same scaled model at every damping it tries: it is made once a scale."""

    _MAX_SCALES = 8

    def __init__(self, model: ModalModel, response: str):
        self.model = model
        self.response = response
        self._base: FaceModes | None = None
        self._scaled: dict[float, FaceModes] = {}
        self._models: dict[float, ModalModel] = {}

    def model_at(self, frequency_scale: float) -> ModalModel:
        """``scaled_model(model, frequency_scale)``, kept for the last few scales."""
        key = float(frequency_scale)
        if key not in self._models:
            if len(self._models) >= self._MAX_SCALES:
                self._models.pop(next(iter(self._models)))
            self._models[key] = scaled_model(self.model, key)
        return self._models[key]

    def base(self) -> FaceModes:
        if self._base is None:
            self._base = FaceModes.from_model(self.model, self.response)
        return self._base

    def at(self, frequency_scale: float) -> FaceModes:
        if frequency_scale == 1.0:
            return self.base()
        key = float(frequency_scale)
        if key not in self._scaled:
            if len(self._scaled) >= self._MAX_SCALES:
                self._scaled.pop(next(iter(self._scaled)))
            base = self.base()
            self._scaled[key] = dataclasses.replace(base, f_hz=base.f_hz * key)
        return self._scaled[key]


class Predictor:
    """Racket + modal model + method + knobs -> predicted grip and wrist waveforms.

    Parameters
    ----------
    racket : Racket or str
        A ``predict.Racket`` or a catalogue id.
    model : ident.ModalModel
        Needs the row of the grip accelerometer ``response`` with its driving point.
    method : str or None
        ``"kawazoe"``, ``"convolution"`` or ``"handarm"`` (module notes); None: ``handarm``
        with a ``hand_arm``, else ``convolution`` (``predict.defaults.default_method``).
    knobs : Knobs
        The model's knobs (module notes).
    hand_arm : predict.HandArm, optional
        The hand-arm transmissions of the ``handarm`` method.
    player : predict.player.Player, optional
        The player's substructure of the ``player`` method.
    response : str
        The grip accelerometer's point in the model.
    **options
        Passed on to ``predict.predict_strokes`` (``ball``, ``self_consistent``).
    """

    def __init__(self, racket: Racket | str, model: ModalModel, *,
                 method: str | None = None, knobs: Knobs | None = None,
                 hand_arm: HandArm | None = None, response: str = "G",
                 player: Player | None = None,
                 _faces: _FaceCache | None = None, **options):
        if method is None:
            method = defaults.default_method(hand_arm is not None, player is not None)
        if method not in defaults.METHODS:
            raise ValueError(f"method must be one of {defaults.METHODS}, got {method!r}")
        if method == Method.HANDARM and hand_arm is None:
            raise ValueError("the handarm method needs hand-arm models (hand_arm=...): they "
                             "come with a fit to measured strokes (FIT.json from "
                             "`wristshock fit-damping`, or FitResult.hand_arm)")
        if method == defaults.PLAYER_METHOD and player is None:
            raise ValueError("the player method needs a player's substructure (player=...): "
                             "PLAYER.json from `wristshock player fit`")
        if isinstance(racket, str):
            racket = Racket.from_catalog(racket)
        self.racket = racket
        self.model = model
        self.method = method
        self.knobs = Knobs() if knobs is None else knobs
        self.hand_arm = hand_arm
        self.player = player
        self.response = response
        self.options = dict(options)
        fresh = _faces is None
        self._faces = _FaceCache(model, response) if fresh else _faces
        if fresh and model.racket and racket.racket_id.upper() != str(model.racket).upper():
            warnings.warn(f"the modal model is of racket {model.racket!r}, the racket is "
                          f"{racket.racket_id!r}", UserWarning, stacklevel=2)

    def __getstate__(self) -> dict:
        # the face interpolation is rebuilt on first use, not pickled to worker processes
        state = dict(self.__dict__)
        state["_faces"] = _FaceCache(self.model, self.response)
        state["_held"] = None
        return state

    def __repr__(self) -> str:
        hand_arm = "" if self.hand_arm is None else f", hand_arm={self.hand_arm.signals}"
        return (f"Predictor({self.racket.racket_id!r}, method={self.method!r}, "
                f"knobs={self.knobs!r}{hand_arm})")

    # ---------------------------------------------------------------- derived values
    @property
    def f_hz(self) -> np.ndarray:
        """The modal frequencies as identified (before ``frequency_scale``), Hz."""
        return np.asarray(self.model.f_hz, float)

    @property
    def zeta(self) -> np.ndarray:
        """The modal damping ratios as identified (before the multipliers)."""
        return np.asarray(self.model.zeta, float)

    @property
    def held_model(self) -> ModalModel:
        """The modal model with the frequency scale applied (the racket as held)."""
        return self._faces.model_at(self.knobs.frequency_scale)

    @property
    def modal_method(self) -> str:
        """The method of the racket's modal response (``handarm`` and ``player`` rest on
        ``convolution``: the impact and the batch's scalars)."""
        arm = self.method in (Method.HANDARM, Method.PLAYER)
        return Method.CONVOLUTION.value if arm else self.method

    def held_modes(self, *, where: str = "MODEL.json"):
        """The racket's modes where the coupling to a player needs them
        (``predict.held.RacketModes``), made once; ``where`` names the model in a
        ``CouplingError`` (the model's file, say).

        Parameters
        ----------
        where : str, optional
            The model's name in error messages (default ``"MODEL.json"``); used only by the call
            that makes them.

        Returns
        -------
        predict.held.RacketModes
            The racket's free-free modes at the grip and over the face, kept on the predictor (and
            passed to its copies).
        """
        from predict.held import RacketModes

        if getattr(self, "_held", None) is None:
            self._held = RacketModes.from_model(self.racket, self.model,
                                                response=self.response, where=where)
        return self._held

    def hand_held_modes(self):
        """The held racket's modes with this predictor's player (``predict.held``)."""
        from predict.held import hand_held_modes

        if self.player is None:
            raise ValueError("hand-held modes follow from a player's substructure (player=...)")
        return hand_held_modes(self.held_modes(), self.player)

    @property
    def signal_names(self) -> tuple:
        """The signals ``.signals`` answers with: grip and wrist, and the elbow where the
        hand-arm model has one."""
        if self.method == defaults.PLAYER_METHOD:
            return ("grip", *self.player.sensors)
        extra = () if self.method != Method.HANDARM else tuple(
            s for s in self.hand_arm.signals if s not in ("grip", "wrist"))
        return ("grip", "wrist", *extra)

    # ---------------------------------------------------------------- copies
    def with_knobs(self, **changes) -> Predictor:
        """The same predictor with some knobs changed (names of ``Knobs``).

        Parameters
        ----------
        **changes
            Field of :class:`Knobs` -> new value (``hand_multiplier=2.0``,
            ``wrist_phase_band_hz=(100.0, 300.0)``, ...), in the knob's unit.

        Returns
        -------
        Predictor
            A copy with the same method, hand-arm models, player and face cache.

        Raises
        ------
        TypeError
            A name is not a field of :class:`Knobs`.
        ValueError
            A value the knobs refuse.
        """
        unknown = set(changes) - {f.name for f in dataclasses.fields(Knobs)}
        if unknown:
            raise TypeError(f"unknown knobs {sorted(unknown)}; known: "
                            f"{[f.name for f in dataclasses.fields(Knobs)]}")
        knobs = dataclasses.replace(self.knobs, **changes)
        return self._copy(self.method, knobs, self.hand_arm)

    def with_method(self, method: str) -> Predictor:
        """The same predictor with another method (same knobs, hand-arm models, player and
        face cache).

        Parameters
        ----------
        method : str
            One of ``predict.defaults.METHODS``; ``"player"`` without a player falls back to the
            modal method.

        Returns
        -------
        Predictor
            The copy.

        Raises
        ------
        ValueError
            An unknown method, or ``"handarm"`` without hand-arm models.
        """
        return self._copy(method, self.knobs, self.hand_arm)

    def with_player(self, player: Player | None, method: str | None = None) -> Predictor:
        """The same predictor with this player, by default with the ``player`` method (None:
        without one, and with its modal method).

        Parameters
        ----------
        player : predict.player.Player or None
            The player's substructure; None removes it.
        method : str, optional
            The copy's method; None: ``"player"`` with a player, else :attr:`modal_method`.

        Returns
        -------
        Predictor
            The copy, sharing the face cache and the racket's modes (:meth:`held_modes`).
        """
        if method is None:
            method = defaults.PLAYER_METHOD if player is not None else self.modal_method
        copy = self._copy(method, self.knobs, self.hand_arm, player=player)
        copy._held = getattr(self, "_held", None)
        return copy

    def with_hand_arm(self, hand_arm: HandArm | None, method: str | None = None) -> Predictor:
        """The same predictor with these hand-arm models, by default with the ``handarm``
        method (None: without them, and with its modal method).

        Parameters
        ----------
        hand_arm : predict.HandArm or None
            The hand-arm transmissions; None removes them.
        method : str, optional
            The copy's method; None: ``"handarm"`` with models, else :attr:`modal_method`.

        Returns
        -------
        Predictor
            The copy, with the same knobs, player and face cache.
        """
        if method is None:
            method = "handarm" if hand_arm is not None else self.modal_method
        return self._copy(method, self.knobs, hand_arm)

    def _copy(self, method: str, knobs: Knobs, hand_arm, player=...) -> Predictor:
        player = self.player if player is ... else player
        if method == defaults.PLAYER_METHOD and player is None:
            method = self.modal_method
        copy = Predictor(self.racket, self.model, method=method, knobs=knobs, hand_arm=hand_arm,
                         response=self.response, player=player, _faces=self._faces,
                         **self.options)
        copy._held = getattr(self, "_held", None)
        return copy

    # ---------------------------------------------------------------- answers
    def covers(self, x_mm, y_mm) -> np.ndarray:
        """True where the predictor can answer: on the face and in the measured area.

        Parameters
        ----------
        x_mm, y_mm : float or array_like
            Impact points, mm from the butt along the long axis and across it; they broadcast
            together.

        Returns
        -------
        numpy.ndarray of bool
            Of the broadcast shape of ``x_mm`` and ``y_mm``.
        """
        x = np.asarray(x_mm, float)
        y = np.asarray(y_mm, float)
        return (np.asarray(self.racket.on_face(x, y), bool)
                & np.asarray(self._faces.base().inside(x, y), bool))

    def batch(self, speed_m_s, x_mm, y_mm=0.0, t_s=None) -> StrokeBatch:
        """``predict.predict_strokes`` at these knobs: the paper's waveforms (no wrist gain or
        phase), with contact times, reduced masses and CORs; ``t_s`` None for the default
        clock (``predict.defaults.FS_HZ``, ``N_SAMPLES``).

        Parameters
        ----------
        speed_m_s, x_mm, y_mm : float or array_like
            Impact speed(s), m/s, and points, mm from the butt along the long axis and across it
            (``y_mm`` default 0); broadcast together to n strokes.
        t_s : array_like (n_samples,), optional
            The time axis, s (0 at the start of contact); None: ``N_SAMPLES`` samples at
            ``FS_HZ``.

        Returns
        -------
        predict.StrokeBatch
            The modal (``modal_method``) prediction with the held model's frequencies; with the
            ``player`` method its scalars use the player's arm mass at the contact and no
            multipliers, and its waveforms are not that method's (:meth:`signals_of`).
        """
        knobs = self.knobs
        options = knobs.stroke_options()
        if self.method == defaults.PLAYER_METHOD:
            # the impact's scalars with the player's arm, as ``predict.held`` has them; the
            # batch's modal waveforms are not this method's
            from predict.held import contact_arm_mass_kg

            options.update(arm_mass_kg=contact_arm_mass_kg(self.racket, self.player, speed_m_s,
                                                           x_mm, y_mm),
                           hand_multiplier=1.0, wrist_multiplier=1.0)
        with warnings.catch_warnings():
            # the racket/model mismatch was said once, when the predictor was made
            warnings.filterwarnings("ignore", message="the modal model is of racket")
            if self.method == defaults.PLAYER_METHOD:
                # the modal predictor's vibration energy (with the shapes the hammer struck on
                # the strings) is not this method's waveforms, as in ``predict.held``
                warnings.filterwarnings("ignore", message="vibration energy reached",
                                        category=RuntimeWarning)
            return predict_strokes(self.racket, self.held_model, speed_m_s, x_mm, y_mm,
                                   method=self.modal_method, t_s=t_s, response=self.response,
                                   faces=self._faces.at(knobs.frequency_scale),
                                   **options, **self.options)

    def default_clock(self) -> tuple[np.ndarray, float]:
        """The time axis and rate of a prediction when none is given: ``defaults.FS_HZ`` and
        ``N_SAMPLES`` (40 ms), and with the ``handarm`` method ``HANDARM_WINDOW_S`` (the hand
        and arm ring for tens of milliseconds, longer than the racket's modes); with the
        ``player`` method ``HANDARM_WINDOW_S`` at ``PLAYER_FS_HZ``."""
        n = defaults.N_SAMPLES
        if self.method == defaults.PLAYER_METHOD:
            fs = defaults.PLAYER_FS_HZ
            return time_axis(fs, int(np.ceil(defaults.HANDARM_WINDOW_S * fs))), fs
        if self.method == Method.HANDARM:
            n = max(n, int(np.ceil(defaults.HANDARM_WINDOW_S * defaults.FS_HZ)))
        return time_axis(defaults.FS_HZ, n), defaults.FS_HZ

    def signals(self, speed_m_s, x_mm, y_mm, t_s=None, *,
                fs_hz: float | None = None) -> dict:
        """Every signal the predictor has (``signal_names``: name -> (n_strokes, t_s.size)
        array, m/s^2): the modal grip and the wrist with its gain and phase, or with the
        ``handarm`` method the hand-arm models' signals (the modal grip where the model has
        no grip). ``fs_hz`` is the rate of ``t_s`` (default: from its spacing).

        Parameters
        ----------
        speed_m_s, x_mm, y_mm : float or array_like
            Impact speed(s), m/s, and points, mm from the butt along the long axis and across it;
            broadcast together to n strokes.
        t_s : array_like (n_samples,), optional
            The time axis, s (0 at the start of contact), uniform; None: :meth:`default_clock`
            (and then ``fs_hz`` is that clock's, whatever is given).
        fs_hz : float, optional
            The sample rate of ``t_s``, Hz; None: ``1 / (t_s[1] - t_s[0])``.

        Returns
        -------
        dict
            Signal name (``signal_names``) -> acceleration, m/s^2, shape (n_strokes, n_samples).
        """
        if t_s is None:
            t_s, fs_hz = self.default_clock()
        t_s = np.asarray(t_s, float)
        if fs_hz is None:
            fs_hz = 1.0 / float(t_s[1] - t_s[0])
        return self.signals_of(self.batch(speed_m_s, x_mm, y_mm, t_s), fs_hz)

    def signals_of(self, batch: StrokeBatch, fs_hz: float) -> dict:
        """``signals`` for a batch this predictor made (``batch``), on its clock of ``fs_hz``.

        Parameters
        ----------
        batch : predict.StrokeBatch
            A batch from :meth:`batch` of this predictor.
        fs_hz : float
            The sample rate of ``batch.t_s``, Hz.

        Returns
        -------
        dict
            Signal name (``signal_names``) -> acceleration, m/s^2, shape (n_strokes, n_samples).
        """
        grip = np.asarray(batch.grip_m_s2, float)
        if self.method == defaults.PLAYER_METHOD:
            from predict.held import held_strokes

            held = held_strokes(self.held_modes(), self.player, batch.speed_m_s, batch.x_mm,
                                batch.y_mm, batch.t_s, fs_hz=fs_hz,
                                **{k: v for k, v in self.options.items() if k == "ball"})
            return {name: held.signals[name] for name in self.signal_names}
        if self.method == Method.HANDARM:
            out = {"grip": grip}
            out.update(self.hand_arm.respond(batch_inputs(batch, self.racket.cg_from_butt_mm),
                                             fs_hz))
            return {name: out[name] for name in self.signal_names}
        wrist = np.asarray(batch.wrist_m_s2, float)
        knobs = self.knobs
        if knobs.wrist_phase_deg != 0.0:
            wrist = phase_rotate(wrist, knobs.wrist_phase_deg, fs_hz, knobs.wrist_phase_band_hz)
        return {"grip": grip, "wrist": wrist * knobs.wrist_gain}

    def predict(self, speed_m_s, x_mm, y_mm, t_s=None, *,
                fs_hz: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Grip and wrist acceleration (m/s^2), arrays of shape (n_strokes, t_s.size)
        (``signals``, its grip and wrist).

        Parameters
        ----------
        speed_m_s, x_mm, y_mm, t_s, fs_hz
            As :meth:`signals`.

        Returns
        -------
        grip_m_s2 : numpy.ndarray, shape (n_strokes, n_samples)
            The grip acceleration, m/s^2.
        wrist_m_s2 : numpy.ndarray, shape (n_strokes, n_samples)
            The wrist acceleration, m/s^2.
        """
        out = self.signals(speed_m_s, x_mm, y_mm, t_s, fs_hz=fs_hz)
        return out["grip"], out["wrist"]

    def wrist_pp_m_s2(self, speed_m_s, x_mm, y_mm=0.0) -> np.ndarray:
        """Peak-to-peak of the predicted wrist (m/s^2, gain and phase included) on the
        default clock (``default_clock``), one value a stroke: the paper's comfort measure.

        Parameters
        ----------
        speed_m_s, x_mm : float or array_like
            Impact speed(s), m/s, and points along the long axis, mm from the butt.
        y_mm : float or array_like, optional
            The points across the long axis, mm (default 0, the centreline); the three broadcast
            together to n strokes.

        Returns
        -------
        numpy.ndarray, shape (n_strokes,)
            The wrist's peak-to-peak acceleration, m/s^2.
        """
        _, wrist = self.predict(speed_m_s, x_mm, y_mm)
        return np.ptp(wrist, axis=1)
