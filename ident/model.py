"""The modal model of one racket: what a hammer test reduces to, and what the predictor reads.

The file form is MODEL.json with ``format`` = ``wristshock-modal/1`` (a contract with other
programs, fixed in docs/guide/files.md).

Notes
-----
Receptance convention (docs/physics.rst section 1), time dependence e^{+i w t}::

    H_ij(w) = sum_k A_ijk / (w_k^2 - w^2 + 2 i zeta_k w_k w)

``A_ijk = phi_ik phi_jk`` is the real modal constant in 1/kg of mass-normalised mode k, for
response point i (an accelerometer, in its measuring direction) and force at point j. With
the accelerometer at point G and the hammer also hitting G (the driving point),
``phi_jk = A_Gjk / sqrt(A_GGk)``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from recordings.files import jsonable, write_text_atomic

FORMAT = "wristshock-modal/1"
_CONSTANT_COLUMNS = ("response", "point", "mode", "A_per_kg")
# (estimate, interval's low end, high end): an interval is null (NaN) at both ends or holds
# its estimate
INTERVALS = (("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz"), ("zeta", "zeta_ci95_lo", "zeta_ci95_hi"))


def interval_text(lo: float, hi: float, fmt: str = ".3f", scale: float = 1.0) -> str:
    """``lo-hi`` in ``fmt`` (after multiplying by ``scale``), or ``n/a`` for a null interval.

    Parameters
    ----------
    lo, hi : float or None
        The interval's ends, in the unit of its estimate (Hz for ``f_hz``, a ratio for
        ``zeta``); None or NaN: not available.
    fmt : str, optional
        A format spec for each end (default ``.3f``).
    scale : float, optional
        A factor applied to both ends first, e.g. 100 for a damping ratio in % (default 1).

    Returns
    -------
    str
        ``lo-hi``, or ``n/a`` when either end is None or not finite.
    """
    if lo is None or hi is None or not (np.isfinite(lo) and np.isfinite(hi)):
        return "n/a"
    return f"{scale * lo:{fmt}}-{scale * hi:{fmt}}"


class ModelError(ValueError):
    """A modal model that breaks the MODEL.json contract, or a request it cannot answer."""


def _check_shapes(data: dict, source: str) -> None:
    """The JSON types of MODEL.json's required keys (format wristshock-modal/1), checked before
    pandas sees them: a wrong type is named by file and key, not by a pandas message."""
    def kind(value) -> str:
        names = {dict: "an object", list: "a list", str: "a text"}
        return names.get(type(value), type(value).__name__)

    if not isinstance(data["modes"], list) or not all(isinstance(m, dict) for m in data["modes"]):
        got = kind(data["modes"]) if not isinstance(data["modes"], list) else "a list of " + \
            ", ".join(sorted({kind(m) for m in data["modes"] if not isinstance(m, dict)}))
        raise ModelError(f"{source}: key 'modes' must be a list of objects (one a mode, with "
                         f"f_hz and zeta), got {got}")
    for key in ("points", "modal_constants"):
        if not isinstance(data[key], dict):
            raise ModelError(f"{source}: key {key!r} must be an object, got {kind(data[key])}")
    for point, value in data["points"].items():
        if not isinstance(value, dict) or "x_mm" not in value:
            raise ModelError(f"{source}: points[{point!r}] must be an object with x_mm (and "
                             f"y_mm, label), got {value!r}")
    for response, per_point in data["modal_constants"].items():
        if not isinstance(per_point, dict) or not all(isinstance(v, list)
                                                       for v in per_point.values()):
            raise ModelError(f"{source}: modal_constants[{response!r}] must be an object of "
                             "point -> list of one number a mode")
    if not isinstance(data["responses"], list):
        raise ModelError(f"{source}: key 'responses' must be a list of point ids, got "
                         f"{kind(data['responses'])}")


@dataclass(frozen=True)
class ModalModel:
    """Modal parameters of one racket, with the modal constants of each response point.

    Parameters
    ----------
    racket : str
        Racket id (``IS-10``, ``TSL``, ``EOS120A`` or a user's own).
    points : dict
        Point id -> ``{"x_mm": float, "y_mm": float, "label": str}`` in the racket frame of
        docs/recording_format.rst (x from the butt, y across the face).
    responses : list of str
        The accelerometer points (rows of the FRF matrix), e.g. ``["G", "T"]``.
    modes : DataFrame
        One row a mode, sorted by frequency, with at least ``f_hz`` and ``zeta``; optional
        columns such as ``f_ci95_lo_hz``, ``f_ci95_hi_hz``, ``zeta_ci95_lo``, ``zeta_ci95_hi``,
        ``mpc`` travel along.
    modal_constants : DataFrame
        Long form, columns ``response``, ``point``, ``mode`` (0-based row of ``modes``),
        ``A_per_kg``.
    provenance, quality : dict
        Source file and checksum, band, order, tool version; quality figures (``hits``, ...).
    """

    racket: str
    points: dict
    responses: list
    modes: pd.DataFrame
    modal_constants: pd.DataFrame
    provenance: dict = field(default_factory=dict)
    quality: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        for column in ("f_hz", "zeta"):
            if column not in self.modes.columns:
                raise ModelError(f"modes must have a column {column!r}, got {list(self.modes.columns)}")
        f_hz = self.modes["f_hz"].to_numpy(float)
        zeta = self.modes["zeta"].to_numpy(float)
        if np.any(~np.isfinite(f_hz)) or np.any(f_hz <= 0):
            raise ModelError(f"modes f_hz must be finite and > 0, got {f_hz.tolist()}")
        if np.any(~np.isfinite(zeta)) or np.any((zeta < 0) | (zeta >= 1)):
            raise ModelError(f"modes zeta must satisfy 0 <= zeta < 1, got {zeta.tolist()}")
        missing = set(_CONSTANT_COLUMNS) - set(self.modal_constants.columns)
        if missing:
            raise ModelError(f"modal_constants lacks the columns {sorted(missing)}")
        constants = self.modal_constants
        # the distinct values through numpy: a model is rebuilt for every knob setting a fit
        # tries, and iterating a column of a thousand rows through pandas took most of it
        bad_modes = (set(np.unique(constants["mode"].to_numpy(int)).tolist())
                     - set(range(len(self.modes))))
        if bad_modes:
            raise ModelError(
                f"modal_constants name modes {sorted(bad_modes)} but the model has "
                f"{len(self.modes)} modes"
            )
        unknown_points = ((set(pd.unique(constants["point"]).tolist()) | set(self.responses))
                          - set(self.points))
        if unknown_points:
            raise ModelError(f"points {sorted(unknown_points)} are used but not defined in points")
        unknown_responses = set(pd.unique(constants["response"]).tolist()) - set(self.responses)
        if unknown_responses:
            raise ModelError(
                f"modal_constants use responses {sorted(unknown_responses)} not listed in "
                f"responses {self.responses}"
            )

    def check_intervals(self) -> None:
        """Refuse (ModelError) an interval that is known at one end only or that does not hold
        its estimate. MODEL.json is checked on writing and on reading; a model derived in
        memory (``predict.predictor.scaled_model`` scales ``f_hz`` alone) is not."""
        for value_col, lo_col, hi_col in INTERVALS:
            if lo_col not in self.modes.columns and hi_col not in self.modes.columns:
                continue
            if lo_col not in self.modes.columns or hi_col not in self.modes.columns:
                raise ModelError(f"modes have {lo_col if lo_col in self.modes else hi_col!r} "
                                 f"but not its other end")
            value = self.modes[value_col].to_numpy(float)
            lo = self.modes[lo_col].to_numpy(float)
            hi = self.modes[hi_col].to_numpy(float)
            for k in np.flatnonzero(np.isfinite(lo) != np.isfinite(hi)):
                raise ModelError(f"mode {k + 1}: the 95 % interval of {value_col} must be known "
                                 f"at both ends or at neither, got {lo[k]:g} to {hi[k]:g}")
            bad = np.isfinite(lo) & ~((lo <= value) & (value <= hi))
            for k in np.flatnonzero(bad):
                raise ModelError(f"mode {k + 1}: the 95 % interval of {value_col} must hold its "
                                 f"estimate, got {value[k]:g} outside {lo[k]:g} to {hi[k]:g}")

    # ----------------------------------------------------------------- derived values
    @property
    def n_modes(self) -> int:
        return len(self.modes)

    @property
    def f_hz(self) -> np.ndarray:
        return self.modes["f_hz"].to_numpy(float)

    @property
    def zeta(self) -> np.ndarray:
        return self.modes["zeta"].to_numpy(float)

    def constants(self, response: str) -> pd.DataFrame:
        """Modal constants of one response point: index point, columns mode, values in 1/kg.

        Parameters
        ----------
        response : str
            A response point id of ``responses``.

        Returns
        -------
        DataFrame
            Index the force points that have constants for this response, columns the modes
            0 .. n_modes-1, values ``A_per_kg`` (NaN where a constant is missing).

        Raises
        ------
        ModelError
            The model has no constants for ``response``.
        """
        rows = self.modal_constants[self.modal_constants["response"] == response]
        if rows.empty:
            raise ModelError(
                f"the model has no modal constants for response {response!r}; "
                f"it has {sorted(set(self.modal_constants['response']))}"
            )
        table = rows.pivot(index="point", columns="mode", values="A_per_kg")
        table = table.reindex(columns=range(self.n_modes))
        table.columns.name = "mode"
        return table

    def driving_point(self, response: str = "G") -> str:
        """The point where the response sensor sits, which the hammer must also have hit.

        Parameters
        ----------
        response : str, optional
            A response point id (default ``G``).

        Returns
        -------
        str
            ``response`` itself, once it is known to have a driving-point constant.

        Raises
        ------
        ModelError
            ``response`` is not a response of the model, or has no constant from itself to
            itself.
        """
        if response not in self.responses:
            raise ModelError(f"response {response!r} is not in the model's responses {self.responses}")
        table = self.constants(response)
        if response not in table.index:
            raise ModelError(
                f"the model has no driving point for response {response!r}: no modal constant "
                f"from {response!r} to itself, so mode shapes cannot be scaled"
            )
        return response

    def mode_shapes(self, response: str = "G") -> pd.DataFrame:
        """Mass-normalised mode shapes phi_jk = A_Gjk / sqrt(A_GGk) (unit 1/sqrt(kg)).

        A mode whose driving-point constant is not positive (an unobservable or badly fitted
        mode at G) gets NaN, since its scale cannot be known from this row.

        Parameters
        ----------
        response : str, optional
            The response row used, and its driving point (default ``G``).

        Returns
        -------
        DataFrame
            Index the points, columns the modes 0 .. n_modes-1, values phi in 1/sqrt(kg).

        Raises
        ------
        ModelError
            As :meth:`driving_point`.
        """
        table = self.constants(response)
        a_driving = table.loc[self.driving_point(response)].to_numpy(float)
        with np.errstate(invalid="ignore", divide="ignore"):
            scale = np.where(a_driving > 0, 1.0 / np.sqrt(np.where(a_driving > 0, a_driving, 1.0)), np.nan)
        return table * scale

    # ----------------------------------------------------------------- file form
    def to_dict(self) -> dict:
        self.check_intervals()
        # JSON has no NaN: missing intervals are written as null (recordings.files.jsonable)
        modes = jsonable(self.modes.to_dict(orient="records"))
        constants: dict[str, dict[str, list]] = {}
        for response in self.responses:
            rows = self.modal_constants[self.modal_constants["response"] == response]
            if rows.empty:
                continue
            table = self.constants(response)
            constants[response] = {
                str(point): jsonable(table.loc[point].to_numpy(float))
                for point in table.index
            }
        return {
            "format": FORMAT,
            "racket": self.racket,
            "points": {str(k): dict(v) for k, v in self.points.items()},
            "responses": list(self.responses),
            "modes": modes,
            "modal_constants": constants,
            "provenance": self.provenance,
            "quality": self.quality,
        }

    @classmethod
    def from_dict(cls, data: dict, *, source: str = "<dict>") -> "ModalModel":
        """A model from its MODEL.json form, checked (intervals too).

        Parameters
        ----------
        data : dict
            The parsed MODEL.json object (``format`` ``wristshock-modal/1``); null modal
            constants and interval ends become NaN.
        source : str, optional
            The data's name in messages (default ``<dict>``).

        Returns
        -------
        ModalModel
            The model, with ``provenance`` and ``quality`` as given (empty when absent).

        Raises
        ------
        ModelError
            A wrong format, a missing required key, a value of the wrong type, or a model
            that breaks a rule (the message names ``source`` and the rule).
        """
        if data.get("format") != FORMAT:
            raise ModelError(f"{source}: format must be {FORMAT!r}, got {data.get('format')!r}")
        for key in ("racket", "points", "responses", "modes", "modal_constants"):
            if key not in data:
                raise ModelError(f"{source}: required key {key!r} is missing")
        _check_shapes(data, source)
        modes = pd.DataFrame(data["modes"])
        if modes.empty:
            modes = pd.DataFrame({"f_hz": pd.Series(dtype=float), "zeta": pd.Series(dtype=float)})
        try:
            # null intervals (not available) come back as NaN
            modes = modes.astype({c: float for c in ("f_hz", "zeta", *(
                c for _, lo, hi in INTERVALS for c in (lo, hi))) if c in modes.columns})
        except (KeyError, ValueError, TypeError) as exc:
            raise ModelError(f"{source}: modes need numbers in f_hz and zeta ({exc})") from None
        rows = []
        for response, per_point in data["modal_constants"].items():
            for point, values in per_point.items():
                if len(values) != len(modes):
                    raise ModelError(
                        f"{source}: modal_constants[{response!r}][{point!r}] has {len(values)} "
                        f"values, the model has {len(modes)} modes"
                    )
                for mode, value in enumerate(values):
                    rows.append((response, point, mode, np.nan if value is None else float(value)))
        constants = pd.DataFrame(rows, columns=list(_CONSTANT_COLUMNS))
        constants["mode"] = constants["mode"].astype(int)
        points = {
            str(k): {"x_mm": float(v["x_mm"]), "y_mm": float(v.get("y_mm", 0.0)),
                     "label": str(v.get("label", ""))}
            for k, v in data["points"].items()
        }
        try:
            model = cls(
                racket=str(data["racket"]),
                points=points,
                responses=list(data["responses"]),
                modes=modes,
                modal_constants=constants,
                provenance=dict(data.get("provenance", {})),
                quality=dict(data.get("quality", {})),
            )
            model.check_intervals()
        except ModelError as exc:
            raise ModelError(f"{source}: {exc}") from None
        return model

    def save(self, path: str | os.PathLike) -> Path:
        """Write MODEL.json (``wristshock-modal/1``, docs/guide/files.md) atomically.

        Parameters
        ----------
        path : str or os.PathLike
            Where to write; a temporary file in the same folder is renamed to it when
            complete, so an interrupted write leaves no half-written model.

        Returns
        -------
        pathlib.Path
            The path written.
        """
        return write_text_atomic(path, json.dumps(self.to_dict(), indent=1, allow_nan=False))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "ModalModel":
        """Read a MODEL.json (``wristshock-modal/1``), checked as :meth:`from_dict` checks it.

        Parameters
        ----------
        path : str or os.PathLike
            A MODEL.json written by :meth:`save`, ``wristshock ident`` or another program
            that follows the format.

        Returns
        -------
        ModalModel
            The model the file holds.

        Raises
        ------
        ModelError
            The file is not JSON, not an object, or breaks the format (the message names the
            file and the rule).
        """
        path = Path(path)
        try:
            with open(path, encoding="utf-8") as handle:
                data = json.load(handle)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ModelError(f"{path}: not a MODEL.json file, it is not JSON text ({exc})") from None
        if not isinstance(data, dict):
            raise ModelError(f"{path}: a modal model is a JSON object, got {type(data).__name__}")
        return cls.from_dict(data, source=str(path))
