"""The BEM of a configuration in frequency blocks: set up, solve a block, assemble the blocks.

:func:`simcat.hydro.bem.solve_case` is three steps, kept apart so that the middle one can run
elsewhere (a Dask worker, :mod:`simcat.app.bemcluster`):

(a) :func:`simcat.hydro.bem.prepare_bem` builds the Capytaine body of the configuration and
    everything the solve and the assembly need: a :class:`BEMSetup` (cheap; in the client);
(b) :func:`solve_block` solves every radiation and diffraction problem of some frequencies
    (and omega = inf when asked): a pure function of the setup and the block, returning
    their numbers only (a :class:`BlockResult`, a few kB a frequency);
(c) :func:`assemble_blocks` places the blocks into the :class:`HydroDB` in frequency order.

Each frequency's problems are solved from that frequency's own influence matrices (Capytaine
caches one frequency's) and the seeded Green function (:func:`simcat.hydro.green.bem_solver`),
so a frequency's numbers do not depend on the block it is solved in: with the same BLAS threads
the blocks give the one-block solve bit for bit.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import BEMError
from .database import BodyInfo, HydroDB
from .drift import DriftOperator

log = logging.getLogger(__name__)


class _DropDeepWaterAdvice(logging.Filter):
    """Capytaine advises infinite depth for every short wave in finite depth; simcat keeps the
    depth the case gives, so the advice is noise (its other checks are kept)."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "water_depth > 5*wavelength" not in record.getMessage()


_FILTER = _DropDeepWaterAdvice()


@dataclass(frozen=True)
class BEMSetup:
    """What a block's solve and the assembly need: the Capytaine body and the conditions.

    Attributes
    ----------
    path : str
        The case file, for messages.
    body : capytaine.FloatingBody
        All hulls of the configuration with their DOFs (:func:`simcat.hydro.bem.build_bem_model`).
    dof_names : tuple of str
        simcat's DOF names, in the body's DOF order.
    bodies : tuple of BodyInfo
    mass, stiffness : ndarray (n, n)
        Mass and hydrostatic stiffness matrices about the reference points.
    omega : ndarray (nw,)
        [rad/s] the case's frequencies, in the database's order.
    heading : ndarray (nb,)
        [rad] wave headings.
    water_depth, rho, g : float
        [m] (inf: deep water), [kg/m^3], [m/s^2].
    infinite_frequency : bool
        Solve the radiation at omega = inf too.
    mean_drift : bool
        Also build each block's mean drift operator (:func:`block_drift`).
    reference_points : ndarray (N, 3) or None
        [m] each body's reference point (global frame), for the drift's moments.
    """

    path: str
    body: object
    dof_names: tuple[str, ...]
    bodies: tuple[BodyInfo, ...]
    mass: np.ndarray
    stiffness: np.ndarray
    omega: np.ndarray
    heading: np.ndarray
    water_depth: float
    rho: float
    g: float
    infinite_frequency: bool
    mean_drift: bool = False
    reference_points: np.ndarray | None = None


@dataclass(frozen=True)
class BlockResult:
    """The numbers of one block of frequencies (NaN where a problem failed).

    Attributes
    ----------
    omega : ndarray (k,)
        [rad/s] the block's finite frequencies.
    added_mass, radiation_damping : ndarray (k, n, n)
        [kg ...], [kg/s ...]; row i = force on DOF i.
    diffraction_force, froude_krylov_force : ndarray (nb, k, n) complex
        [N/m, N m/m].
    added_mass_inf : ndarray (n, n) or None
        A(inf), when the block holds omega = inf.
    failed : tuple of str
        The problems that returned non-finite values, named.
    n_problems : int
        Problems solved in the block.
    drift : DriftOperator or None
        The mean drift operator of the block's finite frequencies (:func:`block_drift`).
    """

    omega: np.ndarray
    added_mass: np.ndarray
    radiation_damping: np.ndarray
    diffraction_force: np.ndarray
    froude_krylov_force: np.ndarray
    added_mass_inf: np.ndarray | None
    failed: tuple[str, ...]
    n_problems: int
    drift: DriftOperator | None = None


def block_problems(setup: BEMSetup, omega: Sequence[float] | np.ndarray, *, infinite: bool = False) -> list:
    """The Capytaine problems of a block: radiation of every DOF at each frequency, then
    diffraction at each frequency and heading, then the radiation at omega = inf
    (``infinite``)."""
    import capytaine as cpt

    common = dict(body=setup.body, water_depth=setup.water_depth, rho=setup.rho, g=setup.g)
    dofs = list(setup.body.dofs)  # type: ignore[attr-defined]
    problems = [cpt.RadiationProblem(**common, radiating_dof=d, omega=w) for w in omega for d in dofs]
    problems += [cpt.DiffractionProblem(**common, wave_direction=b, omega=w)
                 for w in omega for b in setup.heading]
    if infinite:
        problems += [cpt.RadiationProblem(**common, radiating_dof=d, omega=np.inf) for d in dofs]
    return problems


