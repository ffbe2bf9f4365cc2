"""The mean drift of a configuration with hinge modes (``[[groups.modes]]``,
:mod:`simcat.hydro.modes`).

A hinge mode moves each hull of its group rigidly (:func:`simcat.hydro.modes.hull_shape`), so
the group's hulls are pieces that each move as a rigid body, by X_h = T_h xi with xi the group's
DOFs (six rigid and one a hinge) and T_h the hull's shape matrix moved to the group's reference
point R. The drift operator (:func:`simcat.hydro.drift.drift_operator`) is built for those
pieces as rigid bodies of their own, six DOFs each about R: their radiation problems are
solved once more (the database's group solve does not give each hull's rigid potentials), with
the diffraction. A piece's second-order force then takes the *full* motion of its hull, rigid
plus hinge, in every term (the waterline's relative elevation, the motion in the pressure
gradient, the rotation of the first-order force, the hydrostatic second-order terms), and the
group's six rows are the sum over its hulls (forces along the global axes, moments about R):

    F_i(xi) = sum_h x_h^H Q_(h,i) x_h,  x_h = [1, T_h xi],

a Hermitian form in [1, xi] again. The generalised drift force of a hinge mode (the mean moment
about the moving hinge line, with the second-order motion of the line itself) is **not built**:
its rows are NaN (:data:`MODE_NAN_REASON`), and ``drift_force = "newman"`` / ``"qtf"`` with
hinge modes is refused when the case is read. The far field's Kochin functions of the group's
DOFs are the pieces' combined by T (linear in the motion).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..conventions import CAPYTAINE_DOFS, point_transform
from .drift import DriftOperator, drift_operator
from .meshing import owner_of_faces
from .modes import hull_shapes

log = logging.getLogger(__name__)

MODE_NAN_REASON = ("the generalised mean drift force of a hinge mode is not built (the mean moment "
                   "about the moving hinge line): NaN; the group's six rigid DOFs take the full motion")
"""Why the drift rows of a hinge mode are NaN."""


@dataclass(frozen=True)
class Pieces:
    """The rigid pieces of a configuration (:func:`piece_body`).

    Attributes
    ----------
    body : capytaine FloatingBody
        Same mesh (and irregular-frequency lid) as the configuration's, six DOFs a piece.
    T : ndarray (6 p, n)
        Motion of each piece about its body's reference point per unit of each DOF.
    owner : ndarray (p,)
        The body of each piece.
    hull : ndarray (p,)
        The hull (index in its body's ``hulls``) of each piece; -1 for a body without modes.
    refs : ndarray (p, 3)
        Each piece's reference point (its body's) [m].
    widths : tuple of int
        Each body's number of DOFs (6 + its modes).
    """

    body: Any
    T: np.ndarray
    owner: np.ndarray
    hull: np.ndarray
    refs: np.ndarray
    widths: tuple[int, ...]


def piece_body(model_body: Any, bodies: list) -> Pieces:
    """The Capytaine body of the pieces: each hull of a body with hinge modes (and each other
    body whole) with six rigid DOFs about its body's reference point.

    Parameters
    ----------
    model_body : capytaine FloatingBody
        The configuration's BEM body (:func:`simcat.hydro.bem.build_bem_model`).
    bodies : list of RigidBody

    Returns
    -------
    Pieces
    """
    import capytaine as cpt

    centers = np.asarray(model_body.mesh.faces_centers)
    owner = owner_of_faces(centers, [(i, m) for i, b in enumerate(bodies) for m in b.meshes])
    dofs: dict[str, np.ndarray] = {}
    blocks, piece_owner, piece_hull, refs = [], [], [], []
    col, n = 0, sum(6 + len(b.modes) for b in bodies)
    for i, b in enumerate(bodies):
        R = np.asarray(b.reference_point, dtype=float)
        width = 6 + len(b.modes)
        if b.modes:
            hull = np.full(len(centers), -1)
            hull[owner == i] = owner_of_faces(centers[owner == i], list(enumerate(b.meshes)))
            pieces = [((owner == i) & (hull == h), point_transform(R - spec.reference_point_global) @ phi)
                      for h, (spec, phi) in enumerate(zip(b.hulls, hull_shapes(b), strict=True))]
        else:
            pieces = [(owner == i, np.eye(6))]
        for h, (mask, shape) in enumerate(pieces):
            piece_hull.append(h if b.modes else -1)
            arm = centers - R
            for k in range(6):
                axis = np.eye(3)[k % 3]
                field = np.broadcast_to(axis, centers.shape) if k < 3 else np.cross(axis, arm)
                dofs[f"{b.name}.{h}__{CAPYTAINE_DOFS[k]}"] = field * mask[:, None]
            block = np.zeros((6, n))
            block[:, col:col + width] = shape
            blocks.append(block)
            piece_owner.append(i)
            refs.append(R)
        col += width
    body = cpt.FloatingBody(mesh=model_body.mesh, dofs=dofs, lid_mesh=model_body.lid_mesh, name="pieces")
    return Pieces(body=body, T=np.vstack(blocks), owner=np.array(piece_owner), hull=np.array(piece_hull),
                  refs=np.array(refs), widths=tuple(6 + len(b.modes) for b in bodies))


def modes_drift(solver: Any, setup: Any, bodies: list, *, progress: bool = False, n_jobs: int = 1
                ) -> DriftOperator:
    """The drift operator of a configuration with hinge modes (module docstring): the pieces'
    radiation and diffraction solved with their sources, their operator mapped to the
    configuration's DOFs (:func:`map_operator`).

    Parameters
    ----------
    solver : capytaine BEMSolver
    setup : BEMSetup
        Of the configuration (:func:`simcat.hydro.bem.prepare_bem`).
    bodies : list of RigidBody
    progress : bool
    n_jobs : int
    """
    import capytaine as cpt

    from .blocks import solve_problems

    pieces = piece_body(setup.body, bodies)
    body = pieces.body
    common = dict(body=body, water_depth=setup.water_depth, rho=setup.rho, g=setup.g)
    problems = [cpt.RadiationProblem(**common, radiating_dof=d, omega=float(w))
                for w in setup.omega for d in body.dofs]
    problems += [cpt.DiffractionProblem(**common, wave_direction=float(b), omega=float(w))
                 for w in setup.omega for b in setup.heading]
    log.info("mean drift with hinge modes: %d rigid pieces, %d problems solved with their sources",
             len(pieces.owner), len(problems))
    results = solve_problems(problems, solver, progress=progress, n_jobs=n_jobs, keep_details=True)
    op = drift_operator(solver, results, omega=setup.omega, heading=setup.heading, reference_points=pieces.refs,
                        rho=setup.rho, g=setup.g)
    return map_operator(op, pieces, hinge_terms(pieces, bodies, rho=setup.rho, g=setup.g))


def map_operator(op: DriftOperator, pieces: Pieces, hinge: np.ndarray | None = None) -> DriftOperator:
    """The pieces' operator as forms in the configuration's [1, xi]: each body's six rows the sum
    of its pieces' rows, x_piece = M [1, xi], plus the hinge's second-order kinematics
    (:func:`hinge_terms`: all six rows of the pressure integration, heave, roll and pitch of the
    control surface, whose still-water part it corrects alike); a hinge mode's rows NaN
    (:data:`MODE_NAN_REASON`).

    Parameters
    ----------
    op : DriftOperator
        Of the pieces (6 DOFs each).
    pieces : Pieces
    hinge : ndarray (n, n + 1, n + 1), optional
        :func:`hinge_terms`.
    """
    T, widths = pieces.T, list(pieces.widths)
    n = T.shape[1]
    M, rows = _maps(pieces)
    start = np.concatenate([[0], np.cumsum(widths)])
    modal = np.zeros(n, dtype=bool)
    for body, width in enumerate(widths):
        modal[start[body] + 6:start[body] + width] = True

    vertical = np.zeros(n, dtype=bool)
    for body in range(len(widths)):
        vertical[start[body] + 2:start[body] + 5] = True

    def form(q: np.ndarray, extra_rows: np.ndarray) -> np.ndarray:
        out = np.einsum("ie,bweac,ap,cq->bwipq", rows, np.nan_to_num(q), M, M, optimize=True)
        if hinge is not None:
            out[:, :, extra_rows] += hinge[extra_rows]
        bad = np.einsum("ie,bwe->bwi", rows, np.isnan(q).any(axis=(3, 4))) > 0
        out[bad] = np.nan
        out[:, :, modal] = np.nan
        return out

    log.info("mean drift of hinge modes: %s", MODE_NAN_REASON)
    surface = None if op.control_surface is None else form(op.control_surface, vertical)
    return replace(op, quadratic=form(op.quadratic, ~modal), control_surface=surface,
                   kochin_radiation=np.einsum("wet,ej->wjt", op.kochin_radiation, T), control_extents=())


def _maps(pieces: Pieces) -> tuple[np.ndarray, np.ndarray]:
    """M (6p + 1, n + 1) with x_pieces = M [1, xi], and the sum (n, 6p) of each body's pieces'
    rows into its six."""
    T = pieces.T
    n = T.shape[1]
    M = np.zeros((T.shape[0] + 1, n + 1))
    M[0, 0] = 1.0
    M[1:, 1:] = T
    rows = np.zeros((n, T.shape[0]))
    start = np.concatenate([[0], np.cumsum(pieces.widths)])
    for piece, body in enumerate(pieces.owner):
        rows[start[body]:start[body] + 6, 6 * piece:6 * piece + 6] = np.eye(6)
    return M, rows


def still_water_forms(pieces: Pieces, *, rho: float, g: float) -> np.ndarray:
    """Q (n, n + 1, n + 1): the pieces' pressure integration with no flow (its hydrostatic terms,
    the drift operator's, :func:`simcat.hydro.drift.drift_operator`) as forms in [1, xi], each
    body's pieces summed; without :func:`hinge_terms` (a check of them)."""
    from .drift import _kinematics, _owner_and_reference, _pinkster, _static_quadratic, _still_fields, _waterline

    body = pieces.body
    owner, _ = _owner_and_reference(body)
    mesh = body.mesh
    centres, normals, areas = (np.asarray(v) for v in (mesh.faces_centers, mesh.faces_normals, mesh.faces_areas))
    wl_face, wl_mid, wl_len = _waterline(mesh)
    n = 6 * len(pieces.owner)
    arm, gen_normal, wl_normal, xi, xi_wl = _kinematics(centres, normals, wl_mid, wl_face, owner, pieces.refs, n)
    still = _static_quadratic(owner, arm, centres[:, 2], normals, areas, n, rho=rho, g=g)
    still += _pinkster(*_still_fields(len(centres), len(wl_mid), n), xi, xi_wl, owner, owner[wl_face], gen_normal,
                       wl_normal, normals, areas, wl_len, omega=1.0, rho=rho, g=g)
    M, rows = _maps(pieces)
    return np.einsum("ie,eac,ap,cq->ipq", rows, still, M, M, optimize=True)


