"""The BEM estimate's memory and mean-drift parts (simcat.hydro.cost, simcat.hydro.calibration)
and the meter it is compared with at the end (simcat.app.guards.BEMMeter).

The models are checked where they are analytic (fabricated rates and timings, counted points);
the drift's field points against those the drift operator evaluates in a real (tiny) solve; the
meter against a known allocation made after an earlier, higher peak.
"""

from __future__ import annotations

import dataclasses
import gc
import weakref
from pathlib import Path

import numpy as np
import pytest

import simcat.hydro.calibration as calibration
from simcat.app.guards import BEMMeter
from simcat.app.loader import case_from_dict
from simcat.hydro import cost as cost_module
from simcat.hydro import drift_fields
from simcat.hydro.bem import solve_case
from simcat.hydro.calibration import MachineRates, ProbeTimings, calibrate, calibrated_cost
from simcat.hydro.cost import BYTES_PER_ENTRY, DRIFT_WORK_RATIO, drift_field_points, drift_memory, estimate_bem_cost

BOX = {"name": "est", "environment": {"water_depth": 40.0}, "mesh": {"panel_size": 2.5},
       "hydrodynamics": {"omega": [0.6, 1.0], "headings": [180.0, 90.0], "mean_drift": True},
       "bodies": [{"name": "box", "hull": {"type": "box", "length": 20.0, "beam": 8.0, "draft": 2.0},
                   "center_of_gravity": [0.0, 0.0, -0.5], "radii_of_gyration": [2.5, 6.0, 6.0]}]}


def _case(tmp_path: Path, **hydro):
    raw = {**BOX, "hydrodynamics": {**BOX["hydrodynamics"], **hydro}}
    return case_from_dict(raw, path=tmp_path / "est.toml")


@pytest.mark.parametrize("y", [0.0, 3.0])
def test_the_drift_points_are_those_the_drift_operator_evaluates(tmp_path, monkeypatch, y):
    """A box with the mean drift, solved (on the axis: two planes of symmetry; off it: one):
    the points handed to the field evaluation at each frequency are the counted ones (waterline
    and control surface; the hull's velocity comes from the BEM's build), and the points closed
    under the mesh's reflections are the counted ``closed``."""
    raw = {**BOX, "bodies": [{**BOX["bodies"][0], "position": [0.0, y, 0.0]}]}
    case = case_from_dict(raw, path=tmp_path / "est.toml")
    assert estimate_bem_cost(case).planes == (("xOz", "yOz") if y == 0.0 else ("yOz",))
    counted = drift_field_points(case)
    closed: dict[int, int] = {}
    evaluated: list[int] = []
    original, original_fields = drift_fields._closed_points, drift_fields.green_fields

    def spy(points, sign, scale):
        out = original(points, sign, scale)
        closed[len(points)] = len(out[0])
        return out

    def spy_fields(green, sigma, points, mesh, gf):
        evaluated.append(len(points))
        return original_fields(green, sigma, points, mesh, gf)

    monkeypatch.setattr(drift_fields, "_closed_points", spy)
    monkeypatch.setattr(drift_fields, "green_fields", spy_fields)
    solve_case(case)
    # the hull's own centres are mapped to the kept build (hull_gradient), not evaluated
    assert evaluated and all(e == counted.evaluated for e in evaluated), (evaluated, counted)
    assert closed[counted.evaluated] == counted.closed, (closed, counted)
    assert counted.hull == 8 * 4 + 2 * 4 * 1 + 2 * 8 * 1     # bottom 8 x 4, ends 4 x 1, sides 8 x 1
    assert counted.surface > 0


def test_the_drift_enters_the_estimate_as_the_model_says(tmp_path):
    """Estimate with and without the drift: the time differs by the frequencies x rate x
    (entries + ratio x work), the memory by the kept sources and potentials and
    :func:`drift_memory`, all from the counted points."""
    with_drift, without = _case(tmp_path), _case(tmp_path, mean_drift=False)
    a, b = estimate_bem_cost(with_drift), estimate_bem_cost(without)
    pts = drift_field_points(with_drift)
    n, p, dofs, headings, nw = a.panels, len(a.planes), 6, 2, 2
    entries = pts.closed * n / 2**p
    work = headings * (dofs + 1) ** 2 * (dofs * pts.hull + 6 * pts.surface)
    assert (a.drift_entries, a.drift_work, a.drift_points) == (entries, work, pts.points)
    rate = cost_module.GREEN_SECONDS_PER_ENTRY["finite"][p] * cost_module.DRIFT_GREEN_RATIO
    assert a.seconds - b.seconds == pytest.approx(nw * rate * (entries + DRIFT_WORK_RATIO * work))
    kept = 2 * a.problems * BYTES_PER_ENTRY * n          # sources and potential of each problem
    assert a.memory - b.memory == pytest.approx(kept + drift_memory(pts, n, p, dofs, headings, nw))
    r = dofs + headings
    assert drift_memory(pts, n, p, dofs, headings, nw) == pytest.approx(16 * (
        4 * r * (pts.closed * 2**p + pts.points) + 6 * r * pts.points + 4 * drift_fields.CHUNK * n / 2**p
        + 2 * headings * nw * dofs * (dofs + 1) ** 2))
    assert b.drift_entries == 0 and "mean drift" not in b.describe() and f"{pts.points:,} points" in a.describe()


