"""Sweeps: the [[sweeps]] table, tasks on Dask and in-process, resume, failures, statistics.

The small case is the single moored barge of tests/test_app_reuse.py (a real BEM of 12
frequencies on 6 m panels and a real radiation fit, a few seconds, once for the module);
each task is a 300-s JONSWAP record at dt = 0.2 s on the fast path (~30 ms).
"""

from __future__ import annotations

import csv
import functools
import io
import os
import shutil
import time

import h5py
import numpy as np
import pytest
import scipy.stats

from simcat.app.cli import main
from simcat.app.loader import case_from_dict, load_case
from simcat.app.pipeline import Pipeline
from simcat.app.sweep import run_sweep, run_task, variant_model
from simcat.app.sweep_dask import local_cluster
from simcat.errors import CaseError
from simcat.post.extremes import contact_statistics, gumbel_fit, impact_statistics, record_statistics

CASE = """
name = "sweepcase"
[environment]
water_depth = 347.8
[mesh]
panel_size = 6.0
[hydrodynamics]
omega = {start = 0.2, stop = 1.3, num = 12}
headings = [180.0, 90.0]
[[bodies]]
name = "barge1"
hull = {type = "box", length = 91.44, beam = 27.43, draft = 4.0}
position = [0.0, -34.215, 0.0]
center_of_gravity = [0.0, 0.0, -0.95]
radii_of_gyration = [9.6, 22.9, 23.8]
extra_damping = {fraction_of_critical = [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]}
[[connectors]]
name = "mooring1"
type = "spring"
body = "barge1"
point = [0.0, -34.215, -0.95]
stiffness = [4.06e4, 4.06e4, 0.0, 0.0, 0.0, 2.30e7]
damping = [2.58e5, 2.58e5, 0.0, 0.0, 0.0, 1.46e8]
[[variants]]
name = "stiff"
set = { "connectors[0].stiffness" = [4.06e5, 4.06e5, 0.0, 0.0, 0.0, 2.30e8] }
[radiation]
accuracy = 0.05
accept_below_target = true   # this 12-frequency 6 m BEM: roll and pitch 7.4 % (the tests need a model)
[[simulations]]
name = "irregular"
waves = "jonswap"
hs = 2.0
tp = 9.0
heading = 90.0
seed = 1
allow_outside_band = true   # 6.5 % of the variance above the 1.3 rad/s of this small BEM
duration = 300.0
dt = 0.2
ramp = 50.0
[[sweeps]]
name = "ops"
simulation = "irregular"
hs = [1.0, 2.0]
tp = [8.0, 10.0]
seeds = 3
limits = { "barge1.roll" = 4.0, "barge1.heave" = 1.0, "mooring1.a.fy" = 2.0e5 }
"""

N_TASKS = 12


def _write(folder, text=CASE, name="sweepcase.toml"):
    path = folder / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def prepared(tmp_path_factory):
    """The case with its BEM and fit stored in a results file (copied by each test)."""
    folder = tmp_path_factory.mktemp("sweep")
    case = load_case(_write(folder))
    path = folder / "prepared" / "results.h5"
    p = Pipeline(case, path)
    p.system()
    p.radiation()
    for v in case.stages.variants:
        p.connectors(None, v)
    return case, path


def _pipeline(prepared, tmp_path, name="results"):
    case, stored = prepared
    path = tmp_path / name / "results.h5"
    path.parent.mkdir(parents=True)
    shutil.copy(stored, path)
    return Pipeline(case, path)


def _tasks(path, name="ops"):
    with h5py.File(path, "r") as f:
        g = f[f"sweeps/{name}/tasks"]
        return {k: g[k][()] for k in g}


@pytest.fixture(scope="module")
def client():
    """A local Dask cluster of two single-threaded worker processes, shared by the module."""
    distributed = pytest.importorskip("distributed")
    cluster = local_cluster(2, silence_logs=40)      # as simcat sweep --workers 2 starts it
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


