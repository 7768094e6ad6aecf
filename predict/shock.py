"""Shock at the grip and the wrist: rigid-body term (eq. 1) plus one term per mode (eq. 2).

Two steps, two pieces:

- :class:`FaceModes` reads the G row of a :class:`ident.ModalModel` (modal constants
  ``A_Gjk`` in 1/kg and the mode shapes ``phi_jk = A_Gjk / sqrt(A_GGk)``) and interpolates
  them between the measured points, along and across the face. Outside the measured area it
  refuses (:class:`MeasuredAreaError`): modal constants are not extrapolated. The measured
  area of points spread over the face is the union of their Delaunay triangles whose
  circumradius is at most twice the widest gap between neighbouring points (an alpha shape):
  the convex hull would also hold the long slivers that join the handle's points on the axis
  to the face's rim, across the unmeasured corners of the face near the throat, where a
  linear interpolation mixes handle and rim values.
- :func:`shock_waveforms` turns force pulses and modal constants into grip and wrist
  accelerations for many strokes at once, by either method.

Notes
-----
Signs: accelerations are positive in the direction of the force on the racket (the ball's
direction of travel). Time: t = 0 at contact start; nothing happens before.

``method="kawazoe"`` (the paper's equation 2)::

    a_i(t) = S_0(t) g_ij - sum_k w_k A_Gjk |S_0(f_k)| exp(-zeta'_k w_k t) sin(w_k t),  t >= 0

with ``g_ij`` the rigid-body acceleration per newton (eq. 1), ``w_k = 2 pi f_k``; it is
``-(2 pi f_k)^2 r_ijk |S_0|`` with the paper's residue ``r_ijk = A_ijk / (2 pi f_k)``. Every mode
starts at t = 0 and the phase of the force spectrum is left out.

``method="convolution"``: each mode driven exactly by the half-sine,
``q'' + 2 zeta' w q' + w^2 q = S_0(t)``, acceleration ``A_Gjk q''``. In closed form, with
``lambda = -zeta' w + i w_d``, ``q(t) = Im[e^{lambda t} int_0^t e^{-lambda tau} S_0 dtau] / w_d``,
so after the contact every mode is ``Im(C_k e^{lambda_k t})`` and during it a few extra terms;
both are evaluated as (strokes x modes) @ (modes x samples) products, which is what makes a
sweep of thousands of strokes cheap. Without residual terms, so the direct (mass-like)
share of the modes is the truncated modal sum ``sum_k A_Gjk S_0(t)`` during contact.

The wrist uses the same model with the damping multiplied again (``zeta'' = alpha_w zeta'``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import LinearNDInterpolator
from scipy.spatial import cKDTree

from ident.model import ModalModel, ModelError
from predict.defaults import MODAL_METHODS as METHODS
from predict.impact import half_sine_spectrum
from predict.methods import Method

_CHUNK = 64  # strokes per block: keeps the (block x samples) arrays in cache


class MeasuredAreaError(ValueError):
    """An impact point outside the area the hammer test measured."""


@dataclass(frozen=True, eq=False)  # holds arrays
class FaceModes:
    """The G row of a modal model, ready to interpolate at impact points.

    Attributes
    ----------
    response : str
        The response (accelerometer) point, ``G``.
    x_i_m, y_i_m : float
        Its position.
    f_hz, zeta : ndarray (n_modes,)
        Free-free (modal-test) frequencies and damping ratios.
    points_mm : ndarray (n_points, 2)
        The measured points (x, y) used for interpolation.
    a_per_kg, phi : ndarray (n_points, n_modes)
        Modal constants ``A_Gjk`` (1/kg) and mode shapes (1/sqrt(kg)) at those points.
    layout : str
        ``"2d"`` (piecewise-linear on the Delaunay triangles of the points, those of the
        measured area) or ``"line"`` (the points lie on one line: linear along it, nothing
        off it).
    alpha_mm : float
        With ``"2d"``: the largest circumradius of a triangle of the measured area (twice the
        widest gap between neighbouring points); NaN for ``"line"``.
    """

    response: str
    x_i_m: float
    y_i_m: float
    f_hz: np.ndarray
    zeta: np.ndarray
    points_mm: np.ndarray
    a_per_kg: np.ndarray
    phi: np.ndarray
    layout: str
    _interp: object = field(default=None, repr=False, compare=False)
    alpha_mm: float = float("nan")
    _kept: object = field(default=None, repr=False, compare=False)

    @property
    def n_modes(self) -> int:
        return len(self.f_hz)

    @classmethod
    def from_model(cls, model: ModalModel, response: str = "G", *,
                   line_tol_mm: float = 1.0) -> "FaceModes":
        """Read the G row of ``model``; refuses a model without the driving point G-G.

        Parameters
        ----------
        model : ident.ModalModel
            The hammer test's model; its points give the positions (mm).
        response : str, optional
            The response (accelerometer) point whose row is read (default ``"G"``).
        line_tol_mm : float, optional
            Points all within this distance (mm) of their principal line are taken as one line
            (layout ``"line"``), else as spread over the face (``"2d"``).

        Returns
        -------
        FaceModes
            The row's modal constants and shapes at the points that have every mode's constant.

        Raises
        ------
        ident.ModelError
            The model has no driving point for ``response``, or fewer than 2 points with every
            mode's constant.

        Warns
        -----
        RuntimeWarning
            A mode's driving-point constant is not positive (its shape is set to 0, out of the
            vibration energy), or points lacking constants are left out.
        """
        driving = model.driving_point(response)  # raises ModelError when G-G is missing
        table = model.constants(response)
        shapes = model.mode_shapes(response).reindex(index=table.index)
        a_gg = table.loc[driving].to_numpy(float)
        a = table.to_numpy(float)
        phi = shapes.to_numpy(float)
        unscaled = ~np.isfinite(a_gg) | (a_gg <= 0)
        for k in np.flatnonzero(unscaled):
            column = a[:, k]
            if np.any(np.isfinite(column) & (column != 0)):
                warnings.warn(
                    f"mode {k} ({model.f_hz[k]:.1f} Hz) has driving-point constant A_{response}"
                    f"{response} = {a_gg[k]!r} <= 0: its shape cannot be scaled, so it is left "
                    "out of the vibration energy (its waveform term is kept)",
                    RuntimeWarning, stacklevel=2)
        phi = np.where(np.isfinite(phi), phi, 0.0)
        measured = np.all(np.isfinite(a), axis=1)
        if not np.all(measured):
            warnings.warn(
                f"points {list(table.index[~measured])} lack modal constants for some modes; "
                "they are left out of the interpolation", RuntimeWarning, stacklevel=2)
        ids = list(table.index[measured])
        points = np.array([[model.points[p]["x_mm"], model.points[p].get("y_mm", 0.0)]
                           for p in ids], float).reshape(-1, 2)
        a, phi = a[measured], phi[measured]
        if len(ids) < 2:
            raise ModelError(f"the model has modal constants at {len(ids)} point(s) of response "
                             f"{response!r}; at least 2 are needed to interpolate")
        centred = points - points.mean(axis=0)
        _, sv, vt = np.linalg.svd(centred, full_matrices=False)
        across = np.abs(centred @ vt[1]) if len(sv) > 1 else np.zeros(len(points))
        values = np.concatenate([np.ones((len(points), 1)), a, phi], axis=1)
        if np.max(across) <= line_tol_mm:
            layout = "line"
            direction = vt[0]
            s = centred @ direction
            order = np.argsort(s)
            interp = ("line", points.mean(axis=0), direction, s[order], values[order], line_tol_mm)
        else:
            layout = "2d"
            interp = LinearNDInterpolator(points, values, fill_value=np.nan)
        alpha_mm, kept = float("nan"), None
        if layout == "2d":
            alpha_mm, kept = _measured_triangles(points, interp.tri.simplices)
        grip = model.points[response]
        return cls(response=response, x_i_m=float(grip["x_mm"]) * 1e-3,
                   y_i_m=float(grip.get("y_mm", 0.0)) * 1e-3,
                   f_hz=np.asarray(model.f_hz, float), zeta=np.asarray(model.zeta, float),
                   points_mm=points, a_per_kg=a, phi=phi, layout=layout, _interp=interp,
                   alpha_mm=alpha_mm, _kept=kept)

    def _values(self, x_mm: np.ndarray, y_mm: np.ndarray) -> np.ndarray:
        """(n, 1 + 2 n_modes): a hull indicator (1 inside, NaN outside), A, phi."""
        width = 1 + 2 * self.n_modes
        if self.layout == "2d":
            q = np.column_stack([x_mm, y_mm])
            out = np.asarray(self._interp(q), float).reshape(len(x_mm), width)
            simplex = self._interp.tri.find_simplex(q)
            out[(simplex < 0) | ~self._kept[np.maximum(simplex, 0)]] = np.nan
            return out
        _, origin, direction, s_sorted, values, tol = self._interp
        rel = np.column_stack([x_mm, y_mm]) - origin
        s = rel @ direction
        off = np.abs(rel @ np.array([-direction[1], direction[0]]))
        out = np.full((len(x_mm), width), np.nan)
        ok = (off <= tol) & (s >= s_sorted[0] - 1e-9) & (s <= s_sorted[-1] + 1e-9)
        if np.any(ok):
            idx = np.clip(np.searchsorted(s_sorted, s[ok]) - 1, 0, len(s_sorted) - 2)
            span = s_sorted[idx + 1] - s_sorted[idx]
            w = np.where(span > 0, (s[ok] - s_sorted[idx]) / np.where(span > 0, span, 1.0), 0.0)
            w = np.clip(w, 0.0, 1.0)[:, None]
            out[ok] = (1 - w) * values[idx] + w * values[idx + 1]
        return out

    @staticmethod
    def _flat(x_mm, y_mm):
        x, y = np.broadcast_arrays(np.asarray(x_mm, float), np.asarray(y_mm, float))
        return x.ravel(), y.ravel(), x.shape

    def inside(self, x_mm, y_mm) -> np.ndarray:
        """True where the point lies in the measured area.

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
        x, y, shape = self._flat(x_mm, y_mm)
        return np.isfinite(self._values(x, y)[:, 0]).reshape(shape)

    def at(self, x_mm, y_mm) -> tuple[np.ndarray, np.ndarray]:
        """Modal constants ``A_Gjk`` (n, n_modes) and shapes ``phi_jk`` at impact points (mm).

        Raises :class:`MeasuredAreaError` naming the first point outside the measured area.

        Parameters
        ----------
        x_mm, y_mm : float or array_like
            Impact points, mm from the butt along the long axis and across it; they broadcast
            together and are flattened to n points.

        Returns
        -------
        a_per_kg : numpy.ndarray, shape (n, n_modes)
            Modal constants ``A_Gjk``, 1/kg, interpolated linearly between the measured points.
        phi : numpy.ndarray, shape (n, n_modes)
            Mode shapes ``phi_jk``, 1/sqrt(kg).
        """
        x, y, _ = self._flat(x_mm, y_mm)
        values = self._values(x, y)
        inside = np.isfinite(values[:, 0])
        if not np.all(inside):
            i = int(np.flatnonzero(~inside)[0])
            where = ("the line of its points (off-axis impacts are outside)"
                     if self.layout == "line" else
                     "the triangles between its points with a circumradius of at most "
                     f"{self.alpha_mm:.0f} mm, twice the widest gap between neighbouring points")
            raise MeasuredAreaError(
                f"impact point (x_mm={x[i]:g}, y_mm={y[i]:g}) is outside the area the modal model "
                f"measured ({len(self.points_mm)} points, x {self.points_mm[:, 0].min():g} to "
                f"{self.points_mm[:, 0].max():g} mm, y {self.points_mm[:, 1].min():g} to "
                f"{self.points_mm[:, 1].max():g} mm; the measured area is {where}); "
                "modal constants are not extrapolated"
            )
        k = self.n_modes
        return values[:, 1:1 + k], values[:, 1 + k:]


