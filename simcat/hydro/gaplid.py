"""A dissipative lid on the free surface of the gap(s) between hulls, and wave probes.

Potential flow has no dissipation, so the piston and sloshing modes of a narrow gap come out far
too strong. On a lid L meshed over the gap's free surface (z = 0), the free-surface condition
phi_z = nu phi (nu = omega^2/g) is replaced by the dissipative one (Chen's "damping lid",
OrcaWave's damping lid factor)::

    phi_z = nu (1 + i eps) phi      on L,   time convention x(t) = Re{X exp(-i omega t)}

Sign, by energy: the mean power leaving the fluid through the lid is
<p u_z> = 1/2 Re{(i omega rho phi) conj(phi_z)} = 1/2 omega rho nu eps |phi|^2, positive for
eps > 0, so eps > 0 dissipates (with exp(+i omega t) the sign of eps flips).

Route (b) of the issue, on Capytaine's public API: the direct method's matrices S (single layer)
and D (double layer with its free term) of the hulls and the lid panels together,
``BEMSolver(method="direct").engine.build_matrices``, built once per frequency; the lid rows and
columns are then changed for each eps. Green's identity with Capytaine's free-surface Green
function G (which satisfies G_z = nu G on z = 0) leaves, of the whole free surface, only the lid
term -i eps nu int_L G phi. With sigma = +1 the sign of D's free term (Capytaine's G is
-1/(4 pi r) + ..., free term +1/2; checked on the matrices), the unknowns phi on hull panels H
and lid panels L solve::

    hull rows:  D_HH phi_H + sigma i eps nu S_HL phi_L               = S_HH V_H
    lid rows:   D_LH phi_H + sigma (I + i eps nu S_LL) phi_L         = S_LH V_H

(the lid's own double layer D_.L does not enter). For diffraction phi is the diffracted
potential, V_H = -d phi_I/dn, and the lid term acts on the total potential: the right-hand side
gains -sigma i eps nu S_.L phi_I,L. At eps = 0 the hull rows are Capytaine's direct method
unchanged. The free-surface elevation at any point x of z = 0, on the lid (between its
collocation points too) or off it, follows from the same identity
(sigma phi(x) = S_xH V_H - D_xH phi_H - sigma i eps nu S_xL phi_L; the indirect method's
phi(x) = (S sigma)(x), Capytaine's ``compute_potential``) and eta = (i omega / g) phi off the
lid, eta = (i omega / g)(1 + i eps) phi on it (the kinematic condition, eta_t = phi_z).

At omega = inf (nu = inf) the lid condition is phi = 0, the free surface's own: A(inf) does
not depend on the lid and is taken from Capytaine's ordinary solve.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from ..conventions import wavenumber
from .lidsymmetry import _Symmetric
from .meshing import PanelMesh, _divisions, _grid, symmetric_half

if TYPE_CHECKING:
    import capytaine as cpt  # no type stubs: its classes are Any to mypy

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class GapLid:
    """A lid over the gap(s) of a configuration: its panels and eps on each.

    Attributes
    ----------
    mesh : PanelMesh
        Horizontal panels at z = 0, global frame.
    weight : ndarray (n_lid,)
        Shape of eps over the lid, in [0, 1] (1 everywhere without a taper): the lid's
        eps on panel p is ``epsilon * weight[p]``.
    rectangles : tuple of (x0, x1, y0, y1)
        The lid's rectangles [m].
    """

    mesh: PanelMesh
    weight: np.ndarray
    rectangles: tuple[tuple[float, float, float, float], ...]

    @property
    def area(self) -> float:
        """Total lid area [m^2]."""
        return float(sum((x1 - x0) * (y1 - y0) for x0, x1, y0, y1 in self.rectangles))


def lid_rectangle_mesh(x0: float, x1: float, y0: float, y1: float, panel_size: float) -> PanelMesh:
    """Panels over the rectangle [x0, x1] x [y0, y1] at z = 0 [m], even counts both ways (so a
    rectangle centred on a symmetry plane is cut by it along panel edges), normals down."""
    nx = _divisions(x1 - x0, panel_size, even=True)
    ny = _divisions(y1 - y0, panel_size, even=True)
    ex, ey, _ = np.eye(3)
    return _grid(np.array([x0, y0, 0.0]), ey * (y1 - y0), ex * (x1 - x0), ny, nx)


def taper_weight(centers: np.ndarray, rect: tuple[float, float, float, float], taper: float) -> np.ndarray:
    """eps's shape over one rectangle: 1 in the middle, falling as a half cosine to 0 at the
    ends of the gap's length over ``taper`` (a fraction of that length, 0 = no taper).

    The length is the rectangle's longer side (along the gap)."""
    x0, x1, y0, y1 = rect
    if taper <= 0.0:
        return np.ones(len(centers))
    axis, lo, hi = (0, x0, x1) if (x1 - x0) >= (y1 - y0) else (1, y0, y1)
    s = np.minimum(centers[:, axis] - lo, hi - centers[:, axis]) / (taper * (hi - lo))
    return np.where(s >= 1.0, 1.0, 0.5 * (1.0 - np.cos(np.pi * np.clip(s, 0.0, 1.0))))


