"""Heave, roll and pitch drift by control surface: the complete momentum balance.

The flux through the control surface S_C (:mod:`simcat.hydro.drift_control`) is the whole
horizontal balance. Vertically the fluid inside S_C also has weight, and its volume changes at
second order: with V_B the body's volume below z = 0, A_F the free surface inside S_C outside the
body's waterplane, zeta its elevation and nu the waterplane's outward normal at the hull's
waterline (time averages, complex amplitudes, a wall-sided hull at the waterline),

    F_z = [flux through S_C]_z + rho g <V_B>_2 - rho g int_{A_F} <zeta_2> dA
          + rho g <oint zeta_1 (xi . nu) dl>,

    -rho g <zeta_2> = rho |grad phi|^2 / 4 - rho omega^4 |phi|^2 / (2 g^2)   on z = 0

(Bernoulli's mean second-order elevation, with phi_z = omega^2 phi / g), the last term the strip
of free surface the moving waterline takes from A_F, and the roll and pitch moments the same
with the lever r x e_z = (r_y, -r_x, 0) about the reference point. rho g <V_B>_2 and its moment
are the still-water part of the pressure integration (its hydrostatic waterline, rotation and
second-order terms, which give Archimedes' buoyancy of the moved hull: tests/test_drift_vertical.py),
so the same convention holds: the body turns about its reference point, which has no mean
second-order displacement.
"""

from __future__ import annotations

import numpy as np

from .drift_control import _gauss, weighted_products


def _breaks(lo: float, hi: float, ends: np.ndarray, step: float) -> np.ndarray:
    """lo, hi and the waterline's vertex coordinates between them, none closer than step / 4
    to the one before (cells aligned with the hull's waterline)."""
    out = [lo]
    for e in np.unique(ends[(ends > lo) & (ends < hi)]):
        if e - out[-1] >= 0.25 * step and hi - e >= 0.25 * step:
            out.append(float(e))
    return np.array([*out, hi])


def _composite(breaks: np.ndarray, step: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on each interval of ``breaks``, cells of at most ``step``."""
    parts = [_gauss(float(a), float(b), step, order) for a, b in zip(breaks[:-1], breaks[1:], strict=True)]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def free_surface_points(lo: np.ndarray, hi: np.ndarray, step: float, segments: np.ndarray, order: int = 1
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Quadrature points (m, 3) on z = 0 and their weights (m,) [m^2] of the rectangle [lo, hi]
    (x, y) outside the polygon(s) given by ``segments`` (s, 2, 2) (the hull's waterline edges):
    cells of at most ``step`` [m] whose sides pass through the waterline's vertices (a hull's
    straight waterline sides are cell sides, not cut by them), ``order`` Gauss-Legendre points a
    side (1: the cell centres), the points inside a polygon left out."""
    x, wx = _composite(_breaks(float(lo[0]), float(hi[0]), segments[:, :, 0].ravel(), step), step, order)
    y, wy = _composite(_breaks(float(lo[1]), float(hi[1]), segments[:, :, 1].ravel(), step), step, order)
    dx = float(np.min(np.diff(x))) if len(x) > 1 else float(hi[0] - lo[0])
    dy = float(np.min(np.diff(y))) if len(y) > 1 else float(hi[1] - lo[1])
    xx, yy = np.meshgrid(x, y, indexing="ij")
    pts = np.stack([xx.ravel(), yy.ravel()], axis=1)
    weights = np.outer(wx, wy).ravel()
    inside = np.zeros(len(pts), dtype=bool)
    for (ax, ay), (bx, by) in segments:           # ray casting along +x
        if ay == by:
            continue
        cross = (ay > pts[:, 1]) != (by > pts[:, 1])
        xc = ax + (pts[:, 1] - ay) * (bx - ax) / (by - ay)
        inside ^= cross & (pts[:, 0] < xc)
    # a cell centre on or next to the hull's waterline (a field point on a panel edge) is left out
    a, b = segments[:, 0], segments[:, 1]
    ab = b - a
    t = np.clip(np.einsum("psk,sk->ps", pts[:, None, :] - a[None], ab) / np.maximum(np.sum(ab * ab, axis=1), 1e-300),
                0.0, 1.0)
    near = np.linalg.norm(a[None] + t[:, :, None] * ab[None] - pts[:, None, :], axis=2).min(axis=1) < 0.05 * min(dx, dy)
    keep = ~inside & ~near
    out = np.zeros((int(keep.sum()), 3))
    out[:, :2] = pts[keep]
    return out, weights[keep]


def vertical_quadratic(fs_points: np.ndarray, fs_areas: np.ndarray, P_fs: np.ndarray, V_fs: np.ndarray,
                       wl_points: np.ndarray, wl_lengths: np.ndarray, wl_nu: np.ndarray, P_wl: np.ndarray,
                       xi_wl: np.ndarray, wl_flare: np.ndarray, reference_point: np.ndarray, *,
                       omega: float, rho: float, g: float) -> np.ndarray:
    """Q (3, n+1, n+1): the free surface's and the moving waterline's part of the heave, roll
    and pitch balance (add the flux through S_C and the still-water part).

    Parameters
    ----------
    fs_points, fs_areas : ndarray (m, 3), (m,)
        Free-surface cells inside S_C outside the body [m, m^2].
    P_fs, V_fs : ndarray (m, n+1), (m, 3, n+1) complex
        Total potential and velocity there, per column of x = [1, X].
    wl_points, wl_lengths, wl_nu : ndarray (w, 3), (w,), (w, 3)
        The hull's waterline: segment midpoints, lengths [m], horizontal outward unit normals.
    P_wl : ndarray (w, n+1) complex
        Total potential at the waterline points.
    xi_wl : ndarray (w, 3, n+1)
        Displacement of the waterline points per unit motion.
    wl_flare : ndarray (w,)
        n_z / |n_h| of the hull at each waterline point (0 for a wall-sided hull).
    reference_point : ndarray (3,)
    omega, rho, g : float
    """
    lever = np.stack([fs_points[:, 1] - reference_point[1], -(fs_points[:, 0] - reference_point[0])], axis=1)
    weight = np.concatenate([np.ones((len(fs_points), 1)), lever], axis=1)             # (m, 3)
    fs_weight = fs_areas[:, None] * weight
    q = (rho / 4) * weighted_products(fs_weight, V_fs, V_fs)
    q -= (rho * omega ** 4 / (2 * g ** 2)) * weighted_products(fs_weight, P_fs, P_fs)
    wl_lever = np.stack([wl_points[:, 1] - reference_point[1], -(wl_points[:, 0] - reference_point[0])], axis=1)
    wl_weight = np.concatenate([np.ones((len(wl_points), 1)), wl_lever], axis=1)
    zeta = (1j * omega / g) * P_wl
    # the moved hull's section at z = 0 moves out by xi . n / |n_h| = xi . nu + flare xi_z
    normal_motion = np.einsum("wk,wkc->wc", wl_nu, xi_wl) + wl_flare[:, None] * xi_wl[:, 2, :]
    q += (rho * g / 2) * weighted_products(wl_lengths[:, None] * wl_weight, zeta, normal_motion)
    # a hull not vertical at the waterline (flare n_z / |n_h|) holds body volume between z = 0 and
    # the elevation zeta inside the free surface's columns: -(rho g / 4) |zeta|^2 n_z / |n_h| (the
    # moved hull below z = 0 is in the still-water part)
    q -= (rho * g / 4) * weighted_products((wl_lengths * wl_flare)[:, None] * wl_weight, zeta, zeta)
    return 0.5 * (q + np.conj(np.swapaxes(q, 1, 2)))
