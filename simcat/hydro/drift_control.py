"""Mean drift on each body by momentum flux through a control surface around it.

The mean force on whatever a closed surface S_C (fixed in space, from the sea floor side up to
the free surface) encloses is the momentum flux through it (time averages, complex amplitudes,
n out of the enclosed region):

    F = -(rho g / 4) sum_wl |zeta|^2 n dl + (rho / 4) sum_S |grad phi|^2 n dS
        - (rho / 2) Re sum_S grad phi conj(d phi / dn) dS,

and the moment about a fixed point likewise with r x n and r x grad phi. It holds for any
motion of the enclosed body (no motion terms: the field carries them). A surface that
encloses one body and no other gives that body's drift, in smooth fluid away from the hull's
edges, where the panel method's fields converge fast. simcat puts around each body an
axis-aligned box (its hull's extent plus a margin: the larger of twice the panel size and the
draft, at most 45 % of the clear horizontal distance to the nearest other body) closed below
the keel by the same margin (above the sea floor), panelled at the hull's median panel size or
1/12 of the shortest wave, whichever is smaller. A body whose box would overlap another's
bounding box gets no control surface (NaN).

The flux through the box is the whole horizontal momentum balance (the free surface inside the
box has a vertical normal: no horizontal force, no yaw moment). The vertical force and the roll
and pitch moments also need the weight of the fluid inside the box, whose volume changes at
second order (the mean free surface inside the box, the moving waterline, the body's displaced
volume): :mod:`simcat.hydro.drift_vertical` adds those terms in :func:`simcat.hydro.drift.
drift_operator`. :func:`control_surface_quadratic` alone gives the flux and leaves heave, roll
and pitch NaN (:data:`NAN_REASON`), never a number that is not the drift (the flux alone gave
0.0003 where the heave drift is 0.15 rho g R on a floating hemisphere).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .meshing import box_mesh

KEPT_MODES = (0, 1, 5)
"""DOFs of a body (0-based, surge, sway, yaw) that the flux through the control surface gives alone."""

NAN_REASON = ("heave, roll and pitch by control surface are NaN for a hull not wall-sided at the "
              "waterline (|n_z| >= 0.5 there), where the free-surface balance inside the surface is not "
              "made; the pressure integration gives them")
"""Why the control surface's heave, roll and pitch are NaN (stored beside the datasets)."""


@dataclass(frozen=True)
class ControlSurface:
    """Panels of a control surface: centres, outward normals, areas; its waterline segments."""

    body: int
    centres: np.ndarray
    normals: np.ndarray
    areas: np.ndarray
    wl_points: np.ndarray
    wl_normals: np.ndarray
    wl_lengths: np.ndarray


