"""The frequency-domain stage's artefacts: RAOs, figures and the gap-resonance table, each kept
with the key of its inputs and reused while they are unchanged.

Artefacts (``<c>``: the root for the main configuration, ``configurations/<name>/`` for the
others)::

    <c>/rao/                    a configuration's RAOs       attrs input_hash
    variants/<v>/rao/           a variant's RAOs             attrs input_hash
    figures/frequency_domain    the stage's PNG figures      attrs input_hash, files
    figures/gap_resonance       gap_resonance.md and .png    attrs input_hash, files

A configuration's RAOs are keyed on its database (the BEM's key and a digest of the arrays
the solve reads, body matrices included), its connectors' key (the main configuration only),
the extra damping of the case's bodies and groups and the wave probes; a variant's on the
main configuration's database, its own connectors and extra damping and its overrides. The
figures are keyed on every RAO key, every database drawn, the case's bodies, groups,
configurations, environment and name, and ``[frequency_domain]``; the gap-resonance table on
the databases and the same case tables (not on the RAOs: a connector change keeps it). The
figures' files are listed (``files``, JSON, relative to the figures' folder) and reused only
while each of them exists.
"""

from __future__ import annotations

import dataclasses
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import h5py
import numpy as np

from ..freqdomain import RAOResult, extra_damping
from ..freqdomain.case import FrequencyDomainSpec
from ..hydro.database import HydroDB
from . import store
from .moorings import (
    mooring_dynamics_key,
    mooring_impedance,
    mooring_statics,
    with_mooring_stiffness,
)
from .results.file import update
from .results.rao import read_rao, write_rao

if TYPE_CHECKING:
    from .loader import Variant
    from .pipeline import Pipeline

log = logging.getLogger(__name__)

RAO_FORMAT = 1
"""Bumped when the RAO solve changes, to invalidate stored RAOs."""

FIGURES_FORMAT = 2   # 2: the BEM error bands
"""Bumped when the figures or the gap-resonance table change, to draw them again."""

FIGURES_GROUP = "figures/frequency_domain"
GAP_GROUP = "figures/gap_resonance"


@dataclass(frozen=True)
class FrequencyDomainRun:
    """What one frequency-domain run computed or found stored (also what the figures draw).

    Attributes
    ----------
    databases : dict
        Configuration name -> HydroDB.
    raos : dict
        Configuration name -> RAOResult (the main one with the connectors).
    variants : dict
        Variant name -> RAOResult on the main configuration's database.
    keys : dict
        Configuration name, or ``variant:<name>`` -> the key of its RAOs.
    solved : tuple of str
        The entries of ``keys`` solved by this run (the others were stored and reused).
    free_floating : RAOResult or None
        The main configuration without connectors, when the case has connectors: solved on
        first access (only the variants' figures draw it).
    """

    databases: dict[str, HydroDB] = field(default_factory=dict)
    raos: dict[str, RAOResult] = field(default_factory=dict)
    variants: dict[str, RAOResult] = field(default_factory=dict)
    keys: dict[str, str] = field(default_factory=dict)
    solved: tuple[str, ...] = ()
    free_solver: Any = field(default=None, repr=False, compare=False)

    @property
    def free_floating(self) -> RAOResult | None:
        """See the class docstring."""
        if self.free_solver is None:
            return None
        if "_free" not in self.__dict__:
            self.__dict__["_free"] = self.free_solver()
        return self.__dict__["_free"]


def database_identity(p: Pipeline, name: str) -> list[str]:
    """What a configuration's RAOs and figures take from its database: the database's key and
    a digest of the arrays they read (so that given databases and changed mass properties,
    which the BEM's key leaves out, key apart). Computed once a pipeline."""
    db = p.database(name)
    if name in p.identities:
        return p.identities[name]
    arrays = [db.omega, db.heading, db.added_mass, db.radiation_damping, db.excitation_force,
              db.mass_matrix, db.hydrostatic_stiffness, *[b.reference_point for b in db.bodies]]
    arrays += [a for a in (db.added_mass_inf, db.probe_positions, db.radiation_elevation,
                           db.diffraction_elevation) if a is not None]
    p.identities[name] = [p.database_key(name), store.digest(*arrays), json.dumps(list(db.dof_names))]
    return p.identities[name]


