"""The wiring between the stages for one case and its results file, every artefact computed once.

A :class:`Pipeline` answers for each artefact of a configuration: the BEM database, the
condensed connectors (of the case and of each variant), the system matrices the case adds to
the bodies (connectors and extra damping), the radiation fit, the coupled time-domain system,
and each simulation. An artefact is taken, in this order, from memory (computed earlier by the
same command), from the results file when its inputs' key is unchanged (the log says
"reused"), or computed and stored with its key (:mod:`simcat.app.store`).

Policy of the connectors: they act on the main configuration (and each variant, on the main
configuration's database); the other configurations are solved free floating, as the seed
compares the single and the catamaran barge without connectors.

Layout of the artefacts (``<c>`` is the configuration's group: the root for the main one,
``configurations/<name>/`` for the others)::

    <c>/hydro/...            BEM database          attrs input_hash (the BEM's own key)
    connectors/...           the main configuration's connectors   attrs input_hash
    variants/<v>/connectors  a variant's connectors                attrs input_hash
    <c>/system/              mass, damping, stiffness (n, n) the case adds   attrs input_hash
    <c>/radiation/...        radiation fit on the radiating DOFs   attrs input_hash, inert_dofs
    <c>/rao/, variants/<v>/rao/   RAOs (:mod:`simcat.app.freqstage`)   attrs input_hash
    figures/frequency_domain, figures/gap_resonance   the figures' key and files
    simulations/<name>/...   one run                               attrs input_hash
"""

from __future__ import annotations

import dataclasses
import json
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..case import Case, Configuration, EpsilonToCalibrate
from ..connectors import Connectors, build_connectors
from ..errors import CaseError, KeyedError, show_value
from ..freqdomain import extra_damping
from ..freqdomain.case import FrequencyDomainSpec
from ..hydro.bem import bem_input_hash, sweep_siblings, uses_direct_solver
from ..hydro.bodies import with_body_matrices
from ..hydro.database import HydroDB
from ..hydro.reuse import derive_database, reuse_source, sub_configurations
from ..io.formats import read_database
from ..radiation.fit import RadiationFit, RadiationSpec
from ..radiation.inert import embed_fit
from ..radiation.statespace import RadiationStateSpace
from ..timedomain.case import CheckSpec, SimulationSpec, check_database_headings
from ..timedomain.nonlinear import build_elements
from ..timedomain.system import CoupledSystem, coupled_system
from . import bem_error, freqstage, guards, store
from .freqstage import FrequencyDomainRun
from .loader import LoadedCase, Variant
from .moorings import line_dynamics, moored_check, moored_run
from .preflight import check_attachments, check_configuration, check_database, check_simulation_paths
from .results.connectors import read_connectors, write_connectors
from .results.file import update
from .results.h5 import replace_group, write_dataset
from .results.hydro import read_hydrodb, write_hydrodb
from .results.radiation import read_radiation, state_space_of, write_radiation
from .solvers import DEFAULT_SOLVERS, Solvers

log = logging.getLogger(__name__)



@dataclass(frozen=True)
class SimulationOutcome:
    """One ``[[simulations]]`` entry as the pipeline ran it (or found it stored)."""

    name: str
    reused: bool
    statistics: dict[str, Any]
    wall_time: float


def configuration_group(case: Case[Any], configuration: str | None) -> str:
    """Group of a configuration's artefacts in the results file: root for the main one."""
    main = case.configuration(None).name
    if configuration is None or configuration == main:
        return "/"
    return f"/configurations/{configuration}"


def _sub(group: str, name: str) -> str:
    return f"{group.rstrip('/')}/{name}".lstrip("/") or name


