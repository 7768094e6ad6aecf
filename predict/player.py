"""The player as a substructure: what the hand and arm put on the handle, and how the wrist and
the elbow follow it. The model knows no racket.

The model (docs/physics.rst section 4) is a lumped, passive hand-arm chain in the manner of the
driving-point models of ISO 10068 (masses, springs and dampers, every parameter positive),
joined to the racket's handle at the grip's centre ``x_H`` (``GRIP_CENTRE_MM`` from the butt)
through three coordinates of the handle (``HANDLE_DOFS``): its translation normal to the face
``u``, its slope (pitch) ``theta = du/dx`` and its roll ``psi`` about the long axis:

- the palm and fingers: a spring and a damper in translation (``grip_k_n_m``,
  ``grip_c_n_s_m``), in pitch (``grip_pitch_k_n_m_rad``, ``grip_pitch_c_n_m_s_rad``) and in
  roll (``grip_roll_k_n_m_rad``, ``grip_roll_c_n_m_s_rad``: the fingers wrapped round the
  handle) between the handle and the hand;
- the hand: a rigid body of mass ``hand_kg`` (translation ``z_h``), pitch inertia
  ``hand_pitch_kg_m2`` (``theta_h``) about the grip's centre and roll inertia
  ``hand_roll_kg_m2`` (``psi_h``) about the handle's axis;
- the forearm: an effective mass ``forearm_kg`` (``z_f``) behind the hand through the wrist's
  spring and damper; the upper arm ``upper_arm_kg`` (``z_u``) behind the forearm through the
  elbow's. The shoulder is free on the impact's time scale (Kawazoe's freely hinged arm);
- the sensors: the wrist's follows the hand's translation and the elbow's the upper arm's,
  each through its mounting (skin and strap) as a base-excited oscillator of negligible mass,
  ``T(s) = (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)`` on the acceleration.

What the substructure answers, as functions of frequency (time dependence e^{+i w t}):

- :meth:`Player.apparent_mass` ``M_H(w)`` (3 x 3, kg, kg m and kg m^2): the force and
  moments the handle must exert on the hand per unit of the handle's acceleration
  ``(a_u, a_theta, a_psi)``; ``M_H = -Z_H / w^2`` with ``Z_H`` the driving-point dynamic stiffness.
  At low frequency it tends to the chain's total mass (translation); its real part of
  impedance ``i w M_H`` is non-negative (passive) by construction.
- :meth:`Player.transmissibility`: each sensor's acceleration per unit of the handle's
  acceleration ``(a_u, a_theta, a_psi)`` (1, m per rad, m per rad).

The coupling to a racket is ``predict.held``'s; the identification from strokes is
``predict.validation.player``'s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

FORMAT = "wristshock-player/1"
#: the grip's centre (mm from the butt), where the hand meets the handle: the grip axis of
#: Kawazoe's Table 1 (70 mm)
GRIP_CENTRE_MM = 70.0
#: the sensors the substructure can answer for, in the order they are reported
SENSORS = ("wrist", "elbow")
#: the lowest frequency the driving point is evaluated at (Hz): at 0 Hz the free chain's
#: dynamic stiffness vanishes and its apparent mass is the limit, taken here
_F_MIN_HZ = 1e-3


class PlayerError(ValueError):
    """A player model or PLAYER.json that cannot be used, naming the file and the field."""


@dataclass(frozen=True)
class PlayerParameters:
    """The hand-arm chain's parameters (SI; module notes). All must be finite and > 0."""

    grip_k_n_m: float = 2.0e4
    grip_c_n_s_m: float = 30.0
    grip_pitch_k_n_m_rad: float = 30.0
    grip_pitch_c_n_m_s_rad: float = 0.05
    grip_roll_k_n_m_rad: float = 4.0
    grip_roll_c_n_m_s_rad: float = 0.005
    hand_kg: float = 0.40
    hand_pitch_kg_m2: float = 6.0e-4
    hand_roll_kg_m2: float = 3.0e-4
    wrist_k_n_m: float = 1.0e4
    wrist_c_n_s_m: float = 30.0
    forearm_kg: float = 0.6
    elbow_k_n_m: float = 4.0e3
    elbow_c_n_s_m: float = 20.0
    upper_arm_kg: float = 1.0
    wrist_mount_hz: float = 120.0
    wrist_mount_zeta: float = 0.2
    elbow_mount_hz: float = 250.0
    elbow_mount_zeta: float = 0.3

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float, np.floating)) and np.isfinite(value)
                    and value > 0):
                raise PlayerError(f"player parameter {f.name} must be finite and > 0, "
                                  f"got {value!r}")
        for name in ("wrist_mount_zeta", "elbow_mount_zeta"):
            if getattr(self, name) >= 1.5:
                raise PlayerError(f"player parameter {name} must be < 1.5, got "
                                  f"{getattr(self, name)!r}")

    @classmethod
    def names(cls) -> tuple:
        return tuple(f.name for f in dataclasses.fields(cls))

    def vector(self) -> np.ndarray:
        return np.array([getattr(self, n) for n in self.names()], float)

    @classmethod
    def from_vector(cls, values) -> PlayerParameters:
        """The parameters from their values in the order of :meth:`names` (the inverse of
        :meth:`vector`).

        Parameters
        ----------
        values : array_like (19,)
            One value a parameter, each in its field's SI unit (kg, kg m^2, N/m, N s/m, N m/rad,
            N m s/rad, Hz, or a damping ratio).

        Returns
        -------
        PlayerParameters
            Validated as on construction.

        Raises
        ------
        PlayerError
            A value that is not finite and positive, or a mounting's damping ratio of 1.5 or more.
        """
        return cls(**{n: float(v) for n, v in zip(cls.names(), np.asarray(values, float))})

    @property
    def total_mass_kg(self) -> float:
        """The chain's mass: what the handle carries at low frequency (translation)."""
        return float(self.hand_kg + self.forearm_kg + self.upper_arm_kg)


