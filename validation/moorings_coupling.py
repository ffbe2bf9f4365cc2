"""MoorDyn coupled to the general path: the staggered scheme's step convergence and cost.

A 40 m x 20 m x 4 m barge on four chains (tests/test_moorings.py's case) released 3 m off its
equilibrium in surge: the surge period (mean of the up-crossing intervals, interpolated) and
the decay of the amplitude over two periods, for dt = 0.5, 0.25, 0.1 s, with the within-step
stiffness correction (F = F_k - K_lin (X - X_k), simcat's scheme) and without (F_k held over
the step); beside them the frequency domain's period of (M, C + K_lin) and the cost of one
MoorDyn Step and of a Serialize/Deserialize pair (what a predictor-corrector would add per
step). Run from the repository root: ``python validation/moorings_coupling.py``. The figures
also go to validation/out/moorings_coupling.json (validation/figures_out.py).

``--case`` (the speed target of the moored mating case): on cases/float_over_mating_moored.toml
(its BEM and fit from ``--results``, solved there if missing), the case's first simulation
(regular beam sea, dt = 0.025 s) shortened to ``--duration`` seconds, run three ways in the
same process, one after the other: the uncoupled general path (the LMUs and fenders alone, on
the events path the case would take without the moorings), the same on ETDRK4, and the coupled
run (the contacts and MoorDyn's 8 chains and 4 hawsers, staggered) on the events path (the
case's own) and on ETDRK4; each ``--repeats`` times in turn, the medians of the wall and CPU
times and their ratios printed, with MoorDyn's own share (its Step calls), and written to
validation/out/moorings_coupling.json under ``case`` (another ``--duration``: under
``case_<duration>s``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests"),
                str(Path(__file__).resolve().parent)]

from figures_out import write_figures  # noqa: E402
from test_moorings import RHO, G, _barge, _db  # noqa: E402

from simcat.timedomain.integrate import simulate_general  # noqa: E402
from simcat.timedomain.model import CumminsModel  # noqa: E402
from simcat.timedomain.mooring_system import (  # noqa: E402
    MooringElement,
    build_systems,
    static_equilibrium,
)


def case_benchmark(case_path: str, results: str, duration: float, repeats: int = 3) -> None:
    """The coupled run's cost beside the uncoupled general path on the moored mating case:
    four runs, each ``repeats`` times in turn (medians of the wall and CPU times)."""
    import dataclasses
    import tomllib

    from simcat.app.loader import case_from_dict
    from simcat.app.moorings import mooring_statics
    from simcat.app.pipeline import Pipeline
    from simcat.timedomain import mooring_system
    from simcat.timedomain.mooring_system import CombinedForce, moored_elements
    from simcat.timedomain.nonlinear import build_elements
    from simcat.timedomain.recipe import RunSpec, simulate

    raw = tomllib.loads(Path(case_path).read_text())
    case = case_from_dict(raw, path=Path(case_path))
    p = Pipeline(case, results)
    system = p.system()
    statics = mooring_statics(p)
    sim = dataclasses.replace(case.stages.simulations[0], duration=float(duration))
    print(f"{case.name}: {sim.name} for {duration:g} s at dt = {sim.dt} s "
          f"({int(round(duration / sim.dt))} steps), {system.radiation.A.shape[0]} radiation states")
    advance = mooring_system.MooringElement._advance
    timing = {"step": 0.0}

    def timed(self, t, motion, dt):
        t0 = time.process_time()           # CPU: the machine is shared
        advance(self, t, motion, dt)
        timing["step"] += time.process_time() - t0

    def elements_of(label):
        contacts = build_elements(case.stages.nonlinear_forces, system.db)
        if label == "uncoupled_events":
            return contacts
        if label == "uncoupled_etdrk4":
            return CombinedForce([contacts])                   # not the events path
        moored = moored_elements(case, system, case.stages.moorings, contacts, statics=statics)
        if label == "coupled_etdrk4":                         # the contacts hidden: ETDRK4
            return CombinedForce([CombinedForce([contacts]), moored.parts[1]])
        return moored

    labels = {"uncoupled_events": "uncoupled, events path", "uncoupled_etdrk4": "uncoupled, ETDRK4",
              "coupled_events": "coupled (MoorDyn), events path",
              "coupled_etdrk4": "coupled (MoorDyn), ETDRK4"}
    walls: dict = {k: [] for k in labels}
    cpus: dict = {k: [] for k in labels}
    md_share: dict = {k: [] for k in labels}
    impacts: dict = {}
    for _ in range(repeats):
        for label in labels:
            elements = elements_of(label)
            run = RunSpec.of_simulation(sim, elements=elements, outputs=())
            mooring_system.MooringElement._advance = timed
            timing["step"] = 0.0
            t0, c0 = time.perf_counter(), time.process_time()
            try:
                r = simulate(system, run)
            finally:
                close = getattr(elements, "close", None)
                if close is not None:
                    close()
                mooring_system.MooringElement._advance = advance
            walls[label].append(time.perf_counter() - t0)
            cpus[label].append(time.process_time() - c0)
            md_share[label].append(timing["step"])
            impacts[label] = None if r.impacts is None else len(r.impacts)
            print(f"  {labels[label]:32s} wall {walls[label][-1]:7.2f} s  CPU {cpus[label][-1]:7.2f} s  "
                  f"MoorDyn CPU {timing['step']:6.2f} s  impacts {impacts[label]}  peak |surge| barge1 "
                  f"{np.abs(r.response.motion[:, 0]).max():.4f} m", flush=True)
    med = {k: {"wall_s": float(np.median(walls[k])), "cpu_s": float(np.median(cpus[k])),
               "moordyn_cpu_s": float(np.median(md_share[k]))} for k in labels}
    base = med["uncoupled_events"]
    figures: dict = {"duration_s": float(duration), "repeats": repeats, "runs": med}
    for k in ("coupled_events", "coupled_etdrk4", "uncoupled_etdrk4"):
        figures[f"{k}_over_uncoupled"] = {"wall": med[k]["wall_s"] / base["wall_s"],
                                          "cpu": med[k]["cpu_s"] / base["cpu_s"]}
    print(f"medians of {repeats}: " + "; ".join(f"{labels[k]} CPU {med[k]['cpu_s']:.2f} s" for k in labels))
    print("coupled (events) / uncoupled (events): CPU "
          f"{figures['coupled_events_over_uncoupled']['cpu']:.2f}, wall "
          f"{figures['coupled_events_over_uncoupled']['wall']:.2f}; coupled (ETDRK4) / uncoupled "
          f"(events): CPU {figures['coupled_etdrk4_over_uncoupled']['cpu']:.2f}; MoorDyn's advance "
          f"{med['coupled_events']['moordyn_cpu_s']:.2f} s CPU of the coupled events run")
    name = "case" if duration == 60.0 else f"case_{duration:g}s"
    print(f"wrote {write_figures(__file__, {**_stored(), name: figures})}")


def _stored() -> dict:
    """The figures in validation/out/moorings_coupling.json so far (each mode keeps the
    other's)."""
    import json

    path = Path(__file__).resolve().parent / "out" / "moorings_coupling.json"
    return json.loads(path.read_text())["figures"] if path.is_file() else {}


def main() -> None:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", help="the moored case to time (e.g. cases/float_over_mating_moored.toml)")
    parser.add_argument("--results", default="results/float_over_mating_moored/results.h5")
    parser.add_argument("--duration", type=float, default=60.0, help="[s] of the case's first run")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each kind (medians)")
    args = parser.parse_args()
    if args.case:
        case_benchmark(args.case, args.results, args.duration, args.repeats)
        return
    m, c, lines, depth = _barge()
    db = _db()
    systems = build_systems(lines, db, water_depth=depth, rho=RHO, g=G)
    x_eq, k = static_equilibrium(systems, c)
    lam, vec = np.linalg.eig(np.linalg.solve(m, c + k))
    mode = int(np.argmax(np.abs(vec[0]) / np.linalg.norm(vec, axis=0)))
    period_fd = 2 * np.pi / np.sqrt(lam[mode].real)
    print(f"FD surge period (M, C + K_lin): {period_fd:.3f} s")
    figures: dict = {"period_fd": float(period_fd)}
    model = CumminsModel(dof_names=db.dof_names, mass=m, damping=np.zeros((6, 6)), stiffness=c,
                         radiation_a=np.zeros((0, 0)), radiation_b=np.zeros((0, 6)),
                         radiation_c=np.zeros((6, 0)))
    print("dt [s]  scheme       period [s]  TD/FD - 1   amplitude after 2 periods [m]  wall [s]")
    for dt in (0.5, 0.25, 0.1):
        for label, kk in (("corrected", k), ("held", None)):
            el = MooringElement(systems, kk)
            t = np.arange(0.0, 2.05 * period_fd, dt)
            t0 = time.perf_counter()
            r = simulate_general(model, t, nonlinear_force=el, motion0=x_eq + np.array([3.0, 0, 0, 0, 0, 0]))
            wall = time.perf_counter() - t0
            el.close()
            s = r.motion[:, 0] - x_eq[0]
            up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
            cross = t[up] - s[up] * dt / (s[up + 1] - s[up])
            period = float(np.mean(np.diff(cross)))
            tail = s[t > 1.5 * period_fd]
            print(f"{dt:5.2f}   {label:10s}  {period:9.3f}  {period / period_fd - 1:+9.4f}   "
                  f"{np.max(np.abs(tail)):8.4f}                       {wall:6.2f}")
            figures.setdefault(f"dt{dt:g}".replace(".", "_"), {})[label] = {
                "period_error": period / period_fd - 1, "amplitude": float(np.max(np.abs(tail))), "wall_s": wall}
    held, corrected, fine = (figures["dt0_5"]["held"]["amplitude"], figures["dt0_5"]["corrected"]["amplitude"],
                             figures["dt0_1"]["corrected"]["amplitude"])
    figures["held_over_corrected_dt0_5"] = held / corrected - 1
    figures["corrected_dt0_5_over_dt0_1_error"] = corrected / fine - 1
    import moordyn
    el = MooringElement(systems, k)
    el(0.0, x_eq, np.zeros(6))
    md = el._md[0]
    n = 200
    t0 = time.perf_counter()
    for i in range(n):
        el.accept(0.5 * (i + 1), x_eq, np.zeros(6))
    step = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for _ in range(n):
        moordyn.Deserialize(md, moordyn.Serialize(md))
    ser = (time.perf_counter() - t0) / n
    el.close()
    print(f"one MoorDyn Step of 0.5 s (4 lines, 30 segments): {step * 1e3:.2f} ms; "
          f"Serialize + Deserialize: {ser * 1e3:.3f} ms")
    figures["step_ms"], figures["serialize_ms"] = step * 1e3, ser * 1e3
    kept = {k: v for k, v in _stored().items() if k.startswith("case")}
    print(f"wrote {write_figures(__file__, {**kept, **figures})}")


if __name__ == "__main__":
    main()
