"""Running a case's ``[[sweeps]]``: one task a (sea state, seed), on Dask or in this process.

Each task is :func:`simcat.timedomain.recipe.simulate` of the base simulation on its sea
(drift force included); ``dask.distributed`` runs them in parallel.

The model of each variant (the coupled system with its fitted radiation, its exact
discretisation at the sweep's time step, its nonlinear elements: a :class:`SweepModel`) is
built once in this process and scattered to every worker once; each task then gets the
model's future and its own sea (:func:`run_task`: a pure function of the two, run with one
BLAS thread, so the same inputs give the same numbers bit for bit on any number of workers).

Safety: each finished task goes at once into ``<results folder>/partial/sweeps/<name>/
<task>.npz`` (written aside and renamed); at the end every task, the sea states' extremes and
the operability table move into the results file in one atomic change
(:func:`simcat.app.results.file.update`) and the side files are removed. A rerun (after a kill, a
failed task or a change of the axes) takes every stored or side-file task whose input key is
unchanged and computes only the rest. A task that raises is reported with its inputs; the
others finish.

Layout written for a sweep ``<name>`` (units in each dataset's ``units`` attribute)::

    sweeps/<name>/output_names (m,), output_units (m,), element_names (e,)
    sweeps/<name>/tasks/{label, variant, heading, hs, tp, gamma, spreading, seed,
                         probability, input_hash, wall_time} (T,)
    sweeps/<name>/tasks/{maximum, minimum, mean, std, absolute_maximum} (T, m)
    sweeps/<name>/tasks/{impacts, time_in_contact} (T, e)
    sweeps/<name>/sea_states/{variant, heading, hs, tp, gamma, spreading, probability,
                              n_seeds, complete, method, utilisation, governing, passed} (k,)
    sweeps/<name>/sea_states/{maxima (k, s, m), gumbel_location, gumbel_scale, extreme (k, m)}

with the limits (JSON, as given), the base simulation and the counts as attributes and the
operability table (CSV) also written to ``sweep_<name>.csv`` beside the results file.
"""

from __future__ import annotations

import contextlib
import json
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..conventions import DOF_UNITS, RIGID_DOFS
from ..errors import CaseError
from ..freqdomain import extra_damping
from ..post.extremes import contact_statistics, impact_statistics, record_statistics
from ..post.operability import SeaStateExtremes, operability_csv, sea_state_extremes
from ..post.sweeps import BASE_VARIANT, SweepSpec, SweepTask, sweep_coverage
from ..timedomain.case import SeaSpec, SimulationSpec
from ..timedomain.integrate import discretise
from ..timedomain.nonlinear import build_elements
from ..timedomain.recipe import RunSpec, simulate
from ..timedomain.system import CoupledSystem, coupled_system
from . import store
from .moorings import line_dynamics, moored_run
from .results.file import update
from .results.h5 import read_strings, replace_group, write_dataset
from .sweeprun import TaskResult, _read_side, _run_here, _side_folder, _write_side

log = logging.getLogger(__name__)

STATISTICS = ("maximum", "minimum", "mean", "std", "absolute_maximum")


@dataclass(frozen=True)
class SweepModel:
    """What every task of one variant shares, built once and shipped to the workers.

    Attributes
    ----------
    variant : str
    system : CoupledSystem
    elements : UnilateralElements or None
    discretisation : Discretisation
        Of ``system.model`` at the base simulation's step (with the elements' extra states).
    simulation : SimulationSpec
        The base simulation (duration, dt, ramp, integrator, interpolation).
    output_names : tuple of str (m,)
        DOFs, connector forces, then ``<element>.force``.
    output_units : tuple of str (m,)
    element_names : tuple of str (e,)
    key : str
        The model's input key (:func:`variant_model`).
    mean_drift : ndarray (nb, nw, n) or None
        The system's mean drift T_ii on its database's grid [N/m^2, N m/m^2]
        (``CoupledSystem.mean_drift``), computed once for a base simulation with
        ``drift_force = "newman"``.
    """

    variant: str
    system: CoupledSystem
    elements: Any
    discretisation: Any
    simulation: SimulationSpec
    output_names: tuple[str, ...]
    output_units: tuple[str, ...]
    element_names: tuple[str, ...]
    key: str
    mean_drift: np.ndarray | None = None


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised: its inputs and the error."""

    task: SweepTask
    error: str
    traceback: str = ""


@dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_sweep` did."""

    name: str
    computed: int
    reused: int
    failures: tuple[TaskFailure, ...]
    sea_states: tuple[SeaStateExtremes, ...]
    output_names: tuple[str, ...]
    csv_path: Path | None
    wall_time: float


