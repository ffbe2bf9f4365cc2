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
axis-aligned box (its hull's extent plus a margin: the larger of twice the hull's median panel
side and the draft, at most 45 % of the clear horizontal distance to the nearest other body)
closed below the keel by the same margin (above the sea floor). The field there is smooth on the
scales of the waves and of the box's distance from the hull, not of the hull's panels, so each
face of the box is integrated by a composite Gauss-Legendre rule (:func:`box_quadrature`):
:data:`SURFACE_ORDER` points a side on panels of at most 1 / :data:`SURFACE_WAVE_PANELS` of the
shortest wave and :data:`SURFACE_MARGIN_PANELS` times the margin (:func:`surface_sizes`;
``validation/drift_surface_convergence.py`` compares rules against a fine one). A body whose
box would overlap another's bounding box gets no control surface (NaN).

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

KEPT_MODES = (0, 1, 5)
"""DOFs of a body (0-based, surge, sway, yaw) that the flux through the control surface gives alone."""

NAN_REASON = ("heave, roll and pitch by control surface are NaN for a hull not wall-sided at the "
              "waterline (|n_z| >= 0.5 there), where the free-surface balance inside the surface is not "
              "made; the pressure integration gives them")
"""Why the control surface's heave, roll and pitch are NaN (stored beside the datasets)."""


SURFACE_ORDER = 4
"""Gauss-Legendre points per side of a control surface's quadrature panel."""

SURFACE_WAVE_PANELS = 2.0
"""Quadrature panels of a control surface per shortest wavelength (at least)."""

SURFACE_MARGIN_PANELS = 2.0
"""A control surface's quadrature panel is at most this many times its clearance from the hull."""

FREE_SURFACE_STEP = 2.0
"""The free-surface cells inside a control surface, in hull panel sides."""

FREE_SURFACE_ORDER = 3
"""Gauss-Legendre points per side of a free-surface cell (the points inside the hull left out)."""


@dataclass(frozen=True)
class SurfaceSizes:
    """The control surfaces' sizes [m]: the hull's panel side (their clearance), their
    quadrature panel, the free-surface cells inside them."""

    hull: float
    panel: float
    free_surface: float


def surface_sizes(areas: np.ndarray, omega: np.ndarray, depth: float, g: float, draft: float) -> SurfaceSizes:
    """The control surfaces' sizes.

    Parameters
    ----------
    areas : ndarray (p,)
        The hull's panel areas [m^2]; h is the median's square root.
    omega : ndarray (nw,)
        [rad/s]; lambda is the shortest wave's length.
    depth : float
        Water depth [m] (inf: deep water).
    g : float
        [m/s^2].
    draft : float
        The deepest hull point below z = 0 [m].

    Returns
    -------
    SurfaceSizes
        Clearance c = max(2 h, draft), a quadrature panel of at most lambda /
        :data:`SURFACE_WAVE_PANELS` and :data:`SURFACE_MARGIN_PANELS` c (the field there is
        smooth on those scales: the waves and the distance to the hull), free-surface cells
        of :data:`FREE_SURFACE_STEP` h.
    """
    from ..conventions import wavenumber as dispersion

    k_max = float(np.max(dispersion(np.asarray(omega), depth, g=g)))
    hull = float(np.sqrt(np.median(areas)))
    clear = max(2 * hull, draft)
    panel = min(2 * np.pi / k_max / SURFACE_WAVE_PANELS, SURFACE_MARGIN_PANELS * clear)
    return SurfaceSizes(hull=hull, panel=panel, free_surface=FREE_SURFACE_STEP * hull)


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
                     margin: float | None = None, order: int = 1,
                     hull_panel: float | None = None) -> list[ControlSurface | None]:
    """One control surface per body (None where it cannot enclose the body alone).

    Parameters
    ----------
    face_vertices : ndarray (p, 4, 3)
        Corners of the hull panels [m].
    owner : ndarray (p,)
        Body index of each panel.
    n_bodies : int
    panel_size : float
        Largest side of the surfaces' quadrature panels [m].
    water_depth : float
        [m] (inf for deep water).
    margin : float or None
        Clearance of the box beyond the hull's extent and below its keel [m]; None: the larger
        of twice ``hull_panel`` and the draft. Either way at most 0.45 of the clear distance to
        the nearest other body. The drift does not depend on it (a check of the method).
    order : int
        Gauss-Legendre points per panel side (1: the panel centres); the box's waterline takes
        as many per panel edge.
    hull_panel : float or None
        The hull's panel side [m] that sets the default margin (default ``panel_size``).
    """
    hull_panel = panel_size if hull_panel is None else hull_panel
    boxes = [_extent(face_vertices[owner == b].reshape(-1, 3)) for b in range(n_bodies)]
    out: list[ControlSurface | None] = []
    for b, (lo, hi) in enumerate(boxes):
        draft = -lo[2]
        clear = max(2 * hull_panel, draft) if margin is None else float(margin)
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
        x = (lo[0] - clear, hi[0] + clear)
        y = (lo[1] - clear, hi[1] + clear)
        out.append(box_quadrature(b, x, y, depth, panel_size, order))
    return out