_LEVI = np.zeros((3, 3, 3))
_LEVI[0, 1, 2] = _LEVI[1, 2, 0] = _LEVI[2, 0, 1] = 1.0
_LEVI[0, 2, 1] = _LEVI[2, 1, 0] = _LEVI[1, 0, 2] = -1.0


def hinge_terms(pieces: Pieces, bodies: list, *, rho: float, g: float) -> np.ndarray:
    """Q (n, n + 1, n + 1), real: the still-water force of the hinge's second-order kinematics.

    The pieces' operator moves each hull to second order as one rigid body turning about R by
    alpha + theta (alpha the group's rotation, theta = q theta_h the hull's turn about the hinge
    line through P). The hinge moves it by the composition x' = R_alpha (R_theta (x - P) + P - R)
    + R + X, under which the hulls stay joined along the hinge line. The two differ at second order
    by a rigid motion of the hull: the rotation beta = (alpha x theta) / 2 about R and the
    translation of R, t = H(theta) d + alpha x (theta x d), d = R - P, H(v) = (v x)^2 / 2. Its
    mean still-water force on the hull's panels (p0 = -rho g z) is
    F = rho g sum (t + beta x a)_z n dS + beta x F0 and M = t x F0 + beta x M0 + rho g
    sum (t + beta x a)_z (a x n) dS (a from R, F0 and M0 the hull's buoyancy and its moment);
    added to the group's rows. Without it, hulls that touch at a cut (Newman's hinged barge,
    each half open at the cut) would get a spurious horizontal still-water force.

    Parameters
    ----------
    pieces : Pieces
    bodies : list of RigidBody
    rho, g : float
    """
    n = pieces.T.shape[1]
    mesh = pieces.body.mesh
    centres, normals, areas = (np.asarray(v) for v in (mesh.faces_centers, mesh.faces_normals, mesh.faces_areas))
    surge = [np.asarray(pieces.body.dofs[d])[:, 0] > 0.5 for d in pieces.body.dofs if d.endswith("__Surge")]
    start = np.concatenate([[0], np.cumsum(pieces.widths)])
    out = np.zeros((n, n + 1, n + 1))
    for p, (i, h) in enumerate(zip(pieces.owner, pieces.hull, strict=True)):
        b = bodies[i]
        if h < 0:
            continue
        (mode,) = b.modes
        alpha, theta = np.zeros((3, n + 1)), np.zeros((3, n + 1))
        alpha[:, 1 + start[i] + 3:1 + start[i] + 6] = np.eye(3)
        theta[:, 1 + start[i] + 6] = mode.rotation(b.hulls[h].name)
        d = np.asarray(b.reference_point, dtype=float) - np.asarray(mode.point, dtype=float)
        delta = _second_order_difference(alpha, theta, d)
        on = surge[p]
        response = _still_response(centres[on] - pieces.refs[p], centres[on, 2], normals[on], areas[on],
                                   rho=rho, g=g)
        out[start[i]:start[i] + 6] += np.einsum("rs,sac->rac", response, delta)
    return 0.5 * (out + np.swapaxes(out, 1, 2))