# -- the task ------------------------------------------------------------------------------------
def run_task(model: SweepModel, task: SweepTask, sea: SeaSpec) -> TaskResult:
    """One task: the base simulation's run (:func:`simcat.timedomain.recipe.simulate`: its
    excitation, drift force, integrator, elements) on the task's sea, and the statistics of the
    record after the ramp.

    A pure function of ``model`` and ``sea`` (``task`` only names it): run with one BLAS
    thread, so that the numbers do not depend on the worker or the thread count.
    """
    from threadpoolctl import threadpool_limits

    t0 = time.perf_counter()
    system = model.system
    with threadpool_limits(limits=1):
        run = RunSpec.of_simulation(model.simulation, sea=sea, elements=model.elements,
                                    outputs=("connector_force",))
        try:
            sim = simulate(system, run, discretisation=model.discretisation,
                           mean_drift=model.mean_drift)
        finally:
            close = getattr(model.elements, "close", None)   # MoorDyn's instances: afresh a task
            if close is not None:
                close()
        tail = sim.after_ramp
        columns = [sim.response.motion[tail]]
        if system.connectors is not None:
            columns.append(sim.connector_force[tail])
        if sim.element_force is not None:
            element_force = sim.element_force[tail]
            columns.append(element_force)
        else:
            element_force = np.zeros((int(tail.sum()), 0))
        st = record_statistics(np.concatenate(columns, axis=1))
        maximum, minimum, absolute = st.maximum, st.minimum, st.absolute_maximum
        if sim.impacts is not None:
            # the events path's records: peaks located between the samples; the contacts'
            # columns come first among the elements' (the moorings' tensions after them)
            t = sim.timepts
            impacts, contact, peak = impact_statistics(sim.impacts, sim.ramp_duration,
                                                       float(t[-1]), float(t[0]))
            e = len(peak)
            first = len(maximum) - element_force.shape[1]
            cols = slice(first, first + e)
            line = np.array([k == "slack_line" for k in _contacts(model.elements).kinds])
            maximum, minimum, absolute = maximum.copy(), minimum.copy(), absolute.copy()
            maximum[cols] = np.where(line, maximum[cols], np.maximum(maximum[cols], peak))
            minimum[cols] = np.where(line, np.minimum(minimum[cols], -peak), minimum[cols])
            absolute[cols] = np.maximum(absolute[cols], peak)
            if element_force.shape[1] > e:          # the lines' tensions: from their samples
                more, more_contact = contact_statistics(element_force[:, e:], run.dt)
                impacts = np.concatenate((impacts, more))
                contact = np.concatenate((contact, more_contact))
        else:
            impacts, contact = contact_statistics(element_force, run.dt)
    return TaskResult(maximum=maximum, minimum=minimum, mean=st.mean, std=st.std,
                      absolute_maximum=absolute, impacts=impacts,
                      time_in_contact=contact, wall_time=time.perf_counter() - t0)


def _contacts(elements: Any) -> Any:
    """The contacts and slack lines of a run's elements (those beside the moorings, when the
    events path took them with MoorDyn's lines)."""
    split = getattr(elements, "events_parts", None)
    parts = split() if split is not None else None
    return elements if parts is None else parts[0]


