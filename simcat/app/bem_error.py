"""The BEM's discretisation error with every result: ``[mesh] error_estimate = true``.

The case is solved again on a mesh of panel size h / sqrt(2) (all frequencies: the error of a
constant-panel BEM is largest near the resonances and the irregular frequencies, which a subset
of frequencies would straddle, and a database's frequencies are what the RAOs read). Each
coefficient's error is estimated by Richardson extrapolation from the two meshes,

    e(h) = Q(h) - Q(0) ~ (Q(h) - Q(h / r)) r^p / (r^p - 1),    r = sqrt(2),

with the order p of the constant-panel method assumed, p = 1 (:data:`ASSUMED_ORDER`; the
order observed on three meshes is p >= 1 for the floating hemisphere and the barge, so p = 1
errs on the large side: ``validation/bem_error_order.py``). The estimate is the error of the
stored database (the case's own mesh), signed: Q(h) - Q(0) estimated. It is stored beside
the database as ``hydro/<quantity>_error``; the refined database itself under
``<c>/bem_error/`` with its own BEM key (reused like the database). The RAOs get theirs by
linear propagation, dX = H^-1 (dF - dH X), dH = -omega^2 dA - i omega dB
(:func:`motion_error`), stored as ``rao/motion_error``; a variant's RAOs (the main
configuration's database and errors, the variant's connectors and extra damping) get the same
propagation through the variant's own H, stored as ``variants/<v>/rao/motion_error``.
"""

from __future__ import annotations

import dataclasses
import logging
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CaseError
from ..hydro.database import HydroDB

if TYPE_CHECKING:
    from .pipeline import Pipeline

log = logging.getLogger(__name__)

REFINEMENT = float(np.sqrt(2.0))
"""Ratio r of the panel sizes of the case's mesh and the refined one."""
ASSUMED_ORDER = 1.0
"""Order p of the constant-panel BEM's error, e ~ h^p, assumed with two meshes."""
SAFETY_FACTOR = 3.0
"""Roache's factor of safety of a two-mesh estimate (his grid convergence index, F_s = 3):
the stored error is F_s times the Richardson estimate, a band meant to hold the true error."""
QUANTITIES = ("added_mass", "radiation_damping", "excitation_force")
"""The coefficients whose error is stored (``hydro/<name>_error``)."""


def refined_case(case: Any, ratio: float = REFINEMENT) -> Any:
    """The case with ``[mesh] panel_size`` (and a gap lid's own panel size) divided by ``ratio``."""
    mesh = case.mesh
    lid = mesh.gap_lid
    if lid is not None and lid.panel_size is not None:
        lid = dataclasses.replace(lid, panel_size=lid.panel_size / ratio)
    return dataclasses.replace(case, mesh=dataclasses.replace(mesh, panel_size=mesh.panel_size / ratio,
                                                              gap_lid=lid))


def richardson_error(coarse: np.ndarray, fine: np.ndarray, *, ratio: float = REFINEMENT,
                     order: float = ASSUMED_ORDER) -> np.ndarray:
    """Estimated error Q(h) - Q(0) of the coarse values from the coarse and a fine mesh.

    Parameters
    ----------
    coarse, fine : ndarray
        The same coefficient on panel size h and h / ``ratio`` (any units, real or complex).
    ratio : float
        h_coarse / h_fine (> 1).
    order : float
        The method's order p (e ~ h^p).

    Returns
    -------
    ndarray
        (coarse - fine) r^p / (r^p - 1), in the coefficient's units.
    """
    rp = ratio ** order
    return (np.asarray(coarse) - np.asarray(fine)) * (rp / (rp - 1.0))


def observed_order(q1: np.ndarray, q2: np.ndarray, q3: np.ndarray, *,
                   ratio: float = REFINEMENT) -> np.ndarray:
    """Observed order p = log(|q1 - q2| / |q2 - q3|) / log(r) of three meshes h, h/r, h/r^2."""
    d12, d23 = np.abs(np.asarray(q1) - q2), np.abs(np.asarray(q2) - q3)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.log(d12 / d23) / np.log(ratio)


