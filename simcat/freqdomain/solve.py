"""The coupled frequency-domain solve (seed Eq. 1, 16-18) and the case's extra damping.

For every frequency omega and heading beta of a :class:`~simcat.hydro.HydroDB`,

    [-omega^2 (M_bb + A(omega) + M_c) - i omega (B(omega) + B_v + B_c) + C_bb + K_c] X_b = F(omega, beta)

is solved for the rigid-body motions X_b (time convention x(t) = Re{X exp(-i omega t)}), with
M_c, K_c, B_c the connectors' condensed matrices moved to the bodies' reference points
(``conn.mass``, ``conn.stiffness``, ``conn.damping`` of :mod:`simcat.connectors`) and B_v the
extra linear damping of the case (:func:`extra_damping`). From X_b follow the forces at the
connectors' master nodes F_m = (-omega^2 M~ + K~ - i omega B~) T_bm X_b and the master and slave
node motions X_m = T_bm X_b, X_s = T_ms X_m (``conn.forces``, ``conn.node_motion``).

Index convention of the matrices: ``added_mass[w, i, j]`` is the force in DOF i per unit
acceleration of DOF j (Capytaine's ``influenced_dof``, ``radiating_dof``).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from ..conventions import RIGID_DOFS, point_transform
from ..errors import CaseError
from ..hydro.database import HydroDB
from ..hydro.drift import design_drift, far_field_drift, mean_drift

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class RAOResult:
    """Response amplitude operators of N connected rigid bodies, and what follows from them.

    Attributes
    ----------
    dof_names : tuple of str (n,)
    omega : ndarray (nw,)
        Angular frequencies [rad/s].
    heading : ndarray (nb,)
        Wave headings [rad].
    motion : ndarray (nb, nw, n) complex
        X_b per unit wave amplitude [m/m, rad/m], about each body's reference point, phase
        relative to the incident wave at the global origin.
    extra_damping : ndarray (n, n)
        The B_v used [kg/s, kg m/s, kg m^2/s].
    connector_force : ndarray (nb, nw, m) complex
        Forces and moments the bodies exert on the connectors at the master nodes
        [N/m, N m/m] (seed Eq. 17); the connector acts on the bodies with -T_bm^T F_m.
    connector_force_names : tuple of str (m,)
    node_motion : ndarray (nb, nw, k) complex
        Motions of the connectors' master and slave nodes [m/m, rad/m] (seed Eq. 18).
    node_names : tuple of str (k,)
    wave_elevation : ndarray (nb, nw, n_probe) complex or None
        Free-surface elevation eta/a at the database's wave probes: incident + diffracted +
        radiated by the coupled motions [m/m].
    probe_positions : ndarray (n_probe, 3) or None
        [m], global frame.
    probe_names : tuple of str
    relative_elevation : ndarray (nb, nw, n_rel) complex or None
        For each probe with ``relative_to``: eta/a minus the vertical motion of the named body
        point per unit wave amplitude, r = eta - (X_heave + X_roll (y_p - y_ref)
        - X_pitch (x_p - x_ref)) [m/m]; r > 0 when the water rises towards the point (the air
        gap shrinks by r). Rigid-body motions only.
    relative_names : tuple of str (n_rel,)
        The probes concerned.
    relative_bodies : tuple of str (n_rel,)
        The body or hull each is relative to.
    relative_points : ndarray (n_rel, 3) or None
        The body points [m], global frame at rest.
    mean_drift : ndarray (nb, nw, n) or None
        The mean drift on every DOF per unit wave amplitude squared [N/m^2, N m/m^2] (forces
        along the global axes, moments about each body's reference point at its mean
        position), one answer per body and DOF (:func:`simcat.hydro.drift.design_drift`): the
        control surface where the body has one (surge, sway, yaw), the pressure integration
        otherwise; when the database has the drift operator.
    mean_drift_pressure : ndarray (nb, nw, n) or None
        The same by near-field pressure integration on each body, all six DOFs
        (:func:`simcat.hydro.drift.mean_drift`).
    mean_drift_control_surface : ndarray (nb, nw, n) or None
        The same by the momentum balance of a control surface around each body (heave, roll
        and pitch with the free surface inside it); NaN for a body without one, and in heave,
        roll and pitch for a hull not wall-sided at the waterline
        (:mod:`simcat.hydro.drift_control`, :mod:`simcat.hydro.drift_vertical`).
    mean_drift_spread : ndarray (nb, nw, n) or None
        |control surface - pressure integration|, the uncertainty of ``mean_drift``
        [N/m^2, N m/m^2]; NaN where one method only gives the DOF.
    mean_drift_method : tuple of str (n,)
        The method of ``mean_drift`` per DOF (``control_surface``, ``pressure_integration``).
    mean_drift_far_field : ndarray (nb, nw, 3) or None
        The far-field (momentum) mean drift of all bodies together: surge, sway [N/m^2] and yaw
        about the global z axis [N m/m^2], NaN where kh < 2 in finite depth
        (:func:`simcat.hydro.drift.far_field_drift`).
    """

    dof_names: tuple[str, ...]
    omega: np.ndarray
    heading: np.ndarray
    motion: np.ndarray
    extra_damping: np.ndarray
    connector_force: np.ndarray
    connector_force_names: tuple[str, ...]
    node_motion: np.ndarray
    node_names: tuple[str, ...]
    wave_elevation: np.ndarray | None = None
    probe_positions: np.ndarray | None = None
    probe_names: tuple[str, ...] = ()
    relative_elevation: np.ndarray | None = None
    relative_names: tuple[str, ...] = ()
    relative_bodies: tuple[str, ...] = ()
    relative_points: np.ndarray | None = None
    mean_drift: np.ndarray | None = None
    mean_drift_far_field: np.ndarray | None = None
    mean_drift_control_surface: np.ndarray | None = None
    mean_drift_pressure: np.ndarray | None = None
    mean_drift_spread: np.ndarray | None = None
    mean_drift_method: tuple[str, ...] = ()

    def dof_index(self, name: str) -> int:
        """Index of DOF ``name`` (``"barge1.heave"``)."""
        return self.dof_names.index(name)


class _NoConnectors:
    """The connectors of a case without any: zero matrices, no forces, no nodes."""

    def __init__(self, dof_names: tuple[str, ...]) -> None:
        n = len(dof_names)
        self.dof_names = tuple(dof_names)
        self.mass = np.zeros((n, n))
        self.stiffness = np.zeros((n, n))
        self.damping = np.zeros((n, n))
        self.force_names: tuple[str, ...] = ()
        self.node_names: tuple[str, ...] = ()

    def forces(self, motion: np.ndarray, acceleration: np.ndarray,
               velocity: np.ndarray | None = None) -> np.ndarray:
        return np.zeros(np.shape(motion)[:-1] + (0,), dtype=np.result_type(motion, float))

    def node_motion(self, motion: np.ndarray) -> np.ndarray:
        return np.zeros(np.shape(motion)[:-1] + (0,), dtype=np.result_type(motion, float))


def _connectors_or_none(db: HydroDB, conn: Any) -> Any:
    if conn is None:
        return _NoConnectors(db.dof_names)
    if tuple(conn.dof_names) != tuple(db.dof_names):
        raise ValueError(f"the connectors are built for DOFs {list(conn.dof_names)[:3]}..., "
                         f"the database has {list(db.dof_names)[:3]}... ({db.n_dof} DOFs)")
    return conn


def _matrix(conn: Any, name: str, n: int) -> np.ndarray:
    value = getattr(conn, name, None)
    if value is None:
        return np.zeros((n, n))
    value = np.asarray(value, dtype=float)
    if value.shape != (n, n):
        raise ValueError(f"connectors.{name} has shape {value.shape}, expected {(n, n)}")
    return value


def impedance_matrix(db: HydroDB, conn: Any = None, *, extra_damping: np.ndarray | None = None,
                     extra_stiffness: np.ndarray | None = None,
                     extra_impedance: np.ndarray | None = None) -> np.ndarray:
    """The left-hand side H(omega) of the coupled equation, (nw, n, n) complex.

    H = -omega^2 (M_bb + A + M_c) - i omega (B + B_v + B_c) + C_bb + K_c (+ extra_stiffness)
    (+ extra_impedance (nw, n, n), a frequency-dependent K(omega) - i omega B(omega): the
    mooring lines' dynamic stiffness and damping, :mod:`simcat.timedomain.mooring_dynamics`).
    """
    conn = _connectors_or_none(db, conn)
    n = db.n_dof
    mass = db.mass_matrix + _matrix(conn, "mass", n)
    stiffness = db.hydrostatic_stiffness + _matrix(conn, "stiffness", n)
    damping = _matrix(conn, "damping", n)
    if extra_damping is not None:
        damping = damping + np.asarray(extra_damping, dtype=float).reshape(n, n)
    if extra_stiffness is not None:
        stiffness = stiffness + np.asarray(extra_stiffness, dtype=float).reshape(n, n)
    w = db.omega[:, None, None]
    h = (-w**2 * (mass + db.added_mass) - 1j * w * (db.radiation_damping + damping)
         + stiffness).astype(complex)
    if extra_impedance is not None:
        h = h + np.asarray(extra_impedance, dtype=complex).reshape(h.shape)
    return h


def solve_rao(db: HydroDB, conn: Any = None, *, extra_damping: np.ndarray | None = None,
              extra_stiffness: np.ndarray | None = None,
              extra_impedance: np.ndarray | None = None,
              relative_to: Sequence[Any] = ()) -> RAOResult:
    """RAOs of the bodies of ``db`` tied by the connectors ``conn`` (seed Eq. 16-18).

    One batched linear solve over all frequencies, with the headings as right-hand sides.

    Parameters
    ----------
    db : HydroDB
        The hydrodynamic database (n DOFs, nw frequencies, nb headings).
    conn : Connectors, optional
        From :func:`simcat.connectors.build_connectors` for the same DOFs; ``None`` for free
        floating bodies.
    extra_damping : ndarray (n, n), optional
        Extra linear damping B_v [kg/s, kg m/s, kg m^2/s] (see :func:`extra_damping`).
    extra_stiffness : ndarray (n, n), optional
        Any further linear stiffness (moorings) [N/m, N, N m/rad].
    extra_impedance : ndarray (nw, n, n) complex, optional
        A frequency-dependent K(omega) - i omega B(omega) added to the left-hand side at the
        database's frequencies (the lines' dynamic stiffness and damping beyond K_lin)
        [N/m, N, N m/rad].
    relative_to : sequence of WaveProbe, optional
        The case's ``[[wave_probes]]``; those with ``relative_body`` give
        ``relative_elevation`` (:func:`relative_elevation`).

    Returns
    -------
    RAOResult
    """
    conn = _connectors_or_none(db, conn)
    n = db.n_dof
    b_v = np.zeros((n, n)) if extra_damping is None else np.asarray(extra_damping, dtype=float)
    h = impedance_matrix(db, conn, extra_damping=b_v, extra_stiffness=extra_stiffness,
                         extra_impedance=extra_impedance)
    rhs = np.transpose(db.excitation_force, (1, 2, 0))          # (nw, n, nb)
    try:
        motion = np.linalg.solve(h, rhs)
    except np.linalg.LinAlgError:
        cond = np.linalg.cond(h)
        bad = db.omega[~np.isfinite(cond) | (cond > 1e15)]
        raise ValueError(f"the coupled equation of motion is singular at omega = {bad} rad/s "
                         "(a DOF with neither mass nor stiffness?)") from None
    motion = np.transpose(motion, (2, 0, 1))                   # (nb, nw, n)
    w = db.omega[None, :, None]
    force = np.asarray(conn.forces(motion, -w**2 * motion, velocity=-1j * w * motion))
    nodes = np.asarray(conn.node_motion(motion))
    elevation = wave_elevation(db, motion)
    rel = relative_elevation(db, elevation, motion, relative_to)
    drift = far = surface = pressure = spread = None
    method: tuple[str, ...] = ()
    if db.drift is not None:
        pressure = mean_drift(db.drift, motion)
        if db.drift.control_surface is not None:
            surface = mean_drift(db.drift, motion, method="control_surface")
        drift, spread, method = design_drift(pressure, surface)
        far = far_field_drift(db.drift, motion, omega=db.omega, heading=db.heading,
                              water_depth=db.water_depth, rho=db.rho, g=db.g)
    return RAOResult(dof_names=tuple(db.dof_names), omega=np.asarray(db.omega, dtype=float),
                     heading=np.asarray(db.heading, dtype=float), motion=motion, extra_damping=b_v,
                     connector_force=force, connector_force_names=tuple(conn.force_names),
                     node_motion=nodes, node_names=tuple(conn.node_names), wave_elevation=elevation,
                     probe_positions=db.probe_positions, probe_names=tuple(db.probe_names),
                     relative_elevation=rel[0], relative_names=rel[1], relative_bodies=rel[2],
                     relative_points=rel[3], mean_drift=drift, mean_drift_far_field=far,
                     mean_drift_control_surface=surface, mean_drift_pressure=pressure,
                     mean_drift_spread=spread, mean_drift_method=method)


def wave_elevation(db: HydroDB, motion: np.ndarray) -> np.ndarray | None:
    """eta/a (nb, nw, n_probe) at the database's probes for the motions ``motion``
    (nb, nw, n): the incident and diffracted wave plus each DOF's radiated wave times its
    motion; None when the database has no probes."""
    if db.probe_positions is None or db.diffraction_elevation is None:
        return None
    if db.radiation_elevation is None:
        raise ValueError("the database has wave probes and their diffracted wave (diffraction_elevation) "
                         "but no radiated wave (radiation_elevation)")
    return db.diffraction_elevation + np.einsum("wdp,bwd->bwp", db.radiation_elevation, motion)


def relative_points(db: HydroDB, probes: Sequence[Any]) -> list[tuple[int, str, np.ndarray, int, np.ndarray]]:
    """The probes of ``probes`` with ``relative_body`` that ``db`` can serve: (index of the probe
    in ``db.probe_names``, probe name, the body point [m], the first DOF of the body that
    carries it, that body's reference point [m]). A probe whose body is not in the
    configuration (a single hull's) or that ``db`` lacks is left out."""
    out = []
    names = list(db.probe_names)
    for p in probes:
        if getattr(p, "relative_body", None) is None or p.name not in names:
            continue
        for body in db.bodies:
            if p.relative_body == body.name or p.relative_body in body.hulls:
                first = db.body_slice(body.name).start
                out.append((names.index(p.name), p.name, np.asarray(p.relative_point, dtype=float),
                            first, np.asarray(body.reference_point, dtype=float)))
                break
    return out


def point_vertical_motion(motion: np.ndarray, first: int, reference: np.ndarray,
                          point: np.ndarray) -> np.ndarray:
    """Vertical motion (...) of a body point from the motions (..., n) [m]: u_z = X_heave +
    X_roll (y_p - y_ref) - X_pitch (x_p - x_ref) (small rotations, theta x r; seed Eq. 10)
    with the body's six rigid DOFs from index ``first``."""
    r = np.asarray(point, dtype=float) - np.asarray(reference, dtype=float)
    m = np.asarray(motion)
    return m[..., first + 2] + m[..., first + 3] * r[1] - m[..., first + 4] * r[0]


def relative_elevation(db: HydroDB, elevation: np.ndarray | None, motion: np.ndarray,
                       probes: Sequence[Any]) -> tuple[np.ndarray | None, tuple[str, ...],
                                                       tuple[str, ...], np.ndarray | None]:
    """Relative elevation r = eta - u_z(point) at the probes with ``relative_to``.

    Parameters
    ----------
    db : HydroDB
    elevation : ndarray (..., n_probe) or None
        eta at the database's probes (RAO [m/m] or record [m]).
    motion : ndarray (..., n)
        The bodies' motions, same leading shape (RAO or record) [m, rad].
    probes : sequence of WaveProbe

    Returns
    -------
    (r (..., n_rel) or None, probe names, body names, points (n_rel, 3) or None)
    """
    if elevation is None:
        return None, (), (), None
    found = relative_points(db, probes)
    if not found:
        return None, (), (), None
    rel = np.stack([elevation[..., k] - point_vertical_motion(motion, first, ref, point)
                    for k, _, point, first, ref in found], axis=-1)
    bodies = tuple(next(p.relative_body for p in probes if p.name == name) for _, name, *_ in found)
    return (rel, tuple(f[1] for f in found), bodies, np.array([f[2] for f in found]))


def move_motion(motion: np.ndarray, from_point: np.ndarray, to_point: np.ndarray) -> np.ndarray:
    """Rigid-body motion (..., 6) about ``from_point`` expressed about ``to_point`` [m].

    Small rotations: u_to = u_from + theta x (to - from) (seed Eq. 10).
    """
    t = point_transform(np.asarray(to_point, dtype=float) - np.asarray(from_point, dtype=float))
    return np.asarray(motion) @ t.T


# -- extra damping -----------------------------------------------------------------------------
def _spec_of(case: Any, name: str) -> tuple[Any, str] | None:
    for i, b in enumerate(case.bodies):
        if b.name == name:
            return b, f"bodies[{i}].extra_damping"
    for i, g in enumerate(case.groups):
        if g.name == name:
            return g, f"groups[{i}].extra_damping"
    return None


def natural_frequency(omega: np.ndarray, added_mass: np.ndarray, *, mass: float,
                      stiffness: float) -> float:
    """Lowest root omega_n of omega^2 (mass + A(omega)) = stiffness [rad/s].

    ``added_mass`` (nw,) is interpolated linearly in omega and held constant beyond the grid.
    """
    omega = np.asarray(omega, dtype=float)
    a = np.asarray(added_mass, dtype=float)

    def residual(w: float) -> float:
        return w**2 * (mass + np.interp(w, omega, a)) - stiffness

    grid = np.unique(np.concatenate([omega, [0.5 * omega[0]]]))
    values = np.array([residual(w) for w in grid])
    if values[0] >= 0:
        # Below the grid A is held at A(omega_0): the root is explicit.
        return float(np.sqrt(stiffness / (mass + a[0])))
    change = np.nonzero(values >= 0)[0]
    if change.size == 0:
        return float(np.sqrt(stiffness / (mass + a[-1])))
    j = int(change[0])
    return float(brentq(residual, grid[j - 1], grid[j], xtol=1e-12))


def rigid_motion(db: HydroDB, body: str, j: int) -> np.ndarray:
    """The DOF vector (n,) of every body moving rigidly with a unit DOF ``j`` (0-5) of ``body``.

    A unit translation moves every body by it; a unit rotation about ``body``'s reference point
    p turns every body by it and moves its reference point q by e_j x (q - p) [m/rad].
    Generalised modes stay at rest.
    """
    from ..conventions import point_transform

    out = np.zeros(db.n_dof)
    p = np.asarray(db.bodies[[b.name for b in db.bodies].index(body)].reference_point, dtype=float)
    for other in db.bodies:
        s = db.body_slice(other.name)
        out[s.start:s.start + 6] = point_transform(np.asarray(other.reference_point, dtype=float) - p)[:, j]
    return out


def extra_damping(case: Any, db: HydroDB, conn: Any = None) -> np.ndarray:
    """The extra linear damping B_v of a case, (n, n) [kg/s, kg m/s, kg m^2/s].

    Each body (or rigid group) of ``db`` takes the ``extra_damping`` of its ``[[bodies]]`` or
    ``[[groups]]`` entry:

    - ``matrix``: a 6x6 matrix about the body's reference point, placed in its diagonal block;
    - ``fraction_of_critical`` = [zeta_1..zeta_6]: B_v,ii = 2 zeta_i omega_i (m_ii + A_ii(omega_i)),
      with m_ii = M_bb,ii + M_c,ii that DOF's own diagonal mass (the connectors' included),
      k_ii = C_bb,ii + (K_c r_i)_i its restoring stiffness to the earth: the hydrostatics plus
      the connectors' force when the whole arrangement moves rigidly with the DOF
      (r_i = :func:`rigid_motion`), so that springs to the earth count and connectors between
      bodies, which resist relative motion only, do not; and omega_i the lowest root of
      omega^2 (m_ii + A_ii(omega)) = k_ii (its uncoupled natural frequency). Equivalently
      B_v,ii = 2 zeta_i sqrt(k_ii (m_ii + A_ii(omega_i))). A DOF with zeta_i > 0 needs k_ii > 0.

    An imported database's own external damping (:attr:`HydroDB.external_damping`, WAMIT's
    ``.mmx``) is added here, once, to what the case gives.

    Parameters
    ----------
    case : Case
    db : HydroDB
        The database of the configuration being solved (its bodies may be rigid groups).
    conn : Connectors, optional

    Raises
    ------
    CaseError
        A fraction of critical damping asked for a DOF without restoring stiffness.
    """
    conn = _connectors_or_none(db, conn)
    n = db.n_dof
    mass = db.mass_matrix + _matrix(conn, "mass", n)
    k_conn = _matrix(conn, "stiffness", n)
    external = getattr(db, "external_damping", None)
    out = np.zeros((n, n)) if external is None else np.array(external, dtype=float)
    for body in db.bodies:
        found = _spec_of(case, body.name)
        if found is None:
            continue
        spec, key = found
        s = db.body_slice(body.name)
        for q, mode in enumerate(getattr(spec, "modes", ())):  # a generalised mode's structural damping
            if q < len(getattr(body, "modes", ())):
                out[s.stop + q, s.stop + q] += mode.damping
        if not spec.extra_damping:
            continue
        if "matrix" in spec.extra_damping:
            out[s, s] += np.asarray(spec.extra_damping["matrix"], dtype=float)
            continue
        zeta = np.asarray(spec.extra_damping["fraction_of_critical"], dtype=float)
        for j in range(6):
            if zeta[j] == 0:
                continue
            i = s.start + j
            m_ii = mass[i, i]
            k_ii = db.hydrostatic_stiffness[i, i] + k_conn[i] @ rigid_motion(db, body.name, j)
            if not k_ii > 0:
                raise CaseError(str(case.path), f"{key}.fraction_of_critical",
                                f"asks {zeta[j]} of critical damping in {RIGID_DOFS[j]} of "
                                f"{body.name!r}, which has no restoring stiffness "
                                f"({k_ii:g}); give a matrix instead", zeta.tolist())
            w_n = natural_frequency(db.omega, db.added_mass[:, i, i], mass=m_ii, stiffness=k_ii)
            a_n = float(np.interp(w_n, db.omega, db.added_mass[:, i, i]))
            out[i, i] += 2.0 * zeta[j] * w_n * (m_ii + a_n)
            log.debug("%s: omega_n = %.4f rad/s, B_v = %.4g", db.dof_names[i], w_n, out[i, i])
    return out