def make_gap_lid(rectangles: list[tuple[float, float, float, float]], *, panel_size: float,
                 taper: float = 0.0) -> GapLid:
    """The :class:`GapLid` over ``rectangles`` (x0, x1, y0, y1) [m]."""
    meshes, weights = [], []
    for rect in rectangles:
        m = lid_rectangle_mesh(*rect, panel_size)
        meshes.append(m)
        weights.append(taper_weight(m.centers, rect, taper))
    mesh = meshes[0]
    for m in meshes[1:]:
        mesh = mesh.join(m)
    return GapLid(mesh=mesh, weight=np.concatenate(weights), rectangles=tuple(rectangles))


EXTENT_PANEL_LIMIT = 2_000_000
"""Panels of one hull above which :func:`configuration_lid` refuses to mesh it for the lid's
extent (a hundred times the BEM's cost limit: a mistyped panel size, not a fine mesh)."""


def waterline_boxes(meshes: list[PanelMesh]) -> list[tuple[float, float, float, float]]:
    """Axis-aligned bounding box (x0, x1, y0, y1) [m] of each hull's wetted mesh."""
    out = []
    for m in meshes:
        v = m.vertices[np.unique(m.faces)]
        out.append((float(v[:, 0].min()), float(v[:, 0].max()), float(v[:, 1].min()), float(v[:, 1].max())))
    return out


def find_gaps(boxes: list[tuple[float, float, float, float]], *, tol: float = 1e-6
              ) -> list[tuple[float, float, float, float]]:
    """The clear gaps between facing sides of hulls, over their common length.

    For each pair of hulls whose boxes overlap along x and are apart along y (side by side),
    the rectangle between them over the overlap (likewise with x and y swapped, hulls in
    line); a rectangle that another hull's box cuts is no gap between these two.
    """
    gaps: list[tuple[float, float, float, float]] = []
    n = len(boxes)
    for i in range(n):
        for j in range(i + 1, n):
            a, b = boxes[i], boxes[j]
            for along, across in ((0, 1), (1, 0)):
                lo = max(a[2 * along], b[2 * along])
                hi = min(a[2 * along + 1], b[2 * along + 1])
                if hi - lo <= tol:
                    continue
                first, second = (a, b) if a[2 * across + 1] <= b[2 * across] + tol else (b, a)
                g0, g1 = first[2 * across + 1], second[2 * across]
                if g1 - g0 <= tol:
                    continue
                rect = [0.0] * 4
                rect[2 * along], rect[2 * along + 1] = lo, hi
                rect[2 * across], rect[2 * across + 1] = g0, g1
                r = tuple(rect)
                if any(_overlap(r, c, tol) for k, c in enumerate(boxes) if k not in (i, j)):
                    continue
                gaps.append(r)   # type: ignore[arg-type]
    return gaps


def _overlap(r, c, tol: float) -> bool:
    return (min(r[1], c[1]) - max(r[0], c[0]) > tol) and (min(r[3], c[3]) - max(r[2], c[2]) > tol)


