"""The events path's search (timedomain/piecewise.py): its scans are the exact states, its
doubled steps the exponential, its predicted events those the scans find."""

from __future__ import annotations

import numpy as np
import pytest

import simcat.timedomain.piecewise as pw
from simcat.timedomain.events import simulate_events
from simcat.timedomain.integrate import _phi_functions
from simcat.timedomain.model import CumminsModel
from simcat.timedomain.nonlinear import UnilateralElements


def _model() -> CumminsModel:
    rng = np.random.default_rng(4)
    n, nr = 2, 6
    q = rng.normal(size=(nr, nr)) / np.sqrt(nr)
    a = -(q @ q.T + 0.3 * np.eye(nr))
    b = rng.normal(size=(nr, n)) * 0.05 * np.sqrt(1.5e6)
    return CumminsModel(("x0", "x1"), np.diag([2e6, 1e6]), np.diag([1e4, 2e4]),
                        np.diag([2e5, 3e5]), a, b, b.T.copy())


def _contacts(offset: float = 0.3, curve: bool = False) -> UnilateralElements:
    curves = (np.array([[0.0, 0.0], [0.05, 1e5], [0.2, 2e6]]), None) if curve else ()
    return UnilateralElements(names=("c0", "l1"), kinds=("contact", "slack_line"),
                              relative=np.array([[1.0, -1.0], [0.0, 1.0]]),
                              offset=np.array([offset, -0.8]), stiffness=np.array([2e7, 5e6]),
                              damping=np.array([2e5, 1e4]), curves=curves)


def _excitation(dt: float, duration: float = 120.0):
    t = np.arange(0.0, duration, dt)
    return t, np.column_stack((4e5 * np.sin(0.7 * t), 3e5 * np.cos(0.45 * t + 0.3)))


@pytest.mark.parametrize("law", [(0, 0), (1, 0), (1, 1)])
def test_scans_are_the_observations_of_the_exact_steps(law) -> None:
    """The SCAN points of one scan (linear input, depths 0 and 1) and of SCAN whole steps (any
    input) against the same states stepped one by one: one exact recursion, rounding only."""
    model, h = _model(), 0.05
    sys = pw._PiecewiseLTI(model, _contacts())
    rng = np.random.default_rng(1)
    y0 = rng.normal(size=model.n_states + 2) * 0.1
    rows = np.vstack((sys.obs, sys._rate_rows(law)[0]))
    ry, ru, c_a = sys._rate_rows(law)

    def observed(y, u):
        out = rows @ y
        out[2 * sys.ne:] += ru @ (u + c_a)
        return out.reshape(3, sys.ne)

    ua, ub = rng.normal(size=2) * 3e5, rng.normal(size=2) * 3e5
    for depth in (0, 1):
        z = sys.scan_linear(y0, law, depth, h, ua, ub)
        y, want = y0, []
        for k in range(pw.SCAN):
            u0 = ua + (ub - ua) * (k / pw.SCAN)
            u1 = ua + (ub - ua) * ((k + 1) / pw.SCAN)
            y = sys.piece(y, law, pw.SCAN_BITS * (depth + 1), u0, u1, h)
            want.append(observed(y, u1))
        want = np.array(want)
        np.testing.assert_allclose(z, want, rtol=0, atol=1e-10 * np.abs(want).max())
    u = rng.normal(size=(pw.SCAN + 1, 2)) * 3e5
    z = sys.scan_steps(y0, law, h, u)
    y, want = y0, []
    for k in range(pw.SCAN):
        y = sys.piece(y, law, 0, u[k], u[k + 1], h)
        want.append(observed(y, u[k + 1]))
    want = np.array(want)
    np.testing.assert_allclose(z, want, rtol=0, atol=1e-10 * np.abs(want).max())


def test_doubled_steps_are_the_exponential() -> None:
    """Levels between the scans' are two steps of the finer level composed (the input's
    midpoint on the line): the same Phi, Gamma_0, Gamma_1 as the exponential at that step."""
    model, h = _model(), 0.05
    sys = pw._PiecewiseLTI(model, _contacts())
    law = (1, 0)
    sys._step(law, 5, h)                         # made by the exponential
    for level in (1, 3, 4):
        phi, g0, g1, _ = sys._step(law, level, h)
        big_l, big_g, _ = sys.system(law)
        d = h / 2**level
        e, p1, p2 = _phi_functions(big_l, big_g, d, 2)
        np.testing.assert_allclose(phi, e, rtol=0, atol=1e-13 * np.abs(e).max())
        np.testing.assert_allclose(g0, d * (p1 - p2), rtol=0, atol=1e-12 * np.abs(d * p1).max())
        np.testing.assert_allclose(g1, d * p2, rtol=0, atol=1e-12 * np.abs(d * p2).max())


