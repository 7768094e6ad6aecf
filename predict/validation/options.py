"""The options of the multiplier fit, in one frozen dataclass, and its fixed analysis settings.

``FitOptions`` holds what a user chooses (which quantities are free, the objective, the start
values, the bootstrap); the analysis settings that follow from the objective (the band around
the first mode, the cost windows, the grid of the cost curves) are constants of this module,
documented where they are defined and recorded in FIT.json's ``settings``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from predict.predictor import Knobs, fit_bounds


class FitError(ValueError):
    """The multipliers cannot be fitted (no usable strokes, a bad option)."""


#: where the grip's cost window starts with the decay objective (s after the impact): after
#: the contact, so that the contact model's errors do not show
GRIP_START_S = 0.010
#: where the wrist's cost window starts with the decay objective (s after the impact). In a
#: linear system a mode decays at the same rate wherever it is measured, so the wrist
#: multiplier of the first mode's late decay is about 1. The wrist sensor's own
#: transient (its mounting resonance, rung by the shock just below the first mode) lasts some
#: 30 ms; an earlier window makes the first-mode model absorb that ringing as damping.
WRIST_START_S = 0.040
#: the band of the decay objective around the first mode, as multiples of its frequency
DECAY_BAND = (0.6, 1.5)
#: the log grid of the total damping multiplier (hand-held x wrist) for the cost curves
GRID = (0.3, 80.0, 72)
#: the cost is evaluated on every k-th sample, k chosen so that the rate stays at least this
FIT_RATE_HZ = 12000.0
#: with the waveform objective, strokes whose grip NRMSE lies this many robust standard
#: deviations above the median are rejected as ``outlier_residual`` and the fit repeated
OUTLIER_Z = 6.0

#: the fitted quantities (the six knobs, ``predict.Knobs``) and the bounds a fit searches
BOUNDS = fit_bounds()
#: solved in closed form (variable projection), never searched by the least squares
LINEAR = ("wrist_gain", "wrist_phase_deg")
OBJECTIVES = ("decay", "waveform")
#: the fewest bootstrap replicates a 95 % interval is made of
MIN_N_BOOT = 20


@dataclass(frozen=True)
class FitOptions:
    """What the multiplier fit frees and how it estimates (validated on construction).

    Attributes
    ----------
    fit_arm_mass, fit_wrist_gain, fit_frequency : bool
        Free the arm's equivalent mass, a gain on the wrist signal, and one scale on every
        modal frequency (the hand shifts the modes of a held racket a little; a fit with the
        frequency off by 1 % loses phase within ten cycles and answers with too much damping).
    fit_wrist_phase : bool or None
        Free a transmission phase on the wrist signal (None: with ``fit_wrist_gain``); gain
        and phase are the two linear coefficients of the wrist prediction.
    objective : {"decay", "waveform"}
        ``decay``: the decay of the first mode (grip and wrist band-passed around it, grip
        from ``GRIP_START_S`` and wrist from ``WRIST_START_S``, every stroke with its own
        amplitudes, weighted by its energy in the band); ``waveform``: the whole windows with
        the model's amplitudes (the multipliers of least NRMSE).
    start : predict.Knobs
        The start values of the knobs, and the default predictor's that the fitted one is
        compared with (the frequency scale starts from the strokes' free decay when it is
        fitted). The multipliers lie within their bounds (``BOUNDS``); the arm mass is >= 0
        (0: a free racket, as everywhere), and within its bounds when it is fitted.
    reject_outliers : bool or None
        Reject strokes far out of line (``OUTLIER_Z``) and fit again; None: with ``waveform``.
    n_boot, seed : int
        Bootstrap replicates over strokes (>= 20) and the seed of their generator.
    band_hz : (low, high) or None
        The decay objective's band (None: ``DECAY_BAND`` times the first mode's frequency).
    vary_settings : bool
        With the decay objective, every bootstrap replicate also draws its analysis settings
        (window start -4 to +4 ms, band narrower or wider), so that the interval holds the
        estimate's dependence on them besides the scatter of the strokes.
    refit_curves : bool
        Compute the cost curves again at the fitted arm mass and frequency scale, for the
        bootstrap and the curves reported; False keeps those at the start values. The point
        estimate (the least squares') is the same either way: a fit whose intervals are
        never used (a fold's in the cross-validation) skips the second pass.
    fit_hand_arm : bool
        Also identify the hand-arm transmissions (``validation.handarm``) to the grip, the
        wrist and (when recorded) the elbow from the fitted predictor's excitation, for the
        ``handarm`` method (FIT.json version 2 ``hand_arm``).
    """

    fit_arm_mass: bool = False
    fit_wrist_gain: bool = True
    fit_wrist_phase: bool | None = None
    fit_frequency: bool = True
    objective: str = "decay"
    start: Knobs = field(default_factory=Knobs)
    reject_outliers: bool | None = None
    n_boot: int = 400
    seed: int = 0
    band_hz: tuple | None = None
    vary_settings: bool = True
    refit_curves: bool = True
    fit_hand_arm: bool = True

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVES:
            raise FitError(f"objective must be one of {OBJECTIVES}, got {self.objective!r}")
        if not isinstance(self.start, Knobs):
            raise FitError(f"start must be a predict.Knobs, got {type(self.start).__name__}")
        for name in ("hand_multiplier", "wrist_multiplier", "arm_mass_kg"):
            lo, hi = BOUNDS[name]
            value = getattr(self.start, name)
            if name == "arm_mass_kg" and not self.fit_arm_mass:
                # held: any arm the predictor takes, 0 being the free racket
                if not (np.isfinite(value) and value >= 0):
                    raise FitError(f"{name} must be finite and >= 0 (0 = free racket), got "
                                   f"{value}")
            elif not (lo < value < hi):
                raise FitError(f"{name} must lie in ({lo}, {hi})"
                               + (" to start a fit of the arm mass" if name == "arm_mass_kg"
                                  else "") + f", got {value}")
        if int(self.n_boot) != self.n_boot or self.n_boot < MIN_N_BOOT:
            raise FitError(f"n_boot must be an integer >= {MIN_N_BOOT} for a 95 % interval, "
                           f"got {self.n_boot}")
        if self.fit_wrist_phase and not self.fit_wrist_gain:
            raise FitError("fit_wrist_phase needs fit_wrist_gain: the phase and the gain are "
                           "the two linear coefficients of the wrist prediction, solved together")
        if self.band_hz is not None:
            band = (float(self.band_hz[0]), float(self.band_hz[1]))
            if not (0 <= band[0] < band[1] and np.all(np.isfinite(band))):
                raise FitError(f"band_hz must satisfy 0 <= low < high, got {self.band_hz}")
            object.__setattr__(self, "band_hz", band)

    # ---------------------------------------------------------------- what follows
    @property
    def wrist_phase(self) -> bool:
        """Whether the wrist phase is fitted: ``fit_wrist_phase``, or when None
        ``fit_wrist_gain``."""
        return bool(self.fit_wrist_gain if self.fit_wrist_phase is None else self.fit_wrist_phase)

    @property
    def decay(self) -> bool:
        """Whether the objective is ``decay``."""
        return self.objective == "decay"

    @property
    def outliers(self) -> bool:
        """Whether outliers are rejected: with the decay objective a stroke's cost is one
        minus its squared correlation in the band, high wherever the impact hardly excites
        the first mode, so there are no outliers to speak of."""
        return (not self.decay) if self.reject_outliers is None else bool(self.reject_outliers)

    @property
    def free(self) -> list:
        """The fitted quantities, by their knob names."""
        free = ["hand_multiplier", "wrist_multiplier"]
        if self.fit_arm_mass:
            free.append("arm_mass_kg")
        if self.fit_wrist_gain:
            free.append("wrist_gain")
        if self.wrist_phase:
            free.append("wrist_phase_deg")
        if self.fit_frequency:
            free.append("frequency_scale")
        return free


@dataclass(frozen=True)
class ValidationOptions:
    """The cross-validation's settings.

    ``n_boot`` is the bootstrap of the multiplier fit inside each fold (its intervals are not
    scored, so few replicates do); ``annotation_sd`` the annotation uncertainties of the floor
    (impact place, mm; speed, m/s; time, s) and ``floor_draws`` the perturbed draws a stroke.
    """

    folds: int = 5
    seed: int = 0
    n_boot: int = 20
    annotation_sd: dict = field(default_factory=lambda: {"xy_mm": 5.0, "speed_m_s": 0.5,
                                                          "time_s": 0.001})
    floor_draws: int = 8

    def __post_init__(self) -> None:
        if int(self.folds) != self.folds or self.folds < 2:
            raise FitError(f"folds must be an integer >= 2, got {self.folds}")