def _extent(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return vertices.min(axis=0), vertices.max(axis=0)


def control_surfaces(face_vertices: np.ndarray, owner: np.ndarray, n_bodies: int, *,
                     panel_size: float, water_depth: float,
                     margin: float | None = None) -> list[ControlSurface | None]:
    """One control surface per body (None where it cannot enclose the body alone).

    Parameters
    ----------
    face_vertices : ndarray (p, 4, 3)
        Corners of the hull panels [m].
    owner : ndarray (p,)
        Body index of each panel.
    n_bodies : int
    panel_size : float
        Panel side of the surfaces [m].
    water_depth : float
        [m] (inf for deep water).
    margin : float or None
        Clearance of the box beyond the hull's extent and below its keel [m]; None: the larger
        of twice ``panel_size`` and the draft. Either way at most 0.45 of the clear distance to
        the nearest other body. The drift does not depend on it (a check of the method).
    """
    boxes = [_extent(face_vertices[owner == b].reshape(-1, 3)) for b in range(n_bodies)]
    out: list[ControlSurface | None] = []
    for b, (lo, hi) in enumerate(boxes):
        draft = -lo[2]
        clear = max(2 * panel_size, draft) if margin is None else float(margin)
        clash = False
        for o, (lo2, hi2) in enumerate(boxes):
            if o == b:
                continue
            gap = max(lo2[0] - hi[0], lo[0] - hi2[0], lo2[1] - hi[1], lo[1] - hi2[1])
            if gap <= 0:
                clash = True
            else:
                clear = min(clear, 0.45 * gap)
        if clash:
            out.append(None)
            continue
        depth = draft + clear
        if np.isfinite(water_depth):
            depth = min(depth, 0.99 * water_depth)
        length, beam = hi[0] - lo[0] + 2 * clear, hi[1] - lo[1] + 2 * clear
        mesh = box_mesh(length=length, beam=beam, draft=depth, panel_size=panel_size)
        centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
        corners = mesh.corners + centre
        centres = mesh.translated(centre).centers
        e1 = corners[:, 1] - corners[:, 0]
        e2 = corners[:, 3] - corners[:, 0]
        cross = np.cross(e1, e2)
        areas = np.linalg.norm(cross, axis=1)
        normals = cross / areas[:, None]
        wl_p, wl_n, wl_l = [], [], []
        for f in range(len(corners)):
            ring = corners[f]
            for a in range(4):
                pa, pb = ring[a], ring[(a + 1) % 4]
                if abs(pa[2]) < 1e-9 and abs(pb[2]) < 1e-9 and np.linalg.norm(pb - pa) > 0:
                    wl_p.append(0.5 * (pa + pb))
                    wl_n.append(normals[f])
                    wl_l.append(float(np.linalg.norm(pb - pa)))
        out.append(ControlSurface(body=b, centres=centres, normals=normals, areas=areas,
                                  wl_points=np.array(wl_p), wl_normals=np.array(wl_n),
                                  wl_lengths=np.array(wl_l)))
    return out


def control_surface_quadratic(surface: ControlSurface, P_wl: np.ndarray, V: np.ndarray,
                              reference_point: np.ndarray, *, omega: float, rho: float,
                              g: float) -> np.ndarray:
    """Q (6, n+1, n+1) of one body's control surface at one heading and frequency.

    Parameters
    ----------
    surface : ControlSurface
    P_wl : ndarray (w, n+1) complex
        Potential at the surface's waterline points, per column of x = [1, X].
    V : ndarray (p, 3, n+1) complex
        Velocity at its panel centres.
    reference_point : ndarray (3,)
        Moments about this fixed point [m].

    Returns
    -------
    ndarray (6, n+1, n+1) complex
        Hermitian forms of surge, sway and yaw [N/m^2, N m/m^2 per (1, X)^2]; heave, roll and
        pitch NaN (:data:`NAN_REASON`).
    """
    q = flux_quadratic(surface, P_wl, V, reference_point, omega=omega, rho=rho, g=g)
    q[[k for k in range(6) if k not in KEPT_MODES]] = np.nan
    return q


def flux_quadratic(surface: ControlSurface, P_wl: np.ndarray, V: np.ndarray, reference_point: np.ndarray,
                   *, omega: float, rho: float, g: float) -> np.ndarray:
    """Q (6, n+1, n+1) of the momentum flux through ``surface`` alone, all six rows (heave, roll
    and pitch need :mod:`simcat.hydro.drift_vertical` beside it)."""
    r = surface.centres - reference_point
    r_wl = surface.wl_points - reference_point
    n_gen = np.concatenate([surface.normals, np.cross(r, surface.normals)], axis=1)        # (p, 6)
    wl_gen = np.concatenate([surface.wl_normals, np.cross(r_wl, surface.wl_normals)], axis=1)
    zeta = (1j * omega / g) * P_wl
    q = -(rho * g / 4) * np.einsum("w,wi,wa,wc->iac", surface.wl_lengths, wl_gen, zeta.conj(), zeta)
    q += (rho / 4) * np.einsum("p,pi,pka,pkc->iac", surface.areas, n_gen, V.conj(), V)
    vn = np.einsum("pk,pka->pa", surface.normals, V)                                     # (p, n+1)
    flux = np.concatenate([V, np.cross(r[:, :, None], V, axis=1)], axis=1)                # (p, 6, n+1)
    q += -(rho / 2) * np.einsum("p,pa,pic->iac", surface.areas, vn.conj(), flux)
    return 0.5 * (q + np.conj(np.swapaxes(q, 1, 2)))
