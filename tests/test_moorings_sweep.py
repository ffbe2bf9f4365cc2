"""Sweeps with ``[[moorings]]``: each task runs MoorDyn's lines through the one recipe
(general path, from the moored equilibrium), afresh a task, on the small barge of
tests/test_sweeps.py; a linear-path base simulation is refused when the case is read."""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from test_sweeps import CASE, _pipeline, _tasks, prepared  # noqa: F401  (the module's BEM)

from simcat.app.loader import case_from_dict
from simcat.app.sweep import run_sweep, variant_model
from simcat.errors import CaseError
from simcat.post.extremes import record_statistics
from simcat.timedomain.recipe import RunSpec, simulate

pytest.importorskip("moordyn")


def _chain(name, x_anchor, x_fair, length):
    return {"name": name, "type": "line", "anchor": [x_anchor, -47.93, -347.8], "body": "barge1",
            "point": [x_fair, -47.93, -2.0], "length": length, "segments": 20,
            "line_type": {"diameter": 0.1, "mass_per_length": 150.0, "ea": 1.0e9}}


def _moored(case, integrator="general"):
    raw = tomllib.loads(case.path.read_text())
    raw["simulations"][0]["integrator"] = integrator
    # a bow and a stern chain on barge1, the stern one 10 m longer: a net pull forward
    raw["moorings"] = [_chain("bow", 645.72, 45.72, 750.0), _chain("stern", -645.72, -45.72, 760.0)]
    raw["sweeps"][0].update(hs=[2.0], tp=[10.0], seeds=2)
    return case_from_dict(raw, path=case.path)


