"""Mean (second-order) wave drift: near-field pressure integration on each body, far field.

The mean drift is quadratic in the first-order solution, and the first-order solution of N
coupled bodies is linear in the vector of unknowns ``x = [1, X_1, ..., X_n]`` (the unit
incident wave and the n rigid-body motion amplitudes, per unit wave amplitude): the total
potential is ``phi = phi_I + phi_D + sum_j X_j phi_j`` with ``phi_j`` Capytaine's (3.0)
radiation potential per unit motion amplitude of DOF j (its boundary condition is
-i omega dof . n). So for every heading, frequency and DOF i the
mean drift is a Hermitian form

    F_i(omega, beta) = x^H Q_i(omega, beta) x        [N/m^2, N m/m^2]

and :func:`drift_operator` builds ``Q`` once, right after the BEM, from the panel fields of the
same problems (no problem is solved twice); the frequency-domain stage then gets the drift of
any RAO (with connectors, moorings, variants) by :func:`mean_drift`, with no BEM work.

``Q`` sums Pinkster's (1980) near-field terms on each body b (time averages of products of
complex amplitudes a, b: Re(a conj(b)) / 2; N = (n, r x n) the generalised normal of the six
DOFs, n out of the hull into the fluid, r from the body's reference point at its mean position):

I    waterline:  -(rho g / 4) sum_wl |zeta_r|^2 N dl,  zeta_r = (i omega / g) phi - xi_z
II   velocity:   +(rho / 4) sum_S |grad phi|^2 N dS
III  motion x pressure gradient:  +(rho / 2) Re sum_S (xi . conj(-i omega grad phi)) N dS
IV   rotation x first-order force:  Re(alpha x conj(F1)) / 2 for the force,
     Re(alpha x conj(M1) + X x conj(F1)) / 2 for the moment (about the fixed mean reference
     point: the last part is the lever of the first-order translation),

with xi = X + alpha x r the displacement of a hull point and F1, M1 the first-order pressure
force and moment on the mean hull (the first-order pressure p1 = i omega rho phi - rho g xi_z
integrated on the same panels). For a free body Pinkster's term is alpha x (M x''_G); with
connectors that is not a fluid force, hence the pressure force here.

V    hydrostatic second order (:func:`_static_quadratic`): the still-water pressure p0 = -rho g z
     on the hull rotated to second order (H = (alpha x)^2 / 2) and at the second-order
     displacement H a, H F0 + rho g sum (H a)_z n dS for the force, H M0 + X x (alpha x F0) +
     rho g sum (H a)_z (a x n) dS for the moment (F0, M0: the buoyancy and its moment). With
     term IV these make the rotation term alpha x (true first-order force, buoyancy rotated
     with the body). Their horizontal parts are not zero (rho g V alpha_6 (alpha_4, alpha_5)
     in the force): without them the surge, sway and yaw of coupled rotations (roll or pitch
     with yaw) were wrong by O(1) and did not converge. All six rows are kept: the heave, roll
     and pitch rows depend on the reference point, and take the body turning about its
     reference point with no mean second-order displacement of that point (the body held at its
     mean position; global axes, moments about the reference point's mean position).

Panel evaluation. Velocities at the panel centres from the gradient of the source
distribution (Capytaine's Green function, ``early_dot_product=False``) plus the jump term
sigma n / 2 of the panel's own source; the incident wave's own potential and velocity
analytically. The hull's gradient is the BEM's own: its matrix build keeps the gradient whose
normal component is K, and each frequency's is applied to its problems' sources right after
their solve (:mod:`simcat.hydro.hull_gradient`; the hull's gradient is evaluated here only
when it was not kept). One evaluation of the Green function per frequency for the waterline
and control-surface points, from the reference part of a symmetric mesh only, applied to every
problem of the frequency at once (:mod:`simcat.hydro.drift_fields`). The waterline term takes
the potential at the midpoint of each hull panel edge lying on z = 0 (the source
distribution's single layer is continuous there), times that edge's length, with the panel's
normal. On a smooth hull (a hemisphere) every motion converges
as O(h). At a sharp bilge the velocity is singular (~ r^(-1/3) at a 270 deg edge): the
|grad phi|^2 term at the panel centres converges as h^(1/3) only, worst for heave (whose flow
turns round the bilge), so a box or a truncated cylinder needs panels graded towards its
bilge (``hydro.meshing``'s ``grading = "cosine"``), or the control-surface forms
(:mod:`simcat.hydro.drift_control` for the flux,
:mod:`simcat.hydro.drift_vertical` for the free surface inside the surface, which heave, roll
and pitch need), built in the same pass, which converge fast. ``validation/drift_near_far.py``
prints both against the far field at two meshes, ``validation/drift_convergence.py`` all six
DOFs of free bodies on three meshes. ``drift_operator(edge_quadrature=True)`` integrates the
velocity terms on the panels next to sharp edges by a singular fit (:mod:`simcat.hydro.drift_edges`);
it is off by default: measured, it over-corrects on every hull tried
(``validation/drift_edge_quadrature.py``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from ..conventions import wavenumber as dispersion
from . import drift_control, drift_fields
from .drift_control import (
    NAN_REASON,
    control_surface_quadratic,
    flux_quadratic,
    hull_control_surfaces,
    plan_extents,
    weighted_products,
)
from .drift_edges import EdgeRule, mesh_edge_rule, panel_average, squared_velocity
from .drift_far import FAR_FIELD_KH, FAR_FIELD_NAN_REASON, design_drift, far_field_drift, far_field_valid
from .drift_vertical import free_surface_points, vertical_quadratic
from .hull_gradient import kept_columns

log = logging.getLogger(__name__)

__all__ = ["FAR_FIELD_KH", "FAR_FIELD_NAN_REASON", "DriftOperator", "design_drift", "drift_operator",
           "far_field_drift", "far_field_valid", "kochin_theta", "mean_drift"]

THETA_STEP_DEG = 2.0
"""Angular step of the Kochin functions [deg] (0 and 360 deg are grid points)."""

_LEVI = np.zeros((3, 3, 3))
_LEVI[0, 1, 2] = _LEVI[1, 2, 0] = _LEVI[2, 0, 1] = 1.0
_LEVI[0, 2, 1] = _LEVI[2, 1, 0] = _LEVI[1, 0, 2] = -1.0


@dataclass(frozen=True)
class DriftOperator:
    """The mean drift as Hermitian forms in ``x = [1, X]``, and the Kochin functions.

    Attributes
    ----------
    quadratic : ndarray (nb, nw, n, n + 1, n + 1) complex
        Q_i(omega, beta), Hermitian in its last two axes: the mean drift on DOF i is
        ``Re(x^H Q_i x)`` [N/m^2, N m/m^2] with x per unit wave amplitude (X in m/m, rad/m).
    theta : ndarray (nt,)
        Directions of the Kochin functions [rad], a uniform grid wider than [0, 2 pi].
    kochin_diffraction : ndarray (nb, nw, nt) complex
        Capytaine's Kochin function of the diffraction problems.
    kochin_radiation : ndarray (nw, n, nt) complex
        Capytaine's Kochin function of the radiation problems (per unit motion).
    wavenumber : ndarray (nw,)
        [rad/m].
    control_surface : ndarray (nb, nw, n, n + 1, n + 1) complex or None
        The same forms by momentum flux through a control surface around each body
        (:mod:`simcat.hydro.drift_control`), heave, roll and pitch with the free surface inside
        it (:mod:`simcat.hydro.drift_vertical`); those three NaN for a hull not wall-sided at
        the waterline (:data:`simcat.hydro.drift_control.NAN_REASON`), all six NaN for a body
        that has none.
    lid_force : ndarray (nb, nw, 3, n + 1, n + 1) complex or None
        With a gap lid of eps > 0: the lid's mean horizontal force on the fluid and its yaw
        moment about the global z axis (:mod:`simcat.hydro.drift_direct`), added to the far
        field so that it is the hulls' total.
    control_extents : tuple of (x0, x1, y0, y1) or None
        Each body's control surface box in plan [m] (None where it has none).
    """

    quadratic: np.ndarray
    theta: np.ndarray
    kochin_diffraction: np.ndarray
    kochin_radiation: np.ndarray
    wavenumber: np.ndarray
    control_surface: np.ndarray | None = None
    lid_force: np.ndarray | None = None
    control_extents: tuple = ()


def kochin_theta(step_deg: float = THETA_STEP_DEG) -> np.ndarray:
    """Uniform directions from -90 to 450 deg [rad], 0 and 360 deg on the grid."""
    n = int(round(360.0 / step_deg))
    k = np.arange(-n // 4, n + n // 4 + 1)
    return np.deg2rad(k * step_deg)


def _owner_and_reference(body) -> tuple[np.ndarray, list[str]]:
    """Index of the simcat body of each hull panel, from the face-wise surge fields."""
    surge = [d for d in body.dofs if d.endswith("__Surge")]
    owner = np.full(body.mesh.nb_faces, -1)
    for i, d in enumerate(surge):
        owner[np.abs(np.asarray(body.dofs[d])[:, 0]) > 0.5] = i
    return owner, [d.removesuffix("__Surge") for d in surge]


def _waterline(mesh, *, tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edges of hull panels on z = 0: panel index, edge midpoint (m, 3), edge length (m,)."""
    plain = mesh.merged() if hasattr(mesh, "merged") else mesh
    verts, faces = np.asarray(plain.vertices), np.asarray(plain.faces)
    index, mids, lengths = [], [], []
    for f, face in enumerate(faces):
        ring = list(dict.fromkeys(int(v) for v in face))  # a triangle repeats a vertex
        for a, b in zip(ring, ring[1:] + ring[:1], strict=True):
            pa, pb = verts[a], verts[b]
            if abs(pa[2]) < tol and abs(pb[2]) < tol:
                index.append(f)
                mids.append(0.5 * (pa + pb))
                lengths.append(float(np.linalg.norm(pb - pa)))
    return np.array(index, dtype=int), np.array(mids).reshape(-1, 3), np.array(lengths)