def _measured_triangles(points_mm: np.ndarray, simplices: np.ndarray) -> tuple[float, np.ndarray]:
    """The alpha of the measured area and which Delaunay triangles belong to it.

    alpha = twice the largest nearest-neighbour distance of the points: every point then
    reaches its neighbours, while a sliver that spans an unmeasured region (its circumcircle
    is far larger than the point spacing) is left out. scipy has Delaunay but no alpha shape,
    so the test is written here.
    """
    dist, _ = cKDTree(points_mm).query(points_mm, k=2)
    alpha_mm = 2.0 * float(np.max(dist[:, 1]))
    a, b, c = (points_mm[simplices[:, k]] for k in range(3))
    la, lb, lc = (np.hypot(*(u - v).T) for u, v in ((b, c), (a, c), (a, b)))
    area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = la * lb * lc / (4.0 * area)
    return alpha_mm, np.isfinite(radius) & (radius <= alpha_mm)


def _window(t_s: np.ndarray, t_end_s: float):
    """Index (a slice when possible) of the samples with 0 <= t < t_end."""
    idx = np.flatnonzero((t_s >= 0) & (t_s < t_end_s))
    if len(idx) and np.all(np.diff(idx) == 1):
        return slice(int(idx[0]), int(idx[-1]) + 1), t_s[idx]
    return idx, t_s[idx]


