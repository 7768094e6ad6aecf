"""The held racket: a racket's free-free modal model coupled to a player's substructure.

The racket's free-free accelerance between two points a, b (time dependence e^{+i w t}) is

    Acc_ab(w) = sum_rigid phi_a phi_b + sum_k phi_ak phi_bk (-w^2) / (w_k^2 - w^2 + 2 i zeta_k w_k w)

with the rigid-body modes from the racket record (translation 1/sqrt(M_R), pitch about the
centre of gravity (x - x_G)/sqrt(I_GY), roll y/sqrt(I_GX)) and the flexible ones from the
hammer test's MODEL.json (``phi_jk = A_Gjk / sqrt(A_GGk)``, docs/physics.rst section 1). The player
(``predict.player``) holds the handle at the grip's centre through its translation, slope and
roll, c = (u, theta, psi), with the apparent mass ``M_H(w)`` (3 x 3): the handle exerts
``M_H a_c`` on the hand, so the hand exerts ``-M_H a_c`` on the racket. For a force F at the
impact point j:

    a_c = (I + Acc_cc M_H)^-1 Acc_cj F         (the handle's motion at the grip)
    a_G = Acc_Gj F - Acc_Gc M_H a_c            (the grip accelerometer, G)
    a_s = T_s(w) a_c                           (the wrist's and the elbow's sensors)

which is impedance coupling in accelerance form (LM-FBS gives the same for a rigid joint of
these coordinates). The poles of the coupled system are the hand-held modes; they are
computed from the assembled equations of racket and chain (:func:`hand_held_modes`).

The ball pushes the frame through the strings: Kawazoe's ball/string stiffness K_GB already
holds the strings' deflection, and a ball in contact for 4 to 5 ms rides on the string bed
(whose own period is about 2 ms) rather than ringing it. So a mode is driven by the frame's
shape at the impact point, not by the shape that a hammer struck on the strings measures
there: each mode's string-bed part, c_k times the membrane's fundamental psi(x, y)
(``membrane_shape``), is taken out of the face's shapes (``string_bed_amplitudes``: the frame
moves as w(x) + y theta(x), linear across the face, so a pair of points at +-y and the centre
line between them give c_k).

The handle's translation and slope at the grip's centre come from a quadratic fit of each
mode's shape over the hammer test's points on the handle's axis (``HANDLE_SPAN_MM``): a modal
model without at least three such points cannot be coupled (:class:`CouplingError`). Its roll
there is the grip accelerometer's offset from the axis: (phi_G - phi_axis(x_G)) / y_G, where G
sits off the axis (a bevel); a G on the axis leaves the torsion modes without the fingers'
roll. Modes above the fitted band are left out (no residual terms), as in ``predict.shock``.

Waveforms are synthesised from their spectra on a long zero-padded FFT grid (``TAIL_S`` after
the window), so that the arm's slow modes do not wrap round into it; they are the band-limited
responses (nothing above the grid's Nyquist frequency), as a DAQ records them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg

from ident.model import ModalModel
from predict.arm import racket_arm
from predict.catalog import Racket
from predict.impact import Ball, impact
from predict.player import GRIP_CENTRE_MM, Player
from predict.pulse import PULSES, hertz_shape
from predict.shock import FaceModes

#: the handle's points whose shapes give the grip's translation and slope (mm from the butt)
HANDLE_SPAN_MM = (0.0, 160.0)
#: at most this far off the axis counts as on it (mm)
AXIS_TOL_MM = 1.0
#: the zero-padding after a window (s): the chain's slowest modes (a few Hz, damped 10 to 30 %)
#: decay by 1e-5 in it
TAIL_S = 1.0
#: the first zero of J0: the string bed's fundamental is J0(2.405 rho) (``membrane_shape``)
STRING_BED_ZERO = 2.404825557695773
#: the contact force's shape of the player method (``predict.pulse``)
DEFAULT_PULSE = "hertz"
#: strokes a block in :func:`held_strokes`
CHUNK = 64


class CouplingError(ValueError):
    """A racket or modal model without what the coupling needs."""


@dataclass(frozen=True, eq=False)  # holds arrays
class RacketModes:
    """A racket's free-free modes where the coupling needs them: rigid (3) then flexible.

    Attributes
    ----------
    racket : Racket
    faces : FaceModes
        The model's G row, interpolated at impact points.
    f_hz, zeta : ndarray (n_flex,)
        Free-free frequencies and damping ratios of the flexible modes.
    grip_phi : ndarray (3, 3 + n_flex)
        Each mode's translation (1/sqrt(kg)), slope and roll (1/(m sqrt(kg))) at the grip's
        centre.
    sensor_phi : ndarray (3 + n_flex,)
        Each mode's shape at the grip accelerometer G.
    """

    racket: Racket
    faces: FaceModes
    f_hz: np.ndarray
    zeta: np.ndarray
    grip_phi: np.ndarray
    sensor_phi: np.ndarray
    #: each flexible mode's string-bed amplitude (``string_bed_amplitudes``; zeros: none)
    string_bed: np.ndarray | None = None

    @property
    def n_rigid(self) -> int:
        return 3

    @classmethod
    def from_model(cls, racket: Racket, model: ModalModel, *, response: str = "G",
                   where: str = "MODEL.json") -> RacketModes:
        """A racket's modes for the coupling, from its record and its hammer test's model.

        The rigid modes come from the racket's mass and inertias; the flexible ones' translation
        and slope at the grip's centre from a quadratic fit over the handle's points, their roll
        from G's offset from the axis, and their face shapes from the model with the strings'
        share taken out (module notes).

        Parameters
        ----------
        racket : Racket
            The racket's rigid-body properties.
        model : ident.ModalModel
            Its free-free model, with mode shapes at three or more points on the handle's axis
            (``HANDLE_SPAN_MM``, within ``AXIS_TOL_MM`` of it) and the driving point of
            ``response``.
        response : str, optional
            The grip accelerometer's point in the model (default ``"G"``).
        where : str, optional
            The model's name (its file) in the error message.

        Returns
        -------
        RacketModes
            Rigid (3) then flexible modes at the grip's centre, at G and over the face.

        Raises
        ------
        CouplingError
            Fewer than three points with shapes on the handle's axis.
        """
        shapes = model.mode_shapes(response)
        xs, ys = [], []
        for point in shapes.index:
            entry = model.points[point]
            xs.append(float(entry["x_mm"]))
            ys.append(float(entry.get("y_mm", 0.0)))
        xs, ys = np.array(xs), np.array(ys)
        phi = shapes.to_numpy(float)
        on = ((np.abs(ys) <= AXIS_TOL_MM) & (xs >= HANDLE_SPAN_MM[0]) & (xs <= HANDLE_SPAN_MM[1])
              & np.all(np.isfinite(phi), axis=1))
        if on.sum() < 3:
            raise CouplingError(
                f"{where}: the coupling to a player needs the mode shapes at three or more "
                f"points on the handle's axis (|y| <= {AXIS_TOL_MM:g} mm, x {HANDLE_SPAN_MM[0]:g}"
                f" to {HANDLE_SPAN_MM[1]:g} mm from the butt), found {int(on.sum())}")
        dx = (xs[on] - GRIP_CENTRE_MM) * 1e-3
        basis = np.stack([np.ones_like(dx), dx, dx**2], axis=1)
        coef, *_ = np.linalg.lstsq(basis, phi[on], rcond=None)  # (3, n_flex)
        m, i_gy, i_gx = racket.mass_kg, racket.I_GY_kg_m2, racket.I_GX_kg_m2
        x_c = GRIP_CENTRE_MM * 1e-3
        rigid_grip = np.array([[1 / np.sqrt(m), (x_c - racket.cg_m) / np.sqrt(i_gy), 0.0],
                               [0.0, 1 / np.sqrt(i_gy), 0.0],
                               [0.0, 0.0, 1 / np.sqrt(i_gx)]])
        driving = model.driving_point(response)
        a_gg = model.constants(response).loc[driving].to_numpy(float)
        phi_g = np.where(np.isfinite(a_gg) & (a_gg > 0), np.sqrt(np.abs(a_gg)), 0.0)
        x_g = float(model.points[driving]["x_mm"])
        y_g = float(model.points[driving].get("y_mm", 0.0))
        roll = np.zeros_like(phi_g)
        if abs(y_g) > AXIS_TOL_MM and HANDLE_SPAN_MM[0] <= x_g <= HANDLE_SPAN_MM[1]:
            d = (x_g - GRIP_CENTRE_MM) * 1e-3
            roll = (phi_g - (coef[0] + coef[1] * d + coef[2] * d**2)) / (y_g * 1e-3)
        grip_phi = np.concatenate([rigid_grip, np.vstack([coef[:2], roll])], axis=1)
        finite = np.all(np.isfinite(phi), axis=1)
        string_bed = string_bed_amplitudes(racket, xs[finite], ys[finite], phi[finite])
        faces = FaceModes.from_model(frame_model(model, racket, string_bed, response), response)
        rigid_g = np.array([1 / np.sqrt(m), (faces.x_i_m - racket.cg_m) / np.sqrt(i_gy),
                            faces.y_i_m / np.sqrt(i_gx)])
        return cls(racket=racket, faces=faces, f_hz=np.asarray(faces.f_hz, float),
                   zeta=np.asarray(faces.zeta, float), grip_phi=grip_phi,
                   sensor_phi=np.concatenate([rigid_g, phi_g]), string_bed=string_bed)

    def with_frequencies(self, f_hz) -> RacketModes:
        """The same modes with other free-free frequencies of the flexible modes.

        Parameters
        ----------
        f_hz : array_like (n_flex,)
            The new frequencies, Hz.

        Returns
        -------
        RacketModes
            A copy; the shapes (and ``faces``) are unchanged.
        """
        from dataclasses import replace

        return replace(self, f_hz=np.asarray(f_hz, float))

    def impact_rows(self, x_mm, y_mm) -> tuple[np.ndarray, np.ndarray]:
        """At impact points: the shapes of every mode (n, 3 + n_flex) and the products with
        the sensor's, ``A_Gjk`` (n, 3 + n_flex; the flexible ones interpolated from the model's
        constants with the strings' share taken out, :func:`frame_model`).

        Parameters
        ----------
        x_mm, y_mm : array_like
            Impact points, mm from the butt along the long axis and across it (flattened, of one
            size n).

        Returns
        -------
        shapes : numpy.ndarray, shape (n, 3 + n_flex)
            Each mode's shape at the points, 1/sqrt(kg).
        products : numpy.ndarray, shape (n, 3 + n_flex)
            Each mode's shape at G times that at the points, 1/kg.

        Raises
        ------
        MeasuredAreaError
            A point outside the area the model measured.
        """
        x = np.asarray(x_mm, float).ravel()
        y = np.asarray(y_mm, float).ravel()
        a_gj, phi_j = self.faces.at(x, y)  # the frame's (``frame_model``)
        r = self.racket
        rigid = np.stack([np.full(x.shape, 1 / np.sqrt(r.mass_kg)),
                          (x * 1e-3 - r.cg_m) / np.sqrt(r.I_GY_kg_m2),
                          y * 1e-3 / np.sqrt(r.I_GX_kg_m2)], axis=1)
        shapes = np.concatenate([rigid, phi_j], axis=1)
        products = np.concatenate([rigid * self.sensor_phi[None, :3], a_gj], axis=1)
        return shapes, products

    def accelerance_factors(self, freq_hz) -> np.ndarray:
        """(3 + n_flex, nf): 1 for the rigid modes, -w^2 / (w_k^2 - w^2 + 2 i zeta_k w_k w).

        Parameters
        ----------
        freq_hz : array_like (nf,)
            Frequencies, Hz.

        Returns
        -------
        numpy.ndarray of complex, shape (3 + n_flex, nf)
            Each mode's factor (dimensionless) of the accelerance ``sum_k phi_a phi_b factor_k``.
        """
        w = 2 * np.pi * np.asarray(freq_hz, float)[None, :]
        wk = 2 * np.pi * self.f_hz[:, None]
        flex = -w**2 / (wk**2 - w**2 + 2j * self.zeta[:, None] * wk * w)
        return np.concatenate([np.ones((3, w.shape[1])), flex], axis=0)


def membrane_shape(racket: Racket, x_mm, y_mm) -> np.ndarray:
    """The string bed's fundamental shape at face points: J0(2.405 rho), rho the elliptical
    radius of the face (1 on its rim, the frame; 0 outside), the fundamental of a circular
    membrane mapped onto the face's ellipse (Rayleigh's approximation for an elliptical one).

    Parameters
    ----------
    racket : Racket
        The racket whose face ellipse the shape fills.
    x_mm, y_mm : float or array_like
        Face points, mm from the butt along the long axis and across it; they broadcast
        together.

    Returns
    -------
    numpy.ndarray
        The shape (dimensionless, 1 at the face centre), of the broadcast shape.
    """
    from scipy.special import j0

    a, b = racket.face_semi_axes_m
    rho = np.hypot((np.asarray(x_mm, float) * 1e-3 - racket.face_centre_m) / a,
                   np.asarray(y_mm, float) * 1e-3 / b)
    return np.where(rho < 1.0, j0(STRING_BED_ZERO * rho), 0.0)


def string_bed_amplitudes(racket: Racket, x_mm, y_mm, phi) -> np.ndarray:
    """Each mode's string-bed amplitude c_k (1/sqrt(kg)) from its shapes at face points.

    A face point's shape is the frame's motion, w(x) + y theta(x) (bending and roll: linear
    across the face), plus the strings' own deflection c_k psi(x, y) (``membrane_shape``).
    At a station x with a pair of points at +-y and the centre line: the centre minus the
    pair's mean is c_k (psi(x, 0) - psi(x, y)), the frame's part cancelling; c_k is the
    least-squares fit over the stations (the centre line's shape interpolated along x at the
    pair's x). Zeros when the points hold no such pair.

    Parameters
    ----------
    racket : Racket
        The racket, for its face (:func:`membrane_shape`).
    x_mm, y_mm : array_like (n_points,)
        The measured points, mm from the butt along the long axis and across it.
    phi : array_like (n_points, n_modes)
        The flexible modes' shapes at them, 1/sqrt(kg).

    Returns
    -------
    numpy.ndarray, shape (n_modes,)
        The amplitudes c_k, 1/sqrt(kg).
    """
    x = np.asarray(x_mm, float)
    y = np.asarray(y_mm, float)
    phi = np.asarray(phi, float)
    centre = np.abs(y) <= AXIS_TOL_MM
    order = np.argsort(x[centre])
    xc, pc = x[centre][order], phi[centre][order]
    rows, psi_rows = [], []
    used = set()
    for i in np.flatnonzero(y > AXIS_TOL_MM):
        mate = np.flatnonzero((np.abs(x - x[i]) <= AXIS_TOL_MM)
                              & (np.abs(y + y[i]) <= AXIS_TOL_MM))
        if mate.size == 0 or i in used or xc.size < 2 or not xc[0] <= x[i] <= xc[-1]:
            continue
        j = int(mate[0])
        used.update((i, j))
        psi_pair = membrane_shape(racket, [x[i], x[j]], [y[i], y[j]])
        psi_centre = membrane_shape(racket, [x[i]], [0.0])[0]
        d_psi = psi_centre - 0.5 * psi_pair.sum()
        if d_psi <= 0.05:
            continue
        centre_phi = np.array([np.interp(x[i], xc, pc[:, k]) for k in range(phi.shape[1])])
        rows.append(centre_phi - 0.5 * (phi[i] + phi[j]))
        psi_rows.append(d_psi)
    if not rows:
        return np.zeros(phi.shape[1])
    d = np.array(rows)
    w = np.array(psi_rows)
    return (w @ d) / (w @ w)


def frame_model(model: ModalModel, racket: Racket, string_bed: np.ndarray,
                response: str = "G") -> ModalModel:
    """The model with the strings' share taken out of its constants at face points:
    ``A_Gjk - phi_Gk c_k psi(x_j, y_j)``, so that what is interpolated between the points is
    the frame's smooth motion (the membrane's curved shape is not linear between them).

    Parameters
    ----------
    model : ident.ModalModel
        The hammer test's model.
    racket : Racket
        The racket, for its face (:func:`membrane_shape`).
    string_bed : numpy.ndarray (n_modes,)
        Each mode's string-bed amplitude c_k, 1/sqrt(kg) (:func:`string_bed_amplitudes`).
    response : str, optional
        The row corrected (default ``"G"``).

    Returns
    -------
    ident.ModalModel
        A copy with corrected ``A_per_kg`` (1/kg) in the row of ``response``; ``model`` itself
        when every c_k is 0.
    """
    import dataclasses

    if not np.any(string_bed):
        return model
    constants = model.modal_constants
    driving = model.driving_point(response)
    a_gg = model.constants(response).loc[driving].to_numpy(float)
    phi_g = np.where(np.isfinite(a_gg) & (a_gg > 0), np.sqrt(np.abs(a_gg)), 0.0)
    rows = constants["response"] == response
    points = constants.loc[rows, "point"]
    x = np.array([float(model.points[p]["x_mm"]) for p in points])
    y = np.array([float(model.points[p].get("y_mm", 0.0)) for p in points])
    k = constants.loc[rows, "mode"].to_numpy(int)
    strings = membrane_shape(racket, x, y) * string_bed[k] * phi_g[k]
    corrected = constants.copy()
    corrected.loc[rows, "A_per_kg"] = constants.loc[rows, "A_per_kg"].to_numpy(float) - strings
    return dataclasses.replace(model, modal_constants=corrected)


def half_sine_transform(freq_hz, peak_force_n, contact_time_s) -> np.ndarray:
    """Fourier transform (N s, complex, e^{-i w t}) of F(t) = F_max sin(pi t / T_c) on
    0 <= t <= T_c: F_max W (1 + e^{-i w T_c}) / (W^2 - w^2), W = pi / T_c (its limit at w = W).
    Shapes broadcast: (n, 1) pulses against (nf,) frequencies.

    Parameters
    ----------
    freq_hz : array_like
        Frequencies f, Hz (w = 2 pi f).
    peak_force_n : array_like
        The peak force F_max, N.
    contact_time_s : array_like
        The contact time T_c, s.

    Returns
    -------
    numpy.ndarray of complex
        The transform, N s, of the broadcast shape.
    """
    w = 2 * np.pi * np.asarray(freq_hz, float)
    tc = np.asarray(contact_time_s, float)
    big_w = np.pi / tc
    den = big_w**2 - w**2
    near = np.abs(den) < 1e-9 * big_w**2
    safe = np.where(near, 1.0, den)
    value = big_w * (1 + np.exp(-1j * w * tc)) / safe
    value = np.where(near, -0.5j * tc, value)
    return np.asarray(peak_force_n, float) * value


@dataclass(frozen=True, eq=False)  # holds arrays
class Coupling:
    """The racket's side of the coupling at some impact points and frequencies: the
    accelerances of module notes, which do not depend on the player (a fit of the player
    computes them once)."""

    freq_hz: np.ndarray
    acc_cc: np.ndarray   # (nf, c, c), c the handle's coordinates
    acc_gc: np.ndarray   # (nf, c)
    acc_cj: np.ndarray   # (n, c, nf)
    acc_gj: np.ndarray   # (n, nf)

    @classmethod
    def of(cls, modes: RacketModes, x_mm, y_mm, freq_hz) -> Coupling:
        """The racket's side of the coupling at these impact points and frequencies.

        Parameters
        ----------
        modes : RacketModes
            The racket's free-free modes.
        x_mm, y_mm : array_like
            Impact points, mm from the butt along the long axis and across it (n of them).
        freq_hz : array_like (nf,)
            Frequencies, Hz.

        Returns
        -------
        Coupling
            The accelerances (m/s^2 per N, or per N m and rad for the rotations) between the
            handle's coordinates, G and the impact points.
        """
        freq_hz = np.asarray(freq_hz, float)
        shapes, products = modes.impact_rows(x_mm, y_mm)
        dk = modes.accelerance_factors(freq_hz)                  # (k, nf)
        g = modes.grip_phi                                       # (c, k)
        nc = g.shape[0]
        acc_cc = np.stack([np.stack([(g[a] * g[b]) @ dk for b in range(nc)], axis=-1)
                           for a in range(nc)], axis=-2)         # (nf, c, c)
        acc_gc = np.stack([(modes.sensor_phi * g[a]) @ dk for a in range(nc)], axis=-1)
        acc_cj = np.stack([(shapes * g[a]) @ dk for a in range(nc)], axis=1)
        return cls(freq_hz, acc_cc, acc_gc, acc_cj, products @ dk)

    def spectra(self, player: Player) -> dict:
        """Per unit force at each impact point: the spectra (n, nf) of the grip accelerometer,
        the handle's translation and angular acceleration at the grip's centre and each
        sensor of the player (module notes).

        Parameters
        ----------
        player : predict.player.Player
            The player holding the handle.

        Returns
        -------
        dict
            ``"grip"``, ``"handle_u"``, ``"handle_theta"``, ``"handle_psi"`` and each of the
            player's sensors -> complex array (n, nf): (m/s^2)/N, and rad/s^2 per N for the
            angles.
        """
        mh, trans = player.responses(self.freq_hz)               # (nf, c, c)
        nc = mh.shape[1]
        q = np.linalg.inv(np.eye(nc)[None] + self.acc_cc @ mh)
        cj = [self.acc_cj[:, b] for b in range(nc)]
        # the handle's motion, one (n, nf) array a coordinate (no (n, nf, c, c) temporary)
        a_c = [sum(q[None, :, a, b] * cj[b] for b in range(nc)) for a in range(nc)]
        v = np.einsum("fa,fab->fb", self.acc_gc, mh)
        grip = self.acc_gj - sum(v[None, :, b] * a_c[b] for b in range(nc))
        out = {"grip": grip, "handle_u": a_c[0], "handle_theta": a_c[1],
               "handle_psi": a_c[2]}
        for name, t in trans.items():
            out[name] = sum(t[None, :, b] * a_c[b] for b in range(nc))
        return out


def held_spectra(modes: RacketModes, player: Player, x_mm, y_mm, freq_hz) -> dict:
    """``Coupling.spectra`` of these impact points and frequencies.

    Parameters
    ----------
    modes : RacketModes
        The racket's free-free modes.
    player : predict.player.Player
        The player holding the handle.
    x_mm, y_mm : array_like
        Impact points, mm from the butt along the long axis and across it.
    freq_hz : array_like (nf,)
        Frequencies, Hz.

    Returns
    -------
    dict
        As :meth:`Coupling.spectra`.
    """
    return Coupling.of(modes, x_mm, y_mm, freq_hz).spectra(player)


def effective_arm_mass_kg(player: Player, f_hz: float) -> float:
    """The player's translational apparent mass at ``f_hz`` (``|M_uu|``, kg): the arm's share of
    the reduced mass at the impact's frequencies (``predict.arm``'s point mass at the grip).

    Parameters
    ----------
    player : predict.player.Player
        The player.
    f_hz : float
        The frequency, Hz.

    Returns
    -------
    float
        The apparent mass's magnitude, kg.
    """
    return float(abs(player.apparent_mass([f_hz])[0, 0, 0]))


def fft_grid(t_s, fs_hz: float, tail_s: float | None = None) -> tuple[int, np.ndarray]:
    """The FFT length and its frequencies (Hz) for waveforms on ``t_s``: the window and
    ``tail_s`` (default ``TAIL_S``) after it, to a power of two.

    Parameters
    ----------
    t_s : array_like (n_samples,)
        The window's times, s.
    fs_hz : float
        Its sample rate, Hz.
    tail_s : float, optional
        The zero-padding after the window, s; None: ``TAIL_S`` (1 s).

    Returns
    -------
    n_fft : int
        The FFT length, a power of two.
    freq_hz : numpy.ndarray, shape (n_fft // 2 + 1,)
        Its frequencies (``numpy.fft.rfftfreq``), Hz.
    """
    t = np.asarray(t_s, float)
    tail_s = TAIL_S if tail_s is None else float(tail_s)
    n_fft = int(2 ** np.ceil(np.log2((t[-1] - t[0] + tail_s) * fs_hz + 1)))
    return n_fft, np.fft.rfftfreq(n_fft, 1.0 / fs_hz)


def contact_arm_mass_kg(racket: Racket, player: Player, speed_m_s, x_mm, y_mm, *,
                        ball: Ball = Ball()) -> float:
    """The arm's mass in the impact's reduced mass: the player's apparent mass
    (``effective_arm_mass_kg``) at the contact's frequency 1 / (2 T_c) of the strokes'
    median, T_c of the free racket.

    Parameters
    ----------
    racket : Racket
        The racket.
    player : predict.player.Player
        The player.
    speed_m_s, x_mm, y_mm : float or array_like
        The strokes' impact speeds, m/s, and points, mm from the butt along the long axis and
        across it; broadcast together.
    ball : Ball, optional
        The ball and string bed (default :class:`predict.impact.Ball`'s defaults).

    Returns
    -------
    float
        The arm's mass, kg, one for all the strokes.
    """
    v, x, y = np.broadcast_arrays(np.atleast_1d(np.asarray(speed_m_s, float)),
                                  np.asarray(x_mm, float), np.asarray(y_mm, float))
    free = impact(racket_arm(racket, 0.0).reduced_mass_kg(x * 1e-3, y * 1e-3), v, ball=ball)
    return effective_arm_mass_kg(player, float(np.median(0.5 / free.contact_time_s)))


@dataclass(frozen=True, eq=False)  # holds arrays
class HeldStrokes:
    """Predicted strokes of a held racket: signals (n, n_t) in m/s^2 on ``t_s`` and the impact."""

    t_s: np.ndarray
    signals: dict
    force_n: np.ndarray
    contact_time_s: np.ndarray
    peak_force_n: np.ndarray
    reduced_mass_kg: np.ndarray
    cor: np.ndarray


def held_strokes(modes: RacketModes, player: Player, speed_m_s, x_mm, y_mm, t_s, *,
                 fs_hz: float, ball: Ball = Ball(), gain=None,
                 coupling: Coupling | None = None, pulse: str = DEFAULT_PULSE,
                 tail_s: float | None = None) -> HeldStrokes:
    """Grip, wrist and elbow of strokes at these speeds and points, on the clock ``t_s``.

    The clock is in s, 0 at contact start, spaced 1 / ``fs_hz``. The signals are the held
    racket's response to the contact force of ``predict.impact`` (its reduced mass with the
    player's apparent mass at the contact's frequency as the arm's). ``gain``, a function of frequency (Hz) to a real
    factor, filters every signal (the zero-phase low-pass that a decimation applied to the
    measured ones, say). ``pulse`` is the contact force's shape (``predict.pulse``:
    ``hertz``, the default, or the paper's ``half-sine``), with the impulse and the contact
    time of ``predict.impact`` either way. ``coupling`` is the racket's side (``Coupling.of``
    these points and the FFT grid's frequencies, ``fft_grid`` with ``tail_s``), when the
    caller keeps it.

    Parameters
    ----------
    modes : RacketModes
        The racket's free-free modes.
    player : predict.player.Player
        The player holding the handle.
    speed_m_s, x_mm, y_mm : float or array_like
        Impact speeds, m/s, and points, mm from the butt along the long axis and across it;
        broadcast together and flattened to n strokes.
    t_s : array_like (n_samples,)
        The clock, s, uniform.
    fs_hz : float
        Its sample rate, Hz.
    ball : Ball, optional
        The ball and string bed (default :class:`predict.impact.Ball`'s defaults).
    gain : callable, optional
        ``gain(freq_hz)`` -> real factor per frequency; None: no filter.
    coupling : Coupling, optional
        As above; None: computed here (in blocks of ``CHUNK`` strokes).
    pulse : str, optional
        ``"hertz"`` or ``"half-sine"``.
    tail_s : float, optional
        The zero-padding after the window, s (:func:`fft_grid`; None: ``TAIL_S``).

    Returns
    -------
    HeldStrokes
        ``signals``: ``"grip"`` and the player's sensors -> acceleration (n, n_samples), m/s^2;
        the force on the clock (N), and per stroke the contact time (s), peak force (N),
        reduced mass (kg) and COR.

    Raises
    ------
    ValueError
        ``pulse`` is not one of ``PULSES``.
    """
    v, x, y = np.broadcast_arrays(np.atleast_1d(np.asarray(speed_m_s, float)),
                                  np.asarray(x_mm, float), np.asarray(y_mm, float))
    v, x, y = v.ravel(), x.ravel(), y.ravel()
    t = np.asarray(t_s, float).ravel()
    if coupling is None and v.size > CHUNK:
        # blocks of strokes keep the (strokes x frequencies) arrays small for a sweep
        parts = [held_strokes(modes, player, v[i:i + CHUNK], x[i:i + CHUNK], y[i:i + CHUNK],
                              t, fs_hz=fs_hz, ball=ball, gain=gain, pulse=pulse,
                              tail_s=tail_s)
                 for i in range(0, v.size, CHUNK)]
        return HeldStrokes(
            t_s=t, signals={name: np.concatenate([p.signals[name] for p in parts])
                            for name in parts[0].signals},
            **{f: np.concatenate([getattr(p, f) for p in parts])
               for f in ("force_n", "contact_time_s", "peak_force_n", "reduced_mass_kg", "cor")})
    racket = modes.racket
    system = racket_arm(racket, contact_arm_mass_kg(racket, player, v, x, y, ball=ball))
    _, phi_j = modes.faces.at(x, y)
    with warnings.catch_warnings():
        # a capped vibration energy is the modal predictor's concern; the waveforms here do
        # not use it
        warnings.simplefilter("ignore", RuntimeWarning)
        result = impact(system.reduced_mass_kg(x * 1e-3, y * 1e-3), v, ball=ball,
                        phi_j=phi_j, f_hz=modes.f_hz)
    n_fft, freq = fft_grid(t, fs_hz, tail_s)
    tc = result.contact_time_s[:, None]
    if pulse == "half-sine":
        force = half_sine_transform(freq[None, :], result.peak_force_n[:, None], tc)
        peak = result.peak_force_n
        inside = (t[None, :] >= 0) & (t[None, :] <= tc)
        force_t = np.where(inside, result.peak_force_n[:, None]
                           * np.sin(np.pi * np.clip(t[None, :], 0, None) / tc), 0.0)
    elif pulse == "hertz":
        shape = hertz_shape(float(ball.e_bg))
        force = shape.transform(freq[None, :], result.impulse_n_s[:, None], tc)
        force_t = shape.force(t[None, :], result.impulse_n_s[:, None], tc)
        peak = result.impulse_n_s / result.contact_time_s * float(shape.f.max())
    else:
        raise ValueError(f"pulse must be one of {PULSES}, got {pulse!r}")
    if coupling is None:
        coupling = Coupling.of(modes, x, y, freq)
    spectra = coupling.spectra(player)
    shift = np.exp(2j * np.pi * freq * t[0])[None, :] * fs_hz
    if gain is not None:
        shift = shift * np.asarray(gain(freq), float)[None, :]
    n_t = t.size
    signals = {name: np.fft.irfft(spec * force * shift, n=n_fft, axis=1)[:, :n_t]
               for name, spec in spectra.items() if name in ("grip", *player.sensors)}
    return HeldStrokes(t_s=t, signals=signals, force_n=force_t,
                       contact_time_s=result.contact_time_s, peak_force_n=peak,
                       reduced_mass_kg=result.reduced_mass_kg, cor=result.cor)


def hand_held_modes(modes: RacketModes, player: Player) -> pd.DataFrame:
    """The held racket's flexible modes: one row a free-free mode of the model (``mode``, its
    row), its free-free ``f_free_hz``, ``zeta_free``, and held ``f_hz``, ``zeta`` and
    ``multiplier`` (held over free-free damping: the paper's hand-held multiplier, predicted).

    From the complex eigenvalues of racket (modal coordinates, rigid and flexible) and chain
    assembled together: for mode k, the eigenvector whose kinetic energy lies most in modal
    coordinate k is that mode held.

    Parameters
    ----------
    modes : RacketModes
        The racket's free-free modes.
    player : predict.player.Player
        The player holding the handle.

    Returns
    -------
    pandas.DataFrame
        One row a flexible mode, frequencies in Hz; ``multiplier`` NaN where the free-free
        damping is 0.
    """
    from predict.player import CHAIN_DOFS, chain_matrices

    nq = 3 + len(modes.f_hz)
    nc, npl = modes.grip_phi.shape[0], len(CHAIN_DOFS)
    wk = 2 * np.pi * modes.f_hz
    mp, cp, kp = chain_matrices(player.parameters)
    t = np.zeros((nc + npl, nq + npl))
    t[:nc, :nq] = modes.grip_phi
    t[nc:, nq:] = np.eye(npl)
    m = np.zeros((nq + npl, nq + npl))
    m[:nq, :nq] = np.eye(nq)
    k = np.zeros_like(m)
    c = np.zeros_like(m)
    k[3:nq, 3:nq] = np.diag(wk**2)
    c[3:nq, 3:nq] = np.diag(2 * modes.zeta * wk)
    m = m + t.T @ mp @ t
    k = k + t.T @ kp @ t
    c = c + t.T @ cp @ t
    n = nq + npl
    minv = np.linalg.inv(m)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -minv @ k
    a[n:, n:] = -minv @ c
    lam, vec = scipy.linalg.eig(a)
    keep = lam.imag > 2 * np.pi * 1.0
    lam, v = lam[keep], vec[:n, keep]
    energy = np.abs(v) ** 2 * np.diag(m)[:, None]
    frac = energy / energy.sum(axis=0)
    rows = []
    for i in range(len(modes.f_hz)):
        j = int(np.argmax(frac[3 + i]))
        f = abs(lam[j]) / (2 * np.pi)
        z = -lam[j].real / abs(lam[j])
        rows.append({"mode": i, "f_free_hz": float(modes.f_hz[i]),
                     "zeta_free": float(modes.zeta[i]), "f_hz": float(f), "zeta": float(z),
                     "multiplier": float(z / modes.zeta[i]) if modes.zeta[i] > 0 else np.nan})
    return pd.DataFrame(rows)
