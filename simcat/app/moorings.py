"""The moorings' statics as a keyed artefact: the main configuration's static equilibrium under
its ``[[moorings]]`` and the lines' linearised stiffness there, stored in ``moorings/`` and
reused while the database, the bodies, the connectors and the lines are unchanged; the
frequency domain adds the stiffness to the connectors' (:func:`with_mooring_stiffness`), the
time domain starts its MoorDyn element from it; and the lines' dynamic stiffness and damping
about that equilibrium on the main database's frequencies (:func:`mooring_impedance`, stored in
``mooring_dynamics/``), which the frequency domain adds beyond K_lin."""

from __future__ import annotations

import dataclasses
import logging
from typing import Any

import h5py
import numpy as np

from ..connectors import Connectors
from ..timedomain.mooring_dynamics import AMPLITUDE, LineImpedance, line_impedance
from ..timedomain.mooring_system import build_systems, moored_elements, static_equilibrium
from ..timedomain.system import coupled_system
from . import store
from .results.file import update
from .results.moorings import (
    read_mooring_dynamics,
    read_moorings,
    write_mooring_dynamics,
    write_moorings,
)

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


def line_dynamics(p: Any) -> tuple[bool, float]:
    """(``[frequency_domain] line_dynamics``, ``line_amplitude`` [m]): whether the frequency
    domain takes the lines' dynamics, and their linearisation's amplitude (defaults: True,
    :data:`~simcat.timedomain.mooring_dynamics.AMPLITUDE`)."""
    spec = p.case.stages.frequency_domain
    if spec is None:
        return True, AMPLITUDE
    return bool(spec.line_dynamics), float(spec.line_amplitude)


def mooring_dynamics_key(p: Any) -> str:
    """The key of the lines' dynamic stiffness and damping: the statics' key, the main
    database's frequencies and the linearisation's amplitude; the statics' key alone when
    the case asks for K_lin alone (``line_dynamics = false``)."""
    wanted, amplitude = line_dynamics(p)
    if not wanted:
        return moorings_key(p)
    db = p.database(p.main)
    return store.artefact_key("mooring_dynamics", statics=moorings_key(p),
                              omega=store.digest(db.omega), amplitude=amplitude)


def mooring_impedance(p: Any, configuration: str | None = None) -> LineImpedance | None:
    """The lines' :class:`~simcat.timedomain.mooring_dynamics.LineImpedance` about the main
    configuration's equilibrium on its database's frequencies (stored or computed and stored:
    one MoorDyn drive per coupled DOF); None where :func:`mooring_statics` is None or the case
    sets ``[frequency_domain] line_dynamics = false``."""
    statics = mooring_statics(p, configuration)
    wanted, amplitude = line_dynamics(p)
    if statics is None or not wanted:
        return None
    key = mooring_dynamics_key(p)
    if store.current(p.path, "mooring_dynamics", key, what="moorings' dynamics"):
        with h5py.File(p.path, "r") as f:
            omega, k, b, amplitude = read_mooring_dynamics(f)
        log.info("moorings: stored dynamic stiffness and damping reused")
        return LineImpedance(omega=omega, stiffness=k, damping=b, amplitude=amplitude)
    db = p.database(p.main)
    env = p.case.environment
    systems = build_systems(p.case.stages.moorings, db, water_depth=env.water_depth, rho=env.rho, g=env.g)
    imp = line_impedance(systems, statics[0], db.omega, amplitude=amplitude)
    with update(p.path, case_text=p.case.text) as f:
        store.mark(write_mooring_dynamics(f, imp.omega, imp.stiffness, imp.damping, imp.amplitude), key)
    return imp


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


def with_moored_drift(system: Any, statics: tuple[np.ndarray, np.ndarray] | None,
                      impedance: LineImpedance | None = None) -> Any:
    """The coupled system of a moored run with its drift built from the moored RAOs: its
    ``drift_connectors`` are its connectors plus the lines' linearised stiffness at their
    equilibrium (``statics`` of :func:`mooring_statics`; the system as it is when None), and
    its ``drift_impedance`` the lines' dynamics beyond it (``impedance`` of
    :func:`mooring_impedance`, none when None): the frequency domain's moored RAOs. The lines
    act in the run as MoorDyn's elements; the drift (Newman's T, simcat's own QTF) is
    quadratic in the first-order motions, which they change (docs/drift.md)."""
    if statics is None:
        return system
    excess = None if impedance is None else impedance.impedance(system.db.omega, without=statics[1])
    return dataclasses.replace(system, drift_connectors=with_mooring_stiffness(
        system.connectors, statics[1], tuple(system.dof_names)), drift_impedance=excess)


def moored_check(p: Any, configuration: str | None = None) -> tuple[Any, Any] | None:
    """``simcat check`` with the lines: (the frequency domain's system, the bodies with the
    lines' linearised stiffness K_lin added to their connectors and their dynamic stiffness
    and damping beyond it in its frequency response, :func:`mooring_impedance`; the time
    domain's element, MoorDyn's lines from their static equilibrium), or None without
    moorings on that configuration. The extra damping is the time-domain system's (fractions
    of critical taken without K_lin), so that both domains damp alike."""
    statics = mooring_statics(p, configuration)
    if statics is None:
        return None
    system = p.system(configuration)
    conn = with_mooring_stiffness(system.connectors, statics[1], tuple(system.dof_names))
    fd = dataclasses.replace(coupled_system(system.db, conn, system.extra_damping, system.radiation),
                             line_impedance=mooring_impedance(p, configuration), line_static=statics[1])
    return fd, moored_elements(p.case, system, p.case.stages.moorings, statics=statics)


def moored_run(p: Any, case: Any, system: Any, elements: Any, configuration: str | None,
               drift_force: str, *, variant: bool = False) -> tuple[Any, Any]:
    """(the system, the elements) of a moored run, ``simcat simulate``'s and a sweep task's
    alike: MoorDyn's lines beside ``elements`` from their static equilibrium, and, with a drift
    force (``drift_force`` not ``"none"``), the system's drift built from the moored RAOs
    (:func:`with_moored_drift`: the lines' K_lin there and their dynamics beyond it).

    The case's own system (``variant`` False) takes the stored statics and dynamics of
    ``configuration`` (:func:`mooring_statics`, :func:`mooring_impedance`); a sweep's variant
    (``case`` its case, ``system`` its coupled system on the main database) solves its own
    equilibrium against its model's C_bb + K_c, and its lines' dynamics about it (the main
    configuration's when its offset is the main one's to 1e-9 m or rad: a variant of damping
    alone)."""
    specs = case.stages.moorings
    if not variant:
        statics = mooring_statics(p, configuration)
        elements = moored_elements(case, system, specs, elements, statics=statics)
        if drift_force == "none":
            return system, elements
        return with_moored_drift(system, statics, mooring_impedance(p, configuration)), elements
    env = case.environment
    systems = build_systems(specs, system.db, water_depth=env.water_depth, rho=env.rho, g=env.g)
    own = static_equilibrium(systems, np.asarray(system.model.stiffness, dtype=float))
    elements = moored_elements(case, system, specs, elements, statics=own)
    if drift_force == "none":
        return system, elements
    impedance = mooring_impedance(p, configuration)
    main = mooring_statics(p, p.main)
    if impedance is not None and (main is None or not np.allclose(own[0], main[0], rtol=0.0,
                                                                  atol=1e-9)):
        impedance = line_impedance(systems, own[0], system.db.omega, amplitude=line_dynamics(p)[1])
    return with_moored_drift(system, own, impedance), elements
