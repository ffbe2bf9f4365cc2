"""Sweep throughput: tasks per second in-process, on 1 and on 2 Dask workers, in one run.

The twin barges and beams of ``cases/twin_barges_beams_timedomain.toml`` (moored, hinged
beams, 12 DOFs) on a coarse grid (6 m panels, 27 frequencies 0.2-1.5 rad/s, no refinement;
the radiation fit at the case's accuracy settings), 3-hour JONSWAP seeds at dt = 0.1 s on the
fast path (108,001 steps a task). The same tasks are run

- directly: :func:`simcat.app.sweep.run_task` called in a loop (the simulation alone: the
  sea's excitation, the integration, the statistics; no Dask, no storage);
- in-process: ``run_sweep(workers=0)`` (the same plus the side files and the merge);
- on a local Dask cluster of 1 and of 2 single-threaded worker processes, started as
  ``simcat sweep`` starts them (:func:`simcat.app.sweep_dask.local_cluster`; ``run_sweep``
  with the cluster's client; the cluster's start is timed apart and not counted).

Each run starts from the same results file without the sweep, so every task is computed.
Printed: wall time, tasks per second, the time per task, the overhead per task beside the
direct calls, the speed-up of 2 workers over in-process and over 1, the time of one task on a
worker over its time in-process, the cluster's start, and whether the
numbers of every run equal the direct ones bit for bit. The machine is shared: the numbers
are medians of ``--repeats`` runs.

Then the figures that decide whether 2 workers reach 1.8x on 2 idle cores (``--scaling``,
default on; the lead's run on an idle machine is the one that counts):

- the load average before and after each run (another job on the cores caps the speed-up);
- the CPU time of one task (``time.process_time`` around :func:`~simcat.app.sweep.run_task`,
  the process's: a worker's own threads count) in this process and on a worker of the
  2-worker cluster, and that of the task's thread alone (``time.thread_time``): equal when a
  worker has no cost of its own (allocator, profiler, threads), whatever the load;
- the BLAS threads of each worker (``threadpoolctl``), and inside a task (``run_task`` limits
  them to 1): above 1 outside a task is harmless, inside one it would oversubscribe;
- 2 workers with tasks batched ``--batch`` seeds a submit against one a submit: the same
  rate means the tasks are not too small for Dask (its overhead per task is also printed);
- the ceiling without Dask: the same tasks on a pool of 2 plain processes against a loop in
  one, wall-clock ratio and CPU per task (memory bandwidth and the cores' shared caches:
  what no scheduler can beat).

Usage::

    python validation/sweep_benchmark.py [--seeds 4] [--repeats 3] [--batch 4]
                                         [--no-scaling | --scaling-only] [--out DIR]

The printed figures also go to validation/out/sweep_benchmark.json (validation/figures_out.py):
``scaling.<run>.{wall, speedup, cpu_task, cpu_ratio, task_thread}`` (run ``loop``,
``workers_1``, ``workers_4`` (tasks a submit), ``processes``; s and ratios to the loop),
``scaling.dask_cost_ms``, ``model.{states, build}``. ``--from-text [FILE]`` writes it from a
stored output (default validation/out/sweep_benchmark_scaling.txt) without running anything.
"""

from __future__ import annotations

import argparse
import logging
import os
import re
import shutil
import statistics
import sys
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import captured, from_text, write_figures  # noqa: E402

from simcat.app.pipeline import Pipeline  # noqa: E402
from simcat.app.sweep import run_sweep, run_task, variant_model  # noqa: E402
from simcat.app.sweep_dask import local_cluster  # noqa: E402
from simcat.post.sweeps import SeaState, SweepSpec  # noqa: E402

COARSE = {"mesh": {"panel_size": 6.0, "symmetry": True},
          "hydrodynamics": {"omega": {"start": 0.2, "stop": 1.5, "num": 27},
                            "headings": [90.0, 135.0, 180.0], "infinite_frequency": True}}


_RUNS = {"in-process loop": "loop", "2 workers, 1 task a submit": "workers_1",
         "2 workers, 4 tasks a submit": "workers_4", "2 plain processes (no Dask)": "processes"}