# -- the solver -------------------------------------------------------------------------------
@dataclass(frozen=True)
class DirectSolution:
    """What :func:`solve_frequency` returns at one frequency, for each eps.

    Attributes
    ----------
    radiation_force : ndarray (n_eps, n_dof, n_dof) complex
        F[i, j]: force on DOF i due to unit motion amplitude of DOF j (Capytaine's sign:
        added mass Re F / omega^2, damping Im F / omega).
    diffraction_force : ndarray (n_eps, n_heading, n_dof) complex
        Per unit wave amplitude.
    radiation_elevation : ndarray (n_eps, n_dof, n_probe) complex
        Free-surface elevation [m/m] at the probes per unit motion amplitude of each DOF.
    diffraction_elevation : ndarray (n_eps, n_heading, n_probe) complex
        Incident + diffracted elevation per unit wave amplitude.
    lid_potential_radiation : ndarray (n_eps, n_dof, n_lid) complex
        phi on the lid panels per unit motion amplitude (energy checks).
    sources, potential : ndarray (n_eps, n_hull + n_lid, n_dof + n_b) complex or None
        With ``keep_fields`` (indirect method): the source strengths (Capytaine's convention,
        phi = S sigma) and the disturbance potential [m^2/s] on the hull panels (in the hull
        body's order) then the lid panels (lid order), per unit motion amplitude of each DOF
        then per unit wave amplitude of each heading: what the mean drift needs
        (:mod:`simcat.hydro.drift_direct`).
    """

    radiation_force: np.ndarray
    diffraction_force: np.ndarray
    radiation_elevation: np.ndarray
    diffraction_elevation: np.ndarray
    lid_potential_radiation: np.ndarray
    sources: np.ndarray | None = None
    potential: np.ndarray | None = None


@dataclass(frozen=True)
class DirectModel:
    """The meshes of the direct solve: hulls and lid as one Capytaine mesh (symmetric where the
    geometry is), with the map from its faces to the hull's and the lid's."""

    cpt_mesh: cpt.Mesh | cpt.ReflectionSymmetricMesh
    hull_index: np.ndarray     # faces of cpt_mesh that are hull panels, in the hull body's order
    lid_index: np.ndarray      # faces of cpt_mesh that are lid panels, in lid order
    normals: np.ndarray        # (n_hull, 3) hull normals in the hull body's order
    areas: np.ndarray          # (n_hull,)
    centers: np.ndarray        # (n_hull, 3)
    lid_centers: np.ndarray    # (n_lid, 3)
    lid_areas: np.ndarray      # (n_lid,)
    dof_motion: np.ndarray     # (n_dof, n_hull, 3) motion fields in the hull body's order
    lid_boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    # (n_lid, 4) each lid panel's footprint (x0, x1, y0, y1) [m], lid order