def _fields(solver, results: list, points_mesh, wl_points: np.ndarray, n_hull: int):
    """Potential and velocity at the hull panel centres, potential at the waterline points, of
    the problems ``results`` (all at one frequency, same body): arrays (p, r), (p, 3, r), (w, r)."""
    return _frequency_fields(solver, results, points_mesh, wl_points, n_hull, np.zeros((0, 3)))[:3]


def _frequency_fields(solver, results: list, points_mesh, wl_points: np.ndarray, n_hull: int,
                      cs_points: np.ndarray, kept: tuple | None = None) -> tuple[np.ndarray, ...]:
    """:func:`_fields` and :func:`_fields_at_points` of one frequency from one evaluation of the
    Green function for all the points (:func:`simcat.hydro.drift_fields.green_fields`: the
    mesh's symmetries, every problem at once): hull potential (p, r), velocity (p, 3, r),
    waterline potential (w, r), control-surface potential (c, r) and velocity (c, 3, r).
    ``kept``: (results, hull velocity (p, 3, r')) of this frequency from the BEM's own build
    (:mod:`simcat.hydro.hull_gradient`); the hull's points are then not evaluated."""
    body = results[0].body
    pb = results[0]
    gf = dict(free_surface=pb.free_surface, water_depth=pb.water_depth, wavenumber=pb.encounter_wavenumber)
    sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)        # (faces + lid, r)
    centres = np.asarray(points_mesh.faces_centers)[:n_hull]
    normals = np.asarray(points_mesh.faces_normals)[:n_hull]
    potential = np.stack([np.asarray(r.potential)[:n_hull] for r in results], axis=-1)
    wl_points = np.asarray(wl_points, dtype=float).reshape(-1, 3)
    cs_points = np.asarray(cs_points, dtype=float).reshape(-1, 3)
    columns = kept_columns(kept, results, n_hull)
    hull = np.zeros((0, 3)) if columns is not None else centres
    phi, grad = drift_fields.green_fields(solver.engine.green_function, sigma,
                                          np.concatenate([hull, wl_points, cs_points]),
                                          body.mesh_including_lid, gf)
    if columns is not None and kept is not None:
        velocity = kept[1][:, :, columns]       # the BEM build's gradient: the jump included
    else:
        # the jump of the normal derivative across a panel's own source: + sigma / 2 on the fluid side
        velocity = grad[:n_hull] + 0.5 * normals[:, :, None] * sigma[:n_hull, None, :]
    h, n_wl = len(hull), len(wl_points)
    return (potential, velocity, phi[h:h + n_wl], phi[h + n_wl:], grad[h + n_wl:])