# -- the table -----------------------------------------------------------------------------------
def test_sweep_table_gives_its_tasks() -> None:
    import tomllib
    from pathlib import Path

    raw = tomllib.loads(CASE)
    spec = case_from_dict(raw, path=Path("sweepcase.toml")).stages.sweeps[0]
    tasks = spec.tasks()
    assert len(tasks) == N_TASKS and len({t.label for t in tasks}) == N_TASKS
    assert sorted({t.seed for t in tasks}) == [1, 2, 3]      # from the base simulation's seed
    assert {(t.hs, t.tp) for t in tasks} == {(1.0, 8.0), (1.0, 10.0), (2.0, 8.0), (2.0, 10.0)}
    assert spec.limits["barge1.roll"] == pytest.approx(np.deg2rad(4.0), rel=1e-15)   # deg in, rad
    assert spec.limits["barge1.heave"] == 1.0 and spec.limits_as_given["barge1.roll"] == 4.0
    sea = spec.sea(tasks[-1])
    assert (sea.hs, sea.tp, sea.seed, sea.kind) == (2.0, 10.0, 3, "jonswap")
    # a scatter diagram with probabilities, headings and two variants
    raw["sweeps"] = [{"name": "scatter", "simulation": "irregular", "heading": [90.0, 180.0],
                      "seeds": [5, 7], "variants": ["base", "stiff"],
                      "sea_states": [{"hs": 1.0, "tp": 8.0, "probability": 0.3},
                                     {"hs": 1.5, "tp": 9.0, "probability": 0.2}]}]
    spec = case_from_dict(raw, path=Path("sweepcase.toml")).stages.sweeps[0]
    tasks = spec.tasks()
    assert len(tasks) == 2 * 2 * 2 * 2 and spec.scatter
    assert {t.probability for t in tasks} == {0.3, 0.2} and {t.seed for t in tasks} == {5, 7}


@pytest.mark.parametrize("change, key, match", [
    ({"simulation": "nope"}, "sweeps[0].simulation", "names no"),
    ({"hs": [1.0, -1.0]}, "sweeps[0].hs", "> 0"),
    ({"tp": [8.0, 8.0]}, "sweeps[0].tp", "twice"),
    ({"seeds": [1, 1]}, "sweeps[0].seeds", "distinct"),
    ({"variants": ["base", "soft"]}, "sweeps[0].variants", "names no variant"),
    ({"heading": [45.0]}, "sweeps[0].heading", "outside the database's headings"),
    ({"spreading": [2.0]}, "sweeps[0].spreading", "spreading_headings"),
    ({"limits": {"barge1.roll": -1.0}}, "sweeps[0].limits.barge1.roll", "> 0"),
    ({"tp": [2.0], "allow_outside_band": False}, "sweeps[0].tp",
     "outside the database's frequency band"),
    ({"sea_states": [{"hs": 1.0, "tp": 8.0, "probability": 0.5}, {"hs": 2.0, "tp": 8.0}]},
     "sweeps[0].sea_states", "some rows only"),
    ({"colour": "red"}, "sweeps[0].colour", "not a known key"),
])
def test_bad_sweep_entries_name_file_key_and_value(change, key, match) -> None:
    import tomllib
    from pathlib import Path

    raw = tomllib.loads(CASE)
    sweep = {k: v for k, v in raw["sweeps"][0].items()}
    if "sea_states" in change:
        sweep = {k: v for k, v in sweep.items() if k not in ("hs", "tp")}
    sweep.update(change)
    raw["sweeps"] = [sweep]
    with pytest.raises(CaseError, match=match) as info:
        case_from_dict(raw, path=Path("sweepcase.toml"))
    assert info.value.file == "sweepcase.toml" and info.value.key == key