def test_moored_sweep_tasks_are_the_runs_made_directly(prepared, tmp_path) -> None:  # noqa: F811
    """Two seeds: each task's statistics (motions, connector forces, the chains' tensions)
    equal those of the same run made directly through the recipe (to 1e-9: the second task
    starts MoorDyn afresh, not from the first task's lines), and the barge's mean surge after
    the ramp is the moored offset X0 (within 5 %: the chains' nonlinearity), not 0."""
    case = _moored(prepared[0])
    p = _pipeline((case, prepared[1]), tmp_path)
    spec = case.stages.sweeps[0]
    out = run_sweep(p, spec, workers=0)
    names = list(out.output_names)
    assert names[-2:] == ["bow.force", "stern.force"] and not out.failures
    tasks = _tasks(p.path)
    model = variant_model(p, spec, "base")
    x0 = model.elements.settle()
    assert x0[0] > 0.5
    sim = spec.simulation
    for i, task in enumerate(spec.tasks()):
        run = RunSpec.of_simulation(sim, sea=spec.sea(task), elements=model.elements,
                                    outputs=("connector_force",))
        try:
            r = simulate(p.system(), run, discretisation=model.discretisation)
        finally:
            model.elements.close()
        tail = r.after_ramp
        st = record_statistics(np.concatenate([r.response.motion[tail], r.connector_force[tail],
                                               r.element_force[tail]], axis=1))
        np.testing.assert_allclose(tasks["mean"][i], st.mean, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(tasks["maximum"][i], st.maximum, rtol=1e-9, atol=1e-9)
        assert tasks["mean"][i][0] == pytest.approx(x0[0], rel=0.05)
        assert np.all(tasks["minimum"][i][-2:] > 0)          # the chains never go slack here
    assert not np.allclose(tasks["std"][0], tasks["std"][1])     # two seas


def test_moored_sweep_on_the_linear_path_is_refused(prepared) -> None:  # noqa: F811
    with pytest.raises(CaseError) as err:
        _moored(prepared[0], integrator="linear")
    message = str(err.value)
    # the case has variants: their load (each variant's case checked whole) meets the base
    # simulation's path first, so the refusal comes wrapped in variants[0].set, naming the same key
    assert message.startswith(f"{prepared[0].path}: "), message
    assert "simulations[0].integrator: " in message and "[[moorings]]" in message, message
    assert message.endswith("(got 'linear')"), message


def test_moorings_element_ships_to_a_worker_without_its_files() -> None:
    """A sweep ships its model to the workers (pickled): the element arrives without MoorDyn
    instances and writes simcat's MoorDyn files again where they are missing (a worker on
    another machine) and runs: its statics as shipped, a pulling tension in every chain."""
    import pickle

    from test_moorings import RHO, G, _barge, _db

    from simcat.timedomain.mooring_system import MooringElement, build_systems, static_equilibrium

    _, c, lines, depth = _barge()
    systems = build_systems(lines, _db(), water_depth=depth, rho=RHO, g=G)
    x0, k = static_equilibrium(systems, c)
    element = MooringElement(systems, k, offset=x0, restoring=c)
    shipped = pickle.dumps(element)
    for s in systems:
        s.path.unlink()
    copy = pickle.loads(shipped)
    assert copy.settle() == pytest.approx(x0, abs=0)
    try:
        f = copy(0.0, x0, np.zeros(6))
        _, tension = copy.tension_record()
    finally:
        copy.close()
    assert all(s.path.is_file() for s in copy.systems)
    assert np.all(tension[0] > 0) and np.isfinite(f).all()


def test_moored_sweep_with_a_fender_counts_its_impacts_from_the_records(prepared, tmp_path) -> None:  # noqa: F811
    """The chains and a fender between barge1 and the earth (tests/test_sweeps.py's): the task
    runs on the events path with MoorDyn beside it; its fender columns are the impact records'
    (impacts, time in contact, the located peak), those of the chains' tensions their
    samples' as without contacts, each equal to the same run made directly."""
    from simcat.post.extremes import contact_statistics, impact_statistics

    raw = tomllib.loads(prepared[0].path.read_text())
    raw["simulations"][0]["integrator"] = "general"
    raw["moorings"] = [_chain("bow", 645.72, 45.72, 750.0), _chain("stern", -645.72, -45.72, 760.0)]
    raw["sweeps"][0].update(hs=[2.0], tp=[10.0], seeds=[1])
    raw["nonlinear_forces"] = [{"name": "fender", "type": "contact", "body": "barge1",
                                "point": [0.0, -20.5, 0.0], "body_b": "earth",
                                "point_b": [0.0, -20.2, 0.0], "normal": [0.0, 1.0, 0.0],
                                "stiffness": 1.0e6, "damping": 1.0e5}]
    both = case_from_dict(raw, path=prepared[0].path)
    p = _pipeline((both, prepared[1]), tmp_path)
    spec = both.stages.sweeps[0]
    out = run_sweep(p, spec, workers=0)
    assert list(out.output_names)[-3:] == ["fender.force", "bow.force", "stern.force"]
    assert not out.failures, out.failures
    tasks = _tasks(p.path)
    model = variant_model(p, spec, "base")
    sim = spec.simulation
    run = RunSpec.of_simulation(sim, sea=spec.sea(spec.tasks()[0]), elements=model.elements,
                                outputs=("connector_force",))
    try:
        r = simulate(p.system(), run, discretisation=model.discretisation)
    finally:
        model.elements.close()
    assert r.impacts is not None                       # the events path, with the chains
    t = r.timepts
    impacts, contact, peak = impact_statistics(r.impacts, sim.ramp, float(t[-1]), float(t[0]))
    lines, lines_contact = contact_statistics(r.element_force[r.after_ramp][:, 1:], sim.dt)
    assert impacts[0] >= 1
    np.testing.assert_array_equal(tasks["impacts"][0], np.concatenate((impacts, lines)))
    np.testing.assert_allclose(tasks["time_in_contact"][0], np.concatenate((contact, lines_contact)),
                               rtol=1e-9)
    fender = len(tasks["maximum"][0]) - 3
    sampled = r.element_force[r.after_ramp][:, 0].max()
    np.testing.assert_allclose(tasks["maximum"][0, fender], max(peak[0], sampled), rtol=1e-9)
    assert np.all(tasks["minimum"][0, -2:] > 0)        # the chains pull all the time