def figures_from_text(text: str) -> dict:
    """The figures of a printed output of this benchmark (module docstring)."""
    scaling: dict = {}
    figures: dict = {"scaling": scaling, "model": {}}
    for line in text.splitlines():
        label = next((k for k in _RUNS if line.startswith(k + " ")), None)
        if label is not None:
            wall, speedup, cpu, cpu_ratio, thread = (float(v) for v in line[len(label):].split()[:5])
            scaling[_RUNS[label]] = {"wall": wall, "speedup": speedup, "cpu_task": cpu, "cpu_ratio": cpu_ratio,
                                     "task_thread": thread}
        elif m := re.match(r"Dask's cost per task .*: ([0-9.]+) ms", line):
            scaling["dask_cost_ms"] = float(m.group(1))
        elif m := re.match(r"model: .*; (\d+) states in all", line):
            figures["model"]["states"] = int(m.group(1))
        elif m := re.match(r"model build .*: ([0-9.]+) s", line):
            figures["model"]["build"] = float(m.group(1))
    return figures


def main() -> None:
    """Run and print (module docstring); write the JSON of what was printed."""
    if sys.argv[1:2] == ["--from-text"]:
        stored = (sys.argv[2:] or [str(Path(__file__).resolve().parent / "out" / "sweep_benchmark_scaling.txt")])[0]
        print(f"wrote {from_text(__file__, figures_from_text, stored)}")
        return
    with captured() as text:
        _benchmark()
    print(f"wrote {write_figures(__file__, figures_from_text(text.getvalue()))}")


def _benchmark() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=4, help="seeds per sea state (4 sea states)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--batch", type=int, default=4, help="seeds a submit in the batched run")
    ap.add_argument("--no-scaling", action="store_true", help="skip the scaling figures")
    ap.add_argument("--scaling-only", action="store_true", help="the scaling figures alone")
    ap.add_argument("--out", default=str(ROOT / "results" / "sweep_benchmark"))
    args = ap.parse_args()
    logging.basicConfig(level=logging.WARNING)
    from conftest import shipped_case

    case = shipped_case("twin_barges_beams_timedomain", **COARSE)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stored = out / "prepared" / "results.h5"
    p = Pipeline(case, stored)
    t0 = time.perf_counter()
    p.system()
    print(f"model: {case.name} on 6 m panels, 27 frequencies; {p.system().model.n_states} "
          f"states in all ({time.perf_counter() - t0:.1f} s to build or read)")
    base = next(s for s in case.stages.simulations if s.name == "jonswap_beam_3h")
    seas = tuple(SeaState(hs=hs, tp=tp, gamma=3.3) for hs in (1.0, 2.0) for tp in (8.0, 10.0))
    spec = SweepSpec(name="bench", simulation=base, sea_states=seas, headings=(90.0,),
                     spreading=(None,), seeds=tuple(range(1, args.seeds + 1)),
                     allow_outside_band=True)
    tasks = spec.tasks()
    n = len(tasks)
    print(f"tasks: {n} (4 sea states x {args.seeds} seeds), 3-h records at dt = "
          f"{base.dt} s, {base.integrator} path")
    t0 = time.perf_counter()
    model = variant_model(p, spec, "base")
    build = time.perf_counter() - t0
    print(f"model build (discretisation of {model.system.model.n_states} states, once a run): "
          f"{build:.2f} s")

    if args.scaling_only:
        scaling(model, spec, tasks, args.batch, args.repeats)
        return

    def direct() -> tuple[float, np.ndarray]:
        t = time.perf_counter()
        res = [run_task(model, task, spec.sea(task)).absolute_maximum for task in tasks]
        return time.perf_counter() - t, np.array(res)

    def swept(client=None, workers: int = 0) -> tuple[float, np.ndarray, float]:
        path = out / "run" / "results.h5"
        shutil.rmtree(path.parent, ignore_errors=True)
        path.parent.mkdir(parents=True)
        shutil.copy(stored, path)
        q = Pipeline(case, path)
        q.system()
        t = time.perf_counter()
        outcome = run_sweep(q, spec, workers=workers, client=client)
        wall = time.perf_counter() - t
        assert outcome.computed == n and not outcome.failures
        with h5py.File(path, "r") as f:
            g = f["sweeps/bench/tasks"]
            labels = [s.decode() for s in g["label"][()]]
            values = g["absolute_maximum"][()]
            busy = float(g["wall_time"][()].sum())
        order = [labels.index(task.label) for task in tasks]
        return wall, values[order], busy

    from distributed import Client

    rows: dict[str, list[float]] = {"direct": [], "in-process": [], "1 worker": [], "2 workers": []}
    busy: dict[str, list[float]] = {k: [] for k in rows}
    starts: list[float] = []
    reference = None
    same = {k: True for k in rows}
    load = os.getloadavg()
    for _ in range(args.repeats):
        wall, values = direct()
        rows["direct"].append(wall)
        busy["direct"].append(wall)
        reference = values if reference is None else reference
        same["direct"] &= np.array_equal(values, reference)
        wall, values, b = swept()
        rows["in-process"].append(wall)
        busy["in-process"].append(b)
        same["in-process"] &= np.array_equal(values, reference)
        for workers in (1, 2):
            t = time.perf_counter()
            cluster = local_cluster(workers, silence_logs=logging.ERROR)   # simcat sweep's
            client = Client(cluster)
            starts.append(time.perf_counter() - t)
            try:
                wall, values, b = swept(client=client)
            finally:
                client.close()
                cluster.close()
            key = f"{workers} worker" + ("s" if workers > 1 else "")
            rows[key].append(wall)
            busy[key].append(b)
            same[key] &= np.array_equal(values, reference)
    med = {k: statistics.median(v) for k, v in rows.items()}
    med_busy = {k: statistics.median(v) for k, v in busy.items()}
    per_direct = med["direct"] / n
    print(f"\nmedians of {args.repeats} runs, {n} tasks each (load average at the start "
          f"{load[0]:.1f} on {os.cpu_count()} cores: the machine is shared):")
    print(f"{'run':<12} {'wall [s]':>9} {'tasks/s':>8} {'task [s]':>9} {'overhead/task':>14} "
          f"{'= direct bit for bit':>21}")
    for k, wall in med.items():
        # the run's wall time less the one-off model build (not for the direct loop, which
        # uses the model built above), less the direct loop's, per task
        over = "" if k == "direct" else f"{1e3 * ((wall - build) / n - per_direct):+.0f} ms"
        print(f"{k:<12} {wall:>9.2f} {n / wall:>8.2f} {med_busy[k] / n:>9.3f} {over:>14} "
              f"{str(same[k]):>21}")
    print(f"speed-up of 2 workers over in-process: {med['in-process'] / med['2 workers']:.2f}; "
          f"over 1 worker: {med['1 worker'] / med['2 workers']:.2f}; "
          f"over the direct loop: {med['direct'] / med['2 workers']:.2f}")
    print(f"one task on a worker / in-process: 1 worker "
          f"{med_busy['1 worker'] / med_busy['in-process']:.2f}, 2 workers "
          f"{med_busy['2 workers'] / med_busy['in-process']:.2f}")
    print(f"cluster start (not counted above): median {statistics.median(starts):.1f} s")
    print("task [s]: the mean time of one task where it ran (its worker's clock); overhead/task: "
          "(the run's wall time - the model build) / tasks - the direct call's time per task: "
          "scattering the model, scheduling, side files and the merge into the results file")
    if not args.no_scaling:
        scaling(model, spec, tasks, args.batch, args.repeats)


