"""No BEM solved twice: a configuration made of another configuration's hulls reuses its solution.

Within one case every configuration shares the mesh options, frequencies, headings and
environment, so two configurations of the same hulls have the same panels and the same
free-surface problem: the diffraction problems are identical, and a rigid motion of a group of
hulls (or a hinge mode between them, :mod:`simcat.hydro.modes`) moves each hull rigidly, so its
radiation field is an exact combination of the hulls' own rigid-body fields. With X_s the
source configuration's DOFs (six a hull about each hull's reference point) and X the derived
configuration's, X_s = T X where T (n_s x n) stacks each hull's shape matrix Phi_h
(:func:`simcat.hydro.modes.hull_shape`: the 6x6 point transform from a group's reference point
to the hull's, and the hinge columns), and by virtual work the generalised forces are T^T F_s:

    A = T^T A_s T,   B = T^T B_s T,   A_inf = T^T A_inf_s T,   F = T^T F_s   (FK, diffraction)

exactly (the BEM is linear in its boundary condition), to the BEM's round-off. The body
matrices (mass, hydrostatics) come from the configuration's own bodies as for a solved one.

The source of a configuration is the first configuration of the case (in file order) whose
members are single hulls (no groups) forming the same set of hulls; a configuration that is its
own source is solved. Not derived, solved as before: a configuration with a gap lid or wave
probes (the direct method of :mod:`simcat.hydro.gaplid`), a case with ``[hydrodynamics]
mean_drift`` (the drift operator is built from the panel fields of the solve), and any
configuration whose hulls no single-hull configuration holds exactly (a subset, such as one
hull alone, is a different problem: it is solved, but together with the configuration of all
the hulls from that one's influence matrices, :func:`sub_configurations` and
:mod:`simcat.hydro.shared`).
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Callable

import numpy as np

from ..case import Case, Configuration
from ..conventions import RIGID_DOFS
from .bodies import RigidBody, body_matrices, configuration_bodies
from .database import HydroDB
from .modes import hull_shape

log = logging.getLogger(__name__)

REUSE_FORMAT = 1
"""Bumped when the derivation changes, to invalidate stored derived databases."""


def _hulls(case: Case, members: tuple[str, ...]) -> list[str]:
    out: list[str] = []
    for member in members:
        try:
            out += list(case.group(member).members)
        except KeyError:
            out.append(member)
    return out


def _single_hulls(case: Case, members: tuple[str, ...]) -> bool:
    group_names = {g.name for g in case.groups}
    return not any(m in group_names for m in members)


def reuse_source(case: Case, configuration: str | Configuration | None = None) -> str | None:
    """The configuration whose BEM solution ``configuration`` is derived from, or None.

    Parameters
    ----------
    case : Case
    configuration : str, optional
        The main one by default.

    Returns
    -------
    str or None
        The first configuration of the case made of single hulls forming the same set of hulls
        (module docstring); None when there is none, when it is ``configuration`` itself, or
        when the derivation does not apply (an imported database, mean drift, gap lid or wave
        probes).
    """
    from .bem import uses_direct_solver

    spec = case.hydrodynamics
    config = case.configuration(configuration)
    if spec.source is not None or spec.mean_drift or uses_direct_solver(case, config.name):
        return None
    hulls = _hulls(case, config.members)
    for other in case.configurations:
        if not _single_hulls(case, other.members) or uses_direct_solver(case, other.name):
            continue
        if sorted(other.members) == sorted(hulls) and len(set(hulls)) == len(hulls):
            return None if other.name == config.name else other.name
    return None


def sub_configurations(case: Case, configuration: str | Configuration | None = None) -> list[str]:
    """The configurations solved together with ``configuration`` from its influence matrices.

    Parameters
    ----------
    case : Case
    configuration : str, optional
        The main one by default.

    Returns
    -------
    list of str
        In file order, the other configurations whose hulls are a proper subset of
        ``configuration``'s, both solved by Capytaine's own solve (not derived by
        :func:`reuse_source`, no gap lid or wave probes, no imported database, no mean drift:
        the drift's own work is per configuration). Whether their meshes are translates of a
        part of ``configuration``'s is checked when they are solved
        (:func:`simcat.hydro.shared.leading_blocks`).
    """
    from .bem import uses_direct_solver

    spec = case.hydrodynamics
    config = case.configuration(configuration)
    if (spec.source is not None or spec.mean_drift or uses_direct_solver(case, config.name)
            or reuse_source(case, config.name) is not None):
        return []
    hulls = set(_hulls(case, config.members))
    out = []
    for other in case.configurations:
        if other.name == config.name or uses_direct_solver(case, other.name):
            continue
        if reuse_source(case, other.name) is None and set(_hulls(case, other.members)) < hulls:
            out.append(other.name)
    return out


def reuse_transform(source: list[RigidBody], bodies: list[RigidBody]) -> np.ndarray:
    """T (n_s, n): the source DOFs (six a hull) per unit of each derived DOF, X_s = T X.

    Parameters
    ----------
    source : list of RigidBody
        The source configuration's bodies, each a single hull (six DOFs about its reference
        point).
    bodies : list of RigidBody
        The derived configuration's bodies (groups of those hulls, hinge modes allowed).

    Raises
    ------
    ValueError
        When a source body is not a single rigid hull, or the hulls differ.
    """
    rows = {}
    for i, b in enumerate(source):
        if len(b.hulls) != 1 or b.modes or b.hulls[0].name != b.name:
            raise ValueError(f"reuse_transform: source body {b.name!r} is not a single rigid hull")
        rows[b.name] = 6 * i
    n = sum(6 + len(b.modes) for b in bodies)
    T = np.zeros((6 * len(source), n))
    col = 0
    seen = []
    for b in bodies:
        width = 6 + len(b.modes)
        for spec in b.hulls:
            if spec.name not in rows:
                raise ValueError(f"reuse_transform: hull {spec.name!r} is not in the source")
            # a single hull's own DOFs are about its reference point: Phi = identity
            T[rows[spec.name]:rows[spec.name] + 6, col:col + width] = hull_shape(b.reference_point, b.modes, spec)
            seen.append(spec.name)
        col += width
    if sorted(seen) != sorted(rows):
        raise ValueError(f"reuse_transform: hulls {sorted(seen)} are not the source's {sorted(rows)}")
    return T


def transform_of(case: Case, source: str, configuration: str) -> np.ndarray:
    """:func:`reuse_transform` of two configurations of ``case``."""
    return reuse_transform(configuration_bodies(case, source), configuration_bodies(case, configuration))


def derived_key(source_hash: str, T: np.ndarray, dof_names: list[str]) -> str:
    """SHA-256 of what a derived database depends on: the source configuration's BEM key, the
    transform T (its exact bytes) and the DOF names."""
    T = np.ascontiguousarray(T, dtype=float)
    key = {"format": REUSE_FORMAT, "source": source_hash, "dofs": dof_names, "shape": list(T.shape),
           "transform": hashlib.sha256(T.tobytes()).hexdigest()}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()


def dof_names_of(bodies: list[RigidBody]) -> list[str]:
    """The DOF names of bodies, as :func:`simcat.hydro.bem.build_bem_model` gives them."""
    return [f"{b.name}.{d}" for b in bodies for d in (*RIGID_DOFS, *(m.name for m in b.modes))]


def derive_database(case: Case, source_db: HydroDB, configuration: str) -> HydroDB:
    """The database of ``configuration`` from its source's (:func:`reuse_source`), no solve.

    Parameters
    ----------
    case : Case
    source_db : HydroDB
        The source configuration's database (six DOFs a hull).
    configuration : str

    Returns
    -------
    HydroDB
        A, B, A_inf [kg.., kg/s..] as T^T (.) T, excitation, Froude-Krylov and diffraction forces
        [N/m, N m/m] as T^T F; mass and hydrostatic stiffness from the configuration's bodies.

    Raises
    ------
    ValueError
        When the source database does not hold the source's DOFs, or holds what the
        derivation does not carry (a gap lid, wave probes, a drift operator).
    """
    source = reuse_source(case, configuration)
    if source is None:
        raise ValueError(f"configuration {configuration!r} has no source configuration to derive from")
    src_bodies, bodies = configuration_bodies(case, source), configuration_bodies(case, configuration)
    expected = dof_names_of(src_bodies)
    if list(source_db.dof_names) != expected:
        raise ValueError(f"derive_database: the source database's DOFs {list(source_db.dof_names)} "
                         f"are not configuration {source!r}'s {expected}")
    if (source_db.gap_lid_epsilon is not None or source_db.probe_positions is not None
            or source_db.drift is not None):
        raise ValueError(f"derive_database: configuration {source!r}'s database holds a gap lid, "
                         "probes or a drift operator, which the derivation does not carry")
    T = reuse_transform(src_bodies, bodies)

    def matrices(x: np.ndarray) -> np.ndarray:
        return np.einsum("ip,...ij,jq->...pq", T, x, T)

    def forces(x: np.ndarray) -> np.ndarray:
        return x @ T

    def optional(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray | None) -> np.ndarray | None:
        return None if x is None else f(x)

    env = case.environment
    mass, stiffness = body_matrices(bodies, rho=env.rho, g=env.g)
    return HydroDB(dof_names=tuple(dof_names_of(bodies)), bodies=tuple(b.info() for b in bodies),
                   omega=source_db.omega, heading=source_db.heading,
                   added_mass=matrices(source_db.added_mass),
                   radiation_damping=matrices(source_db.radiation_damping),
                   added_mass_inf=optional(matrices, source_db.added_mass_inf),
                   excitation_force=forces(source_db.excitation_force),
                   froude_krylov_force=optional(forces, source_db.froude_krylov_force),
                   diffraction_force=optional(forces, source_db.diffraction_force),
                   hydrostatic_stiffness=stiffness, mass_matrix=mass,
                   water_depth=source_db.water_depth, rho=source_db.rho, g=source_db.g)