class Pipeline:
    """One case and its results file: the stages wired, each artefact computed at most once.

    Parameters
    ----------
    case : Case
        The case (:func:`simcat.app.loader.load_case`).
    results_path : path
        Its results file (created if absent).
    progress : bool
        Show the BEM's progress bar.
    databases : dict, optional
        Configuration name -> HydroDB to use as given (neither solved nor read nor stored):
        for scripts and tests that hold the databases already.
    force_bem : bool
        Solve a BEM above the cost limits (:func:`simcat.app.guards.guard_bem`).
    solvers : Solvers, optional
        The BEM, RAO, fit and time-domain functions it calls (:mod:`simcat.app.solvers`;
        default the stages' own).
    """

    def __init__(self, case: LoadedCase, results_path: str | Path, *, progress: bool = False,
                 databases: dict[str, HydroDB] | None = None, force_bem: bool = False,
                 solvers: Solvers = DEFAULT_SOLVERS) -> None:
        self._case = case
        self.path = Path(results_path)
        self.progress = progress
        self.force_bem = force_bem
        self.solvers = solvers
        self._db: dict[str, HydroDB] = dict(databases or {})
        self._conn: dict[str, Connectors | None] = {}
        self._matrices: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._fit: dict[str, RadiationStateSpace] = {}
        self._system: dict[str, CoupledSystem] = {}
        self._checked: set[str] = set()
        self.identities: dict[str, list[str]] = {}
        """Configuration name -> :func:`simcat.app.freqstage.database_identity` (memo)."""
        self._resolved: dict[str, Configuration] = {}
        """Configuration name -> the configuration with its calibrated gap lid eps (a target's)."""
        self.calibrations: dict[str, Any] = {}
        """Configuration name -> the :class:`~simcat.freqdomain.gap.LidCalibration` that chose
        its gap lid's eps (``[mesh] gap_lid = {damping_ratio}``)."""
        self.fresh_fits: dict[str, Any] = {}
        """Configuration name -> the :class:`~simcat.radiation.fit.RadiationFit` computed by this
        pipeline (absent when the stored fit was reused)."""

    @property
    def case(self) -> LoadedCase:
        """The case as loaded, never rewritten (a calibrated eps: :meth:`configuration`)."""
        return self._case

    # -- names and keys ----------------------------------------------------------------------
    def _name(self, configuration: str | None) -> str:
        return self.case.configuration(configuration).name

    def configuration(self, configuration: str | None = None) -> Configuration:
        """A configuration of the case with its gap lid's eps as resolved so far: a target's
        (:class:`~simcat.case.EpsilonToCalibrate`) carries its calibrated eps once
        :meth:`database` (or a key) has chosen it; the case itself is never rewritten."""
        c = self.case.configuration(configuration)
        return self._resolved.get(c.name, c)

    @property
    def main(self) -> str:
        """The main configuration's name."""
        return self.case.configuration(None).name

    def database_key(self, configuration: str | None = None) -> str:
        """The key of a configuration's database (the BEM's inputs, or the imported file)."""
        self._resolve_target(configuration)
        if self.case.hydrodynamics.source is not None:
            return store.artefact_key("imported", source=Path(self.case.hydrodynamics.source),
                                      format=self.case.hydrodynamics.source_format)
        return bem_input_hash(self.case, self.configuration(configuration))

    def _body_key(self, db: HydroDB) -> str:
        return store.digest(db.mass_matrix, db.hydrostatic_stiffness,
                            *[b.reference_point for b in db.bodies])

    def connectors_key(self, configuration: str | None = None, variant: Variant | None = None) -> str:
        """The key of a configuration's (or a variant's) condensed connectors."""
        case = variant.case if variant is not None else self.case
        db = self.database(configuration)
        return store.artefact_key("connectors", database=self.database_key(configuration),
                                  bodies=self._body_key(db),
                                  specs=case.stages.connectors)

    def system_key(self, configuration: str | None = None) -> str:
        """The key of the system matrices (connectors and extra damping) of a configuration."""
        name = self._name(configuration)
        conn = self.connectors_key(configuration) if name == self.main else None
        return store.artefact_key("system", connectors=conn, database=self.database_key(configuration),
                                  bodies=self._body_key(self.database(configuration)),
                                  extra_damping=[(b.name, b.extra_damping) for b in self.case.bodies]
                                  + [(g.name, g.extra_damping) for g in self.case.groups])

    def radiation_spec(self) -> RadiationSpec:
        """The case's ``[radiation]`` table (defaults when absent)."""
        return self.case.stages.radiation or RadiationSpec()

    def fit_key(self, configuration: str | None = None) -> str:
        """The key of a configuration's radiation fit: its database, body matrices, system
        matrices (they weigh the fit) and ``[radiation]`` table."""
        return store.artefact_key("radiation", database=self.database_key(configuration),
                                  bodies=self._body_key(self.database(configuration)),
                                  system=self.system_key(configuration), spec=self.radiation_spec())

    # -- artefacts ---------------------------------------------------------------------------
    def preflight(self, configuration: str | None = None) -> None:
        """The sanity checks (:mod:`simcat.app.preflight`) of every configuration and the attachment
        points, once, by :meth:`database` before anything is solved, read or written."""
        self._name(configuration)
        for name in [c.name for c in self.case.configurations if c.name not in self._checked]:
            check_configuration(self.case, name)
            if self.case.mesh.error_estimate and self.case.hydrodynamics.source is None:
                bem_error.refuse_unestimated(self.case, name)
            if not self._checked:
                check_attachments(self.case)
            self._checked.add(name)

    def database(self, configuration: str | None = None) -> HydroDB:
        """The database of a configuration: stored, or solved (imported, or derived from another
        configuration's: :mod:`simcat.hydro.reuse`) and stored."""
        name = self._name(configuration)
        if name in self._db:
            return self._db[name]
        self._resolve_target(name)
        case, group = self.case, configuration_group(self.case, name)
        if case.hydrodynamics.source is not None:
            db = read_database(case.hydrodynamics.source, case.hydrodynamics.source_format, case=case)
            # each direction once (0 and 360 deg are one), before anything is stored
            check_database_headings(guards.coverage_of(case, db), file=str(case.path))
            check_database(case, db)   # rho and g of water on Earth, whatever the format
            with update(self.path, case_text=case.text) as f:
                write_hydrodb(f, db)
            self._db[name] = db
            return db
        # the cost before the hulls are meshed (bem_input_hash meshes them); with a stored
        # database of this configuration, only once it is known not to be reused
        # (a configuration of another's hulls is derived from its solution: simcat.hydro.reuse)
        source = reuse_source(case, name)
        unguarded = source is not None or _has_group(self.path, _sub(group, "hydro"))
        cost = None if unguarded else guards.guard_bem(case, name, force=self.force_bem, solving=False)
        self.preflight(name)   # the physical model's sanity, before the BEM (simcat.app.preflight)
        key = bem_input_hash(case, self.configuration(name))
        if store.current(self.path, _sub(group, "hydro"), key, what=f"configuration {name!r}: BEM database",
                         allow_non_finite=store.DB_NON_FINITE):
            stored = read_hydrodb(self.path, group=group)
            db = with_body_matrices(case, stored, name)
            log.info("configuration %r: stored BEM database reused (%s)", name, self.path)
            if not _same_body_matrices(db, stored):   # rewrite only what a mass change made stale
                with update(self.path, case_text=case.text) as f:
                    write_hydrodb(f.require_group(group), db, key=key)
        elif source is not None:   # the source's own database: stored, or solved here
            db = derive_database(case, self.database(source), name)
            log.info("configuration %r: derived from configuration %r's BEM solution (the same hulls, "
                     "mesh and conditions; no BEM solve)", name, source)
            with update(self.path, case_text=case.text) as f:
                write_hydrodb(f.require_group(group), db, key=key)
        else:
            siblings = self._unsolved(name, sweep_siblings(self.case, name))
            shared = self.solvers.shared()
            subs = self._unsolved(name, sub_configurations(case, name))[1:] if shared is not None else []
            for other in subs:   # solved with it from its influence matrices (hydro.shared)
                self.preflight(other)
            cost = guards.guard_bem(case, name, force=self.force_bem, cost=cost, shared=subs)
            meter = guards.BEMMeter()
            if shared is not None and subs:
                log.info("configurations %s: solving the BEM problems together", [name, *subs])
                solved = shared(case, [name, *subs], progress=self.progress)
            elif uses_direct_solver(case, name):
                # an eps sweep of the gap lid: the influence matrices built once per frequency
                log.info("configurations %s: solving the BEM problems together (gap lid eps %s)",
                         siblings, [self.configuration(n).epsilon for n in siblings])
                solved = self.solvers.solve_sweep(case, [self.configuration(n) for n in siblings],
                                                  progress=self.progress)
            else:
                log.info("configuration %r: solving the BEM problems", name)
                solved = {name: self.solvers.solve_case(case, name, progress=self.progress)}
            guards.report_bem_time(name, cost, meter)
            with update(self.path, case_text=case.text) as f:
                for other, other_db in solved.items():
                    write_hydrodb(f.require_group(configuration_group(case, other)), other_db,
                                  key=bem_input_hash(case, self.configuration(other)))
            for other, other_db in solved.items():
                if other != name and other not in subs:   # a sub: read back (its error estimate)
                    self._db[other] = other_db
            db = solved[name]
        if case.mesh.error_estimate:   # the refined solve and hydro/*_error (simcat.app.bem_error)
            bem_error.ensure_errors(self, name, db)
        self._db[name] = db
        return db

    def _resolve_target(self, configuration: str | None) -> None:
        """Choose the gap lid's eps of a configuration with ``[mesh] gap_lid = {damping_ratio}``:
        solve (or read) its calibration sweep ``<name>_eps<value>``, measure the named mode's
        (``mode``, the piston by default) damping ratio at each eps
        (:func:`simcat.freqdomain.gap.calibrate_epsilon`) and
        keep the configuration resolved to the eps for the target (:meth:`configuration`),
        before its key or database is asked for. Logged, and kept in :attr:`calibrations`."""
        c = self.configuration(configuration)
        target = c.gap_lid_epsilon
        if not isinstance(target, EpsilonToCalibrate) or target.calibrated is not None:
            return
        from ..freqdomain.gap import calibrate_epsilon
        from ..hydro.gaplid import configuration_lid

        spec, lid = self.case.mesh.gap_lid, configuration_lid(self.case, c.name)
        if spec is None or lid is None:
            raise RuntimeError(f"configuration {c.name!r} waits for a gap lid's eps but has no gap lid")
        sweep = [o.name for o in self.case.configurations if o.base == c.name and o.in_sweep]
        gap = max(lid.rectangles, key=lambda r: (r[1] - r[0]) * (r[3] - r[2]))   # the largest gap
        dbs = [self.database(n) for n in sweep]     # (their own errors are not the calibration's)
        try:
            cal = calibrate_epsilon(dbs, gap, target.target, mode=spec.mode, near=spec.mode_frequency)
        except ValueError as exc:   # a GapModeError names its own key (mode, mode_frequency)
            key = getattr(exc, "key", "damping_ratio")
            raise CaseError(str(self.case.path), f"mesh.gap_lid.{key}", f"cannot be calibrated for "
                            f"configuration {c.name!r}: {exc}", getattr(spec, key)) from None
        log.info("configuration %r: gap lid eps %.4f for a %s-mode damping ratio %.3f (measured at "
                 "probe %s: eps %s -> zeta %s)", c.name, cal.epsilon, cal.mode, cal.target,
                 cal.probe, show_value([float(e) for e in cal.epsilons]),
                 show_value([round(float(z), 4) for z in cal.zetas]))
        self.calibrations[c.name] = cal
        self._resolved[c.name] = dataclasses.replace(c, gap_lid_epsilon=target.resolved(cal.epsilon))

    def _unsolved(self, name: str, others: list[str]) -> list[str]:
        """``name`` and those of ``others`` (its eps sweep, :func:`simcat.hydro.bem.sweep_siblings`;
        or configurations of some of its hulls) neither in memory nor stored with their key."""
        def stored(other: str) -> bool:
            return other in self._db or store.current(
                self.path, _sub(configuration_group(self.case, other), "hydro"),
                bem_input_hash(self.case, self.configuration(other)), what=f"configuration {other!r}: BEM database",
                allow_non_finite=store.DB_NON_FINITE)

        return ([] if name in others else [name]) + [o for o in others if o == name or not stored(o)]

    def connectors(self, configuration: str | None = None, variant: Variant | None = None
                   ) -> Connectors | None:
        """The condensed connectors of the main configuration (or of a variant on it); None
        for another configuration or a case without connectors."""
        name = self._name(configuration)
        case = variant.case if variant is not None else self.case
        if name != self.main or not case.stages.connectors:
            return None
        memo = f"variant:{variant.name}" if variant is not None else name
        if memo in self._conn:
            return self._conn[memo]
        group = f"variants/{variant.name}" if variant is not None else ""
        key = self.connectors_key(name, variant)
        what = f"variant {variant.name!r}: connectors" if variant is not None else "connectors"
        conn = None
        if store.current(self.path, _sub(group, "connectors"), key, what=what):
            try:
                with h5py.File(self.path, "r") as f:
                    conn = read_connectors(f[group] if group else f)
                log.info("%s: stored condensation reused", what)
            except Exception as exc:   # an older layout: condense again
                log.info("%s: stored record not usable (%s); condensing again", what, exc)
                conn = None
        if conn is None:
            conn = build_connectors(case.stages.connectors, self.database(name))
            with update(self.path, case_text=self.case.text) as f:
                root = f.require_group(group) if group else f
                write_connectors(root, conn)
                store.mark(root["connectors"], key)
            log.info("%s: %d condensed onto %d DOFs", what, len(conn.items), len(conn.dof_names))
        self._conn[memo] = conn
        return conn

    def system_matrices(self, configuration: str | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(mass, damping, stiffness) (n, n) the case adds to a configuration's bodies: its
        connectors and the extra damping [kg.., kg/s.., N/m..]."""
        name = self._name(configuration)
        if name in self._matrices:
            return self._matrices[name]
        group = _sub(configuration_group(self.case, name), "system")
        key = self.system_key(name)
        if store.current(self.path, group, key, what=f"configuration {name!r}: system matrices"):
            with h5py.File(self.path, "r") as f:
                out = tuple(f[group][k][()] for k in ("mass", "damping", "stiffness"))
        else:
            db = self.database(name)
            conn = self.connectors(name)
            n = db.n_dof
            b_v = extra_damping(self.case, db, conn)
            if conn is None:
                out = (np.zeros((n, n)), b_v, np.zeros((n, n)))
            else:
                out = (np.asarray(conn.mass, float), b_v + np.asarray(conn.damping, float),
                       np.asarray(conn.stiffness, float))
            with update(self.path, case_text=self.case.text) as f:
                g = replace_group(f.require_group(configuration_group(self.case, name)), "system")
                for k, units, v in zip(("mass", "damping", "stiffness"),
                                       ("kg, kg m, kg m^2", "kg/s, kg m/s, kg m^2/s", "N/m, N, N m/rad"),
                                       out, strict=True):
                    write_dataset(g, k, v, units + " (by DOF pair)")
                store.mark(g, key)
        self._matrices[name] = out   # type: ignore[assignment]
        return self._matrices[name]

    def radiation(self, configuration: str | None = None) -> RadiationStateSpace:
        """The radiation state space of a configuration on all its DOFs
        (:func:`simcat.radiation.inert.embed_fit`): the stored fit when its key is unchanged
        ("reused" in the log), else fitted once and stored."""
        name = self._name(configuration)
        if name in self._fit:
            return self._fit[name]
        db = self.database(name)
        cgroup = configuration_group(self.case, name)
        group = _sub(cgroup, "radiation")
        key = self.fit_key(name)
        model: RadiationStateSpace
        figures: RadiationFit | dict[str, Any]
        if store.current(self.path, group, key, what=f"configuration {name!r}: radiation fit"):
            with h5py.File(self.path, "r") as f:
                figures = read_radiation(f[cgroup])
            model = state_space_of(figures, str(self.path))
            log.info("configuration %r: stored radiation fit reused (%d states)", name,
                     model.n_states)
        else:
            t0 = time.perf_counter()
            try:
                fit = self.solvers.fit(db, spec=self.radiation_spec(), system=self.system_matrices(name))
            except KeyedError as exc:    # the file (and, for an imported grid, its source) named
                source = self.case.hydrodynamics.source
                if source is not None and exc.key.startswith("hydrodynamics."):
                    raise exc.in_file(str(self.case.path), "hydrodynamics.source", str(source)) from None
                raise exc.in_file(str(self.case.path)) from None
            inert = [nm for nm in db.dof_names if nm not in fit.dof_names]
            with update(self.path, case_text=self.case.text) as f:
                root = f.require_group(cgroup)
                write_radiation(root, fit)
                root["radiation"].attrs["inert_dofs"] = json.dumps(inert)
                store.mark(root["radiation"], key)
            log.info("configuration %r: radiation fitted (%d states, %.1f s)", name, fit.n_states,
                     time.perf_counter() - t0)
            self.fresh_fits[name] = fit
            model, figures = fit.state_space, fit
        spec = self.radiation_spec()
        guards.guard_fit(self.case, name, figures, accept=spec.accept_below_target)
        self._fit[name] = embed_fit(model, db)
        return self._fit[name]

    def system(self, configuration: str | None = None) -> CoupledSystem:
        """The coupled time-domain system of a configuration."""
        name = self._name(configuration)
        if name not in self._system:
            db = self.database(name)
            conn = self.connectors(name)
            self._system[name] = coupled_system(db, conn, extra_damping(self.case, db, conn),
                                                self.radiation(name))
        return self._system[name]

    def _coverage(self, configuration: str | None) -> Any:
        """The frequencies and headings the time domain may use: the case's [hydrodynamics],
        or an imported database (read, neither stored nor fitted)."""
        hydro = self.case.hydrodynamics
        if hydro.source is None:
            return guards.coverage_of(self.case)
        db = self._db.get(self._name(configuration))
        return guards.coverage_of(self.case, db if db is not None else
                                  read_database(hydro.source, hydro.source_format, case=self.case))

    # -- the frequency domain ----------------------------------------------------------------
    def raos(self, spec: FrequencyDomainSpec | None = None) -> FrequencyDomainRun:
        """RAOs of every configuration ``spec`` names (the main one with the connectors, the
        others free floating) and of every variant (on the main configuration's database):
        ``rao/``, ``configurations/<name>/rao/``, ``variants/<name>/rao/``, each reused while
        its key is unchanged, the others solved and written in one atomic change
        (:func:`simcat.app.freqstage.raos`)."""
        if spec is None:
            spec = self.case.stages.frequency_domain or FrequencyDomainSpec(configurations=(self.main,))
        run = freqstage.raos(self, spec)
        if self.case.mesh.error_estimate:   # rao/motion_error from hydro/*_error
            bem_error.ensure_motion_errors(self, run)
        return run

    # -- the time domain ---------------------------------------------------------------------
    def simulation_key(self, spec: SimulationSpec) -> str:
        """The key of one simulation: its system (database, connectors, extra damping, fit),
        its own spec and the case's nonlinear forces."""
        name = spec.configuration
        return store.artefact_key("simulation", radiation=self.fit_key(name), system=self.system_key(name),
                                  spec=spec, elements=self.case.stages.nonlinear_forces,
                                  **({"moorings": self.case.stages.moorings,
                                      "line_dynamics": line_dynamics(self)}   # the moored drift's RAOs
                                     if self.case.stages.moorings else {}),
                                  **({"probes": self.case.wave_probes} if spec.wave_probes else {}))

    def simulate(self, only: str | None = None, *,
                 progress: Callable[[str], Callable[[int, int], None] | None] | None = None,
                 force: bool = False) -> list[SimulationOutcome]:
        """Run the case's ``[[simulations]]`` (or only the one named); a stored run with an
        unchanged key and ``complete = True`` is reused unless ``force``."""
        from .simulations import stored_statistics

        case = self.case
        specs = case.stages.simulations
        if only is not None:
            specs = tuple(s for s in specs if s.name == only)
            if not specs:
                known = [s.name for s in case.stages.simulations]
                raise CaseError(str(case.path), "simulations", f"has no simulation {only!r}; "
                                f"known: {known}")
        element_specs = case.stages.nonlinear_forces
        mooring_specs = case.stages.moorings
        if specs:   # before any fit: the seas against the database they will run on
            guards.guard_seas(case, self._coverage(specs[0].configuration), simulations=specs)
            if case.hydrodynamics.source is not None:    # and the drift it must give
                guards.guard_drift(case, self.database(specs[0].configuration), specs)
        out = []
        check_simulation_paths(case)   # refused on load already (app/preflight); a backstop
        for spec in specs:
            key = self.simulation_key(spec)
            group = f"simulations/{spec.name}"
            if not force and _complete(self.path, group) and store.current(
                    self.path, group, key, what=f"simulation {spec.name}",
                    allow_non_finite=("statistics", "spectra")):
                log.info("simulation %s: stored run reused (inputs unchanged)", spec.name)
                out.append(SimulationOutcome(spec.name, True, stored_statistics(self.path, spec.name), 0.0))
                continue
            system = self.system(spec.configuration)
            elements: Any = build_elements(element_specs, system.db) if element_specs else None
            if mooring_specs:   # the lines, and the drift of the moored RAOs
                system, elements = moored_run(self, case, system, elements, spec.configuration,
                                              spec.drift_force)
            t0 = time.perf_counter()
            try:
                stats = self.solvers.simulate(system, spec, self.path, nonlinear_force=elements,
                                              progress=progress(spec.name) if progress else None,
                                              case_text=case.text, input_key=key,
                                              relative_to=case.wave_probes)
            finally:
                close = getattr(elements, "close", None)     # MoorDyn's instances
                if close is not None:
                    close()
            wall = time.perf_counter() - t0
            log.info("simulation %s: %.0f s simulated in %.2f s", spec.name, spec.duration, wall)
            out.append(SimulationOutcome(spec.name, False, stats, wall))
        return out

    def check(self, *, quick: bool = False) -> tuple[bool, str]:
        """``simcat check``: the FD/TD comparisons of the case's ``[check]`` table, written to
        ``check/`` and ``check.md`` beside the results file. Returns (all passed, the table).

        ``quick`` runs the irregular sea for 1 h instead of its stated duration (the tolerances
        stay; a shorter record scatters more in (b)).
        """
        import dataclasses

        from ..post.check import format_table, irregular_checks, regular_checks
        from .results.check import write_check

        case = self.case
        spec: CheckSpec | None = case.stages.check
        if spec is None:
            raise CaseError(str(case.path), "check", "is required by simcat check (see "
                            "docs/timedomain.md)")
        if quick and spec.irregular is not None:
            spec = dataclasses.replace(spec, irregular_duration=min(spec.irregular_duration, 3600.0))
        guards.guard_seas(case, self._coverage(spec.configuration), check=spec)
        system = self.system(spec.configuration)
        moored = moored_check(self, spec.configuration)     # MoorDyn's lines against K_lin
        lines = {} if moored is None else {"fd_system": moored[0], "elements": moored[1]}
        rows = regular_checks(system, spec, **lines)
        if spec.irregular is not None:
            rows += irregular_checks(system, spec, **lines)[0]
        table = format_table(rows)
        passed = all(r.passed for r in rows)
        with update(self.path, case_text=case.text) as f:
            write_check(replace_group(f, "check"), rows, table=table)
        report = self.path.parent / "check.md"
        report.write_text(f"# simcat check: {case.name}\n\n```\n{table}\n```\n\n"
                          f"Result: {'PASSED' if passed else 'FAILED'}\n", encoding="utf-8")
        return passed, table


def _has_group(path: Path, group: str) -> bool:
    if not path.is_file():
        return False
    with h5py.File(path, "r") as f:
        return group in f


def _same_body_matrices(a: HydroDB, b: HydroDB) -> bool:
    return (np.array_equal(a.mass_matrix, b.mass_matrix)
            and np.array_equal(a.hydrostatic_stiffness, b.hydrostatic_stiffness)
            and all(x.mass == y.mass and np.array_equal(x.center_of_gravity, y.center_of_gravity)
                    for x, y in zip(a.bodies, b.bodies, strict=True)))


def _complete(path: Path, group: str) -> bool:
    if not path.is_file():
        return False
    with h5py.File(path, "r") as f:
        return group in f and bool(f[group].attrs.get("complete", False))