def solve_problems(problems: list, solver: object, *, progress: bool = False, n_jobs: int = 1,
                   keep_details: bool = False, velocity: dict | None = None) -> list:
    """Capytaine's ``solve_all`` of ``problems`` with its deep-water advice filtered out.

    With a dict ``velocity`` (and one process), the problems are solved a frequency at a time
    and ``velocity`` receives each frequency's hull velocity from its own matrix build, for the
    drift (:func:`simcat.hydro.hull_gradient.solve_keeping_velocity`; the same numbers).
    """
    checks = logging.getLogger("capytaine.bem.problems_checks")
    checks.addFilter(_FILTER)
    try:
        if velocity is not None and n_jobs == 1:
            from .hull_gradient import solve_keeping_velocity

            results, kept = solve_keeping_velocity(problems, solver, progress=progress, keep_details=keep_details)
            velocity.update(kept)
            return results
        return solver.solve_all(problems, n_jobs=n_jobs, progress_bar=progress,  # type: ignore[attr-defined]
                                keep_details=keep_details)
    finally:
        checks.removeFilter(_FILTER)


def _problem_label(pb: object) -> str:
    import capytaine as cpt

    if isinstance(pb, cpt.RadiationProblem):
        return f"radiation {pb.radiating_dof} at omega={float(pb.omega):.4g} rad/s"
    return (f"diffraction heading={np.rad2deg(pb.wave_direction):.4g} deg at "  # type: ignore[attr-defined]
            f"omega={float(pb.omega):.4g} rad/s")  # type: ignore[attr-defined]


def block_of(setup: BEMSetup, omega: Sequence[float] | np.ndarray, results: list) -> BlockResult:
    """The numbers of a block's solved problems (:func:`block_problems` of ``omega``)."""
    from capytaine.bem.airy_waves import froude_krylov_force

    cpt_dofs = list(setup.body.dofs)  # type: ignore[attr-defined]
    index = {d: i for i, d in enumerate(cpt_dofs)}
    w_block = np.asarray(omega, dtype=float)
    n, nw, nb = len(cpt_dofs), len(w_block), len(setup.heading)
    w_index = {float(w): i for i, w in enumerate(w_block)}
    b_index = {float(b): i for i, b in enumerate(setup.heading)}
    A = np.full((nw, n, n), np.nan)
    B = np.full((nw, n, n), np.nan)
    has_inf = any(hasattr(r, "radiating_dof") and np.isinf(float(r.problem.omega)) for r in results)
    A_inf = np.full((n, n), np.nan) if has_inf else None
    diffraction = np.full((nb, nw, n), np.nan, dtype=complex)
    fk = np.full((nb, nw, n), np.nan, dtype=complex)
    failed = []
    for res in results:
        pb = res.problem
        if hasattr(res, "radiating_dof"):
            values = np.array([[res.added_mass[d], res.radiation_damping[d]] for d in cpt_dofs], dtype=float)
        else:
            values = np.array([res.forces[d] for d in cpt_dofs], dtype=complex)
        if not np.all(np.isfinite(values)):
            failed.append(_problem_label(pb) + (f" ({res.exception})" if hasattr(res, "exception") else ""))
            continue
        if hasattr(res, "radiating_dof"):
            j = index[res.radiating_dof]
            if np.isinf(float(pb.omega)):
                A_inf[:, j] = values[:, 0]  # type: ignore[index]
            else:
                k = w_index[float(pb.omega)]
                # column j: the force on every DOF i due to motion of DOF j (F_i = -A_ij a_j)
                A[k, :, j] = values[:, 0]
                B[k, :, j] = values[:, 1]
        else:
            k, m = w_index[float(pb.omega)], b_index[float(pb.wave_direction)]
            diffraction[m, k] = values
            f = froude_krylov_force(pb)
            fk[m, k] = [f[d] for d in cpt_dofs]
    return BlockResult(omega=w_block, added_mass=A, radiation_damping=B, diffraction_force=diffraction,
                       froude_krylov_force=fk, added_mass_inf=A_inf, failed=tuple(failed),
                       n_problems=len(results))


def solve_block(setup: BEMSetup, omega: Sequence[float], *, infinite: bool = False,
                blas_threads: int | None = 1) -> BlockResult:
    """Solve the problems of a block of frequencies (the task a Dask worker runs).

    Parameters
    ----------
    setup : BEMSetup
    omega : sequence of float
        [rad/s] finite frequencies of the case (any subset, any order).
    infinite : bool
        Also the radiation at omega = inf.
    blas_threads : int or None
        BLAS threads during the solve (threadpoolctl); None leaves them as they are.

    Returns
    -------
    BlockResult
        With the block's mean drift operator when ``setup.mean_drift`` (:func:`block_drift`).
    """
    from .green import bem_solver

    problems = block_problems(setup, omega, infinite=infinite)
    limits: contextlib.AbstractContextManager = contextlib.nullcontext()
    if blas_threads is not None:
        from threadpoolctl import threadpool_limits

        limits = threadpool_limits(limits=blas_threads)
    with limits:
        solver = bem_solver()
        velocity: dict | None = {} if setup.mean_drift else None
        results = solve_problems(problems, solver, keep_details=setup.mean_drift, velocity=velocity)
        block = block_of(setup, omega, results)
        if setup.mean_drift and len(omega) and not block.failed:
            block = dataclasses.replace(block, drift=block_drift(setup, solver, results, omega, velocity=velocity))
    return block