def test_the_probes_drift_rate_is_its_timing_per_entry_and_scales_the_estimate(tmp_path, monkeypatch):
    """Fabricated timings: the drift rate is the median of the drift's timings over the entries
    timed (one stalled frequency does not set it); the calibrated estimate adds the finite
    frequencies x that rate x (entries + ratio x work)."""
    base = ProbeTimings(panels=400, planes=2, first_solve=(0.2,) * 4, later_solves=(0.01,) * 20, setup=0.1,
                        fixed=0.05, problems=6, lu_seconds=0.01, lu_size=400)
    timed = dataclasses.replace(base, drift_fields=(0.3, 0.3, 3.0, 0.3), drift_entries=40_000)
    assert calibrate(timed).drift_per_entry == pytest.approx(0.3 / 40_000)
    assert calibrate(base).drift_per_entry == 0.0
    case = _case(tmp_path)
    cost = estimate_bem_cost(case)
    monkeypatch.setattr(calibration, "time_algebra", lambda n, p: (1e-3, 1e-4))   # no timing of its own
    rates = MachineRates(green_per_entry=1e-6, lu_per_cube=1e-10, per_problem=1e-3, setup_per_panel=1e-6,
                         probe_panels=400, drift_per_entry=5e-6)
    plain = calibrated_cost(case, None, dataclasses.replace(cost, drift_entries=0.0), rates=rates)
    drift = calibrated_cost(case, None, cost, rates=rates)
    finite = cost.frequencies - (1 if case.hydrodynamics.infinite_frequency else 0)
    assert drift.seconds - plain.seconds == pytest.approx(
        finite * 5e-6 * (cost.drift_entries + DRIFT_WORK_RATIO * cost.drift_work))


def test_the_memory_model_of_a_shared_solve(tmp_path):
    """The twin of two boxes with one of them from its matrices: its own estimate plus 1.5 x
    16 m^2 and its problems' boundary conditions (no second copy of the source's blocks)."""
    raw = {**BOX, "hydrodynamics": {"omega": [0.6, 1.0], "headings": [180.0]},
           "bodies": [{**BOX["bodies"][0], "name": "a", "position": [0.0, -10.0, 0.0]},
                      {**BOX["bodies"][0], "name": "b", "position": [0.0, 10.0, 0.0]}],
           "configurations": [{"name": "twin", "members": ["a", "b"]}, {"name": "one", "members": ["a"]}]}
    case = case_from_dict(raw, path=tmp_path / "twin.toml")
    twin, one = estimate_bem_cost(case, "twin"), estimate_bem_cost(case, "one")
    shared = cost_module.with_shared(case, twin, ["one"])
    m = one.panels
    assert twin.planes == ("xOz", "yOz") and one.planes == ("yOz",)
    assert twin.memory == pytest.approx(2.4 * 16 * twin.panels**2 + 11e6 + twin.problems * 16 * twin.panels)
    assert shared.memory - twin.memory == pytest.approx(1.5 * 16 * m**2 + one.problems * 16 * m)


def test_the_meter_sees_the_bems_peak_below_an_earlier_higher_one():
    """200 MB touched and freed before the meter starts, then 60 MB touched: the meter reads
    the 60 MB (within 15 MB of the interpreter's own), not 0 as the process's lifetime peak
    above the start would."""
    if not Path("/proc/self/clear_refs").exists():
        pytest.skip("no /proc/self/clear_refs (not Linux)")
    earlier = np.ones(25_000_000)   # 200 MB
    del earlier
    gc.collect()
    meter = BEMMeter()
    now = np.ones(7_500_000)        # 60 MB
    added = meter.peak_added()
    del now
    assert meter.reset and added is not None and abs(added - 60e6) < 15e6, added


def test_finished_solvers_are_released_with_their_tables(tmp_path):
    """Capytaine's method cache on the finite-depth decomposition keeps each solved Green
    function (and its 10 MB table) alive; release_green_caches lets it go."""
    import capytaine as cpt

    from simcat.hydro.green import bem_solver
    from simcat.hydro.meshing import box_mesh

    mesh = box_mesh(length=10.0, beam=4.0, draft=2.0, panel_size=2.0).to_capytaine(name="b")
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)), name="b")
    solver = bem_solver()
    solver.solve(cpt.RadiationProblem(body=body, radiating_dof="Heave", omega=1.0, water_depth=30.0))
    green = weakref.ref(solver.engine.green_function)
    del solver
    gc.collect()
    assert green() is not None          # kept by the cache: the leak the release is for
    calibration.release_green_caches()
    gc.collect()
    assert green() is None


@pytest.mark.parametrize("depth, per_problem", [(40.0, cost_module.OVERHEAD_SECONDS_PER_PROBLEM),
                                                ("infinite", cost_module.DEEP_OVERHEAD_SECONDS_PER_PROBLEM)])
def test_a_problem_costs_the_default_overhead_of_its_depth(tmp_path, depth, per_problem):
    """One heading more (one diffraction problem a frequency, the same builds) adds the
    frequencies x the per-problem overhead of the depth (deep water's 8 ms, not finite depth's 70)."""
    def case(headings):
        raw = {**BOX, "environment": {"water_depth": depth},
               "hydrodynamics": {"omega": [0.6, 1.0, 1.4], "headings": headings}}
        return case_from_dict(raw, path=tmp_path / "h.toml")

    one, two = estimate_bem_cost(case([180.0])), estimate_bem_cost(case([180.0, 90.0]))
    assert two.problems - one.problems == 3
    assert two.seconds - one.seconds == pytest.approx(3 * per_problem)