def _fields_at_points(solver, results: list, points: np.ndarray):
    """Potential (p, r) and velocity (p, 3, r) at points in the fluid, off the hull."""
    pb = results[0]
    gf = dict(free_surface=pb.free_surface, water_depth=pb.water_depth, wavenumber=pb.encounter_wavenumber)
    sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)
    return drift_fields.green_fields(solver.engine.green_function, sigma, points, pb.body.mesh_including_lid, gf)


def drift_operator(solver, results: list, *, omega: np.ndarray, heading: np.ndarray,
                   reference_points: np.ndarray, rho: float, g: float,
                   control_surface: bool = True, surface_omega: np.ndarray | None = None,
                   edge_quadrature: bool = False,
                   hull_velocity: dict | None = None) -> DriftOperator:
    """Build the :class:`DriftOperator` from solved Capytaine problems (with their sources).

    Parameters
    ----------
    solver : capytaine.BEMSolver
        The solver that solved ``results`` (its Green function evaluates the panel fields).
    results : list
        Radiation problems of every DOF and diffraction problems of every heading at every
        frequency of ``omega`` (others, e.g. omega = inf, are ignored), solved with the
        indirect method and ``keep_details=True``, all on the same body.
    omega : ndarray (nw,)
        [rad/s].
    heading : ndarray (nb,)
        [rad].
    reference_points : ndarray (N, 3)
        Each body's reference point, global frame [m], in the body order of the DOFs.
    rho, g : float
        [kg/m^3], [m/s^2].
    control_surface : bool
        Also build the control-surface forms (:mod:`simcat.hydro.drift_control`).
    surface_omega : ndarray, optional
        [rad/s] the frequencies whose shortest wave sets the control surfaces' quadrature
        (default ``omega``): a block of a case's frequencies passes all of them, so that each
        frequency's forms do not depend on the block it is built in.
    edge_quadrature : bool
        The velocity terms next to sharp edges by :mod:`simcat.hydro.drift_edges` (else midpoint).
    hull_velocity : dict, optional
        omega -> (results, hull velocity) of :func:`simcat.hydro.hull_gradient.solve_keeping_velocity`
        (a frequency not in it has its hull's gradient evaluated here; equal to round-off).

    Returns
    -------
    DriftOperator
    """
    from capytaine.bem.airy_waves import airy_waves_potential, airy_waves_velocity

    body = results[0].body
    cpt_dofs = list(body.dofs)
    n, nw, nb = len(cpt_dofs), len(omega), len(heading)
    owner, names = _owner_and_reference(body)
    if n != 6 * len(names):
        raise ValueError(f"mean drift needs six rigid DOFs per body (got {n} DOFs for {len(names)} bodies)")
    mesh, n_hull = body.mesh, int(body.mesh.nb_faces)
    plain, centres = _merged(mesh)
    normals, areas = np.asarray(plain.faces_normals), np.asarray(plain.faces_areas)
    wl_face, wl_mid, wl_len = _waterline(mesh)
    edges = mesh_edge_rule(plain) if edge_quadrature else None
    theta = kochin_theta()
    by_omega = _group_problems(results, omega, heading)
    Q = np.zeros((nb, nw, n, n + 1, n + 1), dtype=complex)
    H_dif, H_rad = np.zeros((nb, nw, theta.size), dtype=complex), np.zeros((nw, n, theta.size), dtype=complex)
    # geometry of the rigid-body displacement xi = X + alpha x r on each panel / waterline point
    refs = np.asarray(reference_points, dtype=float)
    arm, gen_normal, wl_normal, xi, xi_wl = _kinematics(centres, normals, wl_mid, wl_face, owner, refs, n)
    # control surfaces around each body: Gauss points sized by the waves and the margin
    wave_omega = omega if surface_omega is None else surface_omega
    sizes, surfaces = hull_control_surfaces(plain, owner, n // 6, areas, wave_omega, body_depth(results[0]), g,
                                            control_surface)
    wl_owner = owner[wl_face]
    hull_wl = _HullWaterline(mid=wl_mid, length=wl_len, owner=wl_owner, normal=normals[wl_face], xi=xi_wl)
    free, walled = _free_surfaces(surfaces, mesh, hull_wl, wl_face, sizes.free_surface)
    cs_points = [np.concatenate([c.centres, c.wl_points, free[c.body][0]]) for c in surfaces if c is not None]
    cs_all = np.concatenate(cs_points) if cs_points else np.zeros((0, 3))
    Q_cs = np.full((nb, nw, n, n + 1, n + 1), np.nan, dtype=complex)
    static = _static_quadratic(owner, arm, centres[:, 2], normals, areas, n, rho=rho, g=g)
    still = static + _pinkster(*_still_fields(n_hull, len(wl_mid), n), xi, xi_wl, owner, wl_owner, gen_normal,
                               wl_normal, normals, areas, wl_len, omega=1.0, rho=rho, g=g)
    for k in range(nw):
        slot = by_omega.get(k)
        if slot is None or len(slot["rad"]) != n or len(slot["dif"]) != nb:
            raise RuntimeError(f"drift: missing problems at omega = {omega[k]} rad/s")
        w = float(omega[k])
        rad = [slot["rad"][d] for d in cpt_dofs]
        dif = [slot["dif"][m] for m in range(nb)]
        kept = (hull_velocity or {}).get(w)
        phi, vel, phi_wl, cs_phi, cs_vel = _frequency_fields(solver, rad + dif, mesh, wl_mid, n_hull, cs_all, kept)
        kochin = drift_fields.kochin_functions(rad + dif, theta)     # every problem at once
        H_rad[k], H_dif[:, k] = kochin[:n], kochin[n:]
        for m, r in enumerate(dif):
            inc_phi = airy_waves_potential(centres, r)
            inc_vel = airy_waves_velocity(centres, r)
            inc_wl = airy_waves_potential(wl_mid, r) if len(wl_mid) else np.zeros(0, complex)
            # columns: the wave (incident + diffracted), then phi_j per unit motion X_j
            P = np.concatenate([(phi[:, n + m] + inc_phi)[:, None], phi[:, :n]], axis=1)
            V = np.concatenate([(vel[:, :, n + m] + inc_vel)[:, :, None], vel[:, :, :n]], axis=2)
            W = np.concatenate([(phi_wl[:, n + m] + inc_wl)[:, None], phi_wl[:, :n]], axis=1)
            Q[m, k] = _pinkster(P, V, W, xi, xi_wl, owner, owner[wl_face], gen_normal, wl_normal,
                                normals, areas, wl_len, omega=w, rho=rho, g=g, edges=edges)
            Q[m, k] += static
            if surfaces:
                Q_cs[m, k] = _surface_forms(surfaces, free, walled, still, hull_wl, cs_all, cs_phi, cs_vel, W, r,
                                            m, refs, omega=w, rho=rho, g=g)
    return DriftOperator(quadratic=Q, theta=theta, kochin_diffraction=H_dif, kochin_radiation=H_rad,
                         wavenumber=np.asarray(dispersion(omega, body_depth(results[0]), g=g)),
                         control_surface=Q_cs if control_surface else None, control_extents=plan_extents(surfaces))


