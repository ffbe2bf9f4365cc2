"""The moorings' statics as a keyed artefact: the main configuration's static equilibrium under
its ``[[moorings]]`` and the lines' linearised stiffness there, stored in ``moorings/`` and
reused while the database, the bodies, the connectors and the lines are unchanged; the
frequency domain adds the stiffness to the connectors' (:func:`with_mooring_stiffness`), the
time domain starts its MoorDyn element from it."""

from __future__ import annotations

import dataclasses
import logging
from typing import Any

import h5py
import numpy as np

from ..connectors import Connectors
from ..timedomain.mooring_system import build_systems, moored_elements, static_equilibrium
from ..timedomain.system import coupled_system
from . import store
from .results.file import update
from .results.moorings import read_moorings, write_moorings

log = logging.getLogger(__name__)


def moorings_key(p: Any) -> str:
    """The key of the main configuration's mooring statics."""
    db = p.database(p.main)
    return store.artefact_key("moorings", database=p.database_key(p.main),
                              bodies=store.digest(db.mass_matrix, db.hydrostatic_stiffness,
                                                  *[b.reference_point for b in db.bodies]),
                              connectors=p.connectors_key(p.main),
                              specs=p.case.stages.moorings)


def mooring_statics(p: Any, configuration: str | None = None) -> tuple[np.ndarray, np.ndarray] | None:
    """(offset (n,) [m, rad], stiffness (n, n) [N/m, N, N m/rad]) of the case's moorings on
    the main configuration (stored or computed and stored); None for another configuration or
    a case without moorings."""
    specs = p.case.stages.moorings
    name = p.main if configuration is None else configuration
    if not specs or name != p.main:
        return None
    key = moorings_key(p)
    if store.current(p.path, "moorings", key, what="moorings"):
        with h5py.File(p.path, "r") as f:
            _, offset, k = read_moorings(f)
        log.info("moorings: stored static equilibrium reused")
        return offset, k
    db = p.database(name)
    conn = p.connectors(name)
    c = np.asarray(db.hydrostatic_stiffness, dtype=float)
    if conn is not None:
        c = c + conn.stiffness
    env = p.case.environment
    systems = build_systems(specs, db, water_depth=env.water_depth, rho=env.rho, g=env.g)
    offset, k = static_equilibrium(systems, c)
    big = [f"{db.dof_names[i]} {offset[i]:+.4g}" for i in np.flatnonzero(np.abs(offset) > 1e-6)]
    log.info("moorings: static equilibrium offset %s", ", ".join(big) or "none")
    with update(p.path, case_text=p.case.text) as f:
        store.mark(write_moorings(f, tuple(db.dof_names), offset, k), key)
    return offset, k


def with_mooring_stiffness(conn: Connectors | None, stiffness: np.ndarray | None,
                           dof_names: tuple[str, ...]) -> Connectors | None:
    """The connectors with the moorings' linearised stiffness added to their summed K_c
    (connectors of none when the case has none); ``conn`` itself without moorings."""
    if stiffness is None:
        return conn
    if conn is None:
        n = len(dof_names)
        zero = np.zeros((n, n))
        conn = Connectors(dof_names=tuple(dof_names), mass=zero, stiffness=zero, damping=zero,
                          force_names=(), node_names=(), items=(),
                          force_from_motion=np.zeros((0, n)), force_from_acceleration=np.zeros((0, n)),
                          force_from_velocity=np.zeros((0, n)), node_transform=np.zeros((0, n)))
    return dataclasses.replace(conn, stiffness=conn.stiffness + stiffness)


def with_moored_drift(system: Any, statics: tuple[np.ndarray, np.ndarray] | None) -> Any:
    """The coupled system of a moored run with its drift built from the moored RAOs: its
    ``drift_connectors`` are its connectors plus the lines' linearised stiffness at their
    equilibrium (``statics`` of :func:`mooring_statics`; the system as it is when None). The
    lines act in the run as MoorDyn's elements; the drift (Newman's T, simcat's own QTF) is
    quadratic in the first-order motions, which they change (docs/drift.md)."""
    if statics is None:
        return system
    return dataclasses.replace(system, drift_connectors=with_mooring_stiffness(
        system.connectors, statics[1], tuple(system.dof_names)))


def moored_check(p: Any, configuration: str | None = None) -> tuple[Any, Any] | None:
    """``simcat check`` with the lines: (the frequency domain's system, the bodies with the
    lines' linearised stiffness K_lin added to their connectors; the time domain's element,
    MoorDyn's lines from their static equilibrium), or None without moorings on that
    configuration. The extra damping is the time-domain system's (fractions of critical
    taken without K_lin), so that both domains damp alike."""
    statics = mooring_statics(p, configuration)
    if statics is None:
        return None
    system = p.system(configuration)
    conn = with_mooring_stiffness(system.connectors, statics[1], tuple(system.dof_names))
    fd = coupled_system(system.db, conn, system.extra_damping, system.radiation)
    return fd, moored_elements(p.case, system, p.case.stages.moorings, statics=statics)