def _damping_specs(case: Any) -> list[Any]:
    return ([(b.name, b.extra_damping) for b in case.bodies]
            + [(g.name, g.extra_damping) for g in case.groups])


def rao_key(p: Pipeline, name: str, variant: Variant | None = None) -> str:
    """The key of a configuration's (or, on the main configuration, a variant's) RAOs."""
    case = variant.case if variant is not None else p.case
    conn = p.connectors_key(name, variant) if name == p.main else None
    moor = {"moorings": mooring_dynamics_key(p)} if name == p.main and p.case.stages.moorings else {}
    return store.artefact_key("rao", format=RAO_FORMAT, database=database_identity(p, name),
                              connectors=conn, extra_damping=_damping_specs(case), **moor,
                              probes=p.case.wave_probes,
                              overrides=dict(variant.overrides) if variant is not None else None)


def _moored(p: Pipeline, name: str, conn: Any, db: HydroDB) -> Any:
    """The connectors with the main configuration's mooring stiffness added (a variant uses
    the main case's mooring statics)."""
    statics = mooring_statics(p, name)
    return with_mooring_stiffness(conn, None if statics is None else statics[1], tuple(db.dof_names))


def _line_excess(p: Pipeline, name: str, db: HydroDB) -> np.ndarray | None:
    """The lines' dynamic stiffness and damping beyond K_lin (in :func:`_moored`'s connectors)
    at ``db``'s frequencies, K_dyn - K_lin - i omega B_dyn (nw, n, n); None without moorings on
    that configuration."""
    statics = mooring_statics(p, name)
    imp = mooring_impedance(p, name)
    if statics is None or imp is None:
        return None
    return imp.impedance(db.omega, without=statics[1])


def _excess_arg(excess: np.ndarray | None) -> dict[str, Any]:
    """``extra_impedance`` for the RAO solve when there is one (a solver without moorings is
    called as before)."""
    return {} if excess is None else {"extra_impedance": excess}


def _stored(p: Pipeline, group: str, key: str, what: str) -> RAOResult | None:
    """The RAOs stored at ``group`` (``""``: the root) under ``key``, or None."""
    if not store.current(p.path, f"{group}/rao".lstrip("/"), key, what=f"{what}: RAOs",
                         allow_non_finite=store.RAO_NON_FINITE):
        return None
    with h5py.File(p.path, "r") as f:
        result = read_rao(f[group] if group else f)
    log.info("%s: stored RAOs reused (inputs unchanged)", what)
    return result


def raos(p: Pipeline, spec: FrequencyDomainSpec) -> FrequencyDomainRun:
    """RAOs of every configuration ``spec`` names (the main one with the connectors, the others
    free floating) and of every variant (on the main configuration's database): stored ones
    whose key is unchanged are read, the others solved and written in one atomic change."""
    case, main = p.case, p.main
    databases: dict[str, HydroDB] = {}
    results: dict[str, RAOResult] = {}
    keys: dict[str, str] = {}
    fresh: dict[str, tuple[str, RAOResult]] = {}    # tag in keys -> (group, result)
    for name in spec.configurations:
        db = databases[name] = p.database(name)
        conn = _moored(p, name, p.connectors(name), db)
        group = "" if name == main else f"configurations/{name}"
        keys[name] = rao_key(p, name)
        stored = _stored(p, group, keys[name], f"configuration {name!r}")
        if stored is None:
            stored = p.solvers.solve_rao(db, conn, extra_damping=extra_damping(case, db, conn),
                                         relative_to=case.wave_probes,
                                         **_excess_arg(_line_excess(p, name, db)))
            fresh[name] = (group, stored)
            log.info("RAOs of configuration %r: %d DOFs, %d frequencies, %d headings",
                     name, db.n_dof, len(db.omega), len(db.heading))
        results[name] = stored
    db_main = databases[main]
    variants: dict[str, RAOResult] = {}
    for variant in case.stages.variants:
        tag = f"variant:{variant.name}"
        keys[tag] = rao_key(p, main, variant)
        stored = _stored(p, f"variants/{variant.name}", keys[tag], f"variant {variant.name!r}")
        if stored is None:
            conn = _moored(p, main, p.connectors(main, variant), db_main)
            stored = p.solvers.solve_rao(db_main, conn,
                                         extra_damping=extra_damping(variant.case, db_main, conn),
                                         relative_to=case.wave_probes,
                                         **_excess_arg(_line_excess(p, main, db_main)))
            fresh[tag] = (f"variants/{variant.name}", stored)
            log.info("RAOs of variant %r", variant.name)
        variants[variant.name] = stored
    _write(p, fresh, keys, set(variants))

    def free_floating() -> RAOResult:
        return p.solvers.solve_rao(db_main, None, extra_damping=extra_damping(case, db_main),
                                   relative_to=case.wave_probes)

    return FrequencyDomainRun(databases=databases, raos=results, variants=variants, keys=keys,
                              solved=tuple(fresh),
                              free_solver=free_floating if p.connectors(main) is not None else None)


