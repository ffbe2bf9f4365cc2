"""The rigid bodies of a configuration: hulls, groups, mass properties, hydrostatics.

"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..case import BodySpec, Case, HingeModeSpec
from ..errors import CaseError
from .database import BodyInfo
from .hydrostatics import (
    WaterplaneIntegrals,
    hydrostatic_stiffness,
    mesh_integrals,
    rigid_body_mass_matrix,
    transform_mass_matrix,
)
from .meshing import PanelMesh, hull_mesh

MASS_TOLERANCE = 0.01
"""Relative mismatch between mass and displaced mass beyond which a case must say so."""


@dataclass(frozen=True)
class RigidBody:
    """One rigid body of a configuration: a hull, or a group of hulls moving together.

    Attributes
    ----------
    name : str
    hulls : tuple of BodySpec
    meshes : tuple of PanelMesh
        Wetted mesh of each hull, global frame.
    reference_point : ndarray (3,)
        Global frame [m].
    mass : float
        [kg].
    center_of_gravity : ndarray (3,)
        Global frame [m].
    mass_matrix : ndarray (6, 6)
        About the reference point.
    integrals : WaterplaneIntegrals
        Of all hulls together (from the mesh).
    extra_damping : Mapping
        As given in the case (``fraction_of_critical`` or ``matrix``).
    modes : tuple of HingeModeSpec
        A group's hinges (:mod:`simcat.hydro.modes`), DOFs after the six.
    hull_parts : tuple of (float, ndarray (6, 6), WaterplaneIntegrals)
        Each hull's mass [kg], mass matrix about its own reference point and integrals (what
        the hinge modes' matrices are built from).
    """

    name: str
    hulls: tuple[BodySpec, ...]
    meshes: tuple[PanelMesh, ...]
    reference_point: np.ndarray
    mass: float
    center_of_gravity: np.ndarray
    mass_matrix: np.ndarray
    integrals: WaterplaneIntegrals
    extra_damping: Mapping[str, np.ndarray] = field(default_factory=dict)
    modes: tuple[Any, ...] = ()
    hull_parts: tuple[tuple[float, np.ndarray, WaterplaneIntegrals], ...] = ()

    def hydrostatic_stiffness(self, *, rho: float, g: float) -> np.ndarray:
        """6x6 hydrostatic stiffness about the reference point."""
        return hydrostatic_stiffness(self.integrals, reference_point=self.reference_point, mass=self.mass,
                                     center_of_gravity=self.center_of_gravity, rho=rho, g=g)

    def info(self) -> BodyInfo:
        """The database's metadata of this body."""
        return BodyInfo(name=self.name, reference_point=self.reference_point,
                        center_of_gravity=self.center_of_gravity,
                        center_of_buoyancy=self.integrals.center_of_buoyancy,
                        volume=self.integrals.volume, mass=self.mass,
                        hulls=tuple(h.name for h in self.hulls), modes=tuple(m.name for m in self.modes))


def _hull_mass(case: Case, index: int, spec: BodySpec, integrals: WaterplaneIntegrals) -> float:
    displaced = case.environment.rho * integrals.volume
    if spec.mass is None:
        return displaced
    if abs(spec.mass - displaced) > MASS_TOLERANCE * displaced and not spec.allow_mass_mismatch:
        raise CaseError(str(case.path), f"bodies[{index}].mass",
                        f"differs from the displaced mass {displaced:.6g} kg by more than "
                        f"{MASS_TOLERANCE:.0%}; say mass = \"displacement\" or set "
                        "allow_mass_mismatch = true", spec.mass)
    return spec.mass


def _hull_mass_matrix(spec: BodySpec, mass: float) -> np.ndarray:
    if spec.inertia_matrix is not None:
        return np.array(spec.inertia_matrix, dtype=float)
    inertia_cog = mass * np.diag(np.asarray(spec.radii_of_gyration) ** 2)
    return rigid_body_mass_matrix(mass=mass, center_of_gravity=spec.center_of_gravity_global,
                                  reference_point=spec.reference_point_global, inertia_cog=inertia_cog)


def configuration_bodies(case: Case, configuration: str | None = None) -> list[RigidBody]:
    """The rigid bodies of a configuration, in DOF order.

    Parameters
    ----------
    case : Case
    configuration : str, optional
        Name of a ``[[configurations]]`` entry; the main (first) one by default.
    """
    config = case.configuration(configuration)
    panel = case.mesh.panel_size
    out = []
    for member in config.members:
        try:
            group = case.group(member)
            hull_names = group.members
        except KeyError:
            group, hull_names = None, (member,)
        specs = [case.body(h) for h in hull_names]
        meshes = [hull_mesh(s, panel_size=panel, grading=case.mesh.grading) for s in specs]
        integrals = [mesh_integrals(m) for m in meshes]
        masses = [_hull_mass(case, case.bodies.index(s), s, w) for s, w in zip(specs, integrals, strict=True)]
        total = float(sum(masses))
        cog = sum((m * s.center_of_gravity_global for m, s in zip(masses, specs, strict=True)), np.zeros(3)) / total
        if group is None:
            ref = specs[0].reference_point_global
            mass_matrix = _hull_mass_matrix(specs[0], masses[0])
            damping = specs[0].extra_damping
            modes: tuple[HingeModeSpec, ...] = ()
        else:
            ref = cog if group.reference_point is None else np.asarray(group.reference_point, dtype=float)
            mass_matrix = sum((transform_mass_matrix(_hull_mass_matrix(s, m), s.reference_point_global - ref)
                               for s, m in zip(specs, masses, strict=True)), np.zeros((6, 6)))
            damping = group.extra_damping
            modes = group.modes
        w_total = integrals[0]
        for w in integrals[1:]:
            w_total = w_total + w
        out.append(RigidBody(name=member, hulls=tuple(specs), meshes=tuple(meshes), reference_point=ref,
                             mass=total, center_of_gravity=cog, mass_matrix=mass_matrix,
                             integrals=w_total, extra_damping=damping, modes=modes,
                             hull_parts=tuple((m, _hull_mass_matrix(s, m), w) for s, m, w
                                              in zip(specs, masses, integrals, strict=True))))
    return out


def body_matrices(bodies: list[RigidBody], *, rho: float, g: float,
                  modes: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Block-diagonal mass matrix and hydrostatic stiffness of the bodies (6N x 6N, plus the
    hinge modes of groups unless ``modes`` is False: :func:`simcat.hydro.modes.mode_matrices`)."""
    from scipy.linalg import block_diag

    from .modes import mode_matrices

    blocks = [mode_matrices(b, rho=rho, g=g) if modes and b.modes else
              (b.mass_matrix, b.hydrostatic_stiffness(rho=rho, g=g)) for b in bodies]
    return block_diag(*[m for m, _ in blocks]), block_diag(*[c for _, c in blocks])


def with_body_matrices(case: Case, db: Any, configuration: str | None = None) -> Any:
    """``db`` (a :class:`~simcat.hydro.database.HydroDB`) with the mass, hydrostatic stiffness
    and body records the case gives now: mass properties are no BEM inputs, so a stored
    database follows a change of them without a new BEM run."""
    bodies = configuration_bodies(case, configuration)
    mass, stiffness = body_matrices(bodies, rho=case.environment.rho, g=case.environment.g)
    return db.replace(mass_matrix=mass, hydrostatic_stiffness=stiffness,
                      bodies=tuple(b.info() for b in bodies))