def timed_task(model, task, sea) -> tuple[float, float, np.ndarray, float]:
    """(CPU of the process [s], wall [s], absolute maxima, CPU of the task's thread [s]) of
    one :func:`run_task` where it runs (the process's CPU counts a worker's own threads)."""
    c, w, th = time.process_time(), time.perf_counter(), time.thread_time()
    res = run_task(model, task, sea).absolute_maximum
    return time.process_time() - c, time.perf_counter() - w, res, time.thread_time() - th


def timed_batch(model, batch, seas) -> list[tuple[float, float, np.ndarray]]:
    """:func:`timed_task` on several tasks in one call (one submit)."""
    return [timed_task(model, task, sea) for task, sea in zip(batch, seas, strict=True)]


def blas_threads() -> dict[str, int]:
    """The BLAS libraries' thread counts here, and inside a task's limit (as run_task sets)."""
    from threadpoolctl import threadpool_info, threadpool_limits

    out = {f"{i['internal_api']}": int(i["num_threads"]) for i in threadpool_info()}
    with threadpool_limits(limits=1):
        out.update({f"{i['internal_api']} in a task": int(i["num_threads"])
                    for i in threadpool_info()})
    return out


_POOL_MODEL = None
"""The model in a plain pool process (set by its initializer)."""


def _pool_init(model) -> None:
    global _POOL_MODEL
    _POOL_MODEL = model