# -- the models ----------------------------------------------------------------------------------
def variant_model(p: Any, spec: SweepSpec, variant: str) -> SweepModel:
    """The :class:`SweepModel` of one variant of a sweep, from the pipeline's artefacts.

    The base variant is the case's own system (:meth:`Pipeline.system`); a variant takes its
    own connectors, extra damping and nonlinear forces on the main configuration's database
    and the case's radiation fit (the memory of the fluid depends on the BEM alone, which the
    variants share).
    """
    sim = spec.simulation
    config = sim.configuration
    if variant == BASE_VARIANT:
        case = p.case
        system = p.system(config)
        conn_key = None
    else:
        v = next(x for x in p.case.stages.variants if x.name == variant)
        case = v.case
        db = p.database(p.main)
        conn = p.connectors(p.main, v)
        system = coupled_system(db, conn, extra_damping(case, db, conn), p.radiation(p.main))
        conn_key = p.connectors_key(p.main, v)
    element_specs = case.stages.nonlinear_forces
    mooring_specs = case.stages.moorings
    if mooring_specs and sim.integrator == "linear":
        raise CaseError(str(p.case.path), "sweeps",
                        f"sweep {spec.name!r}: the base simulation {sim.name!r} asks for the linear "
                        "path, which cannot take [[moorings]] (MoorDyn's lines): set its "
                        "integrator = \"general\"")
    if element_specs and sim.integrator == "linear":
        raise CaseError(str(p.case.path), "sweeps",
                        f"sweep {spec.name!r}: the base simulation {sim.name!r} asks for the linear "
                        "path but the case has [[nonlinear_forces]]: set its integrator = \"general\"")
    elements = build_elements(element_specs, system.db) if element_specs else None
    if mooring_specs:   # MoorDyn's lines, from the statics of this variant's own system, and
        # the drift of its moored RAOs: the direct run's (simcat simulate) for the base
        base = variant == BASE_VARIANT
        system, elements = moored_run(p, case, system, elements, config if base else p.main,
                                      sim.drift_force, variant=not base)
    n_extra = int(getattr(elements, "n_states", 0) or 0) if sim.integrator == "general" else 0
    disc = discretise(system.model, sim.dt, extra_states=n_extra)
    dofs = tuple(system.dof_names)
    conn = system.connectors
    fnames = tuple(conn.force_names) if conn is not None else ()
    enames = tuple(elements.names) if elements is not None else ()
    names = dofs + fnames + tuple(f"{e}.force" for e in enames)
    units = (tuple(_dof_unit(d) for d in dofs)
             + tuple("N m" if n.rsplit(".", 1)[-1].startswith("m") else "N" for n in fnames)
             + ("N",) * len(enames))
    key = store.artefact_key(
        "sweep_model", radiation=p.fit_key(config if variant == BASE_VARIANT
                                                                 else p.main),
        system=p.system_key(config), connectors=conn_key,
        extra_damping=[(b.name, b.extra_damping) for b in case.bodies]
        + [(g.name, g.extra_damping) for g in case.groups],
        elements=element_specs, **({"moorings": mooring_specs} if mooring_specs else {}),
        # the moored RAOs' drift (before: the drift of the RAOs without the lines)
        **({"moored_drift": line_dynamics(p)} if mooring_specs and sim.drift_force != "none"
           else {}))
    return SweepModel(variant=variant, system=system, elements=elements, discretisation=disc,
                      simulation=sim, output_names=names, output_units=units, element_names=enames,
                      key=key,
                      mean_drift=system.mean_drift() if sim.drift_force == "newman" else None)


def _dof_unit(name: str) -> str:
    dof = name.rsplit(".", 1)[-1]
    return DOF_UNITS[RIGID_DOFS.index(dof)] if dof in RIGID_DOFS else "generalised coordinate"


def task_key(model: SweepModel, spec: SweepSpec, task: SweepTask) -> str:
    """The input key of one task: its model, the base simulation's record and its sea (and
    its drift force, when it has one: a sweep without keys as before the drift acted)."""
    sim = spec.simulation
    drift = {} if sim.drift_force == "none" else {"drift_force": sim.drift_force}
    return store.artefact_key("sweep_task", model=model.key, duration=sim.duration, dt=sim.dt,
                              ramp=sim.ramp, integrator=sim.integrator,
                              interpolation=sim.interpolation, sea=spec.sea(task), **drift)


# -- the stored tasks (side files: app/sweeprun.py) ------------------------------------------
def _read_stored(results_path: Path, name: str) -> dict[str, tuple[str, TaskResult]]:
    out: dict[str, tuple[str, TaskResult]] = {}
    if not results_path.is_file():
        return out
    with h5py.File(results_path, "r") as f:
        g = f.get(f"sweeps/{name}/tasks")
        if g is None or "label" not in g:
            return out
        labels = read_strings(g["label"])
        keys = read_strings(g["input_hash"])
        data = {k: g[k][()] for k in (*STATISTICS, "impacts", "time_in_contact", "wall_time")}
    for i, (label, key) in enumerate(zip(labels, keys, strict=True)):
        res = TaskResult(**{k: data[k][i] for k in (*STATISTICS, "impacts", "time_in_contact")},
                         wall_time=float(data["wall_time"][i]))
        if all(np.all(np.isfinite(getattr(res, k))) for k in STATISTICS):
            out[label] = (key, res)
    return out