def block_drift(setup: BEMSetup, solver: object, results: list, omega: Sequence[float] | np.ndarray,
                *, velocity: dict | None = None) -> DriftOperator:
    """The mean drift operator of a block's frequencies from its solved problems (with their
    sources), its control surfaces panelled for the case's shortest wave (``setup.omega``): each
    frequency's numbers are those of the one-block build. ``velocity``: the hull velocity kept
    by :func:`solve_problems`."""
    from .drift import drift_operator

    if setup.reference_points is None:
        raise ValueError(f"{setup.path}: the BEM setup has no reference points for the mean drift")
    log.info("mean drift: panel fields of %d problems", len(results))
    return drift_operator(solver, results, omega=np.asarray(omega, dtype=float), heading=setup.heading,
                          reference_points=setup.reference_points, rho=setup.rho, g=setup.g,
                          surface_omega=setup.omega, hull_velocity=velocity)


def _merged_drift(setup: BEMSetup, blocks: Sequence[BlockResult]) -> DriftOperator | None:
    """The blocks' drift operators placed in the setup's frequency order (None without drift)."""
    parts = [b for b in blocks if len(b.omega)]
    if not setup.mean_drift or not parts:
        return None
    missing = [f"{w:.4g}" for b in parts if b.drift is None for w in b.omega]
    if missing:
        raise BEMError(f"{setup.path}: the BEM blocks of omega = {', '.join(missing)} rad/s have no mean drift")
    w_index = {float(w): i for i, w in enumerate(setup.omega)}
    order = np.argsort([w_index[float(w)] for b in parts for w in b.omega], kind="stable")
    ops = [b.drift for b in parts if b.drift is not None]
    surfaces = [op.control_surface for op in ops]
    return DriftOperator(
        quadratic=np.concatenate([op.quadratic for op in ops], axis=1)[:, order],
        theta=ops[0].theta,
        kochin_diffraction=np.concatenate([op.kochin_diffraction for op in ops], axis=1)[:, order],
        kochin_radiation=np.concatenate([op.kochin_radiation for op in ops], axis=0)[order],
        wavenumber=np.concatenate([op.wavenumber for op in ops])[order],
        control_surface=None if any(c is None for c in surfaces)
        else np.concatenate([c for c in surfaces if c is not None], axis=1)[:, order])


def assemble_blocks(setup: BEMSetup, blocks: Sequence[BlockResult]) -> HydroDB:
    """The database of a configuration from blocks covering each of its frequencies once
    (and omega = inf when the setup asks), placed in the setup's frequency order.

    Raises
    ------
    BEMError
        When a problem returned non-finite values (the message names them), or a frequency is
        missing.
    """
    failed = [f for b in blocks for f in b.failed]
    if failed:
        total = sum(b.n_problems for b in blocks)
        shown = "; ".join(failed[:5]) + (f"; and {len(failed) - 5} more" if len(failed) > 5 else "")
        raise BEMError(f"{setup.path}: the BEM engine returned non-finite values for "
                       f"{len(failed)} of {total} problems: {shown}")
    w_index = {float(w): i for i, w in enumerate(setup.omega)}
    n, nw, nb = len(setup.dof_names), len(setup.omega), len(setup.heading)
    A = np.full((nw, n, n), np.nan)
    B = np.full((nw, n, n), np.nan)
    diffraction = np.full((nb, nw, n), np.nan, dtype=complex)
    fk = np.full((nb, nw, n), np.nan, dtype=complex)
    A_inf = None
    seen = np.zeros(nw, dtype=bool)
    for b in blocks:
        k = np.array([w_index[float(w)] for w in b.omega], dtype=int)
        A[k], B[k] = b.added_mass, b.radiation_damping
        diffraction[:, k], fk[:, k] = b.diffraction_force, b.froude_krylov_force
        seen[k] = True
        if b.added_mass_inf is not None:
            A_inf = b.added_mass_inf
    missing = [f"{w:.4g}" for w, s in zip(setup.omega, seen, strict=True) if not s]
    if missing or (setup.infinite_frequency and A_inf is None):
        raise BEMError(f"{setup.path}: the BEM blocks miss omega = {', '.join(missing) or 'inf'} rad/s")
    drift = _merged_drift(setup, blocks)
    return HydroDB(dof_names=setup.dof_names, bodies=setup.bodies, omega=setup.omega,
                   heading=setup.heading, added_mass=A, radiation_damping=B, excitation_force=fk + diffraction,
                   froude_krylov_force=fk, diffraction_force=diffraction, added_mass_inf=A_inf,
                   hydrostatic_stiffness=setup.stiffness, mass_matrix=setup.mass,
                   water_depth=setup.water_depth, rho=setup.rho, g=setup.g, drift=drift)