def coefficient_errors(coarse: HydroDB, fine: HydroDB, *, ratio: float = REFINEMENT,
                       order: float = ASSUMED_ORDER, safety: float = SAFETY_FACTOR) -> dict[str, np.ndarray]:
    """``safety`` times :func:`richardson_error` of A [kg..], B [kg/s..] and F [N/m..] of
    ``coarse`` (same DOFs, frequencies and headings as ``fine``)."""
    if coarse.dof_names != fine.dof_names or not np.array_equal(coarse.omega, fine.omega):
        raise ValueError("the refined database has other DOFs or frequencies than the database")
    return {q: safety * richardson_error(getattr(coarse, q), getattr(fine, q), ratio=ratio, order=order)
            for q in QUANTITIES}


def effective_ratio(case: Any, fine_case: Any, name: str | None = None) -> float:
    """h_coarse / h_fine from the panel counts, sqrt(N_fine / N_coarse) (h ~ N^-1/2 on a surface):
    a box or cylinder is panelled with a whole number of panels an edge, so panel_size / sqrt(2)
    refines by sqrt(2) only on average (a 5 m draft keeps 2 panels from 4 m to 2.83 m)."""
    from ..hydro.cost import estimate_bem_cost

    return float(np.sqrt(estimate_bem_cost(fine_case, name).panels / estimate_bem_cost(case, name).panels))


def motion_error(impedance: np.ndarray, omega: np.ndarray, motion: np.ndarray,
                 errors: dict[str, np.ndarray]) -> np.ndarray:
    """The RAOs' error by linear propagation of the coefficients' errors.

    dX = H^-1 (dF - dH X), dH = -omega^2 dA - i omega dB.

    Parameters
    ----------
    impedance : ndarray (nw, n, n) complex
        H(omega) (:func:`simcat.freqdomain.solve.impedance_matrix`).
    omega : ndarray (nw,)
        [rad/s].
    motion : ndarray (nb, nw, n) complex
        X [m/m, rad/m].
    errors : dict
        :func:`coefficient_errors`.

    Returns
    -------
    ndarray (nb, nw, n) complex
        dX [m/m, rad/m].
    """
    w = np.asarray(omega)[:, None, None]
    dh = -w**2 * errors["added_mass"] - 1j * w * errors["radiation_damping"]     # (nw, n, n)
    rhs = np.transpose(errors["excitation_force"], (1, 2, 0)) \
        - dh @ np.transpose(motion, (1, 2, 0))                                  # (nw, n, nb)
    return np.transpose(np.linalg.solve(impedance, rhs), (2, 0, 1))


def refuse_mesh_files(case: Any, name: str) -> None:
    """Refuse ``[mesh] error_estimate = true`` on a configuration with a mesh-file hull (its
    panels do not follow ``panel_size``): a :class:`~simcat.errors.CaseError` naming the case
    file, ``mesh.error_estimate`` and the value."""
    from ..hydro.bem import configuration_bodies

    for b in configuration_bodies(case, name):
        for h in b.hulls:
            if h.hull.file is not None:
                raise CaseError(str(case.path), "mesh.error_estimate",
                                f"solves again on panel_size / sqrt(2), which the mesh file "
                                f"{str(h.hull.file)!r} of hull {h.name!r} does not follow: set "
                                "error_estimate = false (or give the hull as a box or cylinder)", True)