def _match(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Index into ``b`` of each point of ``a`` (face centres that must coincide)."""
    dist, idx = cKDTree(b).query(a)
    scale = max(1.0, float(np.abs(b).max()))
    if np.max(dist, initial=0.0) > 1e-6 * scale:
        raise RuntimeError("the faces of the direct solve's mesh do not match the hull and lid meshes")
    return idx


def direct_model(body, hull: PanelMesh, lid: GapLid | None, planes: tuple[str, ...]) -> DirectModel:
    """The :class:`DirectModel` of a Capytaine body (hull mesh, DOFs) and a lid.

    ``planes`` are the symmetry planes (outer first) both hull and lid meshes have; the joint
    mesh is a (nested) ``ReflectionSymmetricMesh`` of them, which halves (quarters) the Green
    function's evaluations.
    """
    import capytaine as cpt

    joint = hull if lid is None else hull.join(lid.mesh)
    part = joint
    for plane in planes:
        half = symmetric_half(part, plane)
        if half is None:
            raise RuntimeError(f"hull and lid are not symmetric about {plane}")
        part = half
    cpt_mesh = part.to_capytaine(name="hulls_and_lid")
    for plane in reversed(planes):
        cpt_mesh = cpt.ReflectionSymmetricMesh(half=cpt_mesh, plane=plane, name="hulls_and_lid")
    centers = np.asarray(cpt_mesh.faces_centers)
    body_centers = np.asarray(body.mesh.faces_centers)
    n_hull = len(body_centers)
    is_hull = np.zeros(len(centers), dtype=bool)
    hull_index = np.empty(n_hull, dtype=int)
    # faces of the joint mesh that are hull faces: matched to the body's faces
    pool = np.vstack([body_centers, lid.mesh.centers]) if lid is not None else body_centers
    which = _match(centers, pool)
    is_hull = which < n_hull
    hull_index[which[is_hull]] = np.flatnonzero(is_hull)
    lid_index = np.empty(0, dtype=int)
    lid_centers = np.zeros((0, 3))
    lid_areas = np.zeros(0)
    lid_boxes = np.zeros((0, 4))
    if lid is not None:
        n_lid = len(lid.mesh.faces)
        lid_index = np.empty(n_lid, dtype=int)
        lid_index[which[~is_hull] - n_hull] = np.flatnonzero(~is_hull)
        lid_centers = np.asarray(cpt_mesh.faces_centers)[lid_index]
        lid_areas = np.asarray(cpt_mesh.faces_areas)[lid_index]
        corners = lid.mesh.vertices[lid.mesh.faces]               # (n_lid, 4, 3), lid order
        lid_boxes = np.stack([corners[..., 0].min(axis=1), corners[..., 0].max(axis=1),
                              corners[..., 1].min(axis=1), corners[..., 1].max(axis=1)], axis=1)
    motion = np.stack([np.asarray(body.dofs[d]) for d in body.dofs])
    return DirectModel(cpt_mesh=cpt_mesh, hull_index=hull_index, lid_index=lid_index,
                       normals=np.asarray(body.mesh.faces_normals), areas=np.asarray(body.mesh.faces_areas),
                       centers=body_centers, lid_centers=lid_centers, lid_areas=lid_areas,
                       dof_motion=motion, lid_boxes=lid_boxes)


def _airy(points: np.ndarray, k: float, omega: float, beta: float, depth: float, g: float
          ) -> tuple[np.ndarray, np.ndarray]:
    """Incident potential and velocity (Capytaine's Airy wave, unit amplitude, phase 0 at the
    origin) at ``points``: phi (n,), grad phi (n, 3)."""
    x, y, z = points.T
    wbar = x * np.cos(beta) + y * np.sin(beta)
    if np.isfinite(depth) and k * depth < 20:
        ch = np.cosh(k * (z + depth)) / np.cosh(k * depth)
        sh = np.sinh(k * (z + depth)) / np.cosh(k * depth)
    else:
        ch = sh = np.exp(k * z)
    phase = np.exp(1j * k * wbar)
    phi = -1j * g / omega * ch * phase
    grad = np.stack([phi * 1j * k * np.cos(beta), phi * 1j * k * np.sin(beta),
                     -1j * g / omega * k * sh * phase], axis=-1)
    return phi, grad


def solve_frequency(model: DirectModel, *, omega: float, headings: np.ndarray, epsilons: np.ndarray,
                    weight: np.ndarray | None, depth: float, rho: float, g: float,
                    probes: np.ndarray | None = None, method: str = "indirect",
                    solver=None, keep_fields: bool = False) -> DirectSolution:
    """Radiation and diffraction at one frequency for every eps of ``epsilons``, the influence
    matrices built once.

    Parameters
    ----------
    model : DirectModel
    omega : float
        [rad/s], finite and > 0.
    headings : ndarray
        [rad].
    epsilons : ndarray (n_eps,)
        Lid damping factors (>= 0); ignored without a lid.
    weight : ndarray (n_lid,) or None
        eps's shape over the lid (:attr:`GapLid.weight`).
    depth, rho, g : float
        Water depth [m] (inf: deep), density [kg/m^3], gravity [m/s^2].
    probes : ndarray (n_probe, 3), optional
        Points on z = 0 [m] where the elevation is wanted.
    method : {"indirect", "direct"}
        The boundary integral equation (module docstring); "indirect" is Capytaine's default,
        so that eps = 0 gives simcat's database without a lid.
    solver : capytaine.BEMSolver, optional
        Its engine builds the matrices (default :func:`simcat.hydro.green.bem_solver`).
    keep_fields : bool
        Return the panels' sources and potential (:attr:`DirectSolution.sources`), indirect only.
    """
    from .green import bem_solver

    if method not in ("indirect", "direct") or (keep_fields and method == "direct"):
        raise ValueError(f"method must be 'indirect' or 'direct' (keep_fields: indirect), not {method!r}")
    solver = solver if solver is not None else bem_solver()
    k = float(wavenumber(omega, depth, g))
    nu = omega**2 / g
    gf = dict(free_surface=0.0, water_depth=depth, wavenumber=k)
    S, K = solver.engine.build_matrices(model.cpt_mesh, model.cpt_mesh, **gf,
                                        adjoint_double_layer=(method == "indirect"),
                                        diagonal_term_in_double_layer=True)
    h, lid = model.hull_index, model.lid_index
    n_dof, n_b = len(model.dof_motion), len(headings)
    epsilons = np.atleast_1d(np.asarray(epsilons, dtype=float))
    w_lid = np.ones(len(lid)) if weight is None else np.asarray(weight, dtype=float)
    sym = _Symmetric.of(S, K, lid, w_lid)
    n_all = sym.size
    # normal velocities on the hull faces (the body's order), placed on the joint mesh
    vn_rad = -1j * omega * np.einsum("dfk,fk->df", model.dof_motion, model.normals)      # (n_dof, n_hull)
    grad_inc = [_airy(model.centers, k, omega, b, depth, g)[1] for b in headings]
    vn_dif = np.array([-np.sum(gr * model.normals, axis=1) for gr in grad_inc]).reshape(n_b, -1)
    V = np.zeros((n_all, n_dof + n_b), dtype=complex)
    V[h] = np.concatenate([vn_rad, vn_dif]).T
    phi_inc_l = (np.array([_airy(model.lid_centers, k, omega, b, depth, g)[0] for b in headings]).T
                 if len(lid) else np.zeros((0, n_b)))
    pr = _probe_operators(model, probes, solver, gf, k=k, omega=omega, headings=headings,
                          depth=depth, g=g, weight=weight)
    n_p, kept = pr.n_p, []                           # kept (keep_fields): hull panels (body order), then lid
    out_rf, out_df = (np.zeros((len(epsilons), n, n_dof), dtype=complex) for n in (n_dof, n_b))
    out_re, out_de = (np.zeros((len(epsilons), n, n_p), dtype=complex) for n in (n_dof, n_b))
    out_lid = np.zeros((len(epsilons), n_dof, len(lid)), dtype=complex)
    proj = -np.einsum("dfk,fk->df", model.dof_motion, model.normals) * model.areas[None, :]
    V_hat = sym.hat(V)
    rhs_direct_hat = sym.single_layer(V_hat) if method == "direct" else None
    for e, eps in enumerate(epsilons):
        c = 1j * eps * nu * w_lid                     # the lid term's factor on each lid panel
        c_full = np.zeros(n_all, dtype=complex)
        c_full[lid] = c
        lid_inc = np.zeros((n_all, n_b), dtype=complex)
        lid_inc[lid] = c[:, None] * phi_inc_l            # the lid term of the incident wave
        if rhs_direct_hat is not None:      # method == "direct"
            # D phi = S V with the lid's columns i eps nu S_.L and the lid rows' free term 1;
            # diffraction: the lid term acts on the total potential
            rhs_hat = rhs_direct_hat.copy()
            rhs_hat[:, :, n_dof:] -= sym.single_layer(sym.hat(lid_inc))
            phi = sym.unhat(sym.solve(sym.system(c_full, rows=False), rhs_hat))
            src = None
        else:
            # hull rows: K sigma = V; lid rows: sigma_L + i eps nu (S sigma)_L = -i eps nu phi_I,L
            rhs = V.copy()
            rhs[lid, n_dof:] = -lid_inc[lid]
            src_hat = sym.solve(sym.system(c_full, rows=True), sym.hat(rhs))
            phi = sym.unhat(sym.single_layer(src_hat))
            src = sym.unhat(src_hat)
            if keep_fields:
                kept.append((src[np.r_[h, lid]], phi[np.r_[h, lid]]))
        forces = proj @ (1j * omega * rho * phi[h])      # -int p (dof_i . n) dS, as Capytaine
        out_rf[e] = forces[:, :n_dof]
        out_df[e] = forces[:, n_dof:].T
        if len(lid):
            out_lid[e] = phi[lid, :n_dof].T
        if n_p:
            eta = _probe_elevation(pr, model, phi=phi, src=src, V=V, c=c, phi_inc_l=phi_inc_l,
                                   eps=eps, omega=omega, g=g, method=method)
            out_re[e] = eta[:, :n_dof].T
            out_de[e] = eta[:, n_dof:].T
    return DirectSolution(radiation_force=out_rf, diffraction_force=out_df, radiation_elevation=out_re,
                          diffraction_elevation=out_de, lid_potential_radiation=out_lid,
                          sources=np.array([a for a, _ in kept]) if kept else None,
                          potential=np.array([b for _, b in kept]) if kept else None)


@dataclass(frozen=True)
class _ProbeOperators:
    """What the probes of :func:`solve_frequency` need at one frequency: the Green function's
    S and D from every panel of the joint mesh at each probe (``Sp``, ``Dp``, (n_p, n_all)),
    the lid's weight at each probe (``w_on``, 0 off the lid) and which probes lie on it
    (``on``), and the incident potential at each (n_b, n_p)."""

    n_p: int
    on: np.ndarray
    w_on: np.ndarray
    Sp: np.ndarray
    Dp: np.ndarray
    phi_inc_p: np.ndarray


def _probe_operators(model: DirectModel, probes: np.ndarray | None, solver, gf: dict, *, k: float,
                     omega: float, headings: np.ndarray, depth: float, g: float,
                     weight: np.ndarray | None = None) -> _ProbeOperators:
    """The probes' operators at one frequency (wavenumber ``k`` [1/m], ``omega`` [rad/s],
    ``headings`` [rad], ``depth`` [m], ``g`` [m/s^2]; ``gf`` the Green function's arguments;
    ``weight`` eps's shape on the lid panels, lid order)."""
    n_p = 0 if probes is None else len(probes)
    n_b = len(headings)
    if not n_p:
        empty = np.zeros((0, 0))
        return _ProbeOperators(n_p=0, on=np.zeros(0, dtype=bool), w_on=np.zeros(0), Sp=empty, Dp=empty,
                               phi_inc_p=np.zeros((n_b, 0), dtype=complex))
    pts = np.asarray(probes, dtype=float)
    w_lid = np.ones(len(model.lid_index)) if weight is None else np.asarray(weight, dtype=float)
    on, w_on = _lid_weight_at(pts, model, w_lid)
    Sp, Dp = solver.engine.green_function.evaluate(
        pts, model.cpt_mesh.merged(), **gf, adjoint_double_layer=False,
        diagonal_term_in_double_layer=False)
    phi_inc_p = np.array([_airy(pts, k, omega, b, depth, g)[0] for b in headings]).reshape(n_b, n_p)
    return _ProbeOperators(n_p=n_p, on=on, w_on=w_on, Sp=np.asarray(Sp), Dp=np.asarray(Dp),
                           phi_inc_p=phi_inc_p)


def _probe_elevation(pr: _ProbeOperators, model: DirectModel, *, phi: np.ndarray, src: np.ndarray | None,
                     V: np.ndarray, c: np.ndarray, phi_inc_l: np.ndarray, eps: float, omega: float,
                     g: float, method: str) -> np.ndarray:
    """Free-surface elevation (n_p, n_dof + n_b) [m per unit motion or wave amplitude] at the
    probes for one eps, from the solved sources ``src`` (indirect: phi = S sigma, as
    Capytaine's ``compute_potential``) or the panels' potential ``phi`` (direct: Green's
    identity), at any point of z = 0, on the lid as off it (both layers are continuous there:
    the lid's double layer does not enter)."""
    h, lid = model.hull_index, model.lid_index
    n_dof = len(model.dof_motion)
    if method == "direct":
        phi_p = pr.Sp[:, h] @ V[h] - pr.Dp[:, h] @ phi[h]
        if len(lid):
            tot_l = phi[lid].copy()
            tot_l[:, n_dof:] += phi_inc_l
            phi_p -= pr.Sp[:, lid] @ (c[:, None] * tot_l)
    else:
        phi_p = pr.Sp @ src
    phi_p[:, n_dof:] += pr.phi_inc_p.T                                 # + incident
    # off the lid the dynamic condition, on it the kinematic one (eta_t = phi_z)
    factor = 1.0 + 1j * eps * pr.w_on
    return (1j * omega / g) * factor[:, None] * phi_p


def _lid_weight_at(points: np.ndarray, model: DirectModel, w_lid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which ``points`` lie on the lid (within a lid panel's footprint, its edges included) and
    eps's shape there: the panel's weight, the mean of the panels' on an edge they share (so
    that mirrored points get mirrored weights); 0 off the lid."""
    n = len(points)
    if not len(model.lid_index):
        return np.zeros(n, dtype=bool), np.zeros(n)
    b = model.lid_boxes
    tol = 1e-9 * max(1.0, float(np.abs(b).max()))
    x, y = points[:, 0:1], points[:, 1:2]
    inside = ((x >= b[None, :, 0] - tol) & (x <= b[None, :, 1] + tol)
              & (y >= b[None, :, 2] - tol) & (y <= b[None, :, 3] + tol))
    count = inside.sum(axis=1)
    on = count > 0
    w = np.where(on, (inside * w_lid[None, :]).sum(axis=1) / np.maximum(count, 1), 0.0)
    return on, w


# -- a configuration's lid and probes -----------------------------------------------------------
def configuration_lid(case, configuration: str | None = None) -> GapLid | None:
    """The gap lid of a configuration of ``case`` (a :class:`simcat.case.Case`): the explicit
    ``extent`` of ``[mesh] gap_lid``, or the clear gaps between the configuration's hulls;
    None when the case has no gap lid or the configuration no gap.

    Raises
    ------
    CaseError
        When an explicit rectangle overlaps a hull of the configuration.
    """
    from ..errors import CaseError, show_value
    from .meshing import hull_mesh

    spec = case.mesh.gap_lid
    if spec is None:
        return None
    config = case.configuration(configuration)
    hulls = [case.body(h) for m in config.members
             for h in next((g.members for g in case.groups if g.name == m), (m,))]
    from .cost import hull_panel_count

    for h in hulls:        # the extent comes from the hull meshes: refuse one too fine to mesh
        count = hull_panel_count(h, panel_size=case.mesh.panel_size)
        if count > EXTENT_PANEL_LIMIT:
            raise CaseError(str(case.path), "mesh.panel_size",
                            f"hull {h.name!r} would have {count:,} panels (the gap lid's extent is "
                            f"found from the hull meshes; above {EXTENT_PANEL_LIMIT:,} they are "
                            "not built): use a coarser mesh", case.mesh.panel_size)
    boxes = waterline_boxes([hull_mesh(h, panel_size=case.mesh.panel_size, grading=case.mesh.grading) for h in hulls])
    if spec.extent:
        for i, r in enumerate(spec.extent):
            for h, b in zip(hulls, boxes, strict=True):
                if _overlap(r, b, 1e-6):
                    raise CaseError(str(case.path), f"mesh.gap_lid.extent[{i}]",
                                    f"overlaps hull {h.name!r} (its waterline box "
                                    f"{show_value([round(float(v), 6) for v in b])})", list(r))
        rects = list(spec.extent)
    else:
        rects = find_gaps(boxes)
    if not rects:
        return None
    return make_gap_lid(rects, panel_size=spec.panel_size or case.mesh.panel_size, taper=spec.taper)


def probe_points(case, lid: GapLid | None, *, per_gap: int = 11) -> np.ndarray:
    """The wave probes (n, 3) [m] of a configuration: ``[[wave_probes]]``, or by default
    ``per_gap`` points along each lid rectangle's centreline, spread evenly over the gap's
    length (half a spacing in from its ends); empty without either."""
    if case.wave_probes:
        return np.array([[p.x, p.y, 0.0] for p in case.wave_probes])
    if lid is None:
        return np.zeros((0, 3))
    pts = []
    for x0, x1, y0, y1 in lid.rectangles:
        s = (np.arange(per_gap) + 0.5) / per_gap
        if x1 - x0 >= y1 - y0:
            pts += [[x0 + t * (x1 - x0), 0.5 * (y0 + y1), 0.0] for t in s]
        else:
            pts += [[0.5 * (x0 + x1), y0 + t * (y1 - y0), 0.0] for t in s]
    return np.array(pts)


def probe_names(case, n: int) -> tuple[str, ...]:
    """Names of the probes: the case's, or ``gap1`` ... for the default ones."""
    if case.wave_probes:
        return tuple(p.name for p in case.wave_probes)
    return tuple(f"gap{i + 1}" for i in range(n))