def shock_waveforms(t_s, peak_force_n, contact_time_s, rigid_per_n, a_per_kg, f_hz, zeta_grip,
                    zeta_wrist, *, spectrum_n_s=None, method: str = "kawazoe"):
    """Force, grip and wrist accelerations of many strokes on one time axis.

    Parameters
    ----------
    t_s : ndarray (n_samples,)
        Common time axis, t = 0 at contact start (any spacing; negative times give zeros).
    peak_force_n, contact_time_s, rigid_per_n : ndarray (n,)
        Half-sine amplitude (N) and duration (s); rigid-body acceleration per newton at the
        grip (1/kg).
    a_per_kg : ndarray (n, n_modes)
        Modal constants A_Gjk between the impact point and the grip (1/kg).
    f_hz : ndarray (n_modes,)
        The modes' natural frequencies, Hz.
    zeta_grip, zeta_wrist : ndarray (n_modes,)
        Damping ratios at the grip (hand-held) and at the wrist.
    spectrum_n_s : ndarray (n, n_modes), optional
        ``|S_0(f_k)|`` (kawazoe method); computed from the pulse when not given.
    method : ``"kawazoe"`` or ``"convolution"``
        The paper's equation 2, or each mode driven exactly by the half-sine (module notes).

    Returns
    -------
    force_n : ndarray (n, n_samples)
        The contact force, N, one row a stroke.
    grip_m_s2, wrist_m_s2 : ndarray (n, n_samples)
        The grip and wrist accelerations, m/s^2.

    Raises
    ------
    ValueError
        ``method`` is not a modal method.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    t = np.asarray(t_s, float)
    f_max = np.asarray(peak_force_n, float)
    tc = np.asarray(contact_time_s, float)
    g = np.asarray(rigid_per_n, float)
    a = np.asarray(a_per_kg, float)
    f = np.asarray(f_hz, float)
    n, n_t = len(f_max), len(t)
    omega = 2 * np.pi * f
    started = t >= 0
    force = np.zeros((n, n_t))
    grip = np.empty((n, n_t))
    wrist = np.empty((n, n_t))
    win, t_w = _window(t, float(np.max(tc)) if n else 0.0)
    # Per-mode time functions, common to every stroke: (modes x samples)
    bases = {}
    for name, zeta in (("grip", np.asarray(zeta_grip, float)), ("wrist", np.asarray(zeta_wrist, float))):
        sigma = zeta * omega
        if method == Method.KAWAZOE:
            with np.errstate(over="ignore"):
                basis = np.exp(-np.outer(sigma, np.where(started, t, 0.0))) * np.sin(np.outer(omega, t))
            bases[name] = (np.where(started, basis, 0.0), sigma)
        else:
            omega_d = omega * np.sqrt(1.0 - zeta**2)
            lam = -sigma + 1j * omega_d
            e = np.exp(np.outer(lam, np.where(started, t, 0.0)))
            e = np.where(started, e, 0.0)
            bases[name] = (np.ascontiguousarray(e.real), np.ascontiguousarray(e.imag), lam, omega_d)
    for s0 in range(0, n, _CHUNK):
        s1 = min(n, s0 + _CHUNK)
        fm, tcc, gc, ac = f_max[s0:s1], tc[s0:s1], g[s0:s1], a[s0:s1]
        phase = np.multiply.outer(np.pi / tcc, t_w)  # pi t / T_c
        inside = phase < np.pi
        force_w = np.sin(phase)
        force_w *= fm[:, None]
        force_w[~inside] = 0.0
        force[s0:s1, win] = force_w
        if method == Method.KAWAZOE:
            if spectrum_n_s is None:
                spec = half_sine_spectrum(f[None, :], fm[:, None], tcc[:, None])
            else:
                spec = np.asarray(spectrum_n_s, float)[s0:s1]
            amp = -(omega[None, :] * ac * spec)
        for name, out in (("grip", grip), ("wrist", wrist)):
            if method == Method.KAWAZOE:
                basis, _ = bases[name]
                np.matmul(amp, basis, out=out[s0:s1])
                out[s0:s1, win] += gc[:, None] * force_w
            else:
                # A_k q_k'' = Im(w e^{lambda t} I(min(t, T_c))) + A_k S_0(t) [t < T_c], with
                # w = A lambda^2 / w_d and I(u) = int_0^u e^{-lambda tau} S_0 dtau. With
                # Omega = pi / T_c and Q = F/(2i) (1/(i Omega - lambda) + 1/(i Omega + lambda)):
                #   t >= T_c: e^{lambda t} I(T_c) = -Q (1 + e^{-lambda T_c}) e^{lambda t}
                #   t <  T_c: e^{lambda t} I(t)   = P(t) - Q e^{lambda t},
                #             P(t) = F/(2i) (e^{i Omega t}/(i Omega - lambda) + e^{-i Omega t}/(i Omega + lambda))
                # The first is applied to every sample, the contact window then corrected.
                e_re, e_im, lam, omega_d = bases[name]
                big_omega = np.pi / tcc[:, None]
                lam_ = lam[None, :]
                w = ac * (lam_**2 / omega_d[None, :])
                inv_minus = 1.0 / (1j * big_omega - lam_)
                inv_plus = 1.0 / (1j * big_omega + lam_)
                half = fm[:, None] / 2j
                q = half * (inv_minus + inv_plus)
                decay_tc = np.exp(-lam_ * tcc[:, None])
                c_after = -w * q * (1.0 + decay_tc)
                # after the contact (and, corrected below, during it): Im(C e^{lambda t})
                np.matmul(c_after.imag, e_re, out=out[s0:s1])
                out[s0:s1] += c_after.real @ e_im
                if np.size(t_w):
                    d = w * q * decay_tc
                    ew_re = e_re[:, win]
                    ew_im = e_im[:, win]
                    corr = d.imag @ ew_re + d.real @ ew_im
                    upper = np.sum(w * half * inv_minus, axis=1)[:, None]
                    lower = np.sum(w * half * inv_plus, axis=1)[:, None]
                    rot = np.exp(1j * phase)
                    p_term = (upper * rot + lower * rot.conj()).imag
                    direct = np.sum(ac, axis=1)[:, None] * force_w
                    extra = np.where(inside, corr + p_term, 0.0) + direct + gc[:, None] * force_w
                    out[s0:s1, win] += extra
    return force, grip, wrist