def ensure_errors(p: Pipeline, name: str, db: HydroDB) -> None:
    """Store ``hydro/<quantity>_error`` of configuration ``name`` (database ``db``): the refined
    database from the file when its BEM key is unchanged, else solved and stored; nothing
    written when the stored errors already belong to these two databases."""
    from ..hydro.bem import bem_input_hash, uses_direct_solver
    from ..hydro.reuse import reuse_source
    from . import guards, store
    from .pipeline import _sub, configuration_group
    from .results.file import update
    from .results.hydro import error_key_of, read_hydrodb, write_errors, write_hydrodb

    case = p.case
    if case.hydrodynamics.source is not None:
        return
    if uses_direct_solver(case, name):
        refuse_direct(case, name)
    source = reuse_source(case, name)
    if source is not None:
        ensure_derived_errors(p, name, source)
        return
    fine_case = refined_case(case)
    group = configuration_group(case, name)
    key, fine_key = bem_input_hash(case, p.configuration(name)), bem_input_hash(fine_case, p.configuration(name))
    error_key = store.digest(np.frombuffer(f"{key}/{fine_key}/{ASSUMED_ORDER}/{SAFETY_FACTOR}".encode(), np.uint8))
    if error_key_of(p.path, group) == error_key:
        return
    fine_group = _sub(group, "bem_error")
    if store.current(p.path, _sub(fine_group, "hydro"), fine_key,
                     what=f"configuration {name!r}: refined BEM database"):
        fine = read_hydrodb(p.path, group=fine_group)
        log.info("configuration %r: stored refined BEM database reused", name)
    else:
        guards.guard_bem(fine_case, name, force=p.force_bem)
        log.info("configuration %r: solving the BEM on the refined mesh (panel size %.4g m) for the "
                 "error estimate", name, fine_case.mesh.panel_size)
        fine = p.solvers.solve_case(fine_case, name, progress=p.progress)
    ratio = effective_ratio(case, fine_case, name)
    errors = coefficient_errors(db, fine, ratio=ratio)
    with update(p.path, case_text=case.text) as f:
        write_hydrodb(f.require_group(fine_group), fine, key=fine_key)
        write_errors(f.require_group(group), errors, key=error_key, ratio=ratio, order=ASSUMED_ORDER,
                     safety=SAFETY_FACTOR)
    log.info("configuration %r: BEM error estimate stored (hydro/*_error)", name)


def refuse_unestimated(case: Any, name: str) -> None:
    """Before any BEM of configuration ``name`` with ``[mesh] error_estimate = true``: refuse
    what has no estimate, a mesh-file hull (:func:`refuse_mesh_files`) and a configuration
    solved directly (:func:`refuse_direct`)."""
    from ..hydro.bem import uses_direct_solver

    refuse_mesh_files(case, name)
    if uses_direct_solver(case, name):
        refuse_direct(case, name)


def refuse_direct(case: Any, name: str) -> None:
    """Refuse ``[mesh] error_estimate = true`` for a configuration solved by the direct method
    (a gap lid, or wave probes: :mod:`simcat.hydro.gaplid`), which has no refined solve here:
    a :class:`~simcat.errors.CaseError` naming the case file, ``mesh.error_estimate``, the
    configuration and the value."""
    cfg = case.configuration(name)
    why = "a gap lid" if cfg.has_gap_lid else "wave probes ([[wave_probes]])"
    raise CaseError(str(case.path), "mesh.error_estimate",
                    f"has no error estimate for configuration {name!r}, solved directly because of "
                    f"{why}: set error_estimate = false (or estimate the error on the case without "
                    "the lid and probes)", True)


def derived_errors(case: Any, source_errors: dict[str, np.ndarray], name: str) -> dict[str, np.ndarray]:
    """The error estimates of a configuration derived from another's solution
    (:mod:`simcat.hydro.reuse`), from its source's: the derivation is linear, A = T^T A_s T and
    F = T^T F_s, so the Richardson estimate of the derived coefficients (the same two meshes)
    is the same transform of the source's, E = T^T E_s T and T^T E_F."""
    from ..hydro.bodies import configuration_bodies
    from ..hydro.reuse import reuse_source, reuse_transform

    source = reuse_source(case, name)
    if source is None:
        raise ValueError(f"configuration {name!r} is not derived from another's solution")
    T = reuse_transform(configuration_bodies(case, source), configuration_bodies(case, name))
    out = {q: np.einsum("ip,...ij,jq->...pq", T, source_errors[q], T)
           for q in ("added_mass", "radiation_damping")}
    out["excitation_force"] = source_errors["excitation_force"] @ T
    return out


