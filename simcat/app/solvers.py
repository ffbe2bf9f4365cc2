"""The numerical work a :class:`~simcat.app.pipeline.Pipeline` hands to the stages, as arguments.

A pipeline calls the BEM, the RAO solve, the radiation fit and the time-domain run only through
its :class:`Solvers`; the defaults are the stages' own functions. A script or a test passes
others (a counting spy, a stub that refuses to start the BEM) to the pipeline, or to the
command line (:func:`simcat.app.cli.main`), instead of patching module attributes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..freqdomain import RAOResult, solve_rao
from ..hydro.bem import solve_case, solve_sweep
from ..hydro.database import HydroDB
from ..hydro.shared import solve_shared
from ..radiation.inert import fit_radiation_model


def run_simulation(system: Any, spec: Any, results_path: str | Path, **kwargs: Any) -> dict[str, Any]:
    """:func:`simcat.app.simulations.run_simulation`, imported when first called (the time
    domain's integrators load scipy's signal tools, which a command that only reads does not
    need)."""
    from .simulations import run_simulation as run

    return run(system, spec, results_path, **kwargs)


@dataclass(frozen=True)
class Solvers:
    """The solvers of a pipeline, each called as the stage's function it defaults to.

    Attributes
    ----------
    solve_case : callable
        ``(case, configuration, *, progress) -> HydroDB``: Capytaine's BEM of one
        configuration (:func:`simcat.hydro.bem.solve_case`).
    solve_sweep : callable
        ``(case, configurations, *, progress) -> {name: HydroDB}``: the direct solve of the gap
        lid's eps sweep and of wave probes (:func:`simcat.hydro.bem.solve_sweep`);
        ``configurations`` are :class:`~simcat.case.Configuration` with their eps resolved.
    solve_shared : callable or None
        ``(case, names, *, progress) -> {name: HydroDB}``: a configuration and those of some
        of its hulls solved together from its influence matrices
        (:func:`simcat.hydro.shared.solve_shared`); None: each solved by ``solve_case``.
        Used only while ``solve_case`` is the stage's own (:meth:`shared`).
    solve_rao : callable
        ``(db, connectors, *, extra_damping, ...) -> RAOResult``: the coupled RAOs
        (:func:`simcat.freqdomain.solve_rao`).
    fit : callable
        ``(db, *, spec, system) -> RadiationFit``: the radiation fit on the radiating DOFs
        (:func:`simcat.radiation.inert.fit_radiation_model`).
    simulate : callable
        ``(system, spec, results_path, **options) -> statistics``: one time-domain run, its
        integration and its record (:func:`simcat.app.simulations.run_simulation`).
    """

    solve_case: Callable[..., HydroDB] = solve_case
    solve_sweep: Callable[..., dict[str, HydroDB]] = solve_sweep
    solve_shared: Callable[..., dict[str, HydroDB]] | None = solve_shared
    solve_rao: Callable[..., RAOResult] = solve_rao
    fit: Callable[..., Any] = fit_radiation_model
    simulate: Callable[..., dict[str, Any]] = run_simulation

    def shared(self) -> Callable[..., dict[str, HydroDB]] | None:
        """``solve_shared``, or None when ``solve_case`` is not the stage's own: a replaced
        one (a test's spy, the Dask cluster's :class:`~simcat.app.bemcluster.ClusterBEM`)
        solves every configuration itself."""
        return self.solve_shared if self.solve_case is solve_case else None


DEFAULT_SOLVERS = Solvers()
"""The stages' own functions."""
