"""The hull's velocity for the mean drift from the BEM's own matrix build.

The indirect method's matrix K is the normal component of the gradient of the panel-integrated
Green function at the collocation points (the hull's panel centres), K_ij = n_i . grad S(x_i, j)
plus the jump 1/2 on the diagonal. Capytaine's Fortran computes the whole gradient to form it;
the drift's pressure integration needs exactly that gradient applied to each problem's sources
(the fluid velocity at the panel centres, jump included). :class:`simcat.hydro.green.
SeededDelhommeau` with ``keep_gradient`` asks the Fortran for the three components
(``early_dot_product=False``), forms K from them (n . G: bit for bit Capytaine's own K, tested)
and keeps G of the last build. :func:`solve_keeping_velocity` solves the problems one frequency
at a time (Capytaine's own grouping and order) and, after each frequency, applies its G to the
sources of its problems: the hull velocity of the drift with no Green-function evaluation of its
own (:func:`simcat.hydro.drift.drift_operator` takes it; the waterline and control-surface points
are still evaluated there).

On a mesh with planes of symmetry the build is of the whole mesh's centres against the reference
part's panels; the velocity unfolds it as :mod:`simcat.hydro.drift_fields` does. G is kept only
when it is at most :data:`KEEP_GRADIENT_BYTES` (three times K's size; otherwise the drift
evaluates the hull's gradient itself, as before).
"""

from __future__ import annotations

import logging

import numpy as np

from . import drift_fields

log = logging.getLogger(__name__)

KEEP_GRADIENT_BYTES = 512 * 2**20
"""The largest gradient array a build keeps for the drift [bytes] (3 x rows x columns x 16)."""


def solve_keeping_velocity(problems: list, solver, *, progress: bool, keep_details: bool
                           ) -> tuple[list, dict[float, tuple[list, np.ndarray]]]:
    """Capytaine's ``solve_all`` (one process) one frequency group at a time, keeping each
    group's hull velocity from its own matrix build.

    Parameters
    ----------
    problems : list
        Capytaine problems (radiation and diffraction, indirect method).
    solver : capytaine.BEMSolver
        On :class:`simcat.hydro.green.SeededDelhommeau` (:func:`simcat.hydro.green.bem_solver`).
    progress : bool
        Capytaine's progress bar over the groups.
    keep_details : bool
        Keep the sources and potentials in the results.

    Returns
    -------
    results : list
        In ``solve_all``'s order, the same numbers.
    velocity : dict
        omega [rad/s] -> (the group's results, their fluid velocity at the hull panel centres
        (p, 3, r) [m/s per unit amplitude]); a group whose gradient was not kept is absent.
    """
    from capytaine.bem.problems_and_results import LinearPotentialFlowProblem
    from capytaine.bem.problems_checks import (
        _check_wavelength_and_irregular_frequencies,
        _check_wavelength_and_mesh_resolution,
        _check_wavelength_and_water_depth,
    )

    _check_wavelength_and_mesh_resolution(problems)
    _check_wavelength_and_water_depth(problems)
    _check_wavelength_and_irregular_frequencies(problems)
    groups = LinearPotentialFlowProblem._group_for_parallel_resolution(problems)
    if progress:
        from rich.progress import track

        groups = track(groups, total=len(groups), description="Solving BEM problems")
    green = solver.engine.green_function
    results: list = []
    velocity: dict[float, tuple[list, np.ndarray]] = {}
    green.keep_gradient = True
    try:
        for group in groups:
            green.kept = None
            solved = solver.solve_all(group, n_jobs=1, progress_bar=False, _check_wavelength=False,
                                      keep_details=keep_details)
            results += solved
            with_sources = [r for r in solved if getattr(r, "sources", None) is not None]
            if green.kept is not None and with_sources and np.isfinite(float(with_sources[0].omega)):
                v = kept_velocity(green.kept, with_sources)
                if v is not None:
                    velocity[float(with_sources[0].omega)] = (with_sources, v)
    finally:
        green.keep_gradient = False
        green.kept = None
    return results, velocity


def kept_velocity(kept: tuple, results: list) -> np.ndarray | None:
    """The fluid velocity (p, 3, r) at the hull panel centres of ``results`` (one frequency,
    one body) from a kept build (collocation points, source centres, Green parameters, G);
    None when the build is not of this body's mesh against its reference part."""
    colloc, source_centres, gf, G = kept
    pb = results[0]
    if gf.get("wavenumber") != pb.encounter_wavenumber or gf.get("water_depth") != pb.water_depth:
        return None
    mesh = pb.body.mesh_including_lid
    sym = drift_fields.symmetry_blocks(mesh)
    merged = mesh.merged() if hasattr(mesh, "merged") else mesh
    reference, sign = sym if sym is not None else (merged, np.ones((1, 3)))
    ref_centres = np.asarray(reference.faces_centers)
    scale = max(float(np.ptp(np.asarray(merged.faces_centers), axis=0).max()), 1.0)
    if source_centres.shape != ref_centres.shape or not np.allclose(source_centres, ref_centres, rtol=0.0,
                                                                   atol=1e-9 * scale):
        return None
    points = np.asarray(pb.body.mesh.faces_centers)          # the hull's, in the merged order
    closed, index = drift_fields._closed_points(points, sign, scale)
    rows = drift_fields.matching_rows(closed, colloc, scale)
    if rows is None:
        return None
    sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)
    nq, r = len(ref_centres), sigma.shape[1]
    sig = np.concatenate([sigma[b * nq:(b + 1) * nq] for b in range(len(sign))], axis=1)
    grad = np.stack([G[k][rows] @ sig for k in range(3)])                      # (3, closed, nb r)
    return drift_fields.unfold_gradient(grad, index, sign, r)


def kept_columns(kept: tuple | None, results: list, n_hull: int) -> list[int] | None:
    """Column of each of ``results`` in a kept hull velocity (None if one is not there)."""
    if kept is None or kept[1].shape[0] != n_hull:
        return None
    where = {id(r): i for i, r in enumerate(kept[0])}
    columns = [where.get(id(r)) for r in results]
    return None if any(c is None for c in columns) else [int(c) for c in columns if c is not None]
