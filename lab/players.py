"""The virtual lab's players: a hand, an arm and two strapped sensors, in physical units.

A :class:`Player` is the second structure of a stroke (docs/physics.rst, section 4): a rigid hand
(translation normal to the face, pitch, roll) on springs and dampers spread over the grip, the
forearm's and the upper arm's effective masses behind the wrist's and the elbow's springs and
dampers, and the two accelerometers strapped over the wrist joint and the lateral epicondyle,
each on its own skin-and-strap mount. Every parameter is fixed in SI units (kg, kg m^2, N/m,
N s/m; a sensor mount as its mass, its mounting resonance in Hz and its damping ratio), and a
player is the same whichever racket it holds: nothing is solved per racket. What a racket's
modes do in the hand (their frequency shift, their hand-held damping, Kawazoe's multiplier)
is what the coupled system of :func:`lab.strokes.coupled_system` gives for that racket.

:data:`PLAYERS` holds the lab's players, the default first:

- ``kawazoe``: a hand whose grip damps the first bending mode of the three catalogue rackets
  about 2.5 times their free-free damping on average (the paper's figure), each racket's own
  ratio emerging from the coupling;
- ``firm``: a firmer, heavier-damped grip after the hand-arm model of Dong et al. 2013 (the
  study behind ISO 10068's revision), which meets the driving-point references and damps the
  first mode 10 to 16 times.

lab/README.md says where each stands against the published measurements (``python -m
lab.world`` prints the numbers).

Conventions: masses are effective masses for motion along the face normal (+z); the grip's
``k_grip_n_m`` and ``c_grip_n_s_m`` are the totals of the springs and dampers spread evenly
over ``grip_span_m`` (in translation, and with the handle's radius as lever in roll); a sensor
mount of mass m, resonance f and damping ratio zeta is a spring k = m (2 pi f)^2 and a damper
c = 2 zeta m (2 pi f) between the sensor and the body it rides on.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

#: the parameters that must be finite and > 0 (all the numbers but the grip's span and the
#: mounts' damping ratios, which have their own rules)
_POSITIVE = ("m_hand_kg", "J_hand_pitch_kg_m2", "J_hand_roll_kg_m2", "m_forearm_kg",
             "m_upper_arm_kg", "k_grip_n_m", "c_grip_n_s_m", "k_wrist_n_m", "c_wrist_n_s_m",
             "k_elbow_n_m", "c_elbow_n_s_m", "wrist_sensor_kg", "wrist_mount_hz",
             "elbow_sensor_kg", "elbow_mount_hz")


@dataclass(frozen=True)
class Player:
    """A player of the virtual lab: hand, arm, grip and the sensors' mounts (SI units).

    Parameters
    ----------
    name, description : str
        The registry's key and one line saying who this is.
    m_hand_kg, J_hand_pitch_kg_m2, J_hand_roll_kg_m2 : float
        The hand as a rigid body at the grip axis (70 mm from the butt): its effective mass
        along z and its moments of inertia in pitch (swing plane) and roll (about the handle).
    m_forearm_kg, m_upper_arm_kg : float
        Effective masses of the forearm (behind the wrist) and of the upper arm (behind the
        elbow; the chain ends there: the shoulder is free on the impact's time scale).
    grip_span_m : (float, float)
        Where the hand holds the handle, from the butt (m).
    k_grip_n_m, c_grip_n_s_m : float
        The grip's springs and dampers, totals over the span.
    k_wrist_n_m, c_wrist_n_s_m, k_elbow_n_m, c_elbow_n_s_m : float
        Hand to forearm, forearm to upper arm.
    wrist_sensor_kg, wrist_mount_hz, wrist_mount_zeta : float
        The wrist accelerometer (with its strap) on the hand's translation at the wrist joint:
        its mass, and the mounting resonance and damping ratio of skin and strap under it.
    elbow_sensor_kg, elbow_mount_hz, elbow_mount_zeta : float
        The same for the accelerometer over the lateral epicondyle, on the upper arm's mass.

    Raises
    ------
    ValueError
        naming the field, the rule and the value: a mass, inertia, stiffness, damping or
        frequency that is not finite and > 0, a damping ratio outside 0 < zeta < 1, a grip
        span that does not run forward from the butt.
    """

    name: str
    description: str
    m_hand_kg: float
    J_hand_pitch_kg_m2: float
    J_hand_roll_kg_m2: float
    m_forearm_kg: float
    m_upper_arm_kg: float
    grip_span_m: tuple[float, float]
    k_grip_n_m: float
    c_grip_n_s_m: float
    k_wrist_n_m: float
    c_wrist_n_s_m: float
    k_elbow_n_m: float
    c_elbow_n_s_m: float
    wrist_sensor_kg: float
    wrist_mount_hz: float
    wrist_mount_zeta: float
    elbow_sensor_kg: float
    elbow_mount_hz: float
    elbow_mount_zeta: float

    def __post_init__(self) -> None:
        where = f"player {self.name!r}"
        if not isinstance(self.name, str) or not self.name.strip():
            raise ValueError(f"player name must be a non-empty string, got {self.name!r}")
        for key in _POSITIVE:
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{where}: {key} must be a finite number > 0, got {value!r}")
        for key in ("wrist_mount_zeta", "elbow_mount_zeta"):
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and 0.0 < value < 1.0):
                raise ValueError(f"{where}: {key} must satisfy 0 < zeta < 1, got {value!r}")
        lo, hi = self.grip_span_m
        if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
            raise ValueError(f"{where}: grip_span_m must satisfy 0 <= from < to (m from the "
                             f"butt), got {self.grip_span_m!r}")

    # ------------------------------------------------------------------ derived values
    @property
    def k_wrist_mount_n_m(self) -> float:
        """Skin and strap under the wrist sensor: m (2 pi f)^2."""
        return self.wrist_sensor_kg * (2 * math.pi * self.wrist_mount_hz) ** 2

    @property
    def c_wrist_mount_n_s_m(self) -> float:
        """2 zeta m (2 pi f) of the wrist sensor's mount."""
        return 2 * self.wrist_mount_zeta * self.wrist_sensor_kg * 2 * math.pi * self.wrist_mount_hz

    @property
    def k_elbow_mount_n_m(self) -> float:
        """Skin and strap under the elbow sensor: m (2 pi f)^2."""
        return self.elbow_sensor_kg * (2 * math.pi * self.elbow_mount_hz) ** 2

    @property
    def c_elbow_mount_n_s_m(self) -> float:
        """2 zeta m (2 pi f) of the elbow sensor's mount."""
        return 2 * self.elbow_mount_zeta * self.elbow_sensor_kg * 2 * math.pi * self.elbow_mount_hz

    @property
    def total_mass_kg(self) -> float:
        """Hand, forearm, upper arm and both sensors: the chain's mass at low frequency."""
        return (self.m_hand_kg + self.m_forearm_kg + self.m_upper_arm_kg + self.wrist_sensor_kg
                + self.elbow_sensor_kg)

    def to_dict(self) -> dict:
        """Every field (the span as a list) and the mounts' springs and dampers, for a truth file.

        ``from_dict`` reads it back.

        Returns
        -------
        dict
            The fields in their units (``grip_span_m`` as a list), and ``derived``: the
            mounts' ``k_*_mount_n_m`` (N/m) and ``c_*_mount_n_s_m`` (N s/m) and
            ``total_mass_kg`` (kg).
        """
        out = asdict(self)
        out["grip_span_m"] = list(self.grip_span_m)
        out["derived"] = {key: getattr(self, key) for key in (
            "k_wrist_mount_n_m", "c_wrist_mount_n_s_m", "k_elbow_mount_n_m",
            "c_elbow_mount_n_s_m", "total_mass_kg")}
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Player":
        """The player that :meth:`to_dict` wrote (its ``derived`` values are ignored).

        Parameters
        ----------
        data : dict
            The form of :meth:`to_dict` (a truth file's ``player``): every field of
            :class:`Player`, ``grip_span_m`` as a list of two numbers (m); keys that are not
            fields are ignored.

        Returns
        -------
        Player
            The player, checked as any other.

        Raises
        ------
        ValueError
            When a field breaks the rules of :class:`Player`.
        """
        names = {f.name for f in fields(cls)}
        values = {k: v for k, v in data.items() if k in names}
        values["grip_span_m"] = tuple(values["grip_span_m"])
        return cls(**values)


#: The lab's mount of a 15 g strapped accelerometer on the skin (both players, both sensors
#: the same model; the mounts differ by the tissue under them). Wrist: a resonance of 100 Hz
#: with zeta 0.15 (k = 5.9 kN/m). Soft tissue under a strapped sensor is a spring and a damper
#: in series with the sensor's mass: a 34 g skin-mounted accelerometer rings at its own
#: resonance on the soft tissue, a 1.5 g one follows the bone (Ziegert and Lewis, J. Biomech.
#: Eng. 101, 1979), so a few tens of grams put the resonance within the band of interest;
#: skin markers of a few grams held by the skin's tangential stiffness (330 to 1900 N/m)
#: resonate at 23 to 51 Hz ("On skin movement artefact: resonant frequencies of skin markers
#: attached to the leg", abstract), and a strap's
#: preload on the dorsal wrist, over tendons and the distal radius and ulna (a few mm of
#: tissue), stiffens the normal direction: 5.9 kN/m is a tissue modulus of about 70 kPa under
#: a 4 cm^2 sensor on 5 mm of tissue, at the stiff end of preloaded soft tissue. Soft tissue's
#: loss factor of about 0.3 gives zeta 0.15. Elbow: 250 Hz, zeta 0.3, an assumption (no
#: measurement was found): bone under thin skin holds the sensor more firmly than the wrist's
#: tendons and muscle.
SENSOR_KG = 0.015
WRIST_MOUNT = {"wrist_sensor_kg": SENSOR_KG, "wrist_mount_hz": 100.0, "wrist_mount_zeta": 0.15}
ELBOW_MOUNT = {"elbow_sensor_kg": SENSOR_KG, "elbow_mount_hz": 250.0, "elbow_mount_zeta": 0.3}

#: Kawazoe's player. A light, loosely coupled hand (the lab's hand of before the players):
#: 0.40 kg on a soft grip (10 kN/m over 140 mm) that leaves the held first modes within 2 to
#: 3 % of free-free. Its grip damping was calibrated ONCE, as a property of the player: the
#: value for which the geometric mean over the three catalogue rackets (IS-10, TSL, EOS120A)
#: of the first bending mode's hand-held / free-free damping ratio is 2.5, Kawazoe's figure
#: (a root search over c_grip with the mounts above in place, lab.world.calibrate_grip_damping;
#: 5.154 N s/m, rounded to 5.15). It is a constant here and is solved for no racket: the
#: three rackets' own ratios (1.98, 2.62, 3.01) emerge from their mode shapes at the grip and
#: their free-free damping.
KAWAZOE = Player(
    name="kawazoe",
    description="a light, loosely coupled hand: on average 2.5 times the first mode's "
                "free-free damping (Kawazoe)",
    m_hand_kg=0.40, J_hand_pitch_kg_m2=6.0e-4, J_hand_roll_kg_m2=3.0e-4,
    m_forearm_kg=0.60, m_upper_arm_kg=1.00, grip_span_m=(0.0, 0.140),
    k_grip_n_m=1.0e4, c_grip_n_s_m=5.15,
    k_wrist_n_m=1.5e4, c_wrist_n_s_m=25.0, k_elbow_n_m=3.5e3, c_elbow_n_s_m=20.0,
    **WRIST_MOUNT, **ELBOW_MOUNT)

#: A firmer hand after Dong, Welcome, McDowell and Wu, J. Sound Vib. 332(4):1125-1140 (2013),
#: mean property-based 5-DOF model of the x_h direction (30 N grip, 50 N push; lab/world.py's
#: DONG_2013_XH): the palm-hand and finger masses M1 + M2 = 0.178 + 0.081 kg as the lab's rigid
#: hand, their contact springs and dampers K3 + K4 = 43205 + 109271 N/m and C3 + C4 = 57.0 +
#: 65.8 N s/m as the grip's, the forearm M0 = 0.344 kg behind the wrist's K1 = 9988 N/m and
#: C1 = 36.0 N s/m. The skin masses M3, M4 ride on the handle and are left out; the shoulder's
#: K0, C0 to ground becomes the lab's free upper arm (the kawazoe player's), so that momentum is
#: conserved; the hand's inertias scale with its mass from the kawazoe player's. The same
#: sensor mounts as the kawazoe player's.
FIRM = Player(
    name="firm",
    description="a firm grip after Dong et al. 2013 (ISO 10068's study): meets the hand's "
                "driving-point impedance, damps the first mode 10 to 16 times",
    m_hand_kg=0.178 + 0.081, J_hand_pitch_kg_m2=6.0e-4 * 0.259 / 0.40,
    J_hand_roll_kg_m2=3.0e-4 * 0.259 / 0.40,
    m_forearm_kg=0.344, m_upper_arm_kg=1.00, grip_span_m=(0.0, 0.140),
    k_grip_n_m=43205.0 + 109271.0, c_grip_n_s_m=57.0 + 65.8,
    k_wrist_n_m=9988.0, c_wrist_n_s_m=36.0, k_elbow_n_m=3.5e3, c_elbow_n_s_m=20.0,
    **WRIST_MOUNT, **ELBOW_MOUNT)

#: The lab's players by name, the default first.
PLAYERS: dict[str, Player] = {p.name: p for p in (KAWAZOE, FIRM)}
DEFAULT_PLAYER = next(iter(PLAYERS))


def get(name: str | None = None) -> Player:
    """The player ``name`` of :data:`PLAYERS` (None: the default).

    Parameters
    ----------
    name : str or None, optional
        A key of :data:`PLAYERS` (``kawazoe`` or ``firm``); None (the default) gives the
        default player, ``kawazoe``.

    Returns
    -------
    Player
        The registry's player.

    Raises
    ------
    ValueError
        Naming the known players, for any other name.
    """
    if name is None:
        return PLAYERS[DEFAULT_PLAYER]
    try:
        return PLAYERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"player must be one of {list(PLAYERS)}, got {name!r}") from None
