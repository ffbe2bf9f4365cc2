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
from dataclasses import replace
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


def piece_body(model_body: Any, bodies: list) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray]:
    """The Capytaine body of the pieces: each hull of a body with hinge modes (and each other
    body whole) with six rigid DOFs about its body's reference point.

    Parameters
    ----------
    model_body : capytaine FloatingBody
        The configuration's BEM body (:func:`simcat.hydro.bem.build_bem_model`).
    bodies : list of RigidBody

    Returns
    -------
    body : capytaine FloatingBody
        Same mesh (and irregular-frequency lid), the pieces' DOFs.
    T : ndarray (6 p, n)
        Motion of each piece about its body's reference point per unit of each DOF of the
        configuration.
    owner : ndarray (p,)
        The body of each piece.
    refs : ndarray (p, 3)
        Each piece's reference point (its body's) [m].
    """
    import capytaine as cpt

    centers = np.asarray(model_body.mesh.faces_centers)
    owner = owner_of_faces(centers, [(i, m) for i, b in enumerate(bodies) for m in b.meshes])
    dofs: dict[str, np.ndarray] = {}
    blocks, piece_owner, refs = [], [], []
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
    return body, np.vstack(blocks), np.array(piece_owner), np.array(refs)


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

    body, T, owner, refs = piece_body(setup.body, bodies)
    common = dict(body=body, water_depth=setup.water_depth, rho=setup.rho, g=setup.g)
    problems = [cpt.RadiationProblem(**common, radiating_dof=d, omega=float(w))
                for w in setup.omega for d in body.dofs]
    problems += [cpt.DiffractionProblem(**common, wave_direction=float(b), omega=float(w))
                 for w in setup.omega for b in setup.heading]
    log.info("mean drift with hinge modes: %d rigid pieces, %d problems solved with their sources",
             len(owner), len(problems))
    results = solve_problems(problems, solver, progress=progress, n_jobs=n_jobs, keep_details=True)
    op = drift_operator(solver, results, omega=setup.omega, heading=setup.heading, reference_points=refs,
                        rho=setup.rho, g=setup.g)
    return map_operator(op, T, owner, [6 + len(b.modes) for b in bodies])


def map_operator(op: DriftOperator, T: np.ndarray, owner: np.ndarray, widths: list[int]) -> DriftOperator:
    """The pieces' operator as forms in the configuration's [1, xi]: each body's six rows the sum
    of its pieces' rows, x_piece = M [1, xi]; a hinge mode's rows NaN (:data:`MODE_NAN_REASON`).

    Parameters
    ----------
    op : DriftOperator
        Of the pieces (6 DOFs each).
    T : ndarray (6 p, n)
        :func:`piece_body`'s map.
    owner : ndarray (p,)
    widths : list of int
        Each body's number of DOFs (6 + its modes).
    """
    n = T.shape[1]
    M = np.zeros((T.shape[0] + 1, n + 1))
    M[0, 0] = 1.0
    M[1:, 1:] = T
    rows = np.zeros((n, T.shape[0]))                     # body rows <- sum of its pieces' rows
    start = np.concatenate([[0], np.cumsum(widths)])
    for piece, body in enumerate(owner):
        rows[start[body]:start[body] + 6, 6 * piece:6 * piece + 6] = np.eye(6)
    modal = np.zeros(n, dtype=bool)
    for body, width in enumerate(widths):
        modal[start[body] + 6:start[body] + width] = True

    def form(q: np.ndarray | None) -> np.ndarray | None:
        if q is None:
            return None
        out = np.einsum("ie,bweac,ap,cq->bwipq", rows, np.nan_to_num(q), M, M)
        bad = np.einsum("ie,bwe->bwi", rows, np.isnan(q).any(axis=(3, 4))) > 0
        out[bad] = np.nan
        out[:, :, modal] = np.nan
        return out

    log.info("mean drift of hinge modes: %s", MODE_NAN_REASON)
    return replace(op, quadratic=form(op.quadratic), control_surface=form(op.control_surface),
                   kochin_radiation=np.einsum("wet,ej->wjt", op.kochin_radiation, T), control_extents=())