# -- execution -----------------------------------------------------------------------------------
def test_two_dask_workers_give_the_numbers_of_task_by_task_bit_for_bit(prepared, tmp_path, client):
    p_serial = _pipeline(prepared, tmp_path, "serial")
    spec = p_serial.case.stages.sweeps[0]
    serial = run_sweep(p_serial, spec, workers=0)
    p_dask = _pipeline(prepared, tmp_path, "dask")
    parallel = run_sweep(p_dask, spec, client=client)
    assert serial.computed == parallel.computed == N_TASKS and not parallel.failures
    a, b = _tasks(p_serial.path), _tasks(p_dask.path)
    assert list(a["label"]) == list(b["label"])
    for key in ("maximum", "minimum", "mean", "std", "absolute_maximum"):
        np.testing.assert_array_equal(a[key], b[key])
    # and both are the task function called directly, here
    model = variant_model(p_serial, spec, "base")
    task = spec.tasks()[4]
    direct = run_task(model, task, spec.sea(task))
    i = [s.decode() for s in a["label"]].index(task.label)
    np.testing.assert_array_equal(direct.maximum, a["maximum"][i])
    assert not (p_dask.path.parent / "partial" / "sweeps" / "ops").exists()   # merged, removed


def test_task_statistics_are_those_of_the_simulation_run_directly(prepared, tmp_path) -> None:
    """The task's numbers against CoupledSystem.simulate (its own discretisation and outputs),
    and the linearity of the fast path: the same seeds at twice Hs give twice every extreme."""
    p = _pipeline(prepared, tmp_path)
    spec = p.case.stages.sweeps[0]
    model = variant_model(p, spec, "base")
    task = spec.tasks()[0]
    res = run_task(model, task, spec.sea(task))
    sim = spec.simulation
    t = np.arange(0.0, sim.duration + sim.dt / 2, sim.dt)
    run = p.system().simulate(spec.sea(task).components(duration=sim.duration, dt=sim.dt), t,
                              ramp_duration=sim.ramp)
    tail = t >= sim.ramp
    series = np.concatenate([run.response.motion[tail], run.connector_force[tail]], axis=1)
    ref = record_statistics(series)
    for key in ("maximum", "minimum", "mean", "std"):
        np.testing.assert_allclose(getattr(res, key), getattr(ref, key), rtol=1e-9,
                                   atol=1e-12 * np.abs(ref.absolute_maximum).max())
    double = run_sweep(p, spec, workers=0)
    by_state = {(r.hs, r.tp): r for r in double.sea_states}
    for tp in (8.0, 10.0):
        one, two = by_state[(1.0, tp)], by_state[(2.0, tp)]
        np.testing.assert_allclose(two.maxima, 2 * one.maxima, rtol=1e-9)
        np.testing.assert_allclose(two.extreme, 2 * one.extreme, rtol=1e-9)


def test_an_interrupted_sweep_resumes_and_computes_only_the_rest(prepared, tmp_path) -> None:
    p = _pipeline(prepared, tmp_path)
    spec = p.case.stages.sweeps[0]
    calls = []

    def interrupted(model, task, sea):
        if len(calls) == 5:
            raise KeyboardInterrupt   # Ctrl-C (or a kill) during the sixth task
        calls.append(task.label)
        return run_task(model, task, sea)

    with pytest.raises(KeyboardInterrupt):
        run_sweep(p, spec, workers=0, runner=interrupted)
    side = p.path.parent / "partial" / "sweeps" / "ops"
    assert len(list(side.glob("*.npz"))) == 5
    (side / "junk.tmp").write_bytes(b"half a file")   # a write the kill cut short
    counted = []

    def counting(model, task, sea):
        counted.append(task.label)
        return run_task(model, task, sea)

    resumed = run_sweep(p, spec, workers=0, runner=counting)
    assert (resumed.computed, resumed.reused) == (N_TASKS - 5, 5)
    assert not set(counted) & set(calls) and len(counted) == N_TASKS - 5
    # the same numbers as an uninterrupted run
    clean = _pipeline(prepared, tmp_path, "clean")
    run_sweep(clean, spec, workers=0)
    a, b = _tasks(p.path), _tasks(clean.path)
    np.testing.assert_array_equal(a["absolute_maximum"], b["absolute_maximum"])
    # an unchanged rerun computes nothing; a changed axis computes only the new tasks
    assert run_sweep(p, spec, workers=0).computed == 0
    import tomllib

    raw = tomllib.loads(p.case.path.read_text().replace("seeds = 3", "seeds = 4"))
    more = case_from_dict(raw, path=p.case.path)   # the same file (its path is in the keys)
    p4 = Pipeline(more, p.path)
    grown = run_sweep(p4, more.stages.sweeps[0], workers=0)
    assert (grown.computed, grown.reused) == (4, N_TASKS)