def _waterline_segments(mesh, wl_face: np.ndarray, wl_mid: np.ndarray, wl_len: np.ndarray,
                        wl_owner: np.ndarray, body: int) -> np.ndarray:
    """The hull waterline edges of ``body`` as (s, 2, 2) x-y segments (from midpoints, lengths
    and the panels' normals: each edge lies along e_z x n)."""
    plain = mesh.merged() if hasattr(mesh, "merged") else mesh
    normals = np.asarray(plain.faces_normals)[wl_face[wl_owner == body]]
    tangent = np.cross([0.0, 0.0, 1.0], normals)[:, :2]
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1), 1e-12)[:, None]
    half = 0.5 * wl_len[wl_owner == body][:, None] * tangent
    mid = wl_mid[wl_owner == body][:, :2]
    return np.stack([mid - half, mid + half], axis=1)


def _merged(mesh) -> tuple:
    """(the mesh merged into one, its panel centres): the face order must stay the mesh's."""
    plain = mesh.merged() if hasattr(mesh, "merged") else mesh
    centres = np.asarray(plain.faces_centers)
    if not np.allclose(centres, np.asarray(mesh.faces_centers)):
        raise RuntimeError("the merged mesh does not keep the face order")
    return plain, centres


def _kinematics(centres: np.ndarray, normals: np.ndarray, wl_mid: np.ndarray, wl_face: np.ndarray,
                owner: np.ndarray, refs: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
    """Arms (p, 3) from each body's reference point, generalised normals of the panels (p, 6) and
    of the waterline points (w, 6), displacements per unit motion (p, 3, n+1), (w, 3, n+1)."""
    arm = centres - refs[np.clip(owner, 0, None)]
    wl_arm = wl_mid - refs[np.clip(owner[wl_face], 0, None)]
    gen_normal = np.concatenate([normals, np.cross(arm, normals)], axis=1)
    wl_normal = np.concatenate([normals[wl_face], np.cross(wl_arm, normals[wl_face])], axis=1)
    return arm, gen_normal, wl_normal, _displacement(owner, arm, n), _displacement(owner[wl_face], wl_arm, n)


def _still_fields(n_hull: int, n_wl: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero potential, velocity and waterline potential: the pressure integration in still water
    (its hydrostatic parts: rho g <V_B>_2 and its moment with :func:`_static_quadratic`)."""
    return (np.zeros((n_hull, n + 1), complex), np.zeros((n_hull, 3, n + 1), complex),
            np.zeros((n_wl, n + 1), complex))


def _group_problems(results: list, omega: np.ndarray, heading: np.ndarray) -> dict[int, dict]:
    """The solved problems by frequency index: {"rad": {dof: result}, "dif": {heading index: result}}."""
    w_index = {float(w): i for i, w in enumerate(omega)}
    b_index = {float(b): i for i, b in enumerate(heading)}
    by_omega: dict[int, dict] = {}
    for res in results:
        w = float(res.omega)
        if w not in w_index:
            continue
        slot = by_omega.setdefault(w_index[w], {"rad": {}, "dif": {}})
        if hasattr(res, "radiating_dof"):
            slot["rad"][res.radiating_dof] = res
        else:
            slot["dif"][b_index[float(res.wave_direction)]] = res
    return by_omega


@dataclass(frozen=True)
class _HullWaterline:
    """The hull's waterline points: midpoints (w, 3), lengths (w,), body (w,), panel normals
    (w, 3), displacement per unit motion (w, 3, n+1)."""

    mid: np.ndarray
    length: np.ndarray
    owner: np.ndarray
    normal: np.ndarray
    xi: np.ndarray

    @property
    def nu(self) -> np.ndarray:
        """Horizontal outward unit normals (w, 3)."""
        h = self.normal * [1.0, 1.0, 0.0]
        return h / np.maximum(np.linalg.norm(h, axis=1), 1e-12)[:, None]

    @property
    def flare(self) -> np.ndarray:
        """n_z / |n_h| (w,)."""
        return self.normal[:, 2] / np.maximum(np.linalg.norm(self.normal[:, :2], axis=1), 1e-12)


def _free_surfaces(surfaces: list, mesh, wl: _HullWaterline, wl_face: np.ndarray, step: float
                   ) -> tuple[dict[int, tuple[np.ndarray, np.ndarray]], dict[int, bool]]:
    """Free-surface cells (side ``step`` [m]) inside each control surface (outside its body), and
    whether the body is wall-sided at the waterline (else its heave, roll and pitch by control
    surface are NaN)."""
    free = {c.body: free_surface_points(c.centres.min(axis=0), c.centres.max(axis=0), step,
                                        _waterline_segments(mesh, wl_face, wl.mid, wl.length, wl.owner, c.body),
                                        order=drift_control.FREE_SURFACE_ORDER)
            for c in surfaces if c is not None}
    walled = {b: bool(np.all(np.abs(wl.normal[wl.owner == b, 2]) < 0.5)) for b in free}
    for b in (b for b, ok in walled.items() if not ok):
        log.info("drift of body %d by control surface: %s", b, NAN_REASON)
    return free, walled


def _surface_forms(surfaces: list, free: dict, walled: dict, still: np.ndarray, wl: _HullWaterline,
                   cs_all: np.ndarray, cs_phi: np.ndarray, cs_vel: np.ndarray, W: np.ndarray, problem,
                   m: int, refs: np.ndarray, *, omega: float, rho: float, g: float) -> np.ndarray:
    """Q (n, n+1, n+1) by control surface of one heading and frequency (NaN where none)."""
    from capytaine.bem.airy_waves import airy_waves_potential, airy_waves_velocity

    n = still.shape[0]
    out = np.full((n, n + 1, n + 1), np.nan, dtype=complex)
    start = 0
    for c in surfaces:
        if c is None:
            continue
        fs, fs_area = free[c.body]
        npts = len(c.centres) + len(c.wl_points) + len(fs)
        pts = cs_all[start:start + npts]
        ph, ve = cs_phi[start:start + npts], cs_vel[start:start + npts]
        start += npts
        inc_p = airy_waves_potential(pts, problem)
        inc_v = airy_waves_velocity(pts, problem)
        PP = np.concatenate([(ph[:, n + m] + inc_p)[:, None], ph[:, :n]], axis=1)
        VV = np.concatenate([(ve[:, :, n + m] + inc_v)[:, :, None], ve[:, :, :n]], axis=2)
        nc, nw_c = len(c.centres), len(c.wl_points)
        out[6 * c.body:6 * c.body + 6] = control_surface_quadratic(c, PP[nc:nc + nw_c], VV[:nc], refs[c.body],
                                                                   omega=omega, rho=rho, g=g)
        if walled[c.body]:
            on = wl.owner == c.body
            vert = flux_quadratic(c, PP[nc:nc + nw_c], VV[:nc], refs[c.body], omega=omega, rho=rho, g=g)[2:5]
            vert += still[6 * c.body + 2:6 * c.body + 5]
            vert += vertical_quadratic(fs, fs_area, PP[nc + nw_c:], VV[nc + nw_c:], wl.mid[on], wl.length[on],
                                       wl.nu[on], W[on], wl.xi[on], wl.flare[on], refs[c.body],
                                       omega=omega, rho=rho, g=g)
            out[6 * c.body + 2:6 * c.body + 5] = vert
    return out


def body_depth(result) -> float:
    """Water depth of a Capytaine problem [m] (inf for deep water)."""
    return float(result.water_depth)


def _displacement(owner: np.ndarray, arm: np.ndarray, n: int) -> np.ndarray:
    """xi (p, 3, n + 1): displacement of points per unit motion of each DOF (column 0: none)."""
    p = len(owner)
    xi = np.zeros((p, 3, n + 1))
    rows = np.flatnonzero(owner >= 0)
    first = 1 + 6 * np.asarray(owner)[rows]
    for k in range(3):
        xi[rows, k, first + k] = 1.0
        # e_k x arm, exactly as the cross product of each row
        xi[rows, :, first + 3 + k] = np.cross(np.eye(3)[k][None, :], arm[rows])
    return xi


def _rotation_second_order(v: np.ndarray) -> np.ndarray:
    """B (3, 3, 3) with (H v)_i = sum_jk B[i, j, k] alpha_j alpha_k, H = (alpha x)^2 / 2 the
    second-order part of the rotation matrix: H v = (alpha (alpha . v) - |alpha|^2 v) / 2."""
    eye = np.eye(3)
    return 0.5 * (np.einsum("ij,k->ijk", eye, v) - np.einsum("jk,i->ijk", eye, v))


def _static_quadratic(owner: np.ndarray, arm: np.ndarray, z0: np.ndarray, normals: np.ndarray,
                      areas: np.ndarray, n: int, *, rho: float, g: float) -> np.ndarray:
    """Q (n, n+1, n+1) of the hydrostatic pressure's second-order terms on the mean hull.

    With p0 = -rho g z the still-water pressure, a the arm from the reference point, R = I +
    (alpha x) + H the rotation to second order (H = (alpha x)^2 / 2) and xi2 = H a the
    second-order displacement of a hull point, the terms left after the four of Pinkster's are

    - force:  H F0 + rho g sum (H a)_z n dS,  F0 = -sum p0 n dS (the buoyancy, rho g V e_z);
    - moment: H M0 + X x (alpha x F0) + rho g sum (H a)_z (a x n) dS,  M0 = -sum p0 (a x n) dS.

    Their horizontal parts do not vanish (e.g. rho g V alpha_6 (alpha_4, alpha_5) in the force):
    together with term IV (which rotates the first-order pressure force on the *mean* normals,
    whose hydrostatic part has a spurious horizontal rho g V (-alpha_5, alpha_4, 0)), they make
    the rotation term equal alpha x F1 with F1 the true first-order fluid force
    (buoyancy rotated with the body). Instantaneous products a(t) b(t) average to
    Re(a conj(b)) / 2.

    All six rows are filled. The surge, sway and yaw rows do not depend on the reference point;
    the heave, roll and pitch rows do, and they take this convention: the body turns about its
    reference point (the RAOs' point) and that point has no mean second-order displacement (the
    body held at its mean position, the mean offset being what a restoring force makes of this
    drift). A rotation about another point d away differs by the second-order translation H d,
    whose hydrostatic force -rho g A_w (H d)_z is vertical and whose moment is in roll and pitch.
    """
    Q = np.zeros((n, n + 1, n + 1), dtype=complex)
    p0 = -rho * g * z0
    for b in range(n // 6):
        on = owner == b
        a, nr, ar = arm[on], normals[on], areas[on]
        mom_n = np.cross(a, nr)
        f0 = -np.einsum("p,pk->k", ar * p0[on], nr)
        m0 = -np.einsum("p,pk->k", ar * p0[on], mom_n)
        # (H a)_z per panel as a form in alpha: (p, 3, 3)
        ha_z = np.stack([_rotation_second_order(ap)[2] for ap in a])
        force = _rotation_second_order(f0) + rho * g * np.einsum("p,pi,pjk->ijk", ar, nr, ha_z)
        moment = _rotation_second_order(m0) + rho * g * np.einsum("p,pi,pjk->ijk", ar, mom_n, ha_z)
        # X x (alpha x F0) = alpha (X . F0) - F0 (X . alpha): C[i, j, k] X_j alpha_k
        eye = np.eye(3)
        lever = np.einsum("ik,j->ijk", eye, f0) - np.einsum("jk,i->ijk", eye, f0)
        t = slice(1 + 6 * b, 4 + 6 * b)
        r = slice(4 + 6 * b, 7 + 6 * b)
        Q[6 * b:6 * b + 3, r, r] += 0.5 * force
        Q[6 * b + 3:6 * b + 6, r, r] += 0.5 * moment
        Q[6 * b + 3:6 * b + 6, t, r] += 0.5 * lever
    return 0.5 * (Q + np.conj(np.swapaxes(Q, 1, 2)))


def _pinkster(P, V, W, xi, xi_wl, owner, wl_owner, gen_normal, wl_normal, normals, areas, wl_len,
              *, omega: float, rho: float, g: float, edges: EdgeRule | None = None) -> np.ndarray:
    """Q (n, n+1, n+1) of one heading and frequency; see the module docstring for the terms.
    ``edges``: the velocity terms II and III by :mod:`simcat.hydro.drift_edges`'s rule on the
    panels next to sharp edges (None: the midpoint rule everywhere)."""
    n = P.shape[1] - 1
    V_mean = V if edges is None else panel_average(edges, areas, V)
    Q = np.zeros((n, n + 1, n + 1), dtype=complex)
    zeta_r = (1j * omega / g) * W - xi_wl[:, 2, :]                       # (w, n+1)
    pressure = 1j * omega * rho * P - rho * g * xi[:, 2, :]             # first-order p, (p, n+1)
    accel_grad = -1j * omega * V_mean                                   # grad(dphi/dt), (p, 3, n+1)
    for b in range(n // 6):
        on, wl = owner == b, wl_owner == b
        s = slice(6 * b, 6 * b + 6)
        # I: waterline
        zr = zeta_r[wl]
        Q[s] += -(rho * g / 4) * weighted_products(wl_len[wl][:, None] * wl_normal[wl], zr, zr)
        # II: squared velocity
        v = V[on]
        weight = areas[on][:, None] * gen_normal[on]
        if edges is None:
            Q[s] += (rho / 4) * weighted_products(weight, v, v)
        else:
            Q[s] += (rho / 4) * squared_velocity(edges, areas, gen_normal * on[:, None], V, V)
        # III: motion times pressure gradient
        Q[s] += (rho / 2) * weighted_products(weight, accel_grad[on], xi[on])
        # IV: rotation of the first-order fluid force and moment, lever of the translation
        force = -np.einsum("p,pk,pa->ka", areas[on], normals[on], pressure[on])        # (3, n+1)
        moment = -np.einsum("p,pk,pa->ka", areas[on], gen_normal[on, 3:], pressure[on])
        alpha = np.zeros((3, n + 1))
        trans = np.zeros((3, n + 1))
        for k in range(3):
            trans[k, 1 + 6 * b + k] = 1.0
            alpha[k, 1 + 6 * b + 3 + k] = 1.0
        # Re(a x conj(F))_i = Re sum eps_ijk a_j conj(F_k) -> x^H [conj(F_k) (x) a_j] x
        Q[6 * b:6 * b + 3] += 0.5 * np.einsum("ijk,ka,jc->iac", _LEVI, force.conj(), alpha)
        Q[6 * b + 3:6 * b + 6] += 0.5 * (np.einsum("ijk,ka,jc->iac", _LEVI, moment.conj(), alpha)
                                         + np.einsum("ijk,ka,jc->iac", _LEVI, force.conj(), trans))
    return 0.5 * (Q + np.conj(np.swapaxes(Q, 1, 2)))


def mean_drift(operator: DriftOperator, motion: np.ndarray, *, method: str = "pressure") -> np.ndarray:
    """Mean drift force on every DOF for the RAOs ``motion``.

    Parameters
    ----------
    operator : DriftOperator
    motion : ndarray (nb, nw, n) complex
        RAOs [m/m, rad/m] about each body's reference point.
    method : str
        ``"pressure"`` (near-field pressure integration on the hull, all six DOFs) or
        ``"control_surface"`` (momentum balance of a surface around each body; NaN where there
        is none). :func:`design_drift` makes the one answer of the two.

    Returns
    -------
    ndarray (nb, nw, n)
        Mean drift per unit wave amplitude squared [N/m^2, N m/m^2]: forces along the global
        axes, moments about each body's reference point at its mean position.
    """
    if method not in ("pressure", "control_surface"):
        raise ValueError(f"method must be 'pressure' or 'control_surface' (got {method!r})")
    q = operator.quadratic if method == "pressure" else operator.control_surface
    if q is None:
        raise ValueError("this drift operator has no control-surface forms")
    nb, nw, _ = motion.shape
    x = np.concatenate([np.ones((nb, nw, 1), dtype=complex), motion], axis=2)
    return np.einsum("bwa,bwiac,bwc->bwi", x.conj(), q, x).real