def _write(p: Pipeline, fresh: dict[str, tuple[str, RAOResult]], keys: dict[str, str],
           variants: set[str]) -> None:
    """Write the RAOs solved now and drop the groups of variants the case no longer has; no
    change to the file when there is neither."""
    stale = []
    if p.path.is_file():
        with h5py.File(p.path, "r") as f:
            stale = [n for n in f.get("variants", {}) if n not in variants]
    if not fresh and not stale:
        return
    with update(p.path, case_text=p.case.text) as f:
        for tag, (group, result) in fresh.items():
            root = f.require_group(group) if group else f
            store.mark(write_rao(root, result), keys[tag])
            summary = drift_summary(result)
            if summary:
                log.info("%s/rao: %s", group or "", summary)
        for name in stale:
            del f[f"variants/{name}"]


def drift_summary(result: RAOResult) -> str | None:
    """One line on the stored mean drift: the method per DOF and the largest spread (its
    uncertainty) relative to the largest drift of those DOFs; None without drift."""
    if result.mean_drift is None:
        return None
    by_cs = [j for j, m in enumerate(result.mean_drift_method) if m == "control_surface"]
    if not by_cs or result.mean_drift_spread is None:
        return "rao/mean_drift by pressure integration (no control surface; no spread)"
    spread = np.nanmax(result.mean_drift_spread[..., by_cs])
    top = np.nanmax(np.abs(result.mean_drift[..., by_cs]))
    share = 100.0 * spread / top if top > 0 else 0.0
    return (f"rao/mean_drift by control surface on {len(by_cs)} of {len(result.mean_drift_method)} DOFs, "
            f"pressure integration on the rest; the largest spread |CS - PI| (rao/mean_drift_spread) "
            f"is {share:.3g} % of the largest of those drifts")


def _case_tables(case: Any) -> dict[str, Any]:
    return {"name": case.name, "bodies": case.bodies, "groups": case.groups,
            "configurations": case.configurations, "environment": case.environment}


def figures_key(p: Pipeline, run: FrequencyDomainRun, spec: FrequencyDomainSpec) -> str:
    """The key of the stage's figures (see the module docstring), with the keys of the error
    estimates they draw as bands."""
    return store.artefact_key("rao_figures", format=FIGURES_FORMAT, raos=run.keys,
                              databases={n: database_identity(p, n) for n in run.databases},
                              case=_case_tables(p.case),
                              spec=dataclasses.replace(spec, gap_resonance=None),
                              errors=figure_errors(p, run)[1])