def ensure_derived_errors(p: Pipeline, name: str, source: str) -> None:
    """Store ``hydro/<quantity>_error`` of a derived configuration from its source's
    (:func:`derived_errors`; the source's are estimated first when missing)."""
    import h5py

    from . import store
    from .pipeline import configuration_group
    from .results.file import update
    from .results.hydro import error_key_of, read_errors, write_errors

    src_group, group = configuration_group(p.case, source), configuration_group(p.case, name)
    ensure_errors(p, source, p.database(source))
    src_key = error_key_of(p.path, src_group)
    with h5py.File(p.path, "r") as f:
        source_errors = read_errors(f[src_group])
        attrs = dict(f[src_group]["hydro"].attrs) if source_errors is not None else {}
    if source_errors is None or src_key is None:
        raise ValueError(f"configuration {source!r} has no stored error estimate to derive {name!r}'s from")
    from ..hydro.bem import bem_input_hash

    key = store.digest(np.frombuffer(f"{src_key}/{bem_input_hash(p.case, p.configuration(name))}".encode(), np.uint8))
    if error_key_of(p.path, group) == key:
        return
    errors = derived_errors(p.case, source_errors, name)
    with update(p.path, case_text=p.case.text) as f:
        write_errors(f.require_group(group), errors, key=key, ratio=float(attrs["error_refinement"]),
                     order=float(attrs["error_assumed_order"]), safety=SAFETY_FACTOR)
    log.info("configuration %r: BEM error estimate derived from configuration %r's (T^T E T)", name, source)


def ensure_motion_errors(p: Pipeline, run: Any) -> None:
    """Store ``rao/motion_error`` (:func:`motion_error`) of each configuration of ``run`` (a
    :class:`~simcat.app.freqstage.FrequencyDomainRun`) whose database has its errors, and of
    each variant (``variants/<v>/rao/motion_error``: the main configuration's database and
    errors, the variant's own connectors and extra damping, so its impedance H); written only
    when missing or made from other RAOs or errors."""
    import h5py

    from ..freqdomain import extra_damping
    from ..freqdomain.solve import impedance_matrix
    from . import freqstage, store
    from .pipeline import configuration_group
    from .results.file import update
    from .results.hydro import read_errors
    from .results.rao import motion_error_key_of, write_motion_error

    # (RAO group, configuration whose database and errors it uses, variant or None, RAOs, RAO key)
    entries: list[tuple[str, str, Any, Any, str]] = [(configuration_group(p.case, n), n, None, r, run.keys[n])
                                                     for n, r in run.raos.items()]
    variants = {v.name: v for v in p.case.stages.variants}
    entries += [(f"variants/{n}", p.main, variants[n], r, run.keys[f"variant:{n}"])
                for n, r in run.variants.items()]
    todo = {}
    for group, name, variant, result, rao_key in entries:
        source = configuration_group(p.case, name)
        with h5py.File(p.path, "r") as f:
            errors = read_errors(f[source])
            if errors is None:
                continue
            key = store.digest(np.frombuffer(f"{rao_key}/{f[source]['hydro'].attrs['error_input_hash']}"
                                             .encode(), np.uint8))
            if motion_error_key_of(f, group) == key:
                continue
        db = run.databases[name]
        conn = freqstage._moored(p, name, p.connectors(name, variant), db)
        case = variant.case if variant is not None else p.case
        h = impedance_matrix(db, conn, extra_damping=extra_damping(case, db, conn))
        todo[group] = (key, motion_error(h, db.omega, result.motion, errors))
    if not todo:
        return
    with update(p.path, case_text=p.case.text) as f:
        for group, (key, dx) in todo.items():
            write_motion_error(f[group] if group else f, dx, key=key)
    log.info("RAO error estimates stored (rao/motion_error) for %d configuration(s) or variant(s)", len(todo))