def _gauss(a: float, b: float, panel: float, order: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Gauss-Legendre nodes and weights on [a, b], ceil((b - a) / panel) equal parts."""
    parts = max(1, int(np.ceil((b - a) / panel - 1e-9)))
    t, w = np.polynomial.legendre.leggauss(order)
    h = (b - a) / parts
    left = a + h * np.arange(parts)
    nodes = (left[:, None] + 0.5 * h * (t[None, :] + 1.0)).ravel()
    return nodes, np.tile(0.5 * h * w, parts)


def box_quadrature(body: int, x: tuple[float, float], y: tuple[float, float], depth: float,
                   panel: float, order: int) -> ControlSurface:
    """The quadrature of an axis-aligned box from z = -depth up to z = 0 (no lid).

    Parameters
    ----------
    body : int
    x, y : (float, float)
        The box's extent in plan [m].
    depth : float
        [m] below z = 0.
    panel : float
        Largest quadrature panel side [m].
    order : int
        Gauss-Legendre points per panel side.

    Returns
    -------
    ControlSurface
        Its points, outward normals and weights [m^2] (the box's bottom and four sides), and its
        waterline (the sides' edges on z = 0: points, normals, weights [m]).
    """
    gx, wx = _gauss(x[0], x[1], panel, order)
    gy, wy = _gauss(y[0], y[1], panel, order)
    gz, wz = _gauss(-depth, 0.0, panel, order)
    pts, nrm, wts, wl_p, wl_n, wl_w = [], [], [], [], [], []

    def face(points: np.ndarray, normal: np.ndarray, weights: np.ndarray) -> None:
        pts.append(points)
        nrm.append(np.broadcast_to(normal, points.shape))
        wts.append(weights)

    X, Y = np.meshgrid(gx, gy, indexing="ij")
    face(np.stack([X.ravel(), Y.ravel(), np.full(X.size, -depth)], axis=1), np.array([0.0, 0.0, -1.0]),
         np.outer(wx, wy).ravel())
    for k, (along, w_along, ends) in enumerate(((gy, wy, x), (gx, wx, y))):
        A, Z = np.meshgrid(along, gz, indexing="ij")
        for end, side in zip(ends, (-1.0, 1.0), strict=True):
            normal = np.zeros(3)
            normal[k] = side
            p = np.empty((A.size, 3))
            p[:, k], p[:, 1 - k], p[:, 2] = end, A.ravel(), Z.ravel()
            face(p, normal, np.outer(w_along, wz).ravel())
            q = np.zeros((len(along), 3))
            q[:, k], q[:, 1 - k] = end, along
            wl_p.append(q)
            wl_n.append(np.broadcast_to(normal, q.shape))
            wl_w.append(w_along)
    return ControlSurface(body=body, centres=np.concatenate(pts), normals=np.concatenate(nrm),
                          areas=np.concatenate(wts), wl_points=np.concatenate(wl_p),
                          wl_normals=np.concatenate(wl_n), wl_lengths=np.concatenate(wl_w))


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


def weighted_products(weight: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """sum over points p (and components k) of weight[p, i] conj(left[p, k, a]) right[p, k, c].

    One matrix product (BLAS) instead of an ``einsum`` over four indices.

    Parameters
    ----------
    weight : ndarray (p, m)
        Quadrature weights times the generalised normals.
    left, right : ndarray (p, a) or (p, k, a), (p, c) or (p, k, c)
        Fields per column of x = [1, X].

    Returns
    -------
    ndarray (m, a, c) complex
    """
    if left.ndim == 2:
        left, right = left[:, None, :], right[:, None, :]
    p, k, a = left.shape
    m = weight.shape[1]
    lhs = (weight[:, None, :, None] * left.conj()[:, :, None, :]).reshape(p * k, m * a)
    return (lhs.T @ right.reshape(p * k, -1)).reshape(m, a, -1)


def flux_quadratic(surface: ControlSurface, P_wl: np.ndarray, V: np.ndarray, reference_point: np.ndarray,
                   *, omega: float, rho: float, g: float) -> np.ndarray:
    """Q (6, n+1, n+1) of the momentum flux through ``surface`` alone, all six rows (heave, roll
    and pitch need :mod:`simcat.hydro.drift_vertical` beside it)."""
    r = surface.centres - reference_point
    r_wl = surface.wl_points - reference_point
    n_gen = np.concatenate([surface.normals, np.cross(r, surface.normals)], axis=1)        # (p, 6)
    wl_gen = np.concatenate([surface.wl_normals, np.cross(r_wl, surface.wl_normals)], axis=1)
    zeta = (1j * omega / g) * P_wl
    q = -(rho * g / 4) * weighted_products(surface.wl_lengths[:, None] * wl_gen, zeta, zeta)
    q += (rho / 4) * weighted_products(surface.areas[:, None] * n_gen, V, V)
    vn = np.einsum("pk,pka->pa", surface.normals, V)                                     # (p, n+1)
    flux = np.concatenate([V, np.cross(r[:, :, None], V, axis=1)], axis=1)                # (p, 6, n+1)
    p, m = flux.shape[0], flux.shape[2]
    weighted = (surface.areas[:, None] * vn.conj()).T                                    # (n+1, p)
    q += -(rho / 2) * np.swapaxes((weighted @ flux.reshape(p, 6 * m)).reshape(m, 6, m), 0, 1)
    return 0.5 * (q + np.conj(np.swapaxes(q, 1, 2)))


def hull_control_surfaces(plain, owner: np.ndarray, n_bodies: int, areas: np.ndarray, omega: np.ndarray,
                          depth: float, g: float, wanted: bool) -> tuple:
    """(:class:`simcat.hydro.drift_control.SurfaceSizes`, the control surfaces (none unless
    ``wanted``)) of the hull mesh ``plain`` for the waves of ``omega`` [rad/s]."""
    verts = np.asarray(plain.vertices)[np.asarray(plain.faces)]
    sizes = surface_sizes(areas, omega, depth, g, float(-verts[..., 2].min()))
    if not wanted:
        return sizes, []
    return sizes, control_surfaces(verts, owner, n_bodies, panel_size=sizes.panel, order=SURFACE_ORDER,
                                   hull_panel=sizes.hull, water_depth=depth)


def plan_extents(surfaces: list) -> tuple:
    """(x0, x1, y0, y1) [m] of each control surface box (its side panels' centres lie on its
    sides), None for a body without one."""
    return tuple(None if c is None else (float(c.centres[:, 0].min()), float(c.centres[:, 0].max()),
                                         float(c.centres[:, 1].min()), float(c.centres[:, 1].max()))
                 for c in surfaces)