# -- the run -------------------------------------------------------------------------------------
def run_sweep(p: Any, spec: SweepSpec, *, workers: int = 0, scheduler: str | None = None,
              client: Any = None, progress: Callable[[int, int], None] | None = None,
              runner: Callable[[SweepModel, SweepTask, SeaSpec], TaskResult] = run_task
              ) -> SweepOutcome:
    """Run one sweep, computing only the tasks whose stored result is missing or stale.

    Parameters
    ----------
    p : Pipeline
    spec : SweepSpec
    workers : int
        0: every task in this process, one after the other; N >= 1: a local Dask cluster of N
        single-threaded worker processes (ignored with ``scheduler`` or ``client``); negative
        is refused.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``): the tasks run there. Its
        port must answer within :data:`simcat.app.guards.SCHEDULER_TIMEOUT` before any work.
    client : distributed.Client, optional
        A client to use as it is (tests, scripts).
    progress : callable, optional
        ``progress(done, total)`` over the tasks to compute.
    runner : callable
        The task function (:func:`run_task`; another one for tests).

    Returns
    -------
    SweepOutcome
    """
    from .guards import guard_scheduler, guard_workers

    t_start = time.perf_counter()
    if client is None and scheduler is not None:   # before any work: the BEM and the fit
        guard_scheduler(scheduler)                    # may take minutes
    elif client is None:
        guard_workers(workers)
    models, first = _sweep_models(p, spec)
    tasks = spec.tasks()
    keys = {t.label: task_key(models[t.variant], spec, t) for t in tasks}
    side = _side_folder(p.path, spec.name)
    done, todo = _known_tasks(p.path, spec, tasks, keys, side)
    reused = len(done)
    log.info("sweep %s: %d tasks, %d stored (reused), %d to compute", spec.name, len(tasks),
             reused, len(todo))
    failures: list[TaskFailure] = []

    def finished(task: SweepTask, result: TaskResult) -> None:
        _write_side(side, task, keys[task.label], result)
        done[task.label] = result

    def failed(task: SweepTask, exc: BaseException, tb: str) -> None:
        failures.append(TaskFailure(task, f"{type(exc).__name__}: {exc}", tb))
        log.error("sweep %s: task failed (%s): %s: %s", spec.name, task.describe(),
                  type(exc).__name__, exc)

    if todo:
        if client is None and scheduler is None and workers <= 0:
            _run_here(models, spec, todo, runner, finished, failed, progress)
        else:
            from .sweep_dask import run_dask

            run_dask(models, spec, todo, runner, finished, failed, progress, workers=workers,
                     scheduler=scheduler, client=client)
    rows, csv_path = _finish(p, spec, tasks, keys, done, first, side)
    return SweepOutcome(name=spec.name, computed=len(done) - reused, reused=reused,
                        failures=tuple(failures), sea_states=tuple(rows),
                        output_names=first.output_names, csv_path=csv_path,
                        wall_time=time.perf_counter() - t_start)


def _sweep_models(p: Any, spec: SweepSpec) -> tuple[dict[str, SweepModel], SweepModel]:
    """The model of each variant of ``spec`` (pipeline ``p``), after the seas are checked
    against the database.

    Returns
    -------
    models, first
        Variant -> :class:`SweepModel`, and the first variant's (whose outputs all share).

    Raises
    ------
    CaseError
        When a variant has other outputs than the first, or a limit names no output.
    """
    from ..timedomain.case import Coverage
    from .guards import guard_drift

    case = p.case
    # the seas against the database (an imported one is checked only now that it is read);
    # the losses allow_outside_band accepts are stated
    index = next((i for i, s in enumerate(case.stages.sweeps) if s.name == spec.name), 0)
    if case.hydrodynamics.source is not None:
        db = p.database(spec.simulation.configuration)
        cover = Coverage.of_database(db, source=str(case.hydrodynamics.source))
        guard_drift(case, db, [spec.simulation])
    else:
        cover = Coverage.of_case(case)
    for text in sweep_coverage(spec, index, cover, file=str(case.path)):
        log.warning("%s", text)
    models = {v: variant_model(p, spec, v) for v in spec.variants}
    first = models[spec.variants[0]]
    for m in models.values():
        if m.output_names != first.output_names:
            raise CaseError(str(case.path), f"sweeps[{index}].variants",
                            f"variant {m.variant!r} has other outputs than {first.variant!r} "
                            "(a sweep compares variants with the same connectors and elements)")
    for k in spec.limits:
        if k not in first.output_names:
            raise CaseError(str(case.path), f"sweeps[{index}].limits.{k}",
                            "names no output of the sweep; outputs: " + ", ".join(first.output_names))
    return models, first


