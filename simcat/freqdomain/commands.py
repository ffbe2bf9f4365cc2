"""``simcat rao CASE`` and the frequency-domain stage of ``simcat run``.

The stage solves the RAOs of every configuration the case's ``[frequency_domain]`` table names
(the main configuration with the case's connectors, the others free floating), then of every
``[[variants]]`` entry on the main configuration's database (the BEM is done once), and writes

    rao/...                              main configuration
    configurations/<name>/rao/...        the other configurations
    variants/<name>/rao/...              each variant (and variants/<name>/connectors/...)

with :func:`simcat.results.update` (one atomic change), then the figures under
``<output>/figures/`` (see :mod:`simcat.freqdomain.figures`).
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..case import Case
from ..hydro.database import HydroDB
from ..results import update
from .case import FrequencyDomainSpec
from .io import write_rao
from .solve import RAOResult, extra_damping, solve_rao

log = logging.getLogger(__name__)

HydroDBProvider = Callable[[Case, Path, "str | None"], HydroDB]


@dataclass(frozen=True)
class FrequencyDomainRun:
    """What one run of the stage computed (also what the figures draw).

    Attributes
    ----------
    databases : dict
        Configuration name -> HydroDB.
    raos : dict
        Configuration name -> RAOResult (the main one with the connectors).
    variants : dict
        Variant name -> RAOResult on the main configuration's database.
    free_floating : RAOResult or None
        The main configuration without connectors, when the case has connectors.
    """

    databases: dict[str, HydroDB] = field(default_factory=dict)
    raos: dict[str, RAOResult] = field(default_factory=dict)
    variants: dict[str, RAOResult] = field(default_factory=dict)
    free_floating: RAOResult | None = None


def _default_provider(case: Case, results_path: Path, configuration: str | None) -> HydroDB:
    from ..hydro.commands import ensure_hydrodb

    return ensure_hydrodb(case, results_path, configuration=configuration)


def build_case_connectors(case: Case, db: HydroDB) -> Any:
    """The case's connectors built on ``db``, or ``None`` when the case has none."""
    specs = case.stages.get("connectors", ())
    if not specs:
        return None
    from ..connectors import build_connectors

    return build_connectors(specs, db)


def case_system_matrices(case: Case, db: HydroDB, conn: Any = None
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mass, damping, stiffness) (n, n) the case adds to the bodies of ``db``: the connectors
    ``conn`` (or :func:`build_case_connectors`, when none is given) and the extra damping
    (:func:`extra_damping`)."""
    n = db.n_dof
    conn = build_case_connectors(case, db) if conn is None else conn
    zero = np.zeros((n, n))
    damp = getattr(conn, "damping", None) if conn is not None else None
    return (zero if conn is None else np.asarray(conn.mass, dtype=float),
            extra_damping(case, db, conn) + (zero if damp is None else np.asarray(damp, dtype=float)),
            zero if conn is None else np.asarray(conn.stiffness, dtype=float))


def _write_connectors(group: Any, conn: Any) -> None:
    from ..connectors import write_connectors

    write_connectors(group, conn)


def solve_case_raos(case: Case, results_path: Path, *, spec: FrequencyDomainSpec | None = None,
                    hydrodb: HydroDBProvider | None = None) -> FrequencyDomainRun:
    """Solve every configuration and variant of ``case`` and write them to ``results_path``.

    Parameters
    ----------
    case : Case
    results_path : Path
        The results file (created or updated atomically).
    spec : FrequencyDomainSpec, optional
        Default: the case's ``[frequency_domain]`` table, or the main configuration only.
    hydrodb : callable, optional
        ``(case, results_path, configuration) -> HydroDB``; default
        :func:`simcat.hydro.commands.ensure_hydrodb` (reuses the stored database).
    """
    provider = hydrodb or _default_provider
    main = case.configurations[0].name
    if spec is None:
        spec = case.stages.get("frequency_domain") or FrequencyDomainSpec(configurations=(main,))
    databases: dict[str, HydroDB] = {}
    raos: dict[str, RAOResult] = {}
    variants: dict[str, RAOResult] = {}
    conns: dict[str, Any] = {}
    for name in spec.configurations:
        db = provider(case, results_path, None if name == main else name)
        conn = build_case_connectors(case, db) if name == main else None
        b_v = extra_damping(case, db, conn)
        databases[name] = db
        raos[name] = solve_rao(db, conn, extra_damping=b_v)
        conns[name] = conn
        log.info("RAOs of configuration %r: %d DOFs, %d frequencies, %d headings",
                 name, db.n_dof, len(db.omega), len(db.heading))
    db_main = databases[main]
    variant_conns: dict[str, Any] = {}
    for variant in case.stages.get("variants", ()):
        conn = build_case_connectors(variant.case, db_main)
        b_v = extra_damping(variant.case, db_main, conn)
        variants[variant.name] = solve_rao(db_main, conn, extra_damping=b_v)
        variant_conns[variant.name] = conn
        log.info("RAOs of variant %r", variant.name)
    free = None
    if conns[main] is not None:
        free = solve_rao(db_main, None, extra_damping=extra_damping(case, db_main))
    run = FrequencyDomainRun(databases=databases, raos=raos, variants=variants, free_floating=free)

    with update(results_path, case_text=case.text) as f:
        write_rao(f, run.raos[main])
        if conns[main] is not None:
            _write_connectors(f, conns[main])
        for name in spec.configurations[1:]:
            write_rao(f.require_group(f"configurations/{name}"), run.raos[name])
        if "variants" in f:
            del f["variants"]
        for name, result in run.variants.items():
            g = f.require_group(f"variants/{name}")
            write_rao(g, result)
            if variant_conns[name] is not None:
                _write_connectors(g, variant_conns[name])
    return run


def stage(case: Case, results_path: Path, args: argparse.Namespace) -> None:
    """``simcat run`` stage: runs when the case has a ``[frequency_domain]`` table."""
    spec = case.stages.get("frequency_domain")
    if spec is None:
        return
    run = solve_case_raos(case, results_path, spec=spec)
    if spec.figures and not getattr(args, "no_figures", False):
        from .figures import write_figures

        write_figures(case, run, results_path.parent / "figures", spec=spec)


def _cmd_rao(args: argparse.Namespace) -> int:
    from ..case import load_case
    from ..cli import results_path_for

    case = load_case(args.case)
    path = results_path_for(case.name, args.out)
    spec = case.stages.get("frequency_domain")
    run = solve_case_raos(case, path, spec=spec)
    written: list[Path] = []
    if not args.no_figures and (spec is None or spec.figures):
        from .figures import write_figures

        written = write_figures(case, run, path.parent / "figures", spec=spec)
    print(f"RAOs: {path} ({', '.join(run.raos)}"
          + (f"; variants {', '.join(run.variants)}" if run.variants else "") + ")")
    if written:
        print(f"figures: {path.parent / 'figures'} ({len(written)} PNG)")
    return 0


def register(subparsers: Any) -> None:
    """Add ``simcat rao``."""
    from ..cli import add_case_arguments

    p = subparsers.add_parser("rao", help="RAOs, connector forces and node motions of a case")
    add_case_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="do not write the PNG figures")
    p.set_defaults(func=_cmd_rao)