def _pool_task(item):
    task, sea = item
    return timed_task(_POOL_MODEL, task, sea)


def scaling(model, spec, tasks, batch: int, repeats: int) -> None:
    """The figures that decide the 2-worker speed-up (see the module's docstring)."""
    import concurrent.futures
    import multiprocessing

    from distributed import Client

    seas = [spec.sea(task) for task in tasks]
    n = len(tasks)
    lines: dict[str, list[tuple[float, float, float, tuple]]] = {}

    def record(name, wall, got, load0):
        lines.setdefault(name, []).append((wall, statistics.median(g[0] for g in got), load0[0],
                                           os.getloadavg(), statistics.median(g[3] for g in got)))

    print(f"\nscaling: {n} tasks a run, medians of {repeats} runs")
    timed_task(model, tasks[0], seas[0])                 # warm, as the workers are below
    for _ in range(repeats):
        load0 = os.getloadavg()
        t = time.perf_counter()
        got = [timed_task(model, task, sea) for task, sea in zip(tasks, seas, strict=True)]
        record("in-process loop", time.perf_counter() - t, got, load0)
        cluster = local_cluster(2, silence_logs=logging.ERROR)
        client = Client(cluster)
        try:
            threads = client.run(blas_threads)
            shipped = client.scatter(model, broadcast=True, hash=False)
            # one task on each worker first: its imports and first allocations, not timed
            # (the loop above and the plain pool below are warm too)
            for address in threads:
                client.submit(timed_task, shipped, tasks[0], seas[0], workers=[address],
                              pure=False).result()
            for size in (1, batch):
                load0 = os.getloadavg()
                t = time.perf_counter()
                futs = [client.submit(timed_batch, shipped, tasks[i:i + size], seas[i:i + size],
                                      pure=False) for i in range(0, n, size)]
                got = [r for f in futs for r in f.result()]
                name = f"2 workers, {size} task{'s' if size > 1 else ''} a submit"
                record(name, time.perf_counter() - t, got, load0)
                lines.setdefault(name + " (worker wall)", []).append(
                    (sum(g[1] for g in got), 0.0, 0.0, (), 0.0))
        finally:
            client.close()
            cluster.close()
        ctx = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(2, mp_context=ctx, initializer=_pool_init,
                                                    initargs=(model,)) as pool:
            list(pool.map(_pool_task, [(tasks[0], seas[0])] * 2))      # started and warm
            load0 = os.getloadavg()
            t = time.perf_counter()
            got = list(pool.map(_pool_task, zip(tasks, seas, strict=True)))
            record("2 plain processes (no Dask)", time.perf_counter() - t, got, load0)
    base = statistics.median(w for w, *_ in lines["in-process loop"])
    base_cpu = statistics.median(c for _, c, *_ in lines["in-process loop"])
    print(f"{'run':<34} {'wall [s]':>9} {'vs loop':>8} {'CPU/task [s]':>13} {'vs loop':>8} "
          f"{'task thread':>12} {'load before -> after (1 min)':>29}")
    for name, rows in lines.items():
        if name.endswith("(worker wall)"):
            continue
        wall = statistics.median(r[0] for r in rows)
        cpu = statistics.median(r[1] for r in rows)
        thread = statistics.median(r[4] for r in rows)
        loads = ", ".join(f"{r[2]:.1f} -> {r[3][0]:.1f}" for r in rows)
        print(f"{name:<34} {wall:>9.2f} {base / wall:>8.2f} {cpu:>13.3f} {cpu / base_cpu:>8.2f} "
              f"{thread:>12.3f} {loads:>29}")
    one = lines["2 workers, 1 task a submit"]
    busy = statistics.median(r[0] for r in lines["2 workers, 1 task a submit (worker wall)"])
    print(f"Dask's cost per task (2 workers x the run's wall - the tasks' wall on the workers) / "
          f"tasks: {1e3 * (2 * statistics.median(r[0] for r in one) - busy) / n:.0f} ms "
          f"(a task takes {base / n:.2f} s in the loop)")
    print(f"BLAS threads per worker: {threads}")
    print("2 workers reach 1.8x only where '2 plain processes' does: its ratio is the machine's; "
          "CPU/task (the process's, a worker's own threads included) equal to the loop's means no "
          "cost of the worker's own; 'task thread' is the task's thread alone")

if __name__ == "__main__":
    main()