def _known_tasks(results_path: Path, spec: SweepSpec, tasks: Sequence[SweepTask],
                 keys: dict[str, str], side: Path) -> tuple[dict[str, TaskResult], list[SweepTask]]:
    """The tasks stored (in the results file or the ``side`` folder) under their current input
    key (``keys``: label -> :func:`task_key`), and those to compute.

    Returns
    -------
    done, todo
        Label -> stored result, and the tasks to compute (in the order of ``tasks``).
    """
    known = _read_stored(results_path, spec.name)
    known.update(_read_side(side))
    done: dict[str, TaskResult] = {}
    todo: list[SweepTask] = []
    for t in tasks:
        hit = known.get(t.label)
        if hit is not None and hit[0] == keys[t.label]:
            done[t.label] = hit[1]
        else:
            todo.append(t)
    return done, todo


def _finish(p: Any, spec: SweepSpec, tasks: Sequence[SweepTask], keys: dict[str, str],
            done: dict[str, TaskResult], first: SweepModel,
            side: Path) -> tuple[list[SeaStateExtremes], Path]:
    """Store the sweep (:func:`_store`), remove its side files, write ``sweep_<name>.csv``.

    Returns
    -------
    rows, csv_path
        The sea states' extremes and the path of the operability table.
    """
    rows = _store(p, spec, tasks, keys, done, first)
    for path in side.glob("*.npz"):
        with contextlib.suppress(OSError):
            path.unlink()
    with contextlib.suppress(OSError):
        side.rmdir()
    csv_path = p.path.parent / f"sweep_{spec.name}.csv"
    csv_path.write_text(operability_csv(rows, first.output_names, spec.limits,
                                        first.element_names), encoding="utf-8")
    return rows, csv_path