def _second_order_difference(alpha: np.ndarray, theta: np.ndarray, d: np.ndarray) -> np.ndarray:
    """<(t, beta)> (6, n+1, n+1) as forms in x (module docstring of :func:`hinge_terms`);
    ``alpha``, ``theta`` (3, n+1) the rotations per unit x, real."""
    def avg(u: np.ndarray, v: np.ndarray) -> np.ndarray:      # <u v> = Re(u conj(v)) / 2 as a form
        return 0.5 * np.outer(v, u)

    beta = [0.5 * sum(_LEVI[i, j, k] * avg(alpha[j], theta[k]) for j in range(3) for k in range(3))
            for i in range(3)]
    td, ad = theta.T @ d, alpha.T @ d
    tt = sum(avg(theta[k], theta[k]) for k in range(3))
    at = sum(avg(alpha[k], theta[k]) for k in range(3))
    t = [0.5 * (avg(theta[i], td) - d[i] * tt) + avg(theta[i], ad) - d[i] * at for i in range(3)]
    return np.stack(t + beta)


def _still_response(arm: np.ndarray, z: np.ndarray, normals: np.ndarray, areas: np.ndarray, *,
                    rho: float, g: float) -> np.ndarray:
    """(6, 6): the still-water force and moment about the reference point on a hull's panels
    (``arm`` from that point) for a small rigid displacement (translation, rotation) of it."""
    f0 = rho * g * np.einsum("p,p,pk->k", areas, z, normals)
    mom_n = np.cross(arm, normals)
    m0 = rho * g * np.einsum("p,p,pk->k", areas, z, mom_n)
    out = np.zeros((6, 6))
    for s in range(6):
        t, beta = (np.eye(3)[s], np.zeros(3)) if s < 3 else (np.zeros(3), np.eye(3)[s - 3])
        u_z = t[2] + np.cross(beta, arm)[:, 2]
        out[:3, s] = rho * g * np.einsum("p,p,pk->k", areas, u_z, normals) + np.cross(beta, f0)
        out[3:, s] = np.cross(t, f0) + np.cross(beta, m0) + rho * g * np.einsum("p,p,pk->k", areas, u_z, mom_n)
    return out
