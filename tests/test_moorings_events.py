"""Contacts with the moorings on the events path: MoorDyn's lines beside a fender.

The synthetic pair (tests/timedomain_synthetic.py) on four taut ropes (as the check's,
tests/test_moorings_check.py: quasi-static, so K_lin holds for small motions) with a fender
between the bodies' inner sides, in a regular beam sea that closes it once a wave period.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_moorings_check import taut_ropes
from test_moorings_statics import _moored_synthetic

from simcat.timedomain import recipe
from simcat.timedomain.events_moored import with_lines
from simcat.timedomain.integrate import simulate_general
from simcat.timedomain.mooring_system import CombinedForce, moored_elements
from simcat.timedomain.nonlinear import ElementSpec, build_elements
from simcat.timedomain.recipe import RunSpec, prepare
from simcat.waves import regular_wave

pytest.importorskip("moordyn")

DURATION, RAMP = 120.0, 30.0


def _setup(gap: float):
    system, _, case = _moored_synthetic()
    lines = taut_ropes()
    # a fender on the bodies' inner sides (y = -24 and +24 m), along +y from b1 to b2; the
    # relative sway in this sea is about 0.3 m, so a gap of 0.2 m closes once a period
    fender = ElementSpec(name="fender", kind="contact", body="b1", point=np.array([0.0, -24.0, 0.0]),
                         body_b="b2", point_b=np.array([0.0, 24.0, 0.0]),
                         axis=np.array([0.0, 1.0, 0.0]), offset=gap, stiffness=2e6, damping=2e5)
    return system, case, tuple(lines), build_elements((fender,), system.db)


def _run(gap: float, dt: float, *, method: str = "auto", chunk_steps: int | None = None):
    """The moored run with the fender (``method = "etdrk4"`` forces ETDRK4)."""
    system, case, lines, contacts = _setup(gap)
    element = moored_elements(case, system, lines, contacts)
    sea = regular_wave(height=1.0, period=9.0, heading=np.pi / 2)
    run = prepare(system, RunSpec(sea=sea, duration=DURATION, dt=dt, ramp=RAMP,
                                  integrator="general", elements=element))
    original = recipe.simulate_general

    def forced(*args, **kwargs):
        return original(*args, **{**kwargs, "method": method})

    recipe.simulate_general = forced
    try:
        sim = run.integrate(chunk_steps=chunk_steps)
    finally:
        recipe.simulate_general = original
        element.close()
    return system, run, element, sim


def test_open_fender_events_path_equals_etdrk4() -> None:
    """A fender that never closes (100 m gap): the events path with the moorings (K_lin in the
    model, the step's affine force exact) and ETDRK4 (fourth order on it) integrate the same
    staggered coupling, equal to 1e-6 of the largest motion (measured 3.5e-9)."""
    *_, ev = _run(100.0, 0.1)
    *_, rk = _run(100.0, 0.1, method="etdrk4")
    assert ev.impacts is not None and len(ev.impacts) == 0
    a, b = ev.response.motion, rk.response.motion
    assert np.abs(a - b).max() < 1e-6 * np.abs(a).max()


def test_moored_fender_events_path_records_impacts_and_matches_etdrk4() -> None:
    """The fender closing (0.2 m gap): the moored run takes the events path (impact records,
    one an engagement) and its motions equal ETDRK4's to within ETDRK4's own error at the
    contact's onsets: below 1e-3 of the largest motion at dt = 0.1 s (measured 1.2e-4), and
    the difference falls at dt = 0.05 s (measured to 7.7e-5: ETDRK4 converging on the events
    path's answer, at about first order across the damper's force jump at each onset). The
    element records hold the fender's force and the ropes' tensions."""
    diffs = []
    for dt in (0.1, 0.05):
        *_, ev = _run(0.2, dt)
        *_, rk = _run(0.2, dt, method="etdrk4")
        assert rk.impacts is None and ev.impacts is not None
        assert len(ev.impacts) >= 8                      # once a 9-s period after the ramp
        a, b = ev.response.motion, rk.response.motion
        diffs.append(np.abs(a - b).max() / np.abs(a).max())
        assert ev.element_names == ("fender", "b1+1", "b1-1", "b2+1", "b2-1")
        assert ev.element_force.shape == (len(a), 5)
        assert ev.element_force[:, 0].max() > 0 and ev.element_force[:, 1:].min() > 0
    assert diffs[0] < 1e-3
    assert diffs[1] < 0.8 * diffs[0]


def test_moored_impacts_equal_those_of_the_lines_linear_spring() -> None:
    """The same run with the lines replaced by their linear spring K_lin about the moored
    equilibrium X0 (the model's stiffness C + K_lin, the constant force (C + K_lin) X0 that
    holds it there), on the events path without MoorDyn: the same impacts, onset within a step
    (0.1 s; measured 1e-3 s), peak force and impulse within 1 % (measured 0.1 %): the taut
    ropes are quasi-static and the motions small, so K_lin is the lines."""
    dt = 0.1
    system, run, element, sim = _run(0.2, dt)
    mooring = element.parts[1]
    x0 = mooring.offset
    lin = with_lines(system.model, mooring)
    contacts = element.parts[0]
    ref = simulate_general(lin, run.timepts, run.excitation + lin.stiffness @ x0,
                           nonlinear_force=contacts, motion0=x0)
    a, b = sim.impacts, ref.impacts.finished()
    assert len(a) == len(b) >= 8
    assert np.abs(a.time - b.time).max() < dt
    np.testing.assert_allclose(a.peak_force, b.peak_force, rtol=0.01)
    np.testing.assert_allclose(a.impulse, b.impulse, rtol=0.01)


def test_moored_events_run_in_chunks_equals_one_run() -> None:
    """A run in chunks of 300 steps (each continuing the last one's state, open engagements
    and MoorDyn's lines) equals the run in one chunk to 1e-9 of the largest motion, with the
    same impact records."""
    *_, one = _run(0.2, 0.1)
    *_, parts = _run(0.2, 0.1, chunk_steps=300)
    a, b = one.response.motion, parts.response.motion
    assert np.abs(a - b).max() < 1e-9 * np.abs(a).max()
    assert len(one.impacts) == len(parts.impacts)
    np.testing.assert_allclose(one.impacts.peak_force, parts.impacts.peak_force, rtol=1e-9)


def test_combined_force_splits_only_contacts_beside_moorings() -> None:
    """The events path takes a CombinedForce of one set of contacts and one MooringElement;
    anything else (the contacts alone wrapped, another part beside) stays on ETDRK4."""
    system, case, lines, contacts = _setup(0.2)
    element = moored_elements(case, system, lines, contacts)
    try:
        assert element.events_parts() == (contacts, element.parts[1])
        assert CombinedForce([contacts]).events_parts() is None
        other = CombinedForce([contacts, element.parts[1], dataclasses.replace(contacts)])
        assert other.events_parts() is None
    finally:
        element.close()