#: the handle's coordinates the player holds it by: translation, pitch, roll at the grip
HANDLE_DOFS = ("u", "theta", "psi")
#: the chain's coordinates behind them: hand translation, pitch and roll, forearm, upper arm
CHAIN_DOFS = ("z_hand", "theta_hand", "psi_hand", "z_forearm", "z_upper_arm")
_NH = len(HANDLE_DOFS)
_N = _NH + len(CHAIN_DOFS)


def chain_matrices(p: PlayerParameters) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K (8 x 8) of the chain in the coordinates ``HANDLE_DOFS`` + ``CHAIN_DOFS``;
    the handle's carry no mass of the player's.

    Parameters
    ----------
    p : PlayerParameters
        The chain's parameters.

    Returns
    -------
    m : numpy.ndarray, shape (8, 8)
        The mass matrix, diagonal: kg or kg m^2 per coordinate (0 for the handle's).
    c : numpy.ndarray, shape (8, 8)
        The damping matrix, symmetric: N s/m or N m s/rad.
    k : numpy.ndarray, shape (8, 8)
        The stiffness matrix, symmetric: N/m or N m/rad.
    """
    m = np.diag([0.0, 0.0, 0.0, p.hand_kg, p.hand_pitch_kg_m2, p.hand_roll_kg_m2,
                 p.forearm_kg, p.upper_arm_kg])
    k = np.zeros((_N, _N))
    c = np.zeros((_N, _N))
    for i, j, kk, cc in ((0, 3, p.grip_k_n_m, p.grip_c_n_s_m),
                         (1, 4, p.grip_pitch_k_n_m_rad, p.grip_pitch_c_n_m_s_rad),
                         (2, 5, p.grip_roll_k_n_m_rad, p.grip_roll_c_n_m_s_rad),
                         (3, 6, p.wrist_k_n_m, p.wrist_c_n_s_m),
                         (6, 7, p.elbow_k_n_m, p.elbow_c_n_s_m)):
        a = np.zeros(_N)
        a[i], a[j] = 1.0, -1.0
        k += kk * np.outer(a, a)
        c += cc * np.outer(a, a)
    return m, c, k


def mount(freq_hz, f_hz: float, zeta: float) -> np.ndarray:
    """A sensor's mounting: its acceleration per unit of the base's, a base-excited oscillator
    of natural frequency ``f_hz`` and damping ratio ``zeta`` (complex, e^{+i w t}).

    Parameters
    ----------
    freq_hz : float or array_like
        Frequencies, Hz.
    f_hz : float
        The mounting's natural frequency, Hz.
    zeta : float
        Its damping ratio.

    Returns
    -------
    numpy.ndarray of complex
        ``T(i w)`` (dimensionless), of the shape of ``freq_hz``.
    """
    s = 2j * np.pi * np.asarray(freq_hz, float)
    w = 2 * np.pi * f_hz
    return (2 * zeta * w * s + w**2) / (s**2 + 2 * zeta * w * s + w**2)


@dataclass(frozen=True, eq=False)
class Player:
    """A player's substructure: its parameters, and what they were identified from.

    Attributes
    ----------
    parameters : PlayerParameters
    name : str
        A label (the session's player where the recordings name one).
    ci95 : dict
        Parameter name -> (low, high), the 95 % interval; empty when unknown.
    covariance_log : ndarray or None
        Covariance of the natural logarithms of the parameters (``PlayerParameters.names()``
        order), for intervals of what follows from them (the held racket's modes).
    fitted_on : dict
        What it was identified from: ``sessions`` (source, racket, strokes used), the
        ``ranges`` of speeds, impact points and racket properties, the ``timing`` (the lag
        between the onset picker and the predictor's time zero) and ``nrmse_in_sample``
        (racket -> signal -> median NRMSE on the strokes it was fitted to;
        ``predict.validation.player``).
    has_elbow : bool
        Whether the elbow's transmissibility was identified (False: no elbow recorded).
    """

    parameters: PlayerParameters = field(default_factory=PlayerParameters)
    name: str = "player"
    ci95: dict = field(default_factory=dict)
    covariance_log: np.ndarray | None = None
    fitted_on: dict = field(default_factory=dict)
    has_elbow: bool = True
    provenance: dict = field(default_factory=dict)

    @property
    def sensors(self) -> tuple:
        return SENSORS if self.has_elbow else ("wrist",)

    # ------------------------------------------------------------------ frequency responses
    def _dynamic(self, freq_hz) -> tuple[np.ndarray, np.ndarray]:
        """D = K + i w C - w^2 M (nf, 8, 8) and w (nf,)."""
        f = np.maximum(np.abs(np.asarray(freq_hz, float)), _F_MIN_HZ)
        w = 2 * np.pi * f
        m, c, k = chain_matrices(self.parameters)
        d = k[None] + 1j * w[:, None, None] * c[None] - (w**2)[:, None, None] * m[None]
        return d, w

    def _follow(self, d: np.ndarray) -> np.ndarray:
        """The chain's motion per unit of the handle's (nf, 5, 3): x_p = -D_pp^-1 D_pc u_c."""
        return -np.linalg.solve(d[:, _NH:, _NH:], d[:, _NH:, :_NH])

    def responses(self, freq_hz) -> tuple[np.ndarray, dict]:
        """``apparent_mass`` and ``transmissibility`` at once (one solve of the chain).

        Parameters
        ----------
        freq_hz : array_like (nf,)
            Frequencies, Hz (the chain is evaluated at no less than 1 mHz in magnitude).

        Returns
        -------
        apparent_mass : numpy.ndarray of complex, shape (nf, 3, 3)
            As :meth:`apparent_mass`.
        transmissibility : dict
            As :meth:`transmissibility`.
        """
        p = self.parameters
        d, w = self._dynamic(freq_hz)
        follow = self._follow(d)
        z = d[:, :_NH, :_NH] + d[:, :_NH, _NH:] @ follow
        f = np.asarray(freq_hz, float)
        trans = {"wrist": mount(f, p.wrist_mount_hz, p.wrist_mount_zeta)[:, None]
                 * follow[:, CHAIN_DOFS.index("z_hand")]}
        if self.has_elbow:
            trans["elbow"] = (mount(f, p.elbow_mount_hz, p.elbow_mount_zeta)[:, None]
                              * follow[:, CHAIN_DOFS.index("z_upper_arm")])
        return -z / (w**2)[:, None, None], trans

    def apparent_mass(self, freq_hz) -> np.ndarray:
        """``M_H(w)`` (nf, 3, 3): the handle's force and moments on the hand per unit of its
        translational and angular accelerations (module notes). Complex, e^{+i w t}.

        Parameters
        ----------
        freq_hz : array_like (nf,)
            Frequencies, Hz.

        Returns
        -------
        numpy.ndarray of complex, shape (nf, 3, 3)
            Rows and columns in ``HANDLE_DOFS`` order (u, theta, psi): kg, kg m and kg m^2 (per
            radian where a rotation is involved).
        """
        return self.responses(freq_hz)[0]

    def impedance(self, freq_hz) -> np.ndarray:
        """Driving-point mechanical impedance in translation, F / v (N s/m, complex): ISO
        10068's quantity, with the handle's pitch and roll free of moment.

        Parameters
        ----------
        freq_hz : array_like (nf,)
            Frequencies, Hz.

        Returns
        -------
        numpy.ndarray of complex, shape (nf,)
            ``i w M_eff``, N s/m, ``M_eff`` the translation's apparent mass with the rotations
            free.
        """
        m = self.apparent_mass(freq_hz)
        w = 2 * np.pi * np.maximum(np.abs(np.asarray(freq_hz, float)), _F_MIN_HZ)
        # the rotations free of moment: the Schur complement of the translation's entry
        eff = m[:, 0, 0] - np.einsum("fa,fab,fb->f", m[:, 0, 1:],
                                     np.linalg.inv(m[:, 1:, 1:]), m[:, 1:, 0])
        return 1j * w * eff

    def transmissibility(self, freq_hz) -> dict:
        """Sensor name (``sensors``) -> (nf, 3): its acceleration per unit of the handle's
        translational and angular accelerations at the grip's centre (1, m/rad, m/rad).

        Parameters
        ----------
        freq_hz : array_like (nf,)
            Frequencies, Hz.

        Returns
        -------
        dict
            ``"wrist"`` (and ``"elbow"`` when :attr:`has_elbow`) -> complex array (nf, 3), columns
            in ``HANDLE_DOFS`` order, the mounting included.
        """
        return self.responses(freq_hz)[1]

    # ------------------------------------------------------------------ PLAYER.json
    def to_dict(self) -> dict:
        from recordings.files import jsonable

        names = PlayerParameters.names()
        return jsonable({
            "format": FORMAT,
            "name": self.name,
            "model": {
                "kind": ("lumped hand-arm chain at the grip's centre (translation, pitch "
                         "and roll)"),
                "grip_centre_from_butt_mm": GRIP_CENTRE_MM,
                "parameters": {n: {"value": float(getattr(self.parameters, n)),
                                   "ci95": (list(self.ci95[n]) if n in self.ci95 else None)}
                               for n in names},
                "has_elbow": bool(self.has_elbow),
                "covariance_log": (None if self.covariance_log is None
                                   else np.asarray(self.covariance_log).tolist()),
            },
            "fitted_on": self.fitted_on,
            "provenance": self.provenance,
        })

    @classmethod
    def from_dict(cls, data: dict, *, where: str = "PLAYER.json") -> Player:
        """A player read back from its PLAYER.json form (:meth:`to_dict`).

        Parameters
        ----------
        data : dict
            The PLAYER.json form (``wristshock-player/1``, docs/guide/files.md):
            ``model.parameters`` with every parameter (a number, or ``{"value": ...,
            "ci95": [low, high]}``), and optionally ``model.covariance_log``,
            ``model.has_elbow`` (default True), ``name``, ``fitted_on`` and ``provenance``.
        where : str, optional
            The file's name in messages.

        Returns
        -------
        Player
            The player; a missing interval leaves the parameter out of ``ci95``.

        Raises
        ------
        PlayerError
            Not an object, another format, a parameter missing or invalid, or a covariance of the
            wrong shape.
        """
        if not isinstance(data, dict):
            raise PlayerError(f"{where}: a player is a JSON object, got {type(data).__name__}")
        fmt = data.get("format")
        if fmt != FORMAT:
            raise PlayerError(f"{where}: format must be {FORMAT!r}, got {fmt!r} (a file of "
                              "another kind or version)")
        model = data.get("model")
        if not isinstance(model, dict) or not isinstance(model.get("parameters"), dict):
            raise PlayerError(f"{where}: model.parameters is missing")
        params = model["parameters"]
        names = PlayerParameters.names()
        missing = [n for n in names if n not in params]
        if missing:
            raise PlayerError(f"{where}: model.parameters lacks {missing}")
        values, ci95 = {}, {}
        for n in names:
            entry = params[n]
            value = entry.get("value") if isinstance(entry, dict) else entry
            try:
                values[n] = float(value)
            except (TypeError, ValueError):
                raise PlayerError(f"{where}: model.parameters.{n}.value must be a number, "
                                  f"got {value!r}") from None
            interval = entry.get("ci95") if isinstance(entry, dict) else None
            if interval is not None:
                ci95[n] = (float(interval[0]), float(interval[1]))
        try:
            parameters = PlayerParameters(**values)
        except PlayerError as exc:
            raise PlayerError(f"{where}: {exc}") from None
        cov = model.get("covariance_log")
        cov = None if cov is None else np.asarray(cov, float)
        if cov is not None and cov.shape != (len(names), len(names)):
            raise PlayerError(f"{where}: model.covariance_log must be {len(names)} x "
                              f"{len(names)}, got {cov.shape}")
        return cls(parameters=parameters, name=str(data.get("name", "player")), ci95=ci95,
                   covariance_log=cov, fitted_on=dict(data.get("fitted_on") or {}),
                   has_elbow=bool(model.get("has_elbow", True)),
                   provenance=dict(data.get("provenance") or {}))

    def save(self, path) -> None:
        """Write PLAYER.json (:meth:`to_dict`), atomically: a temporary file renamed when complete.

        Parameters
        ----------
        path : str or os.PathLike
            The file to write.
        """
        from recordings.files import write_json_atomic

        write_json_atomic(path, self.to_dict())

    @classmethod
    def load(cls, path) -> Player:
        """Read a PLAYER.json (``wristshock-player/1``, docs/guide/files.md).

        Parameters
        ----------
        path : str or os.PathLike
            A file written by ``wristshock player fit``, :meth:`save` or the demo.

        Returns
        -------
        Player
            The player it holds (:meth:`from_dict`).

        Raises
        ------
        PlayerError
            The file cannot be read, is not JSON or breaks the format (the message names the
            file and the rule).
        """
        import json

        try:
            with open(path, encoding="utf-8") as fh:
                data = json.load(fh)
        except OSError as exc:
            raise PlayerError(f"{path}: cannot read: {exc.strerror}") from None
        except json.JSONDecodeError as exc:
            raise PlayerError(f"{path}: not JSON: {exc}") from None
        return cls.from_dict(data, where=str(path))