def _recording(model, task, sea, *, log_path):
    """run_task, after noting where it runs: its process, its model object, its BLAS threads."""
    from threadpoolctl import threadpool_info

    threads = max((i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"),
                  default=1)
    with open(log_path, "a") as fh:
        fh.write(f"{os.getpid()} {id(model)} {threads}\n")
    return run_task(model, task, sea)


def test_workers_get_the_model_once_and_run_one_blas_thread(prepared, tmp_path, client) -> None:
    p = _pipeline(prepared, tmp_path)
    spec = p.case.stages.sweeps[0]
    log_path = tmp_path / "where.txt"
    out = run_sweep(p, spec, client=client, runner=functools.partial(_recording,
                                                                      log_path=str(log_path)))
    assert out.computed == N_TASKS and not out.failures
    rows = [line.split() for line in log_path.read_text().splitlines()]
    assert len(rows) == N_TASKS and os.getpid() not in {int(r[0]) for r in rows}
    models = {}
    for pid, model, _ in rows:
        models.setdefault(pid, set()).add(model)
    # one model object a worker process: scattered once, not deserialised per task
    assert all(len(m) == 1 for m in models.values()), models
    assert {r[2] for r in rows} == {"1"}      # no BLAS threads beside the worker's one thread


def _page_faults_of_reallocation(n_bytes: int, times: int) -> tuple[int, int]:
    """Minor page faults while an array of ``n_bytes`` is made and freed ``times`` times."""
    import resource

    for _ in range(2):                   # the allocator learns the size (mapped, then kept)
        np.ones(n_bytes // 8).sum()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(times):
        np.ones(n_bytes // 8).sum()
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before, os.getpid()


def test_local_cluster_workers_reuse_freed_memory(client) -> None:
    # Dask's nannies set MALLOC_TRIM_THRESHOLD_, which pins glibc's mmap threshold: each
    # ~10 MB array of a task is then mapped and faulted in page by page again (a task 1.8x
    # slower than in-process); simcat's local cluster starts its workers without it
    env = client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert len(env) == 2 and set(env.values()) == {None}
    n_bytes, times = 10_000_000, 20
    faults, pid = client.submit(_page_faults_of_reallocation, n_bytes, times, pure=False).result()
    assert pid != os.getpid()
    pages = n_bytes // 4096                # 2441 pages of 4 KiB an array
    # reused memory: fewer faults in all than the pages of one array (measured: 0; with
    # MALLOC_TRIM_THRESHOLD_=65536, 18,180 over the 20 arrays)
    assert faults < pages, faults


def _fail_one(model, task, sea):
    if task.hs == 2.0 and task.tp == 8.0 and task.seed == 2:
        raise ValueError("a task that cannot be computed")
    return run_task(model, task, sea)


def test_a_failing_task_is_reported_with_its_inputs_and_the_others_finish(prepared, tmp_path,
                                                                          client):
    p = _pipeline(prepared, tmp_path)
    spec = p.case.stages.sweeps[0]
    out = run_sweep(p, spec, client=client, runner=_fail_one)
    assert out.computed == N_TASKS - 1 and len(out.failures) == 1
    failure = out.failures[0]
    assert "Hs 2 m, Tp 8 s" in failure.task.describe() and "seed 2" in failure.task.describe()
    assert "ValueError: a task that cannot be computed" in failure.error
    state = next(r for r in out.sea_states if (r.hs, r.tp) == (2.0, 8.0))
    assert not state.complete and not state.passed and state.seeds == (1, 3)
    with h5py.File(p.path, "r") as f:
        assert f["sweeps/ops"].attrs["n_done"] == N_TASKS - 1
        assert not f["sweeps/ops"].attrs["complete"]
    assert "incomplete" in out.csv_path.read_text()
    again = run_sweep(p, spec, workers=0)
    assert (again.computed, again.reused, again.failures) == (1, N_TASKS - 1, ())


def test_variants_build_their_own_model(prepared, tmp_path) -> None:
    p = _pipeline(prepared, tmp_path)
    spec = p.case.stages.sweeps[0]
    import dataclasses

    both = dataclasses.replace(spec, variants=("base", "stiff"), seeds=(1,))
    out = run_sweep(p, both, workers=0)
    rows = {(r.variant, r.hs, r.tp): r for r in out.sea_states}
    base_only = run_sweep(_pipeline(prepared, tmp_path, "b"), dataclasses.replace(spec, seeds=(1,)),
                          workers=0)
    for r in base_only.sea_states:
        np.testing.assert_array_equal(r.maxima, rows[("base", r.hs, r.tp)].maxima)
    # the variant's own connectors (ten times the mooring's sway stiffness) in its model, and
    # other numbers
    names = list(out.output_names)
    sway = names.index("barge1.sway")
    k_base = variant_model(p, both, "base").system.connectors.stiffness[sway, sway]
    k_stiff = variant_model(p, both, "stiff").system.connectors.stiffness[sway, sway]
    assert k_stiff == pytest.approx(10 * k_base, rel=1e-12)
    stiff, base = rows[("stiff", 2.0, 10.0)], rows[("base", 2.0, 10.0)]
    assert abs(stiff.maxima[0, sway] / base.maxima[0, sway] - 1) > 0.01


# -- statistics ----------------------------------------------------------------------------------
def test_gumbel_fit_recovers_a_known_gumbel() -> None:
    """4000 samples of Gumbel(mu = 3, beta = 0.5): the MLE's standard errors are
    1.05 beta / sqrt(n) for mu and 0.78 beta / sqrt(n) for beta (Fisher information); within
    4 of them, and equal to scipy's independent MLE to 1e-6."""
    mu, beta, n = 3.0, 0.5, 4000
    x = scipy.stats.gumbel_r.rvs(loc=mu, scale=beta, size=n, random_state=np.random.default_rng(7))
    fit = gumbel_fit(x)
    assert abs(fit.location - mu) < 4 * 1.05 * beta / np.sqrt(n)
    assert abs(fit.scale - beta) < 4 * 0.78 * beta / np.sqrt(n)
    loc, scale = scipy.stats.gumbel_r.fit(x)
    assert fit.location == pytest.approx(loc, rel=1e-6) and fit.scale == pytest.approx(scale, rel=1e-6)
    assert fit.mean == pytest.approx(x.mean(), rel=0.01)
    # shifted and scaled samples give the shifted and scaled law
    other = gumbel_fit(10.0 + 4.0 * x)
    assert other.location == pytest.approx(10.0 + 4.0 * fit.location, rel=1e-9)
    assert other.scale == pytest.approx(4.0 * fit.scale, rel=1e-9)
    with pytest.raises(ValueError, match=">= 3"):
        gumbel_fit([1.0, 2.0])


def test_impact_statistics_take_the_engagements_overlapping_the_window() -> None:
    from simcat.timedomain.events import ImpactRecords

    # element 0: engaged at the start (NaN) to 3 s, then 12-12.5 s; element 1: 8-10.5 s
    rec = ImpactRecords.of_rows(("a", "b", "c"), [(0, np.nan, 5e5, 1e5, 3.0, np.nan),
                                                  (1, 8.0, 2e5, 1e4, 2.5, 0.2),
                                                  (0, 12.0, 3e5, 2e4, 0.5, 0.3)])
    impacts, contact, peak = impact_statistics(rec, 10.0, 20.0)
    np.testing.assert_array_equal(impacts, [1, 1, 0])
    np.testing.assert_allclose(contact, [0.5, 0.5, 0.0])
    np.testing.assert_allclose(peak, [3e5, 2e5, 0.0])
    impacts, contact, peak = impact_statistics(rec, 1.0, 20.0)
    np.testing.assert_array_equal(impacts, [2, 1, 0])
    np.testing.assert_allclose(contact, [2.5, 2.5, 0.0])
    np.testing.assert_allclose(peak, [5e5, 2e5, 0.0])


def test_contact_statistics_count_impacts_and_time() -> None:
    dt = 0.5
    force = np.zeros((20, 2))
    force[0:3, 0] = 1.0        # acting from the first sample: one impact, 1.5 s
    force[10:12, 0] = 2.0      # a second impact, 1.0 s
    force[5, 1] = 3.0          # one sample
    impacts, contact = contact_statistics(force, dt)
    np.testing.assert_array_equal(impacts, [2, 1])
    np.testing.assert_allclose(contact, [2.5, 0.5])


def test_operability_table_and_cli(prepared, tmp_path, capsys) -> None:
    case, stored = prepared
    out = tmp_path / "cli"
    out.mkdir()
    shutil.copy(stored, out / "results.h5")
    assert main(["--quiet", "sweep", str(case.path), "--out", str(out), "--workers", "0"]) == 0
    text = capsys.readouterr().out
    assert "sweep ops: 12 tasks computed, 0 reused, 0 failed" in text
    rows = list(csv.DictReader(io.StringIO((out / "sweep_ops.csv").read_text())))
    assert len(rows) == 4
    limits = {"barge1.roll": (4.0, "deg"), "barge1.heave": (1.0, "m"), "mooring1.a.fy": (2.0e5, "N")}
    with h5py.File(out / "results.h5", "r") as f:
        g = f["sweeps/ops"]
        names = [s.decode() for s in g["output_names"][()]]
        ext = g["sea_states/extreme"][()]
        util = g["sea_states/utilisation"][()]
        maxima = g["sea_states/maxima"][()]
    for i, row in enumerate(rows):
        u = {}
        for k, (limit, unit) in limits.items():
            value = ext[i, names.index(k)]
            value = np.rad2deg(value) if unit == "deg" else value
            assert float(row[f"{k} [{unit}]"]) == pytest.approx(value, rel=1e-5)
            u[k] = value / limit
        governing = max(u, key=u.get)
        assert row["governing"] == governing and util[i] == pytest.approx(u[governing], rel=1e-12)
        assert row["result"] == ("pass" if u[governing] <= 1 else "fail")
        # the Gumbel mode of 3 seeds lies within their range
        assert np.all(ext[i] >= maxima[i].min(axis=0) - 1e-12 * maxima[i].max(axis=0))
        assert np.all(ext[i] <= maxima[i].max(axis=0) * (1 + 1e-12))
    assert {r["result"] for r in rows} == {"pass", "fail"}   # the limits cut through the grid
    assert (out / "figures" / "sweep_ops_operability.png").stat().st_size > 10_000
    assert main(["--quiet", "sweep", str(case.path), "--out", str(out), "--only", "nope"]) == 1


def test_contacts_in_a_sweep_count_impacts_and_time_in_contact(prepared, tmp_path) -> None:
    """A fender between barge1 and the earth (general path): the task's impacts, time in
    contact and peak force are those of the same run made by CoupledSystem.simulate, from its
    impact records (the engagements after the ramp, their peaks located between samples)."""
    import tomllib

    case, _ = prepared
    raw = tomllib.loads(case.path.read_text())
    raw["simulations"][0]["integrator"] = "general"
    raw["nonlinear_forces"] = [{"name": "fender", "type": "contact", "body": "barge1",
                                "point": [0.0, -20.5, 0.0], "body_b": "earth",
                                "point_b": [0.0, -20.2, 0.0], "normal": [0.0, 1.0, 0.0],
                                "stiffness": 1.0e6, "damping": 1.0e5}]
    raw["sweeps"][0].update(hs=[2.0], tp=[10.0], seeds=[1])
    raw["sweeps"][0]["limits"]["fender.force"] = 1.0e5
    with_fender = case_from_dict(raw, path=case.path)   # the same BEM, connectors and fit
    p = _pipeline((with_fender, prepared[1]), tmp_path)
    spec = with_fender.stages.sweeps[0]
    out = run_sweep(p, spec, workers=0)
    names = list(out.output_names)
    assert names[-1] == "fender.force"
    tasks = _tasks(p.path)
    sim = spec.simulation
    t = np.arange(0.0, sim.duration + sim.dt / 2, sim.dt)
    model = variant_model(p, spec, "base")
    run = p.system().simulate(spec.sea(spec.tasks()[0]).components(duration=sim.duration, dt=sim.dt),
                              t, ramp_duration=sim.ramp, integrator="general",
                              nonlinear_force=model.elements)
    tail = t >= sim.ramp
    force = model.elements.element_force(run.response.motion[tail], run.response.velocity[tail])
    sampled, sampled_contact = contact_statistics(force, sim.dt)
    impacts, contact, peak = impact_statistics(run.impacts, sim.ramp, t[-1])
    assert impacts[0] >= 1 and 0 < contact[0] < sim.duration - sim.ramp   # the fender works
    np.testing.assert_array_equal(tasks["impacts"][0], impacts)
    np.testing.assert_allclose(tasks["time_in_contact"][0], contact, rtol=1e-12)
    np.testing.assert_allclose(tasks["maximum"][0, -1], max(peak[0], force.max()), rtol=1e-9)
    assert tasks["minimum"][0, -1] == 0.0   # a contact never pulls
    # the samples see the same contacts: counts equal, time within a step per impact, the
    # located peak at or above the sampled one
    np.testing.assert_array_equal(sampled, impacts)
    assert abs(sampled_contact[0] - contact[0]) <= impacts[0] * sim.dt
    assert peak[0] >= force.max() * (1 - 1e-9)


def test_spreading_keeps_the_offsets_of_the_base_sea() -> None:
    import tomllib
    from pathlib import Path

    raw = tomllib.loads(CASE)
    raw["simulations"][0].update(heading=135.0, spreading=4.0,
                                 spreading_headings=[90.0, 112.5, 135.0, 157.5, 180.0])
    raw["hydrodynamics"]["headings"] = [90.0, 135.0, 180.0, 225.0]
    raw["sweeps"][0].update(heading=[135.0, 180.0], spreading=[2.0, 8.0], seeds=1)
    spec = case_from_dict(raw, path=Path("s.toml")).stages.sweeps[0]
    task = next(t for t in spec.tasks() if t.heading == 180.0 and t.spreading == 8.0)
    sea = spec.sea(task)
    np.testing.assert_allclose(np.rad2deg(sea.spreading_headings), [135.0, 157.5, 180.0, 202.5, 225.0])
    assert sea.spreading == 8.0 and np.rad2deg(sea.heading) == pytest.approx(180.0)
    # without 225 deg in the database the 180-deg spread sea cannot run: named at load
    raw["hydrodynamics"]["headings"] = [90.0, 135.0, 180.0]
    with pytest.raises(CaseError, match="heading 180 deg.*202.5 deg is outside") as info:
        case_from_dict(raw, path=Path("s.toml"))
    assert info.value.key == "sweeps[0].spreading_headings"


def test_shipped_mating_sweep_parses_and_limits_its_elements() -> None:
    from conftest import shipped_case

    case = shipped_case("float_over_mating_sweep")
    spec = case.stages.sweeps[0]
    assert spec.simulation.integrator == "general" and len(spec.tasks()) == 2 * 2 * 2 * 3
    elements = {f"{e.name}.force" for e in case.stages.nonlinear_forces}
    assert {k for k in spec.limits if k.endswith(".force")} == elements
    assert spec.limits["barge1.roll"] == pytest.approx(np.deg2rad(2.0))


def test_scheduler_address_runs_on_an_existing_cluster(prepared, tmp_path, client) -> None:
    import dataclasses

    p = _pipeline(prepared, tmp_path, "remote")
    spec = dataclasses.replace(p.case.stages.sweeps[0], seeds=(2,))
    out = run_sweep(p, spec, scheduler=client.scheduler.address)
    assert out.computed == 4 and not out.failures
    here = _pipeline(prepared, tmp_path, "here")
    run_sweep(here, spec, workers=0)
    np.testing.assert_array_equal(_tasks(p.path)["absolute_maximum"], _tasks(here.path)["absolute_maximum"])


def test_operability_table_has_each_elements_peak_extreme_and_impacts() -> None:
    """Per element: the largest per-seed peak, the extreme (the Gumbel mode with 3 seeds, the
    same as for any output) and the mean impacts per seed."""
    from simcat.post.operability import operability_csv, sea_state_extremes
    from simcat.post.sweeps import SweepTask

    names = ("a.heave", "lmu.force")
    tasks = [SweepTask(variant="base", heading=90.0, hs=2.0, tp=8.0, gamma=3.3, spreading=None,
                       seed=s) for s in (1, 2, 3)]
    peaks = [1.0e6, 1.4e6, 1.2e6]
    results = [(t, np.array([0.5 + 0.1 * i, p])) for i, (t, p) in enumerate(zip(tasks, peaks, strict=True))]
    counts = {t.label: np.array([c]) for t, c in zip(tasks, (4, 7, 7), strict=True)}
    rows = sea_state_extremes(results, names, {"lmu.force": 2.0e6}, [1, 2, 3], impacts=counts)
    assert len(rows) == 1
    np.testing.assert_allclose(rows[0].impacts, [6.0])
    mode = gumbel_fit(np.array(peaks)).location
    text = operability_csv(rows, names, {"lmu.force": 2.0e6}, ("lmu",))
    header, line = text.strip().splitlines()
    cols = dict(zip(header.split(","), line.split(","), strict=True))
    assert float(cols["lmu.peak_force_max [N]"]) == pytest.approx(1.4e6)
    assert float(cols["lmu.peak_force_extreme [N]"]) == pytest.approx(mode, rel=1e-5)
    assert float(cols["lmu.impacts_per_seed"]) == 6.0
    assert float(cols["utilisation"]) == pytest.approx(mode / 2.0e6, rel=1e-3)


def test_local_cluster_unsets_the_trim_threshold_this_process_carries(monkeypatch) -> None:
    distributed = pytest.importorskip("distributed")
    # a nanny started in this process before (or the shell) leaves it in os.environ
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "65536")
    with local_cluster(1, silence_logs=40) as cluster, distributed.Client(cluster) as c:
        env = c.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_"))
    assert list(env.values()) == [None]
    assert os.environ["MALLOC_TRIM_THRESHOLD_"] == "65536"      # this process's, given back


def _busy(seconds: float) -> float:
    t0 = time.process_time()
    x = 0.0
    while time.process_time() - t0 < seconds:
        x += float(np.sum(np.ones(1000)))
    return x


def test_local_cluster_workers_do_not_profile(client) -> None:
    # Dask's statistical profiler samples a task's stack every 10 ms from a thread of its own
    # (13 % of a task's CPU time measured); simcat's local cluster starts its workers without
    # it, and with the loop's tick and system monitor woken less often
    from simcat.app.sweep_dask import WORKER_CONFIG

    seen = client.run(lambda: {k: __import__("dask").config.get(k) for k in WORKER_CONFIG})
    assert len(seen) == 2 and all(v == WORKER_CONFIG for v in seen.values())
    assert WORKER_CONFIG["distributed.worker.profile.enabled"] is False
    client.submit(_busy, 0.3, pure=False).result()
    # 0.3 s of work: ~30 samples with the profiler on, none with it off
    assert client.profile()["count"] == 0
