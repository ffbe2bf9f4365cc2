"""The moored equilibrium under a mean force (the mean drift) and runs that start there:
the linear-spring limit, a direct Newton on the catenary's closed form, a calm-sea run that
stays at its offset, and a ramped-in mean force the bodies start in equilibrium with."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import fsolve
from scipy.spatial.transform import Rotation
from test_moorings import CHAIN, RHO, G, _barge, _db, _line
from timedomain_synthetic import synthetic_system

from simcat.timedomain.catenary import catenary_tension
from simcat.timedomain.mooring_system import build_systems, moored_elements, static_equilibrium
from simcat.timedomain.moorings import LineType, MooringSpec
from simcat.timedomain.recipe import RunSpec, prepare
from simcat.waves import ramp, regular_wave

pytest.importorskip("moordyn")


def _bar(name, anchor, fairlead, length, ea):
    """A weightless (neutrally buoyant) rope: an elastic bar, T = EA (d - L) / L when taut."""
    d = 0.1
    lt = LineType(diameter=d, mass_per_length=RHO * np.pi * d ** 2 / 4, ea=ea, damping_ratio=0.8,
                  cd=1.2, ca=1.0, cd_axial=0.2, ca_axial=0.0)
    return MooringSpec(name=name, kind="line", body="earth", point=np.array(anchor, dtype=float),
                       body_b="b", point_b=np.array(fairlead, dtype=float), line_type=lt,
                       length=length, segments=10)


@pytest.mark.parametrize("rigid", [1e6, 1e22])
def test_linear_spring_limit_offset_is_force_over_stiffness(rigid) -> None:
    """Two taut weightless bars along x on one point (each EA / L axially, linear while both
    stay taut) and a surge spring k_s: under a surge force F the offset is F / (k_s + 2 EA/L)
    (the Newton's tolerance 1e-4 m; the problem is linear, so to ~1e-9 relative); also with a
    "rigid" heave of 1e22 N/m beside it (rigid connectors: a truncated least squares dropped
    the soft surge there)."""
    ea, length, span = 1e8, 99.0, 100.0
    lines = (_bar("fwd", [span, 0, 0], [0, 0, 0], length, ea),
             _bar("aft", [-span, 0, 0], [0, 0, 0], length, ea))
    systems = build_systems(lines, _db(), water_depth=100.0, rho=RHO, g=G)
    c = np.diag([3e5, 1e6, rigid, 1e8, 1e8, 1e8])
    force = 2.0e5                                 # stretch 0.0196 m < the pretension's 1.01 m
    x, k = static_equilibrium(systems, c, np.array([force, 0, 0, 0, 0, 0]))
    k_axial = 2 * ea / length
    assert x[0] == pytest.approx(force / (c[0, 0] + k_axial), rel=1e-9)
    assert np.abs(x[1:]).max() < 1e-12
    assert k[0, 0] == pytest.approx(k_axial, rel=1e-6)
    # and without the force, no offset: the pretensions balance
    x0, _ = static_equilibrium(systems, c)
    assert np.abs(x0).max() < 1e-12


def _direct_newton(lines, c, force):
    """X of C X = F_lines(X) + F by scipy's fsolve, the fairleads moved by the exact rotation
    (rotation vector theta) and each line's force from :func:`catenary_tension` alone."""
    def lines_force(x):
        rot = Rotation.from_rotvec(x[3:6]).as_matrix()
        out = np.zeros(6)
        for s in lines:
            arm = rot @ s.point_b                     # the reference point at the origin
            p = x[:3] + arm
            d = p[:2] - s.point[:2]
            span = float(np.hypot(*d))
            h_, v = catenary_tension(span, p[2] - s.point[2], length=s.length,
                                     weight=s.line_type.wet_weight(RHO, G), ea=s.line_type.ea)
            f = np.array([-h_ * d[0] / span, -h_ * d[1] / span, -v])
            out[:3] += f
            out[3:] += np.cross(arm, f)
        return out

    return fsolve(lambda x: (lines_force(x) + force - c @ x) / 1e5, np.zeros(6), xtol=1e-13)


def test_moored_offset_under_drift_matches_a_direct_newton_on_the_catenary() -> None:
    """The four-chain barge of tests/test_moorings.py under a mean surge force of 150 kN
    (a drift): the offset of :func:`static_equilibrium` against a direct Newton on the closed
    form with exact rotations, to 1e-4 m and 1e-6 rad (the equilibrium's 1e-4 tolerance; the
    small-rotation lever arm differs by O(theta^2 r))."""
    _, c, lines, depth = _barge()
    systems = build_systems(lines, _db(), water_depth=depth, rho=RHO, g=G)
    force = np.array([1.5e5, 0, 0, 0, 0, 0])
    x, _ = static_equilibrium(systems, c, force)
    ref = _direct_newton(lines, c, force)
    assert x[0] > 1.0                             # a real offset: metres in surge
    assert x[:3] == pytest.approx(ref[:3], abs=1e-4)
    assert x[3:] == pytest.approx(ref[3:], abs=1e-6)
    x_calm, _ = static_equilibrium(systems, c)
    assert abs(x[0] - x_calm[0]) > 1.0             # the drift moved it


# -- runs start at the moored equilibrium ------------------------------------------------------
def _moored_synthetic():
    """The synthetic two-body system (tests/timedomain_synthetic.py) with a fore and an aft
    chain on each body, the aft one 10 m longer (a net pull forward: an offset in surge)."""
    system = synthetic_system()
    lines = []
    for body, y in (("b1", -34.0), ("b2", 34.0)):
        for sx, extra in ((1, 0.0), (-1, 10.0)):
            lines.append(dataclasses.replace(
                _line(f"{body}_{sx:+d}", [sx * 320.0, y, -100.0], [sx * 20.0, y, -2.0],
                      330.0 + extra, body=body, segments=20), line_type=CHAIN))
    env = type("Env", (), {"water_depth": 100.0, "rho": RHO, "g": G})()
    case = type("Case", (), {"environment": env})()
    return system, tuple(lines), case


def _run(system, element, *, duration=120.0, dt=0.2, ramp_s=20.0, drift=None):
    wave = regular_wave(height=1.0, period=8.0, heading=np.pi / 2)
    waves = dataclasses.replace(wave, amplitude=np.zeros_like(wave.amplitude))   # calm
    run = prepare(system, RunSpec(sea=waves, duration=duration, dt=dt, ramp=ramp_s,
                                  integrator="general", elements=element))
    if drift is not None:
        run = dataclasses.replace(run, drift=drift(run.timepts))
    try:
        return run, run.integrate()
    finally:
        element.close()


def test_calm_sea_run_stays_at_the_moored_offset() -> None:
    """No waves: the run starts at the moored equilibrium X0 (not at X = 0) and stays there,
    within 2 % of X0's surge and 1 mm in heave (MoorDyn's lumped lines against the closed form
    the statics use: 1 %), where a start from X = 0 would move by X0 itself."""
    system, lines, case = _moored_synthetic()
    element = moored_elements(case, system, lines)
    x0 = element.offset.copy()
    assert x0[0] > 0.5 and x0[6] > 0.5 and x0[2] < -0.01      # pulled forward and down
    run, sim = _run(system, element)
    motion = sim.response.motion
    assert motion[0] == pytest.approx(x0, abs=1e-12)
    for i in (0, 6):
        assert np.abs(motion[:, i] - x0[i]).max() < 0.02 * x0[i]
    for i in (2, 8):
        assert np.abs(motion[:, i] - x0[i]).max() < 1e-3


def test_run_under_a_mean_force_starts_at_its_equilibrium() -> None:
    """A mean force F (a mean drift, ramped in as r(t)^2 like the drift record) on body b1's
    surge: the run starts at the equilibrium under F (not the calm one), the element holding
    F (1 - r^2) during the ramp, and stays there within 2 % of the offset F makes."""
    system, lines, case = _moored_synthetic()
    element = moored_elements(case, system, lines)
    x_calm = element.offset.copy()
    mean = np.zeros(12)
    mean[0] = 1.0e5
    run, sim = _run(system, element, drift=lambda t: np.outer(ramp(t, 20.0) ** 2, mean))
    x_f, _ = static_equilibrium(element.systems, system.model.stiffness, mean)
    shift = x_f[0] - x_calm[0]
    assert shift > 0.5
    motion = sim.response.motion
    assert motion[0] == pytest.approx(x_f, abs=1e-12)
    assert np.abs(motion[:, 0] - x_f[0]).max() < 0.02 * shift
