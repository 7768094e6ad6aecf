"""Strokes in the virtual lab: ball, racket (rigid body plus its modes), hand and arm.

The model (all motion along z, normal to the face; no gravity and no muscle force, which are
an order of magnitude below the impact forces, as in Kawazoe's analysis):

- the racket: the free-free modal model of fe_model (three rigid-body modes: translation,
  pitch, roll, plus every flexible mode up to ``F_MAX_HZ``), mass-normalised, with its
  free-free modal damping;
- the player (:class:`lab.players.Player`, the same whichever racket it holds): the hand, a
  rigid body (translation ``z_h`` at the grip centre x = 70 mm, pitch ``theta_h``, roll
  ``psi_h``) joined to the handle by ``N_GRIP`` springs and dampers spread over the player's
  grip span (0 to 140 mm), each in translation and in roll (fingers wrapped round the handle);
- the forearm (``z_f``, its effective mass at the wrist) joined to the hand by the wrist
  spring and damper, and the upper arm (``z_u``, effective mass at the elbow) joined to the
  forearm by the elbow's; the chain ends there (the shoulder is free on the impact's time
  scale), so that no external force acts and the linear momentum of ball + racket + arm is
  conserved;
- the wrist accelerometer (``z_s``, sensor plus skin) is strapped over the wrist joint, on the
  distal end of the forearm. At the joint the radius and ulna move with the hand's carpal
  bones in translation (a joint transmits translation; the wrist spring above is the compliance
  of the forearm's muscle mass behind it), and the forearm meets the handle at an angle, so the
  joint lies beside the hand's centre along the racket axis: the sensor rides on the hand's
  translation ``z_h`` through a soft-tissue spring and damper (skin and strap: the player's
  mounting resonance, fixed in Hz);
- the elbow accelerometer (``z_e``) is strapped over the lateral epicondyle, a bony landmark
  of the humerus: the elbow joint transmits translation between the proximal forearm and the
  distal humerus, and the elbow spring above stands for the joint with the muscles between the
  forearm's and the upper arm's effective masses, so the epicondyle moves with the upper arm's
  ``z_u``; the sensor rides on it through its own skin and strap. (On the forearm's ``z_f`` it
  would read 0.6 to 4 g at 11 m/s, on the upper arm 0.14 to 0.8 g; a measured 0.48 to 0.59 g
  over the epicondyle, lab/README.md, is the nearer to the upper arm's);
- the ball: a point mass on the hysteretic contact of contact.py, acting on the frame at the
  impact point (the contact law lumps ball and string-bed deformation, as Kawazoe's K_GB; the
  string-bed mode is therefore not driven directly by the ball, only through the frame).

Integration: during contact the equations are nonlinear; scipy.integrate.solve_ivp (RK45,
rtol 1e-9) integrates them branch by branch of the contact law (loading, unloading), with
terminal events at the largest compression, at reloading and at separation, and it also
integrates the energy dissipated by each damper group and the work of the contact force, for
the energy balance. After separation the system is linear and free: it is advanced exactly
with the matrix exponential of its state matrix, one step per output sample.

Nothing is solved per racket: a racket's hand-held modes (their frequencies and damping,
Kawazoe's multiplier) are the eigenvalues of the coupled system of the racket's free-free
basis and the player (:func:`hand_held_modes`), and a session's truth records them.

Sign conventions: +z is the face normal towards the ball's side; the ball arrives moving -z;
the contact force pushes the racket towards -z. The simulation runs in the frame where the
racket and arm are at rest before impact (the swing's velocity changes no acceleration).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.integrate
import scipy.linalg
import scipy.signal

from lab import daq
from lab import fe_model as fm
from lab import players as pl
from lab.catalogue import CatalogueRacket
from lab.contact import ContactLaw, tuned_contact_law
from lab.players import Player
from lab.record import (Channel, SynthSession, check_noise_scale, i_gr_note, modes_truth,
                        noise_truth, racket_truth, rigid_truth)

F_MAX_HZ = 6000.0
GRIP_CENTRE_M = 0.070  # the hand's centre and pitch axis: Table 1's grip axis
N_GRIP = 8  # springs and dampers over the player's grip span
GRIP_RADIUS_M = 0.014  # lever of the fingers' forces about the handle's axis
G_SENSOR_M = (0.070, 0.008)  # the grip accelerometer, as in the hammer test
ARM_DOFS = ("z_hand", "theta_hand", "psi_hand", "z_forearm", "z_upper_arm", "z_wrist_sensor",
            "z_elbow_sensor")


@dataclass(frozen=True)
class CoupledSystem:
    """Linear racket + hand + arm system: M q'' + C q' + K q = f (q: racket modal, then arm).

    ``C_parts`` splits C into racket (modal), grip, arm joints and tissue, for the energy
    balance. ``b_*`` are output rows (displacement of a point = b @ q).
    """

    basis: fm.ModalBasis
    player: Player
    m_diag: np.ndarray
    K: np.ndarray
    C: np.ndarray
    C_parts: dict
    n_racket: int
    b_grip: np.ndarray
    b_wrist: np.ndarray
    b_elbow: np.ndarray
    p_vec: np.ndarray  # linear momentum = p_vec @ q'

    @property
    def n(self) -> int:
        return len(self.m_diag)

    def state_matrix(self) -> np.ndarray:
        """The state matrix A of the free system: x' = A x with x = [q, q'].

        Returns
        -------
        ndarray, shape (2 n, 2 n)
            ``[[0, I], [-M^-1 K, -M^-1 C]]``, M the diagonal ``m_diag`` (no contact force).
        """
        n = self.n
        minv = 1.0 / self.m_diag
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -minv[:, None] * self.K
        A[n:, n:] = -minv[:, None] * self.C
        return A

    def contact_row(self, x_m: float, y_m: float) -> np.ndarray:
        """Frame displacement at the impact point as b @ q (string-bed term excluded).

        Parameters
        ----------
        x_m, y_m : float
            The impact point, in metres: from the butt along the axis and across it.

        Returns
        -------
        ndarray, shape (n,)
            The row b: the frame's mode shapes at the point (1/sqrt(kg)) for the racket's
            modal coordinates, 0 for the arm's.
        """
        b = np.zeros(self.n)
        b[:self.n_racket] = self.basis.shapes_at(x_m, y_m, frame_only=True)
        return b


def coupled_system(basis: fm.ModalBasis, player: Player) -> CoupledSystem:
    """Assemble the racket-hand-arm system from the racket's free-free modal basis and the player.

    The player's parameters are the same whichever racket it holds.

    Parameters
    ----------
    basis : lab.fe_model.ModalBasis
        The racket's free-free modal model (:func:`free_free_basis`); every mode of it is
        a coordinate of the system.
    player : lab.players.Player
        The hand, arm, grip and sensor mounts.

    Returns
    -------
    CoupledSystem
        The system in q: the racket's modal coordinates (in sqrt(kg) m), then ``ARM_DOFS``
        (m, and rad for the hand's pitch and roll); ``m_diag`` holds 1 for each modal
        coordinate, then the masses in kg and the hand's inertias in kg m^2; K and C are in
        SI units.
    """
    nr = len(basis.f_hz)
    n = nr + len(ARM_DOFS)
    ih, ith, ips, if_, iu, is_, ie = range(nr, n)
    w = 2 * np.pi * basis.f_hz
    m = np.concatenate([np.ones(nr), [player.m_hand_kg, player.J_hand_pitch_kg_m2,
                                      player.J_hand_roll_kg_m2, player.m_forearm_kg,
                                      player.m_upper_arm_kg, player.wrist_sensor_kg,
                                      player.elbow_sensor_kg]])
    K = np.zeros((n, n))
    parts = {key: np.zeros((n, n)) for key in ("racket", "grip", "arm", "tissue")}
    K[:nr, :nr] = np.diag(w**2)
    parts["racket"][:nr, :nr] = np.diag(2 * basis.zeta * w)

    def spring(a: np.ndarray, k: float, c: float, part: str) -> None:
        K[:] += k * np.outer(a, a)
        parts[part][:] += c * np.outer(a, a)

    lo, hi = player.grip_span_m
    xs = lo + (np.arange(N_GRIP) + 0.5) * (hi - lo) / N_GRIP
    r2 = GRIP_RADIUS_M**2
    for x in xs:
        a = np.zeros(n)
        a[:nr] = basis.shapes_at(x, 0.0, frame_only=True)
        a[ih] -= 1.0
        a[ith] -= x - GRIP_CENTRE_M
        spring(a, player.k_grip_n_m / N_GRIP, player.c_grip_n_s_m / N_GRIP, "grip")
        r = np.zeros(n)  # roll of the handle at x (d u / d y) against the hand's roll
        r[:nr] = (basis.shapes_at(x, 1.0, frame_only=True)
                  - basis.shapes_at(x, 0.0, frame_only=True))
        r[ips] -= 1.0
        spring(r, player.k_grip_n_m * r2 / N_GRIP, player.c_grip_n_s_m * r2 / N_GRIP, "grip")
    for i, j, k, c, part in ((ih, if_, player.k_wrist_n_m, player.c_wrist_n_s_m, "arm"),
                             (if_, iu, player.k_elbow_n_m, player.c_elbow_n_s_m, "arm"),
                             (ih, is_, player.k_wrist_mount_n_m, player.c_wrist_mount_n_s_m,
                              "tissue"),
                             (iu, ie, player.k_elbow_mount_n_m, player.c_elbow_mount_n_s_m,
                              "tissue")):
        a = np.zeros(n)
        a[i], a[j] = 1.0, -1.0
        spring(a, k, c, part)
    C = sum(parts.values())
    b_grip = np.zeros(n)
    b_grip[:nr] = basis.shapes_at(*G_SENSOR_M)
    b_wrist = np.zeros(n)
    b_wrist[is_] = 1.0
    b_elbow = np.zeros(n)
    b_elbow[ie] = 1.0
    # racket momentum: Phi^T M r_translation in modal coordinates
    tr = basis.model.rigid_vectors()[0]
    p_vec = np.concatenate([basis.phi.T @ (basis.model.M @ tr), m[nr:] * [1, 0, 0, 1, 1, 1, 1]])
    return CoupledSystem(basis, player, m, K, C, parts, nr, b_grip, b_wrist, b_elbow, p_vec)


def hand_held_modes(system: CoupledSystem) -> tuple[np.ndarray, np.ndarray]:
    """Frequency and damping ratio of each racket mode in the coupled system.

    From the complex eigenvalues of the state matrix: for racket mode k, the eigenvector whose
    kinetic energy is most in racket mode k (``|v_k|^2`` over ``v^H M v``) is that mode held in the
    hand; ``zeta = -Re(lambda)/|lambda|``. Rigid-body columns get NaN.

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.

    Returns
    -------
    f_hz : ndarray, shape (n_racket,)
        The held mode's undamped natural frequency ``|lambda| / (2 pi)``, in Hz, for each
        column of the racket's basis.
    zeta : ndarray, shape (n_racket,)
        Its damping ratio.
    """
    lam, vec = scipy.linalg.eig(system.state_matrix())
    n = system.n
    keep = lam.imag > 1.0
    lam, v = lam[keep], vec[:n, keep]
    energy = np.abs(v) ** 2 * system.m_diag[:, None]
    frac = energy / energy.sum(axis=0)
    f = np.full(system.n_racket, np.nan)
    z = np.full(system.n_racket, np.nan)
    nrig = system.basis.n_rigid
    for k in range(nrig, system.n_racket):
        j = int(np.argmax(frac[k]))
        f[k] = abs(lam[j]) / (2 * np.pi)
        z[k] = -lam[j].real / abs(lam[j])
    return f, z


def hand_held_modes_truth(system: CoupledSystem, f_max_hz: float) -> dict[str, dict]:
    """The held racket's modes for a truth file: mode label -> ``{"f_hz", "zeta"}``.

    Every flexible mode whose free-free frequency is at most ``f_max_hz``, from
    :func:`hand_held_modes` (the coupled system's complex eigenvalues), in the basis's order.

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    f_max_hz : float
        The highest free-free frequency of a mode kept, in Hz.

    Returns
    -------
    dict of str to dict
        Mode label (``B1``, ``T1`` ...) -> ``{"f_hz": hand-held frequency in Hz, "zeta":
        hand-held damping ratio}``.
    """
    f_hh, z_hh = hand_held_modes(system)
    basis = system.basis
    return {basis.labels[k]: {"f_hz": float(f_hh[k]), "zeta": float(z_hh[k])}
            for k in range(basis.n_rigid, len(basis.f_hz)) if basis.f_hz[k] <= f_max_hz}


@lru_cache(maxsize=8)
def free_free_basis(racket: str | CatalogueRacket) -> fm.ModalBasis:
    """The racket's free-free modal basis up to ``F_MAX_HZ`` (6 kHz).

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file.

    Returns
    -------
    lab.fe_model.ModalBasis
        The free-free modal model (:func:`lab.fe_model.modal_basis`); the same object for
        the same racket while it stays in the cache (8 rackets).
    """
    return fm.modal_basis(racket, suspension=False, f_max_hz=F_MAX_HZ)


def session_system(racket: str | CatalogueRacket, player: Player | str | None = None
                   ) -> CoupledSystem:
    """The coupled system a strokes session of ``racket`` swung by ``player`` uses.

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file.
    player : lab.players.Player or str or None, optional
        A :class:`~lab.players.Player`, a name of :data:`lab.players.PLAYERS` or None: the
        default.

    Returns
    -------
    CoupledSystem
        :func:`coupled_system` of the racket's :func:`free_free_basis` and the player.

    Raises
    ------
    ValueError
        For an unknown player name or racket id.
    """
    if not isinstance(player, Player):
        player = pl.get(player)
    return coupled_system(free_free_basis(racket), player)


# --------------------------------------------------------------------------- one stroke
@dataclass(frozen=True)
class StrokeResult:
    """One simulated impact. Times from the first contact."""

    t_s: np.ndarray  # output grid (oversampled), from t_start
    grip_m_s2: np.ndarray
    wrist_m_s2: np.ndarray
    elbow_m_s2: np.ndarray
    force_n: np.ndarray
    contact_time_s: float
    peak_force_n: float
    cor: float
    ball_rebound_m_s: float
    energy: dict  # at separation: terms of the balance (J)
    momentum: dict  # total linear momentum before and at separation (kg m/s)


def _acc_rows(system: CoupledSystem, A: np.ndarray) -> np.ndarray:
    """Rows (3, 2n) giving grip, wrist and elbow accelerations from the state (no contact
    force)."""
    n = system.n
    acc = A[n:]  # q'' = acc @ x (free)
    return np.stack([system.b_grip @ acc, system.b_wrist @ acc, system.b_elbow @ acc])


def simulate_stroke(system: CoupledSystem, law: ContactLaw, x_m: float, y_m: float,
                    speed_m_s: float, *, t_start_s: float, fs_hz: float,
                    n_samples: int, t0_offset_s: float = 0.0) -> StrokeResult:
    """Ball at ``speed_m_s`` (relative) on (x, y); outputs on the grid t = t_start + i / fs.

    ``t0_offset_s`` shifts the grid relative to the first contact (impact at t = 0 falls
    between samples in general). The grid must start before contact (t_start < 0).

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player, at rest before the impact.
    law : lab.contact.ContactLaw
        The ball/string contact (:func:`lab.contact.tuned_contact_law`).
    x_m, y_m : float
        The impact point, in metres: from the butt along the axis and across it; the ball
        acts on the frame's motion there.
    speed_m_s : float
        The ball's speed towards the face relative to the racket, in m/s (> 0; the ball
        moves along -z).
    t_start_s : float
        Time of the grid's first sample from the first contact, in seconds (< 0).
    fs_hz : float
        The grid's rate in Hz (the oversampled rate when the outputs go to the DAQ).
    n_samples : int
        Length of the grid.
    t0_offset_s : float, optional
        Added to every time of the grid, in seconds (default 0).

    Returns
    -------
    StrokeResult
        ``t_s``: the grid's times from the first contact (s); the grip's, the wrist's and
        the elbow's accelerations (m/s^2, +z) and the contact force (N, >= 0) on the grid;
        the contact time (s), the peak force (N), the COR (the ball's rebound relative to
        the racket's rigid-body motion at the point, over ``speed_m_s``), the ball's
        velocity after separation (m/s, +z), and the energy (J) and linear momentum
        (kg m/s) balances at separation.
    """
    n = system.n
    minv = 1.0 / system.m_diag
    K, C = system.K, system.C
    bc = system.contact_row(x_m, y_m)
    Kc = law.modulus(speed_m_s)
    mb = law.ball_mass_kg
    # one matrix product per call: generalised forces from [q, q'] and the four damper
    # groups' forces (their powers q'^T C_k q' are integrated for the energy balance)
    KC = -minv[:, None] * np.hstack([K, C])
    Cp = np.vstack([system.C_parts[k] for k in ("racket", "grip", "arm", "tissue")])
    mb_bc = minv * bc
    # state: q (n), q' (n), z_b, v_b, 4 dissipated energies, contact work
    y0 = np.zeros(2 * n + 7)
    y0[2 * n + 1] = -speed_m_s

    def rhs_factory(dmax: float, loading: bool):
        def rhs(t, y):
            q, v = y[:n], y[n:2 * n]
            zb, vb = y[2 * n], y[2 * n + 1]
            d = bc @ q - zb
            if d <= 0:
                F = 0.0
            elif loading:
                F = Kc * d**law.p
            else:
                F = Kc * dmax**law.p * (d / dmax) ** law.q
            out = np.empty_like(y)
            out[:n] = v
            out[n:2 * n] = KC @ y[:2 * n] - F * mb_bc
            out[2 * n] = vb
            out[2 * n + 1] = F / mb
            out[2 * n + 2:2 * n + 6] = (Cp @ v).reshape(4, n) @ v
            out[2 * n + 6] = F * (bc @ v - vb)
            return out
        return rhs

    def ddelta(t, y):
        return bc @ y[n:2 * n] - y[2 * n + 1]

    def delta(t, y):
        return bc @ y[:n] - y[2 * n]

    # branches of the law: loading until d' = 0; unloading until separation or reloading
    segments = []
    t, y = 0.0, y0
    dmax, fmax = 0.0, 0.0
    loading = True
    for _ in range(50):
        if loading:
            ev = lambda t, y: ddelta(t, y)  # noqa: E731
            ev.terminal, ev.direction = True, -1
            events = [ev]
        else:
            sep = lambda t, y: delta(t, y) + 1e-12 * (t == 0)  # noqa: E731
            sep.terminal, sep.direction = True, -1
            rel = lambda t, y, dm=dmax: delta(t, y) - dm  # noqa: E731
            rel.terminal, rel.direction = True, +1
            events = [sep, rel]
        sol = scipy.integrate.solve_ivp(rhs_factory(dmax, loading), (t, t + 0.02), y,
                                        method="RK45", rtol=1e-9, atol=1e-12,
                                        max_step=2e-5, events=events, dense_output=True)
        segments.append((t, sol.t[-1], sol.sol, dmax, loading))
        t, y = sol.t[-1], sol.y[:, -1]
        if loading:
            dmax = max(dmax, delta(t, y))
            fmax = max(fmax, Kc * dmax**law.p)
            loading = False
        else:
            if sol.status == 1 and len(sol.t_events[0]):
                break  # separated
            loading = True
    t_sep = t
    y_sep = y
    # outputs on the grid
    dt = 1.0 / fs_hz
    tg = t_start_s + t0_offset_s + np.arange(n_samples) * dt
    grip = np.zeros(n_samples)
    wrist = np.zeros(n_samples)
    elbow = np.zeros(n_samples)
    force = np.zeros(n_samples)
    for (ta, tb, dense, dm, ld) in segments:
        sel = (tg >= ta) & (tg < tb)
        if not sel.any():
            continue
        rhs = rhs_factory(dm, ld)
        for i in np.nonzero(sel)[0]:
            yy = dense(tg[i])
            dy = rhs(tg[i], yy)
            acc = dy[n:2 * n]
            grip[i] = system.b_grip @ acc
            wrist[i] = system.b_wrist @ acc
            elbow[i] = system.b_elbow @ acc
            force[i] = dy[2 * n + 1] * mb
    A = system.state_matrix()
    rows = _acc_rows(system, A)
    after = np.nonzero(tg >= t_sep)[0]
    if len(after):
        # exact propagation x(t + m dt) = expm(A m dt) x(t), in blocks of B samples: the
        # outputs of a block are (rows expm(A m dt)) x for m < B, then x jumps B steps
        x = scipy.linalg.expm(A * (tg[after[0]] - t_sep)) @ y_sep[:2 * n]
        step = scipy.linalg.expm(A * dt)
        B = 256
        Y = np.empty((B, len(rows), 2 * n))
        P = np.eye(2 * n)
        for m in range(B):
            Y[m] = rows @ P
            P = step @ P
        n_after = len(after)
        out = np.empty((-(-n_after // B) * B, len(rows)))
        for b0 in range(0, n_after, B):
            out[b0:b0 + B] = Y @ x
            x = P @ x
        grip[after], wrist[after], elbow[after] = out[:n_after].T
    # energy and momentum at separation
    q, v = y_sep[:n], y_sep[n:2 * n]
    vb = y_sep[2 * n + 1]
    nr = system.n_racket
    nrig = system.basis.n_rigid
    ke = 0.5 * system.m_diag * v**2
    pe_r = 0.5 * (2 * np.pi * system.basis.f_hz) ** 2 * q[:nr] ** 2
    pe_total = 0.5 * q @ K @ q
    energy = {
        "initial_ball_j": 0.5 * mb * speed_m_s**2,
        "ball_j": 0.5 * mb * vb**2,
        "racket_rigid_j": float(ke[:nrig].sum()),
        "racket_vibration_j": float(ke[nrig:nr].sum() + pe_r.sum()),
        "arm_j": float(ke[nr:].sum() + pe_total - pe_r.sum()),
        "dissipated_racket_j": float(y_sep[2 * n + 2]),
        "dissipated_hand_j": float(y_sep[2 * n + 3]),
        "dissipated_arm_joints_j": float(y_sep[2 * n + 4]),
        "dissipated_tissue_j": float(y_sep[2 * n + 5]),
        # int F d(delta)/dt: all of it is lost, since nothing stays stored at separation
        "dissipated_contact_j": float(y_sep[2 * n + 6]),
    }
    p0 = -mb * speed_m_s
    p1 = mb * vb + system.p_vec @ v
    # COR: ball's rebound relative to the rigid-body motion of the racket at the point
    v_point_rigid = bc[:nrig] @ v[:nrig]
    cor = (vb - v_point_rigid) / speed_m_s
    return StrokeResult(tg, grip, wrist, elbow, force, float(t_sep), float(fmax), float(cor),
                        float(vb), energy, {"before": p0, "at_separation": float(p1)})


# --------------------------------------------------------------------------- decay measure
def decay_rate(signal: np.ndarray, fs_hz: float, f_hz: float) -> float:
    """Decay rate sigma (1/s) of a signal's content around ``f_hz`` (band 0.6 to 1.5 f).

    Schroeder's backward integration, as for reverberation times: with e(t) the Hilbert
    envelope of the band-passed signal, E(t) = int_t^end e^2 dt decays as exp(-2 sigma t) for
    an exponential decay; sigma is minus half the slope of a straight-line fit of ln E(t)
    from where E has fallen to 80 % of its value at the envelope's peak to where it reaches
    5 %. Unlike a fit of ln e between thresholds it does not jump when a weak slow tail
    crosses a threshold. For a single mode sigma = zeta w.

    Parameters
    ----------
    signal : ndarray, shape (n,)
        The signal, in any unit, from before the shock to its end.
    fs_hz : float
        Its sample rate, in Hz.
    f_hz : float
        The frequency of the mode whose decay is measured, in Hz (the band is a 4th-order
        Butterworth band-pass from 0.6 to 1.5 times it, run forwards and backwards).

    Returns
    -------
    float
        The decay rate sigma, in 1/s.
    """
    sos = scipy.signal.butter(4, [0.6 * f_hz, 1.5 * f_hz], btype="bandpass", fs=fs_hz,
                              output="sos")
    x = scipy.signal.sosfiltfilt(sos, signal)
    env2 = np.abs(scipy.signal.hilbert(x)) ** 2
    i0 = int(np.argmax(env2))
    E = np.cumsum(env2[i0:][::-1])[::-1]
    E = E / E[0]
    sel = (E <= 0.8) & (E >= 0.05)
    t = np.arange(len(E))[sel] / fs_hz
    return float(-0.5 * np.polyfit(t, np.log(E[sel]), 1)[0])


def early_decay_rate(signal: np.ndarray, t_s: np.ndarray, fs_hz: float, f_hz: float, *,
                     t_contact_end_s: float,
                     window_s: tuple[float, float] = (0.001, 0.015)) -> float:
    """Decay rate sigma (1/s) of the visible shock: the slope of the log envelope early on.

    The signal (sampled at times ``t_s`` from the first contact) is band-passed around
    ``f_hz`` as in :func:`decay_rate`; sigma is minus the slope of a straight-line fit of
    ln e(t) over ``window_s`` after the end of the contact (1 to 15 ms by default), the part
    of the waveform that a plot of the shock shows and that Kawazoe's damped sinusoids are
    fitted to. Where a fast-decaying component (the tissue's own ringing) dominates the start
    of a signal, this rate is larger than the late rate of :func:`decay_rate`.

    Parameters
    ----------
    signal : ndarray, shape (n,)
        The signal, in any unit.
    t_s : ndarray, shape (n,)
        Its sample times from the first contact, in seconds.
    fs_hz : float
        Its sample rate, in Hz.
    f_hz : float
        The frequency of the mode whose decay is measured, in Hz.
    t_contact_end_s : float
        The end of the contact, in seconds from the first contact (the contact time).
    window_s : (float, float), optional
        The fit's window, in seconds after the end of the contact (default 1 to 15 ms).

    Returns
    -------
    float
        The decay rate sigma, in 1/s.
    """
    sos = scipy.signal.butter(4, [0.6 * f_hz, 1.5 * f_hz], btype="bandpass", fs=fs_hz,
                              output="sos")
    env = np.abs(scipy.signal.hilbert(scipy.signal.sosfiltfilt(sos, signal)))
    t = np.asarray(t_s) - t_contact_end_s
    sel = (t >= window_s[0]) & (t <= window_s[1]) & (env > 0)
    return float(-np.polyfit(t[sel], np.log(env[sel]), 1)[0])


def reference_stroke(system: CoupledSystem, law: ContactLaw, *, fs_hz: float = 51200.0,
                     speed_m_s: float = 27.0, duration_s: float = 0.2) -> StrokeResult:
    """Face centre, 27 m/s, noise-free: the stroke on which the wrist's decay is measured.

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    law : lab.contact.ContactLaw
        The ball/string contact.
    fs_hz : float, optional
        The grid's rate in Hz (default 51200).
    speed_m_s : float, optional
        The ball's relative speed in m/s (default 27).
    duration_s : float, optional
        The grid's length in seconds (default 0.2), from 5 ms before the first contact.

    Returns
    -------
    StrokeResult
        The stroke (:func:`simulate_stroke`) at the face centre on the axis.
    """
    return simulate_stroke(system, law, system.basis.model.geom.face_centre_m, 0.0, speed_m_s,
                           t_start_s=-0.005, fs_hz=fs_hz, n_samples=int(duration_s * fs_hz))


def measured_decay_ratio(system: CoupledSystem, law: ContactLaw,
                         stroke: StrokeResult | None = None, fs_hz: float = 51200.0) -> float:
    """Decay rate of the wrist signal over that of the grip signal.

    :func:`decay_rate` of each in the band of the hand-held first mode.

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    law : lab.contact.ContactLaw
        The ball/string contact.
    stroke : StrokeResult or None, optional
        The stroke, sampled at ``fs_hz``; None (the default): :func:`reference_stroke` at
        ``fs_hz``.
    fs_hz : float, optional
        The stroke's sample rate in Hz (default 51200).

    Returns
    -------
    float
        The wrist's decay rate over the grip's.
    """
    res = stroke if stroke is not None else reference_stroke(system, law, fs_hz=fs_hz)
    k1 = system.basis.labels.index("B1")
    f1 = hand_held_modes(system)[0][k1]
    return (decay_rate(res.wrist_m_s2, fs_hz, f1) / decay_rate(res.grip_m_s2, fs_hz, f1))


def measured_early_decay_ratio(system: CoupledSystem, law: ContactLaw, stroke: StrokeResult,
                               fs_hz: float = 51200.0) -> float:
    """:func:`early_decay_rate` of the wrist over the grip's, on the reference stroke.

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    law : lab.contact.ContactLaw
        The ball/string contact (not used: the stroke is given).
    stroke : StrokeResult
        The stroke (:func:`reference_stroke`), sampled at ``fs_hz``.
    fs_hz : float, optional
        The stroke's sample rate in Hz (default 51200).

    Returns
    -------
    float
        The wrist's early decay rate over the grip's, in the band of the hand-held first
        mode.
    """
    k1 = system.basis.labels.index("B1")
    f1 = hand_held_modes(system)[0][k1]
    rates = [early_decay_rate(x, stroke.t_s, fs_hz, f1, t_contact_end_s=stroke.contact_time_s)
             for x in (stroke.wrist_m_s2, stroke.grip_m_s2)]
    return rates[0] / rates[1]


def arm_apparent_mass(system: CoupledSystem, f_hz: float) -> complex:
    """Driving-point apparent mass F / a (kg, complex) of hand and arm at the grip, along z.

    The handle is moved as a rigid body along z at ``f_hz`` (time dependence e^{+i w t}): the
    racket's rigid translation in modal coordinates is e = Phi^T M r (Phi e = r exactly, the
    rigid modes being in the basis); the arm answers x_a = -D_aa^-1 D_ar e with
    D = K - w^2 M + i w C; the force the grip puts on the racket is
    f = -(D_grip,rr e + D_ra x_a) (generalised), whose total along z is e^T f, and the force
    the handle puts on the hand is its opposite. F / a = e^T f / w^2 then, with a = -w^2.
    At low frequency it tends to the mass of the whole arm chain (real, positive); the
    driving-point mechanical impedance is F / v = i w F / a (ISO 10068's quantity).

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    f_hz : float
        The frequency of the handle's motion, in Hz (> 0).

    Returns
    -------
    complex
        The apparent mass F / a, in kg.
    """
    nr = system.n_racket
    w = 2 * np.pi * f_hz
    D = system.K - w**2 * np.diag(system.m_diag) + 1j * w * system.C
    e = system.basis.phi.T @ (system.basis.model.M @ system.basis.model.rigid_vectors()[0])
    arm = slice(nr, system.n)
    x_arm = np.linalg.solve(D[arm, arm], -D[arm, :nr] @ e)
    k_grip_rr = system.K[:nr, :nr] - np.diag(np.diag(system.K[:nr, :nr])) \
        + np.diag(np.diag(system.K[:nr, :nr]) - (2 * np.pi * system.basis.f_hz) ** 2)
    d_grip_rr = k_grip_rr + 1j * w * system.C_parts["grip"][:nr, :nr]
    f = -(d_grip_rr @ e + D[:nr, arm] @ x_arm)
    return complex((e @ f) / w**2)


def arm_apparent_mass_kg(system: CoupledSystem, f_hz: float) -> float:
    """``|F / a|`` of hand and arm at the grip (:func:`arm_apparent_mass`).

    Parameters
    ----------
    system : CoupledSystem
        The racket held by the player.
    f_hz : float
        The frequency of the handle's motion, in Hz (> 0).

    Returns
    -------
    float
        The apparent mass's magnitude, in kg.
    """
    return abs(arm_apparent_mass(system, f_hz))


# --------------------------------------------------------------------------- a session
FS_HZ = 12800.0
N_STROKES = 24
GRIP_FS_M_S2 = 32768.0  # a shock accelerometer (about 3300 g): the grip sees up to ~1000 g
GRIP_NOISE_M_S2 = 0.05
WRIST_FS_M_S2 = 2048.0
WRIST_NOISE_M_S2 = 0.005
# the elbow's sensor is the wrist's model (same noise) on a more sensitive range: the elbow
# sees a few g where the wrist sees tens
ELBOW_FS_M_S2 = 512.0
ELBOW_NOISE_M_S2 = 0.005
HUM_M_S2 = 0.004
CAMERA_XY_SD_M = 0.005
RADAR_SPEED_SD_M_S = 0.5
TRIGGER_TIME_SD_S = 0.001


#: the window of the floor, as the validation cuts its windows: 5 ms before to 100 ms after the
#: annotated impact
FLOOR_WINDOW_S = (-0.005, 0.100)
#: recording samples simulated on either side of the floor's window, so that the anti-alias
#: FIR (daq.anti_alias_taps: 259 taps at the oversampled rate) has settled inside it
FLOOR_PAD_SAMPLES = 40
SIGNALS = ("grip", "wrist", "elbow")


def floor_nrmse(system: CoupledSystem, law: ContactLaw, recorded: dict[str, np.ndarray], *,
                t_impact_s: float, x_m: float, y_m: float, speed_m_s: float,
                fs_hz: float = FS_HZ, window_s: tuple[float, float] = FLOOR_WINDOW_S
                ) -> dict[str, float]:
    """NRMSE of the recorded signals against the lab's own noise-free ones for one stroke.

    The noise-free signals are simulated with the racket, hand and arm of the session at the
    given impact (time ``t_impact_s`` of the first contact on the recording's clock, point,
    relative speed) and passed through the DAQ's anti-alias filter and decimation without
    noise, hum or quantisation (daq.band_limit). With the annotated impact they are the best
    that a predictor which knows the lab exactly could do from the annotations: what is left
    is the annotation errors (camera, radar, trigger), the sensor noise and hum, the 24-bit
    steps and the tails of earlier strokes.

    ``recorded`` maps signal names (``SIGNALS``) to the whole recorded channel (float32 at
    ``fs_hz``); the window is ``window_s`` about ``t_impact_s``, from the first sample at or
    after its start to the last at or before its end. NRMSE = ||recorded - noise-free|| /
    ||recorded|| over the window.

    Parameters
    ----------
    system : CoupledSystem
        The session's racket and player.
    law : lab.contact.ContactLaw
        The ball/string contact.
    recorded : dict of str to ndarray
        Signal name -> the whole recorded channel, in m/s^2.
    t_impact_s : float
        The first contact, in seconds on the recording's clock.
    x_m, y_m : float
        The impact point, in metres: from the butt along the axis and across it.
    speed_m_s : float
        The ball's relative speed, in m/s.
    fs_hz : float, optional
        The recording's rate in Hz (default ``FS_HZ``, 12800).
    window_s : (float, float), optional
        The window's start and end about ``t_impact_s``, in seconds (default
        ``FLOOR_WINDOW_S``, -5 ms to 100 ms).

    Returns
    -------
    dict of str to float
        Signal name (the keys of ``recorded``) -> the NRMSE (dimensionless).
    """
    ov = daq.OVERSAMPLE
    n_lo = int(np.ceil((t_impact_s + window_s[0]) * fs_hz))
    n_hi = int(np.floor((t_impact_s + window_s[1]) * fs_hz))
    pad = FLOOR_PAD_SAMPLES
    fs_os = fs_hz * ov
    res = simulate_stroke(system, law, x_m, y_m, speed_m_s,
                          t_start_s=(n_lo - pad) / fs_hz - t_impact_s, fs_hz=fs_os,
                          n_samples=(n_hi - n_lo + 1 + 2 * pad) * ov)
    out = {}
    for name, rec in recorded.items():
        clean = daq.band_limit(getattr(res, f"{name}_m_s2"), ov)[pad:pad + n_hi - n_lo + 1]
        r = np.asarray(rec[n_lo:n_hi + 1], float)
        out[name] = float(np.linalg.norm(r - clean) / np.linalg.norm(r))
    return out


@dataclass(frozen=True)
class PlannedStroke:
    t_s: float
    x_m: float
    y_m: float
    speed_m_s: float


def plan_strokes(geom: fm.Geometry, rng: np.random.Generator, n: int = N_STROKES,
                 spacing_s: float = 0.6) -> tuple[PlannedStroke, ...]:
    """Impact points and speeds spread like play, in shuffled order.

    A third along the centre line from the throat to the tip (evenly, jittered), a third off
    the axis by 30 mm to 60 % of the half-width (either side), a third clustered about the
    face centre, slightly towards the throat; speeds 20 to 35 m/s, stratified.

    Parameters
    ----------
    geom : lab.fe_model.Geometry
        The racket's plan form.
    rng : numpy.random.Generator
        The random generator of the session.
    n : int, optional
        Number of strokes (default ``N_STROKES``, 24).
    spacing_s : float, optional
        The least time between strokes, in seconds (default 0.6); each gap is 1 to 1.1 times
        it.

    Returns
    -------
    tuple of PlannedStroke
        In the order of play, the first at 0.3 s: its time of first contact (s), its impact
        point (m) and its relative speed (m/s).
    """
    xc, a, b = geom.face_centre_m, geom.face_a_m, geom.face_b_m
    n1 = n // 3
    n2 = n // 3
    n3 = n - n1 - n2
    pts = []
    xs = np.linspace(xc - 0.8 * a, xc + 0.8 * a, n1) + rng.uniform(-0.005, 0.005, n1)
    pts += [(x, rng.uniform(-0.004, 0.004)) for x in xs]
    for _ in range(n2):
        x = xc + rng.uniform(-0.45, 0.45) * a
        half = b * np.sqrt(max(1 - ((x - xc) / a) ** 2, 0.0))
        y = rng.uniform(0.030, max(0.031, 0.6 * half)) * rng.choice([-1.0, 1.0])
        pts.append((x, y))
    pts += [(xc - 0.01 + rng.normal(0, 0.02), rng.normal(0, 0.012)) for _ in range(n3)]
    speeds = 20.0 + 15.0 * (np.arange(n) + rng.uniform(0, 1, n)) / n
    order = rng.permutation(n)
    speeds = rng.permutation(speeds)
    out = []
    t = 0.3
    for k, i in enumerate(order):
        x, y = pts[i]
        out.append(PlannedStroke(round(t, 6), float(x), float(y), float(speeds[k])))
        t += spacing_s * rng.uniform(1.0, 1.1)
    return tuple(out)


def _record_floors(system, law, recorded: dict, strokes_truth: list) -> None:
    """Each stroke's floors (``floor_nrmse``), into its truth entry: at the annotation, at the
    annotated speed and point but the true time, and at the truth (noise only)."""
    for st in strokes_truth:
        ann = st["annotated"]
        st["floor_nrmse"] = floor_nrmse(
            system, law, recorded, t_impact_s=st["annotated_t_s"],
            x_m=ann["impact_x_mm"] * 1e-3, y_m=ann["impact_y_mm"] * 1e-3,
            speed_m_s=ann["relative_speed_m_s"])
        # the validation refines each impact time from the grip's onset: the floor with the
        # true time and the annotated speed and point is what a perfect refinement leaves
        st["floor_nrmse_true_time"] = floor_nrmse(
            system, law, recorded, t_impact_s=st["t_s"],
            x_m=ann["impact_x_mm"] * 1e-3, y_m=ann["impact_y_mm"] * 1e-3,
            speed_m_s=ann["relative_speed_m_s"])
        st["noise_nrmse"] = floor_nrmse(
            system, law, recorded, t_impact_s=st["t_s"], x_m=st["x_mm"] * 1e-3,
            y_m=st["y_mm"] * 1e-3, speed_m_s=st["speed_m_s"])


def _channels(recorded: dict) -> tuple:
    """The session's three sensor channels from their digitised signals."""
    return (
        Channel("grip", "acceleration", "m/s^2", GRIP_FS_M_S2, "G", recorded["grip"],
                sensor="virtual shock accelerometer on the handle bevel",
                sensitivity="0.05 mV/(m/s^2)"),
        Channel("wrist", "acceleration", "m/s^2", WRIST_FS_M_S2, "wrist", recorded["wrist"],
                sensor="virtual accelerometer strapped on the wrist (forearm side)",
                sensitivity="1.02 mV/(m/s^2)"),
        Channel("elbow", "acceleration", "m/s^2", ELBOW_FS_M_S2, "elbow", recorded["elbow"],
                sensor="virtual accelerometer strapped over the lateral epicondyle",
                sensitivity="1.02 mV/(m/s^2)"),
    )


def _floor_medians(strokes_truth: list) -> dict:
    """The session's median floors per signal, with the note that says what they are."""
    return {
        "floor_nrmse_median": {name: float(np.median([st["floor_nrmse"][name]
                                                      for st in strokes_truth]))
                               for name in SIGNALS},
        "floor_nrmse_true_time_median": {
            name: float(np.median([st["floor_nrmse_true_time"][name] for st in strokes_truth]))
            for name in SIGNALS},
        "noise_nrmse_median": {name: float(np.median([st["noise_nrmse"][name]
                                                      for st in strokes_truth]))
                               for name in SIGNALS},
        "floor_note": ("floor_nrmse (each stroke) = ||recorded - noise-free|| / ||recorded|| over "
                       f"{FLOOR_WINDOW_S[0] * 1e3:g} to {FLOOR_WINDOW_S[1] * 1e3:g} ms about the "
                       "ANNOTATED impact time, the noise-free signals simulated by the lab at "
                       "the annotated speed and point and band-limited by the DAQ's filter "
                       "(strokes.floor_nrmse): what annotation errors, noise and earlier "
                       "strokes' tails leave to a predictor that knows the lab exactly; "
                       "floor_nrmse_true_time: annotated speed and point, true time of first "
                       "contact (what a perfect refinement of the impact time leaves); "
                       "noise_nrmse: the true impact (noise, hum, quantisation and tails "
                       "only); *_median: the session's medians per signal"),
    }


def strokes_session(racket: str | CatalogueRacket, seed: int, *,
                    player: Player | str | None = None,
                    noise_scale: float = 1.0) -> SynthSession:
    """Simulate a session of strokes of ``racket`` swung by ``player`` with random seed ``seed``.

    ``racket`` is a catalogue id or a racket of a file, ``player`` a
    :class:`~lab.players.Player`, a name of :data:`lab.players.PLAYERS`, or None: the default;
    the grip's and the wrist's and the elbow's sensor noise RMS is ``noise_scale`` times the
    default (the hum is not scaled).

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file.
    seed : int
        The seed of the session's random generator (the plan, the annotations' errors,
        noise).
    player : lab.players.Player or str or None, optional
        The player (default None: the default player).
    noise_scale : float, optional
        The factor on the sensors' noise RMS (a finite number > 0, default 1).

    Returns
    -------
    SynthSession
        The ``strokes`` session at ``FS_HZ`` (12800 Hz): the channels ``grip``, ``wrist``
        and ``elbow`` (m/s^2, +z), one ``stroke`` event a stroke (at the annotated time, with
        the annotated speed in m/s, point in mm and label), the point ``G``, the racket's
        properties, the truth and the player's name.

    Raises
    ------
    ValueError
        For a ``noise_scale`` that is not a finite number > 0, an unknown player name or
        racket id, or a racket that cannot be built.
    """
    noise_scale = check_noise_scale(noise_scale)
    player = player if isinstance(player, Player) else pl.get(player)
    rng = np.random.default_rng(seed)
    basis = free_free_basis(racket)
    racket = basis.model.racket
    racket_id = racket.racket_id
    law = tuned_contact_law()
    system = coupled_system(basis, player)
    f_hh, z_hh = hand_held_modes(system)
    flex = np.arange(basis.n_rigid, len(basis.f_hz))
    sigma_hh = 2 * np.pi * f_hh[flex] * z_hh[flex]
    spacing = max(0.4, 5.0 / sigma_hh.min())
    geom = basis.model.geom
    plan = plan_strokes(geom, rng, spacing_s=spacing)
    fs_os = FS_HZ * daq.OVERSAMPLE
    duration = plan[-1].t_s + spacing + 0.1
    n_total = int(np.ceil(duration * FS_HZ)) * daq.OVERSAMPLE
    grip = np.zeros(n_total)
    wrist = np.zeros(n_total)
    elbow = np.zeros(n_total)
    n_resp = int(min(10.0 / sigma_hh.min(), 2.5 * spacing) * fs_os)
    strokes_truth = []
    events = []
    for k, ps in enumerate(plan):
        n0 = int(np.ceil((ps.t_s - 0.01) * fs_os))
        n_len = min(n_resp, n_total - n0)
        res = simulate_stroke(system, law, ps.x_m, ps.y_m, ps.speed_m_s,
                              t_start_s=n0 / fs_os - ps.t_s, fs_hz=fs_os, n_samples=n_len)
        grip[n0:n0 + n_len] += res.grip_m_s2
        wrist[n0:n0 + n_len] += res.wrist_m_s2
        elbow[n0:n0 + n_len] += res.elbow_m_s2
        e = res.energy
        balance = sum(v for key, v in e.items() if key != "initial_ball_j")
        strokes_truth.append({
            "t_s": ps.t_s, "x_mm": ps.x_m * 1e3, "y_mm": ps.y_m * 1e3,
            "speed_m_s": ps.speed_m_s, "contact_time_s": res.contact_time_s,
            "peak_force_n": res.peak_force_n, "cor": res.cor,
            "ball_rebound_m_s": res.ball_rebound_m_s,
            "energy_j": e, "energy_balance_error_j": balance - e["initial_ball_j"],
            "momentum_kg_m_s": res.momentum,
        })
        label = f"S{k + 1:02d}"
        ann = {"relative_speed_m_s": round(ps.speed_m_s + rng.normal(0, RADAR_SPEED_SD_M_S), 2),
               "impact_x_mm": round((ps.x_m + rng.normal(0, CAMERA_XY_SD_M)) * 1e3, 1),
               "impact_y_mm": round((ps.y_m + rng.normal(0, CAMERA_XY_SD_M)) * 1e3, 1),
               "label": label}
        t_ann = ps.t_s + float(rng.normal(0, TRIGGER_TIME_SD_S))
        events.append(("stroke", t_ann, ann))
        strokes_truth[-1].update({"label": label, "annotated_t_s": t_ann,
                                  "annotated": {k2: v for k2, v in ann.items() if k2 != "label"}})
    ref = reference_stroke(system, law)
    ratio_ref = measured_decay_ratio(system, law, ref)
    ratio_early = measured_early_decay_ratio(system, law, ref)
    noise_rms = {"grip": GRIP_NOISE_M_S2 * noise_scale, "wrist": WRIST_NOISE_M_S2 * noise_scale,
                 "elbow": ELBOW_NOISE_M_S2 * noise_scale}
    grip_d = daq.digitise(grip, full_scale=GRIP_FS_M_S2, noise_rms=noise_rms["grip"], rng=rng,
                          hum_amplitude=HUM_M_S2, fs_hz=FS_HZ)
    wrist_d = daq.digitise(wrist, full_scale=WRIST_FS_M_S2, noise_rms=noise_rms["wrist"],
                           rng=rng, hum_amplitude=HUM_M_S2, fs_hz=FS_HZ)
    # drawn after the grip's and the wrist's, so that adding it changed neither
    elbow_d = daq.digitise(elbow, full_scale=ELBOW_FS_M_S2, noise_rms=noise_rms["elbow"],
                           rng=rng, hum_amplitude=HUM_M_S2, fs_hz=FS_HZ)
    recorded = {"grip": grip_d, "wrist": wrist_d, "elbow": elbow_d}
    _record_floors(system, law, recorded, strokes_truth)
    channels = _channels(recorded)
    modes, cols = modes_truth(basis, 0.45 * FS_HZ, hand_held=z_hh[
        [k for k in range(basis.n_rigid, len(basis.f_hz)) if basis.f_hz[k] <= 0.45 * FS_HZ]])
    for m, k in zip(modes, cols):
        m["f_hand_held_hz"] = float(f_hh[k])
    g_phi = basis.shapes_at(*G_SENSOR_M)[cols]
    consts = {"G": (g_phi * g_phi).tolist()}
    for st in strokes_truth:
        consts[st["label"]] = (g_phi * basis.shapes_at(st["x_mm"] * 1e-3, st["y_mm"] * 1e-3,
                                                       frame_only=True)[cols]).tolist()
    k1 = basis.labels.index("B1")
    contact_f = 1.0 / (2.0 * float(np.median([s["contact_time_s"] for s in strokes_truth])))
    truth = {
        "racket": racket_id, "kind": "strokes", "seed": seed, "fs_hz": FS_HZ,
        **racket_truth(racket),
        "modes": modes,
        "modes_note": ("free-free flexible modes below 0.45 fs (f_hz, zeta: free-free); "
                       "zeta_hand_held and f_hand_held_hz from the complex eigenvalues of "
                       "the coupled racket-hand-arm system"),
        "modal_constants": {"grip": consts},
        "modal_constants_note": ("A = phi_G phi_j (1/kg), grip sensor at G (70 mm, +8 mm, +z) "
                                 "to G and to each stroke's true impact point (label), frame "
                                 "shapes (the contact acts on the frame)"),
        "strokes": strokes_truth,
        **_floor_medians(strokes_truth),
        "player": player.to_dict(),
        "player_note": ("the hand, arm, grip and sensor mounts of the session (lab.players; SI "
                        "units, the same whichever racket the player holds); nothing is solved "
                        "per racket"),
        "hand_held_modes": hand_held_modes_truth(system, 0.45 * FS_HZ),
        "hand_held_modes_note": ("the held racket's modes: mode label -> f_hz and zeta from "
                                 "the complex eigenvalues of the coupled racket-player system "
                                 "(strokes.hand_held_modes), every flexible mode below 0.45 fs"),
        "hand_held_multiplier_mode1": float(z_hh[k1] / basis.zeta[k1]),
        "hand_held_multiplier_mode1_note": ("B1's hand-held over free-free damping ratio, "
                                            "emerging from the coupling (not tuned)"),
        "wrist_decay_ratio": ratio_ref,
        "wrist_decay_ratio_note": ("decay rate (strokes.decay_rate, band 0.6-1.5 f1) of the "
                                   "wrist over the grip signal, reference stroke at the face "
                                   "centre, 27 m/s, noise-free. A linear model cannot make "
                                   "a mode decay faster at the wrist than at the grip; "
                                   "late decay of the first mode is not 3 times faster at "
                                   "the wrist"),
        "wrist_decay_ratio_early": ratio_early,
        "wrist_decay_ratio_early_note": ("slope of the log envelope (strokes.early_decay_rate, "
                                         "band 0.6-1.5 f1) 1 to 15 ms after the contact, wrist "
                                         "over grip, same reference stroke: the decay of the "
                                         "visible shock, which Kawazoe's factor 3 describes"),
        "arm_effective_mass_kg": arm_apparent_mass_kg(system, contact_f),
        "arm_effective_mass_note": (f"|F/a| of hand and arm for a rigid handle motion at "
                                    f"{contact_f:.0f} Hz = 1/(2 T_c) of the median stroke; "
                                    "arm_apparent_mass_kg_by_hz gives other frequencies; "
                                    "the arm chain's total mass is arm_total_mass_kg"),
        "arm_apparent_mass_kg_by_hz": {f"{f:g}": arm_apparent_mass_kg(system, f)
                                       for f in (1, 5, 10, 20, 50, 100, 150, 200, 300)},
        "arm_total_mass_kg": player.total_mass_kg,
        "contact_law": {"p": law.p, "q": law.q, "k30_n_per_m_p": law.k30, "beta": law.beta,
                        "ball_mass_kg": law.ball_mass_kg, "cor_clamped": law.e,
                        "clamped_contact_time_s": {"20": law.clamped(20)["contact_time_s"],
                                                   "30": law.clamped(30)["contact_time_s"]}},
        "annotation_errors": {"xy_sd_mm": CAMERA_XY_SD_M * 1e3,
                              "speed_sd_m_s": RADAR_SPEED_SD_M_S,
                              "time_sd_s": TRIGGER_TIME_SD_S},
        "sensors": {"grip": {"point": "G", "x_mm": G_SENSOR_M[0] * 1e3,
                             "y_mm": G_SENSOR_M[1] * 1e3, "direction": "+z"},
                    "wrist": {"point": "wrist",
                              "on": ("over the wrist joint (moves with the hand's "
                                     "translation), via skin and strap"),
                              "direction": "+z"},
                    "elbow": {"point": "elbow",
                              "on": ("over the lateral epicondyle (moves with the upper arm's "
                                     "effective mass), via skin and strap"),
                              "direction": "+z"}},
        "rigid_body": rigid_truth(basis.model),
        "first_bending_node_from_butt_mm": fm.first_bending_node_m(basis) * 1e3,
        "swing_note": "no swing or gravity: the racket and arm are at rest before each impact",
        **noise_truth(noise_scale, noise_rms),
    }
    note = i_gr_note(racket)
    if note:
        truth["I_GR_note"] = note
    points = {"G": {"x_mm": G_SENSOR_M[0] * 1e3, "y_mm": G_SENSOR_M[1] * 1e3,
                    "label": "grip accelerometer (bevel)"}}
    return SynthSession("strokes", racket_id, FS_HZ, channels, tuple(events), points,
                        racket.properties_for_recording(), truth,
                        tuple(n for n in (note,) if n), player=player.name)