def test_hermite_root_of_a_cubic() -> None:
    """f(s) = (s - r)(s + 1)(s + 2) on [0, 1], its values and slopes at the ends: the root r."""
    r = np.array([0.13, 0.5, 0.91])
    f = lambda s: (s - r) * (s + 1) * (s + 2)                      # noqa: E731
    df = lambda s: (s + 1) * (s + 2) + (s - r) * (2 * s + 3)        # noqa: E731
    np.testing.assert_allclose(pw._hermite_root(f(0.0), f(1.0), df(0.0), df(1.0)), r,
                               rtol=0, atol=1e-14)


@pytest.mark.parametrize("curve", [False, True])
def test_predicted_events_are_those_the_scans_find(monkeypatch, curve) -> None:
    """With the prediction (cubic Hermite inside the bracket) and without it (scans down to one
    unit), the same events: each at the same unit h / 2**20, the records and the motion equal
    but for rounding. Without the multi-step scan (each step by the sub-step search) too."""
    model = _model()
    el = _contacts(offset=0.05, curve=curve)
    t, f = _excitation(0.1)
    h = 0.1 / simulate_events.__globals__["substeps"](model, el, 0.1)
    deep = {"predicted": 0, "scans only": 0}
    scan = pw._PiecewiseLTI.scan_linear

    def counted(key):
        def run(self, y, law, depth, *a):
            deep[key] += depth > 0
            return scan(self, y, law, depth, *a)
        return run

    with monkeypatch.context() as m:
        m.setattr(pw._PiecewiseLTI, "scan_linear", counted("predicted"))
        ref = simulate_events(model, t, f, elements=el).impacts.finished()
    assert len(ref) >= 10
    runs = {}
    with monkeypatch.context() as m:
        m.setattr(pw, "_predict", lambda *a: 0)
        m.setattr(pw._PiecewiseLTI, "scan_linear", counted("scans only"))
        runs["scans only"] = simulate_events(model, t, f, elements=el)
    # the prediction is what locates most events (each scan-located one takes >= 3 deep scans)
    assert deep["predicted"] < 0.3 * deep["scans only"], deep
    with monkeypatch.context() as m:
        m.setattr("simcat.timedomain.events._engaged_steps",
                  lambda sys, tr, y, *a: (y[None], 0, False))
        runs["sub-step by sub-step"] = simulate_events(model, t, f, elements=el)
    base = simulate_events(model, t, f, elements=el)
    for name, r in runs.items():
        imp = r.impacts.finished()
        assert len(imp) == len(ref), name
        np.testing.assert_array_equal(imp.element, ref.element)
        np.testing.assert_allclose(imp.time, ref.time, rtol=0, atol=0.5 * h / 2**pw.LEVELS,
                                   err_msg=name)
        np.testing.assert_allclose(imp.peak_force, ref.peak_force, rtol=1e-9, err_msg=name)
        np.testing.assert_allclose(imp.impulse, ref.impulse, rtol=1e-9, err_msg=name)
        scale = np.abs(base.motion).max()
        np.testing.assert_allclose(r.motion, base.motion, rtol=0, atol=1e-10 * scale,
                                   err_msg=name)


def test_a_near_miss_is_the_etdrk4_path(monkeypatch) -> None:
    """A contact that comes within 1 mm of closing and never does: its steps go by the scans
    and the sub-step search (no event), and the run equals ETDRK4's (whose linear part is
    exact; its documented tolerance 1e-6 of the largest motion)."""
    from simcat.timedomain.integrate import simulate_general, simulate_linear

    model = _model()
    t, f = _excitation(0.1)
    lin = simulate_linear(model, t, f)
    rel = np.array([[1.0, -1.0]])
    s = lin.motion @ rel.T
    el = UnilateralElements(names=("c0",), kinds=("contact",), relative=rel,
                            offset=np.array([1e-3 - s.min()]), stiffness=np.array([2e7]),
                            damping=np.array([2e5]))
    scans = {"n": 0}
    scan = pw._PiecewiseLTI.scan_steps

    def counted(self, *a):
        scans["n"] += 1
        return scan(self, *a)

    monkeypatch.setattr(pw._PiecewiseLTI, "scan_steps", counted)
    ev = simulate_general(model, t, f, nonlinear_force=el, method="events")
    rk = simulate_general(model, t, f, nonlinear_force=el, method="etdrk4")
    assert len(ev.impacts) == 0 and scans["n"] > 0
    scale = np.abs(rk.motion).max()
    np.testing.assert_allclose(ev.motion, rk.motion, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(ev.motion, lin.motion, rtol=0, atol=1e-12 * scale)