def _store(p: Any, spec: SweepSpec, tasks: Sequence[SweepTask], keys: dict[str, str],
           done: dict[str, TaskResult], model: SweepModel) -> list[SeaStateExtremes]:
    """Every finished task, the sea states' extremes and the operability table into the
    results file (one atomic change); returns the sea states."""
    present = [t for t in tasks if t.label in done]
    results = [(t, done[t.label].absolute_maximum) for t in present]
    rows = sea_state_extremes(results, model.output_names, spec.limits, spec.seeds,
                              impacts={t.label: done[t.label].impacts for t in present})
    nan = float("nan")
    with update(p.path, case_text=p.case.text) as f:
        g = replace_group(f.require_group("sweeps"), spec.name)
        g.attrs["simulation"] = spec.simulation.name
        g.attrs["variants"] = json.dumps(list(spec.variants))
        g.attrs["limits"] = json.dumps(spec.limits_as_given)
        g.attrs["limits_si"] = json.dumps(spec.limits)
        g.attrs["n_tasks"] = len(tasks)
        g.attrs["n_done"] = len(present)
        g.attrs["complete"] = len(present) == len(tasks)
        g.attrs["duration"] = spec.simulation.duration
        g.attrs["dt"] = spec.simulation.dt
        g.attrs["ramp"] = spec.simulation.ramp
        g.attrs["integrator"] = spec.simulation.integrator
        g.attrs["drift_force"] = spec.simulation.drift_force
        g.attrs["waves"] = spec.simulation.sea.kind
        write_dataset(g, "output_names", list(model.output_names), "")
        write_dataset(g, "output_units", list(model.output_units), "")
        if model.element_names:
            write_dataset(g, "element_names", list(model.element_names), "")
        tg = g.create_group("tasks")
        if present:
            write_dataset(tg, "label", [t.label for t in present], "")
            write_dataset(tg, "input_hash", [keys[t.label] for t in present], "")
            write_dataset(tg, "variant", [t.variant for t in present], "")
            write_dataset(tg, "heading", [t.heading for t in present], "deg")
            write_dataset(tg, "hs", [t.hs for t in present], "m")
            write_dataset(tg, "tp", [t.tp for t in present], "s")
            write_dataset(tg, "gamma", [t.gamma for t in present], "")
            write_dataset(tg, "spreading", [nan if t.spreading is None else t.spreading
                                            for t in present], "(cos-2s exponent; NaN long-crested)")
            write_dataset(tg, "seed", [t.seed for t in present], "")
            write_dataset(tg, "probability", [nan if t.probability is None else t.probability
                                              for t in present], "")
            units = "by output: output_units (m, rad, N, N m), after the ramp"
            for k in STATISTICS:
                write_dataset(tg, k, np.array([getattr(done[t.label], k) for t in present]), units)
            e = len(model.element_names)
            write_dataset(tg, "impacts", np.array([done[t.label].impacts for t in present]
                                                  ).reshape(len(present), e), "(by element)")
            write_dataset(tg, "time_in_contact", np.array([done[t.label].time_in_contact
                                                           for t in present]).reshape(len(present), e),
                          "s (by element)")
            write_dataset(tg, "wall_time", [done[t.label].wall_time for t in present], "s")
        sg = g.create_group("sea_states")
        if rows:
            s_max = max(len(r.seeds) for r in rows)
            m = len(model.output_names)
            maxima = np.full((len(rows), s_max, m), np.nan)
            for i, r in enumerate(rows):
                maxima[i, :len(r.seeds)] = r.maxima
            write_dataset(sg, "variant", [r.variant for r in rows], "")
            write_dataset(sg, "heading", [r.heading for r in rows], "deg")
            write_dataset(sg, "hs", [r.hs for r in rows], "m")
            write_dataset(sg, "tp", [r.tp for r in rows], "s")
            write_dataset(sg, "gamma", [r.gamma for r in rows], "")
            write_dataset(sg, "spreading", [nan if r.spreading is None else r.spreading for r in rows],
                          "(NaN long-crested)")
            write_dataset(sg, "probability", [nan if r.probability is None else r.probability
                                              for r in rows], "")
            write_dataset(sg, "n_seeds", [len(r.seeds) for r in rows], "")
            write_dataset(sg, "complete", [r.complete for r in rows], "")
            write_dataset(sg, "maxima", maxima, "max |x| per seed (k, seeds, outputs), SI; NaN pads")
            for k in ("gumbel_location", "gumbel_scale", "extreme"):
                write_dataset(sg, k, np.array([getattr(r, k) for r in rows]), "SI by output")
            write_dataset(sg, "method", [r.method for r in rows], "")
            write_dataset(sg, "utilisation", [r.utilisation for r in rows], "extreme / limit")
            write_dataset(sg, "governing", [r.governing or "-" for r in rows], "")
            write_dataset(sg, "passed", [r.passed for r in rows], "")
        g.attrs["operability_csv"] = operability_csv(rows, model.output_names, spec.limits,
                                                     model.element_names)
    return rows


def stored_sweep_rows(results_path: str | Path, name: str) -> dict[str, Any]:
    """The stored sea-state arrays of a sweep (for plots and scripts): name -> array."""
    out: dict[str, Any] = {}
    with h5py.File(results_path, "r") as f:
        g = f[f"sweeps/{name}/sea_states"]
        for k, ds in g.items():
            out[k] = read_strings(ds) if ds.dtype.kind == "O" else ds[()]
    return out


def describe_failures(failures: Sequence[TaskFailure]) -> list[str]:
    """One line a failed task: its inputs and the error."""
    return [f"{f.task.describe()}: {f.error}" for f in failures]


def write_operability_figure(p: Any, spec: SweepSpec, outcome: SweepOutcome) -> Path:
    """``figures/sweep_<name>_operability.png`` beside the results file
    (:func:`simcat.post.operability.operability_figure`); returns its path."""
    from ..post.operability import limits_row, operability_figure

    folder = p.path.parent / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"sweep_{spec.name}_operability.png"
    sim = spec.simulation
    import textwrap

    title = "\n".join([f"{p.case.name}: sweep {spec.name} ({sim.sea.kind}, {len(spec.seeds)} seeds "
                       f"of {sim.duration:g} s)"]
                      + textwrap.wrap(f"limits: {limits_row(spec.limits) or 'none'}",
                                      width=40 + 45 * len(spec.headings)))
    fig = operability_figure(outcome.sea_states, title=title)
    fig.savefig(path, dpi=110)
    log.info("wrote %s", path)
    return path