def figure_errors(p: Pipeline, run: FrequencyDomainRun) -> tuple[dict[str, dict[str, np.ndarray]],
                                                                  dict[str, list[str]]]:
    """The error estimates the figures draw as bands, per configuration of ``run`` that has
    them stored (``[mesh] error_estimate``): ``added_mass``, ``radiation_damping``
    (``hydro/*_error``) and ``motion`` (``rao/motion_error``), and per variant with a stored
    ``variants/<v>/rao/motion_error``, under ``variant:<v>``, its ``motion``; and the keys they
    were stored under (for the figures' key)."""
    from .pipeline import configuration_group
    from .results.hydro import read_errors

    errors: dict[str, dict[str, np.ndarray]] = {}
    keys: dict[str, list[str]] = {}
    if not Path(p.path).is_file():
        return errors, keys
    with h5py.File(p.path, "r") as f:
        for name in run.databases:
            group = configuration_group(p.case, name)
            if group not in f:
                continue
            found: dict[str, np.ndarray] = dict(read_errors(f[group]) or {})
            ident = [str(f[group]["hydro"].attrs.get("error_input_hash", ""))] if found else []
            rao = f[group].get("rao")
            if rao is not None and "motion_error" in rao:
                found["motion"] = rao["motion_error"][()]
                ident.append(str(rao["motion_error"].attrs.get("input_hash", "")))
            if found:
                errors[name], keys[name] = found, ident
        for name in run.variants:       # a variant's RAOs on the main database: its motion only
            ds = f.get(f"variants/{name}/rao/motion_error")
            if ds is not None:
                errors[f"variant:{name}"] = {"motion": ds[()]}
                keys[f"variant:{name}"] = [str(ds.attrs.get("input_hash", ""))]
    return errors, keys


def gap_key(p: Pipeline, run: FrequencyDomainRun, spec: FrequencyDomainSpec) -> str:
    """The key of the gap-resonance table and figure (see the module docstring)."""
    return store.artefact_key("gap_resonance", format=FIGURES_FORMAT,
                              databases={n: database_identity(p, n) for n in run.databases},
                              case=_case_tables(p.case), gap=spec.gap_resonance)


def _stored_files(p: Pipeline, group: str, key: str, folder: Path, what: str) -> list[Path] | None:
    """The files of a stored figure artefact when its key is unchanged and each file exists."""
    if not store.current(p.path, group, key, what=what):
        return None
    with h5py.File(p.path, "r") as f:
        files = [folder / n for n in json.loads(str(f[group].attrs.get("files", "[]")))]
    missing = [w for w in files if not w.is_file()]
    if missing:
        log.info("%s: %s is missing; drawing them again", what, missing[0])
        return None
    log.info("%s: stored %d files reused (inputs unchanged)", what, len(files))
    return files


def _mark_files(p: Pipeline, group: str, key: str, folder: Path, files: list[Path]) -> None:
    with update(p.path, case_text=p.case.text) as f:
        g = f.require_group(group)
        g.attrs["files"] = json.dumps([str(w.relative_to(folder)) for w in files])
        store.mark(g, key)


def write_figures(p: Pipeline, run: FrequencyDomainRun, spec: FrequencyDomainSpec | None,
                  folder: Path) -> list[Path]:
    """The stage's figures and gap-resonance table under ``folder``: reused when stored under
    an unchanged key and every file exists, else drawn and their key stored. Returns the
    files (drawn or reused)."""
    spec = spec if spec is not None else FrequencyDomainSpec(configurations=(p.main,))
    out: list[Path] = []
    key = figures_key(p, run, spec)
    files = _stored_files(p, FIGURES_GROUP, key, folder, "frequency-domain figures")
    if files is None:
        from ..freqdomain.figures import write_figures as draw  # matplotlib: only to draw

        files = draw(p.case, run, folder, spec=dataclasses.replace(spec, gap_resonance=None),
                     errors=figure_errors(p, run)[0])
        _mark_files(p, FIGURES_GROUP, key, folder, files)
    out += files
    if spec.gap_resonance is not None:
        key = gap_key(p, run, spec)
        files = _stored_files(p, GAP_GROUP, key, folder, "gap-resonance table")
        if files is None:
            from ..freqdomain.figures import write_gap_resonance

            files = write_gap_resonance(p.case, run.databases, folder, body=spec.gap_resonance.body,
                                        modes=spec.gap_resonance.modes)
            _mark_files(p, GAP_GROUP, key, folder, files)
        out += files
    return out
