"""Published measurements of real hands, arms and strokes, and the lab's counterparts.

The virtual lab answers to measurements of the real thing (docs/physics.rst, section 3): this
module holds the reference figures with their sources and computes the same quantities from
the lab's model, so that tests/lab/test_world.py can hold the lab to them and lab/README.md
can tabulate them (``python -m lab.world`` prints the table's numbers).

References (what was found in stored copies of the sources; see lab/README.md for what was
looked for and not found):

- ``DONG_2013_XH``: the hand-arm's driving-point model of Dong, Welcome, McDowell and Wu,
  "Modeling of the biodynamic responses distributed at the fingers and palm of the hand in
  three orthogonal directions", J. Sound Vib. 332(4):1125-1140 (2013), mean property-based
  5-DOF model of the x_h direction (normal to the palm), Table 2, measured at 30 N grip and
  50 N push on a handle shaken at 16 to 500 Hz; the study that proposed the revision of
  ISO 10068's models. Its parameters are as quoted, with the paper's topology, in the source
  notes of a public repository (the paper itself was not in the stored copies): ground -
  K0,C0 - M0 - K1,C1 - M1 - K3,C3 - M3 (on the handle), and M1 - K2,C2 - M2 - K4,C4 - M4 (on
  the handle). Why x_h: in a forehand grip the palm lies behind the handle, parallel to the
  strings, so the face-normal shock enters the hand normal to the palm.
- ``CROSS_2010_ARM_MASS_KG``: Cross, "Impact forces and torques transmitted to the hand by
  tennis racquets", Sports Technology 3(2):102-111 (2010): measured collisions are described
  by replacing hand and arm with a mass of about 200 g attached rigidly to the end of the
  handle.
- ``ELBOW_PEAK_G``: peak accelerations over the lateral epicondyle (uniaxial accelerometer in
  balsa wood, strapped, aligned with the humerus) just after impact, 23 female players, static
  backhands, ball machine at 11.1 +- 1.4 m/s, a stiff racket: 0.48 +- 0.10 g at the centre,
  0.59 +- 0.15 g 10 cm off the centre ("Forearm anthropometry and elbow vibrations of tennis
  players with and without elbow pain", abstract, researcher.life).
- ``KAWAZOE_HAND_HELD_MULTIPLIER``, ``PUBLISHED_HAND_HELD_F1_HZ``: the paper (Kawazoe, the
  project's reference paper): hand-held damping about 2.5 times the modal test's; the
  published figures of the project's physics notes: hand-held first modes of 130 to 200 Hz,
  about the same as free-free.

Each of the lab's players (:data:`lab.players.PLAYERS`) is compared with all of them
(:func:`comparison`, one racket; :func:`b1_ratios`, the average over the catalogue's rackets);
lab/README.md says which each meets and misses.

Conventions: impedance Z = F / v and apparent mass F / a at the driving point (the handle
moved as a rigid body along the face normal), time dependence e^{+i w t}.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.optimize

from lab import players as pl
from lab import strokes as st
from lab.players import Player

#: Dong et al. 2013, x_h, mean property-based 5-DOF (Table 2): kg, N/m, N s/m
DONG_2013_XH = {
    "M0": 0.344, "M1": 0.178, "M2": 0.081, "M3": 0.015, "M4": 0.016,
    "K0": 1611.0, "K1": 9988.0, "K2": 3991.0, "K3": 43205.0, "K4": 109271.0,
    "C0": 12.8, "C1": 36.0, "C2": 56.2, "C3": 57.0, "C4": 65.8,
}
#: the one-third-octave centres of the comparison, 16 to 500 Hz (Dong's measured band)
THIRD_OCTAVES_HZ = (16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0,
                    250.0, 315.0, 400.0, 500.0)
CROSS_2010_ARM_MASS_KG = 0.200
#: mean and SD (g) over the lateral epicondyle at 11.1 m/s, static backhand
ELBOW_PEAK_G = {"centre": (0.48, 0.10), "off_centre_100_mm": (0.59, 0.15)}
ELBOW_BALL_SPEED_M_S = 11.1
KAWAZOE_HAND_HELD_MULTIPLIER = 2.5
PUBLISHED_HAND_HELD_F1_HZ = (130.0, 200.0)
G_M_S2 = 9.80665
#: the catalogue's rackets, over which a player's average hand-held damping is taken
CATALOGUE_RACKETS = ("IS-10", "TSL", "EOS120A")
#: the impact of the wrist's figures: face centre, 27 m/s (st.reference_stroke)
WRIST_SPEED_M_S = 27.0

def dong_2013_impedance(f_hz: float) -> complex:
    """Driving-point impedance F / v (N s/m) of the DONG_2013_XH model at ``f_hz``.

    Parameters
    ----------
    f_hz : float
        The handle's frequency of vibration, in Hz (> 0).

    Returns
    -------
    complex
        The impedance in N s/m: the force on the handle over its velocity, the handle
        carrying the skin masses M3 and M4.
    """
    p = DONG_2013_XH
    w = 2 * np.pi * f_hz
    s = 1j * w

    def d(k: str, c: str) -> complex:  # a spring and damper's dynamic stiffness
        return p[k] + s * p[c]

    # free coordinates x0 (M0), x1 (M1), x2 (M2); the handle (with M3, M4) moves by 1
    D = np.array([
        [-w**2 * p["M0"] + d("K0", "C0") + d("K1", "C1"), -d("K1", "C1"), 0.0],
        [-d("K1", "C1"), -w**2 * p["M1"] + d("K1", "C1") + d("K3", "C3") + d("K2", "C2"),
         -d("K2", "C2")],
        [0.0, -d("K2", "C2"), -w**2 * p["M2"] + d("K2", "C2") + d("K4", "C4")]])
    x = np.linalg.solve(D, np.array([0.0, d("K3", "C3"), d("K4", "C4")]))
    force = (-w**2 * (p["M3"] + p["M4"]) + d("K3", "C3") * (1 - x[1])
             + d("K4", "C4") * (1 - x[2]))
    return complex(force / s)


def lab_impedance(system: st.CoupledSystem, f_hz: float) -> complex:
    """The lab's driving-point impedance F / v (N s/m) at the grip (st.arm_apparent_mass).

    Parameters
    ----------
    system : lab.strokes.CoupledSystem
        The racket held by the player.
    f_hz : float
        The handle's frequency of vibration, in Hz (> 0).

    Returns
    -------
    complex
        The impedance ``i w F / a`` of hand and arm, in N s/m.
    """
    return complex(2j * np.pi * f_hz * st.arm_apparent_mass(system, f_hz))


def impedance_ratios(system: st.CoupledSystem,
                     bands_hz: tuple[float, ...] = THIRD_OCTAVES_HZ) -> np.ndarray:
    """``|Z_lab| / |Z_Dong|`` at each band centre.

    Parameters
    ----------
    system : lab.strokes.CoupledSystem
        The racket held by the player.
    bands_hz : tuple of float, optional
        The band centres in Hz (default ``THIRD_OCTAVES_HZ``, 16 to 500 Hz).

    Returns
    -------
    ndarray, shape (n_bands,)
        The ratios of the magnitudes (:func:`lab_impedance` over
        :func:`dong_2013_impedance`), one a band.
    """
    return np.array([abs(lab_impedance(system, f)) / abs(dong_2013_impedance(f))
                     for f in bands_hz])


def elbow_peaks_g(system: st.CoupledSystem, law=None) -> dict[str, float]:
    """The lab's elbow-sensor peak ``|a|`` (g) at 11.1 m/s, at two impact points.

    At the face centre and 100 mm beyond it (the published measurement's two impact points).

    Parameters
    ----------
    system : lab.strokes.CoupledSystem
        The racket held by the player.
    law : lab.contact.ContactLaw or None, optional
        The ball/string contact; None (the default): :func:`lab.contact.tuned_contact_law`.

    Returns
    -------
    dict of str to float
        ``centre`` and ``off_centre_100_mm`` (100 mm towards the tip, on the axis) -> the
        elbow sensor's peak ``|a|`` over the 0.1 s after the impact, in g (9.80665 m/s^2),
        noise-free.
    """
    law = st.tuned_contact_law() if law is None else law
    xc = system.basis.model.geom.face_centre_m
    out = {}
    for key, dx in (("centre", 0.0), ("off_centre_100_mm", 0.100)):
        res = st.simulate_stroke(system, law, xc + dx, 0.0, ELBOW_BALL_SPEED_M_S,
                                 t_start_s=-0.002, fs_hz=25600.0, n_samples=2600)
        out[key] = float(np.abs(res.elbow_m_s2).max() / G_M_S2)
    return out


def wrist_figures(system: st.CoupledSystem, law=None, fs_hz: float = 51200.0) -> dict:
    """The wrist sensor's peak ``|a|`` (g), dominant frequency (Hz) and early decay ratio.

    Of the stroke at the face centre at 27 m/s, noise-free, over 0.2 s; the dominant
    frequency is the largest line of the wrist signal's amplitude spectrum above 10 Hz.

    Parameters
    ----------
    system : lab.strokes.CoupledSystem
        The racket held by the player.
    law : lab.contact.ContactLaw or None, optional
        The ball/string contact; None (the default): :func:`lab.contact.tuned_contact_law`.
    fs_hz : float, optional
        The simulation's rate in Hz (default 51200).

    Returns
    -------
    dict of str to float
        ``peak_g`` (g, 9.80665 m/s^2), ``dominant_hz`` (Hz) and ``decay_ratio_early``
        (the wrist's over the grip's, :func:`lab.strokes.measured_early_decay_ratio` of the
        same stroke).
    """
    law = st.tuned_contact_law() if law is None else law
    res = st.reference_stroke(system, law, fs_hz=fs_hz, speed_m_s=WRIST_SPEED_M_S)
    spec = np.abs(np.fft.rfft(res.wrist_m_s2))
    f = np.fft.rfftfreq(len(res.wrist_m_s2), 1.0 / fs_hz)
    spec[f < 10.0] = 0.0
    return {"peak_g": float(np.abs(res.wrist_m_s2).max() / G_M_S2),
            "dominant_hz": float(f[int(np.argmax(spec))]),
            "decay_ratio_early": st.measured_early_decay_ratio(system, law, res, fs_hz)}


def b1_ratio(racket_id: str, player: Player) -> dict[str, float]:
    """The first bending mode of ``racket_id`` held by ``player``, free-free and hand-held.

    Its free-free and hand-held frequency and damping ratio, and the ratio of the damping
    ratios (Kawazoe's multiplier).

    Parameters
    ----------
    racket_id : str
        A catalogue id (or a racket of a file, which the lab takes as well).
    player : lab.players.Player
        The player.

    Returns
    -------
    dict of str to float
        ``f_free_hz`` and ``f_hand_held_hz`` (Hz), ``zeta_free``, ``zeta_hand_held`` and
        ``ratio`` (hand-held over free-free damping ratio).
    """
    system = st.session_system(racket_id, player)
    basis = system.basis
    k1 = basis.labels.index("B1")
    f_hh, z_hh = st.hand_held_modes(system)
    return {"f_free_hz": float(basis.f_hz[k1]), "zeta_free": float(basis.zeta[k1]),
            "f_hand_held_hz": float(f_hh[k1]), "zeta_hand_held": float(z_hh[k1]),
            "ratio": float(z_hh[k1] / basis.zeta[k1])}


def b1_ratios(player: Player, rackets: tuple[str, ...] = CATALOGUE_RACKETS) -> dict:
    """:func:`b1_ratio` for each racket, with their geometric and arithmetic means.

    Parameters
    ----------
    player : lab.players.Player
        The player.
    rackets : tuple of str, optional
        The rackets' ids (default ``CATALOGUE_RACKETS``, the catalogue's three).

    Returns
    -------
    dict
        ``rackets`` (id -> :func:`b1_ratio`), the ratios' ``geometric_mean`` and
        ``arithmetic_mean``, and ``spread`` (largest over smallest ratio, minus 1).
    """
    per = {r: b1_ratio(r, player) for r in rackets}
    ratios = np.array([v["ratio"] for v in per.values()])
    return {"rackets": per, "geometric_mean": float(np.exp(np.mean(np.log(ratios)))),
            "arithmetic_mean": float(np.mean(ratios)),
            "spread": float(ratios.max() / ratios.min() - 1.0)}


def calibrate_grip_damping(player: Player, target: float = KAWAZOE_HAND_HELD_MULTIPLIER,
                           rackets: tuple[str, ...] = CATALOGUE_RACKETS) -> float:
    """The grip damping (N s/m) that calibrates ``player`` to the multiplier ``target``.

    The grip damping for which ``player``'s first-mode ratio over ``rackets`` has the
    geometric mean ``target``.

    How the kawazoe player's ``c_grip_n_s_m`` was set, once (lab/players.py keeps the result
    as a constant): a calibration of the player against the catalogue's average, not a
    per-racket solve; no session calls it.

    Parameters
    ----------
    player : lab.players.Player
        The player whose ``c_grip_n_s_m`` is sought (its other parameters are kept).
    target : float, optional
        The geometric mean of the first mode's hand-held over free-free damping ratio
        (default ``KAWAZOE_HAND_HELD_MULTIPLIER``, 2.5).
    rackets : tuple of str, optional
        The rackets' ids (default ``CATALOGUE_RACKETS``).

    Returns
    -------
    float
        The grip damping in N s/m, searched between 0.1 and 2000 N s/m.

    Raises
    ------
    ValueError
        When no damping in that range meets ``target`` (``scipy.optimize.brentq``).
    """
    def err(log_c: float) -> float:
        trial = replace(player, c_grip_n_s_m=float(np.exp(log_c)))
        return np.log(b1_ratios(trial, rackets)["geometric_mean"] / target)

    return float(np.exp(scipy.optimize.brentq(err, np.log(0.1), np.log(2000.0), xtol=1e-6)))


def comparison(racket_id: str, player: Player | str | None = None) -> dict:
    """The lab's side of the README's tables for one racket held by ``player``.

    ``player`` is a Player, a name of lab.players.PLAYERS, or None: the default.

    Parameters
    ----------
    racket_id : str
        A catalogue id.
    player : lab.players.Player or str or None, optional
        The player (default None: the default player).

    Returns
    -------
    dict
        ``player`` (its name); ``impedance_n_s_m`` and ``impedance_ratio`` (band centre in
        Hz -> ``|Z|`` in N s/m, and its ratio to Dong's) and ``bands_within_2x`` (the
        fraction of the bands with a ratio between 0.5 and 2); ``contact_hz`` (1/(2 T_c) of
        the reference stroke, Hz) and ``apparent_mass_at_contact_kg`` there (kg);
        ``f1_free_hz``, ``f1_hand_held_hz`` (Hz), ``zeta1_free``, ``zeta1_hand_held`` and
        ``hand_held_multiplier`` (:func:`b1_ratio`); ``elbow_peak_g``
        (:func:`elbow_peaks_g`) and ``wrist`` (:func:`wrist_figures`).
    """
    player = player if isinstance(player, Player) else pl.get(player)
    system = st.session_system(racket_id, player)
    law = st.tuned_contact_law()
    ref = st.reference_stroke(system, law, duration_s=0.01)
    f_contact = 1.0 / (2.0 * ref.contact_time_s)
    ratios = impedance_ratios(system)
    b1 = b1_ratio(racket_id, player)
    return {
        "player": player.name,
        "impedance_n_s_m": {f: abs(lab_impedance(system, f)) for f in THIRD_OCTAVES_HZ},
        "impedance_ratio": dict(zip(THIRD_OCTAVES_HZ, ratios)),
        "bands_within_2x": float(np.mean((ratios > 0.5) & (ratios < 2.0))),
        "contact_hz": f_contact,
        "apparent_mass_at_contact_kg": st.arm_apparent_mass_kg(system, f_contact),
        "f1_free_hz": b1["f_free_hz"], "f1_hand_held_hz": b1["f_hand_held_hz"],
        "zeta1_free": b1["zeta_free"], "zeta1_hand_held": b1["zeta_hand_held"],
        "hand_held_multiplier": b1["ratio"],
        "elbow_peak_g": elbow_peaks_g(system, law),
        "wrist": wrist_figures(system, law),
    }


def main() -> None:  # pragma: no cover - prints the README's numbers
    print("f_hz  Dong_2013_|Z|_N_s_m")
    for f in THIRD_OCTAVES_HZ:
        print(f"{f:6.1f} {abs(dong_2013_impedance(f)):7.1f}")
    for name, player in pl.PLAYERS.items():
        b1 = b1_ratios(player)
        print(f"\nplayer {name}: {player.description}")
        print(f"  B1 hand-held / free-free damping: geometric mean {b1['geometric_mean']:.3f}, "
              f"arithmetic {b1['arithmetic_mean']:.3f}, max / min - 1 = {b1['spread']:.2f}")
        for racket in CATALOGUE_RACKETS:
            c = comparison(racket, player)
            z = " ".join(f"{v:.0f}" for v in c["impedance_n_s_m"].values())
            w = c["wrist"]
            print(f"  {racket}: |Z| {z}; within 2x {c['bands_within_2x']:.2f}; "
                  f"|M| at {c['contact_hz']:.0f} Hz {c['apparent_mass_at_contact_kg']:.3f} kg; "
                  f"B1 {c['f1_free_hz']:.1f} -> {c['f1_hand_held_hz']:.1f} Hz, zeta "
                  f"{c['zeta1_free']:.4f} -> {c['zeta1_hand_held']:.4f} "
                  f"(x{c['hand_held_multiplier']:.2f}); elbow g "
                  f"{c['elbow_peak_g']['centre']:.2f} / "
                  f"{c['elbow_peak_g']['off_centre_100_mm']:.2f}; wrist at 27 m/s "
                  f"{w['peak_g']:.1f} g, dominant {w['dominant_hz']:.0f} Hz, early decay "
                  f"ratio {w['decay_ratio_early']:.2f}")


if __name__ == "__main__":  # pragma: no cover
    main()
