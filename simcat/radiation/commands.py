"""``simcat fit CASE`` and the radiation stage of ``simcat run``.

Depends on: :mod:`simcat.cli`, :mod:`simcat.case`, :mod:`simcat.hydro`, :mod:`simcat.results`.
"""

from __future__ import annotations

import argparse
import json
import logging
from pathlib import Path
from typing import Any

from ..errors import SimcatError

log = logging.getLogger(__name__)


def _hydrodb(case: Any, results_path: Path):
    try:
        from ..hydro.commands import ensure_hydrodb
    except ImportError:   # the BEM stage has not landed in this checkout
        from ..hydro.database import read_hydrodb

        if not Path(results_path).is_file():
            raise SimcatError(f"{results_path}: no hydrodynamic database; run `simcat bem` first") from None
        return read_hydrodb(results_path)
    return ensure_hydrodb(case, results_path)


def run_fit(case: Any, results_path: Path, *, plots: bool = True):
    """Fit the radiation model of the case's main configuration and store it (the DOFs
    without radiation left out and named in the attribute ``radiation/inert_dofs``)."""
    from .. import results
    from .fit import RadiationSpec, fit_radiation
    from .inert import radiating_subset
    from .io import write_radiation
    from .plots import plot_radiation

    db = _hydrodb(case, results_path)
    full_names = tuple(db.dof_names)
    spec = case.stages.get("radiation") or RadiationSpec()
    system = None
    if spec.weighting == "response":   # the motions it weighs see the connectors too
        from ..freqdomain.commands import case_system_matrices

        system = case_system_matrices(case, db)
    # DOFs whose radiation is BEM noise (an axisymmetric spar's yaw) are left out, as in the
    # time domain: no passive fit of noise exists
    _, db, system = radiating_subset(db, system)
    inert = [nm for nm in full_names if nm not in db.dof_names]
    fit = fit_radiation(db, spec, system=system)
    with results.update(results_path, case_text=case.text) as f:
        write_radiation(f, fit)
        f["radiation"].attrs["inert_dofs"] = json.dumps(inert)
    if plots:
        plot_radiation(fit, db, Path(results_path).parent)
    return fit


def stage(case: Any, results_path: Path, args: argparse.Namespace) -> None:
    """The ``simcat run`` stage: fits when the case has a ``[radiation]`` table."""
    if "radiation" not in case.stages:
        return
    fit = run_fit(case, results_path)
    log.info("radiation: %d states, passivity margin %.3g", fit.n_states, fit.report.passivity_margin)


def _cmd_fit(args: argparse.Namespace) -> int:
    from ..case import load_case
    from ..cli import results_path_for

    case = load_case(args.case)
    path = results_path_for(case.name, args.out)
    fit = run_fit(case, path, plots=not args.no_plots)
    print(fit.report.summary())
    print(f"results: {path}")
    return 0


def register(subparsers: Any) -> None:
    """Add ``simcat fit``."""
    from ..cli import add_case_arguments

    p = subparsers.add_parser("fit", help="fit the radiation memory (K(t), A_inf, state space)")
    add_case_arguments(p)
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.set_defaults(func=_cmd_fit)
