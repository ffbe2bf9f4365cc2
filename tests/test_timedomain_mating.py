"""The float-over mating case (cases/float_over_mating.toml): LMU contacts and sway fenders
between the twin barges and the spar, on a coarse mesh.

The fast tests integrate the case's own bodies and connectors (coarse BEM: 8 m panels, four
frequencies) without the radiation memory: the memory is a linear, passive term that cannot
change what these tests check (one-sided contact laws, action-reaction, the static load
transfer, the general path against the fast path). Its added mass at infinite frequency and a
constant radiation damping B(0.6 rad/s) are kept so that the bodies' inertia and damping are
of the right order.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shipped_case

from simcat.connectors import build_connectors
from simcat.freqdomain import extra_damping
from simcat.radiation.inert import radiation_inert_dofs
from simcat.timedomain import CumminsModel, simulate_general, simulate_linear
from simcat.timedomain.excitation import excitation_force
from simcat.timedomain.nonlinear import build_elements
from simcat.waves import regular_wave

COARSE = {"mesh": {"panel_size": 8.0, "symmetry": True},
          "hydrodynamics": {"omega": {"start": 0.3, "stop": 1.2, "num": 4},
                            "headings": [90.0, 135.0], "infinite_frequency": True}}
LMUS = ("lmu_aft_1", "lmu_fore_1", "lmu_aft_2", "lmu_fore_2")
FENDERS = ("fender_1", "fender_2")


def _case(overrides: dict | None = None):
    """The mating case on the coarse grid, without the tables that ask for a radiation fit (four
    frequencies are too few for one, and these tests build their models without it)."""
    return shipped_case("float_over_mating", overrides, **COARSE, simulations=[], check=None, radiation=None)


@pytest.fixture(scope="module")
def mating_db():
    from simcat.hydro.bem import solve_case

    case = _case()
    return solve_case(case, case.configuration(None).name)


def _model(case, db, *, extra: np.ndarray | None = None):
    conn = build_connectors(case.stages.connectors, db)
    i = int(np.argmin(np.abs(db.omega - 0.6)))
    damping = (extra_damping(case, db, conn) + conn.damping
               + 0.5 * (db.radiation_damping[i] + db.radiation_damping[i].T))
    if extra is not None:
        damping = damping + extra
    model = CumminsModel(dof_names=tuple(db.dof_names),
                         mass=db.mass_matrix + db.added_mass_inf + conn.mass, damping=damping,
                         stiffness=db.hydrostatic_stiffness + conn.stiffness,
                         radiation_a=np.zeros((0, 0)), radiation_b=np.zeros((0, db.n_dof)),
                         radiation_c=np.zeros((db.n_dof, 0)))
    return model, conn


def _gaps(value: float, names=LMUS + FENDERS) -> dict:
    """Overrides giving the named elements the gap ``value`` [m]. A preload (value < 0) also
    moves point_b to point + value * normal: a stated gap must have the sign of the points'
    separation along the normal (moving point_b along the normal leaves the element's
    kinematics as they are)."""
    order = LMUS + FENDERS
    out: dict = {f"nonlinear_forces[{order.index(n)}].gap": value for n in names}
    if value < 0:
        raw = shipped_case("float_over_mating").raw["nonlinear_forces"]
        for n in names:
            entry = raw[order.index(n)]
            normal = np.asarray(entry["normal"], float) / np.linalg.norm(entry["normal"])
            out[f"nonlinear_forces[{order.index(n)}].point_b"] = (np.asarray(entry["point"], float)
                                                                   + value * normal).tolist()
    return out


def _hand_separation(case, db, motion, velocity):
    """s and s' of each element, written out by hand: u(P) = u + theta x (P - ref)."""
    specs = case.stages.nonlinear_forces
    refs = {b.name: np.asarray(b.reference_point, float) for b in db.bodies}
    names = list(db.body_names)

    def point_motion(x, body, p):
        i = names.index(body)
        u, th = x[..., 6 * i:6 * i + 3], x[..., 6 * i + 3:6 * i + 6]
        return u + np.cross(th, p - refs[body])

    s = np.stack([sp.offset + (point_motion(motion, sp.body_b, sp.point_b)
                               - point_motion(motion, sp.body, sp.point)) @ sp.axis
                  for sp in specs], axis=-1)
    sd = np.stack([(point_motion(velocity, sp.body_b, sp.point_b)
                    - point_motion(velocity, sp.body, sp.point)) @ sp.axis
                   for sp in specs], axis=-1)
    return s, sd


def test_case_tables() -> None:
    """The shipped case: LMU pads on the barge of their side, gaps, trusses beside the spar."""
    case = shipped_case("float_over_mating")
    specs = {s.name: s for s in case.stages.nonlinear_forces}
    assert set(specs) == set(LMUS + FENDERS)
    for name in LMUS:
        sp = specs[name]
        assert sp.kind == "contact" and sp.body_b == "spar"
        assert sp.body == ("barge1" if sp.point[1] < 0 else "barge2")
        np.testing.assert_allclose(sp.axis, [0, 0, -1])
        assert sp.offset == pytest.approx(0.15)
    for name, body, y in (("fender_1", "barge1", -20.5), ("fender_2", "barge2", 20.5)):
        sp = specs[name]
        assert sp.body == body and sp.point[1] == y and abs(sp.point_b[1]) == 10.0
        assert sp.axis[1] == pytest.approx(-np.sign(y))     # from the barge towards the spar
        assert sp.offset == pytest.approx(0.2)
    beams = [c for c in case.raw["connectors"] if c["type"] == "beam"]
    assert len(beams) == 2
    for c in beams:      # clear of the spar (R = 10 m), at deck level
        assert all(abs(n["position"][0]) > 10.0 and n["position"][2] == 2.1 for n in c["nodes"])
    sims = case.stages.simulations
    assert {s.sea.kind for s in sims} >= {"regular", "jonswap"}
    assert all(s.integrator == "general" for s in sims)


def test_negative_gap_is_a_preload() -> None:
    case = _case(_gaps(-0.05, LMUS))
    assert [s.offset for s in case.stages.nonlinear_forces][:4] == [-0.05] * 4


def test_radiation_inert_dofs(mating_db) -> None:
    """An axisymmetric spar radiates nothing in yaw; its deep-draft heave radiates < 1e-3 of
    its inertia force: both carry no memory. Every barge DOF does."""
    inert = dict(zip(mating_db.dof_names, radiation_inert_dofs(mating_db), strict=True))
    assert inert["spar.yaw"]
    assert not any(v for k, v in inert.items() if k.startswith("barge"))


def test_horizontal_natural_periods(mating_db) -> None:
    """Moorings: exactly six slow modes (surge, sway, yaw of the tied barges and of the spar),
    all with periods >= 100 s on the mass + added mass at the lowest BEM frequency."""
    from scipy.linalg import eigh

    case = _case()
    conn = build_connectors(case.stages.connectors, mating_db)
    k = mating_db.hydrostatic_stiffness + conn.stiffness
    m = mating_db.mass_matrix + mating_db.added_mass[0] + conn.mass
    w2 = eigh(0.5 * (k + k.T), 0.5 * (m + m.T), eigvals_only=True)
    periods = 2 * np.pi / np.sqrt(np.clip(w2, 1e-30, None))
    slow = np.sort(periods[periods > 50.0])
    assert len(slow) == 6, periods
    assert slow.min() >= 100.0, slow


def test_open_contacts_general_equals_linear(mating_db) -> None:
    """Clearances of 100 m never close: the general path with the elements equals the fast
    path (ETDRK4's quadrature is exact for a force linear within a step)."""
    case = _case(_gaps(100.0))
    model, _ = _model(case, mating_db)
    elements = build_elements(case.stages.nonlinear_forces, mating_db)
    t = np.arange(0.0, 120.0 + 1e-9, 0.05)
    f = excitation_force(mating_db, regular_wave(height=3.0, period=8.0,
                                                 heading=np.deg2rad(90.0)), t, ramp_duration=20.0)
    a = simulate_linear(model, t, f)
    b = simulate_general(model, t, f, nonlinear_force=elements)
    assert np.all(elements.element_force(b.motion, b.velocity) == 0)
    # relative to the largest translation / rotation (a DOF zero by symmetry in beam seas,
    # the spar's surge, pitch and yaw, holds only rounding noise of the fast path): 1e-6
    rot = np.array([i % 6 >= 3 for i in range(mating_db.n_dof)])
    scale = np.where(rot, np.abs(a.motion[:, rot]).max(), np.abs(a.motion[:, ~rot]).max())
    np.testing.assert_allclose(b.motion / scale, a.motion / scale, rtol=0, atol=1e-6)
    np.testing.assert_allclose(b.velocity / scale, a.velocity / scale, rtol=0, atol=1e-6)


@pytest.fixture(scope="module")
def sea_run(mating_db):
    """A 3 m, 8 s beam sea on the case as shipped (0.25 m LMU, 0.5 m fender clearance)."""
    case = _case()
    model, _ = _model(case, mating_db)
    elements = build_elements(case.stages.nonlinear_forces, mating_db)
    t = np.arange(0.0, 150.0 + 1e-9, 0.05)
    f = excitation_force(mating_db, regular_wave(height=3.0, period=8.0,
                                                 heading=np.deg2rad(90.0)), t, ramp_duration=20.0)
    r = simulate_general(model, t, f, nonlinear_force=elements)
    lin = simulate_linear(model, t, f)
    return case, elements, r, lin


def test_contact_laws_in_a_sea(sea_run, mating_db) -> None:
    case, elements, r, lin = sea_run
    force = elements.element_force(r.motion, r.velocity)
    s, sd = _hand_separation(case, mating_db, r.motion, r.velocity)
    specs = case.stages.nonlinear_forces
    k = np.array([sp.stiffness for sp in specs])
    c = np.array([sp.damping for sp in specs])
    lmu = np.array([sp.name in LMUS for sp in specs])
    closed = s < 0
    assert closed[:, lmu].any(axis=0).all()          # every LMU closes in this sea
    assert np.all(force >= 0)                        # never tensile
    assert np.all(force[~closed] == 0)               # zero whenever the gap is open
    acting = force > 0
    # while acting: F = -(k s + c s'); its static part k |s| the penetration it resists
    np.testing.assert_allclose(force[acting] + c.repeat(len(s)).reshape(c.size, -1).T[acting]
                               * sd[acting], -(k * s)[acting], rtol=1e-9)
    # the contacts change the motion (the test above is not run on an open system)
    assert np.abs(r.motion - lin.motion).max() > 0.05


def test_action_reaction(sea_run, mating_db) -> None:
    """The contact forces on the bodies sum to zero, and so do their moments about the
    origin (each element pushes its two points apart along one line of action)."""
    case, elements, r, _ = sea_run
    gen = np.array([elements(0.0, x, v) for x, v in zip(r.motion[::10], r.velocity[::10],
                                                         strict=True)])
    assert np.abs(gen).max() > 1e5
    total_f = np.zeros((len(gen), 3))
    total_m = np.zeros((len(gen), 3))
    for i, b in enumerate(mating_db.bodies):
        fi, mi = gen[:, 6 * i:6 * i + 3], gen[:, 6 * i + 3:6 * i + 6]
        total_f += fi
        total_m += mi + np.cross(np.asarray(b.reference_point, float), fi)
    scale = np.abs(gen).max()
    # rounding of sums of ~1e6 N terms, moments with arms of ~40 m
    assert np.abs(total_f).max() < 1e-9 * scale
    assert np.abs(total_m).max() < 1e-9 * scale * 100


def test_preloaded_lmus_transfer_the_static_load(mating_db) -> None:
    """Calm sea, the four LMUs preloaded by delta = 0.05 m: at rest each pushes the static
    load-transfer force, k_LMU in series with the bodies' heave stiffnesses."""
    delta = 0.05
    case = _case({**_gaps(-delta, LMUS), **_gaps(100.0, FENDERS)})
    # heavy mass-proportional damping (decay rate 0.1 /s in every mode) lets it settle; it
    # changes nothing at rest
    model0, _ = _model(case, mating_db)
    model, _ = _model(case, mating_db, extra=0.2 * model0.mass)
    elements = build_elements(case.stages.nonlinear_forces, mating_db)
    t = np.arange(0.0, 400.0 + 1e-9, 0.05)
    r = simulate_general(model, t, nonlinear_force=elements)
    force = elements.element_force(r.motion[-1], r.velocity[-1])
    k_lmu = case.stages.nonlinear_forces[0].stiffness
    c = mating_db.hydrostatic_stiffness
    names = list(mating_db.dof_names)
    c_barges = c[names.index("barge1.heave"), names.index("barge1.heave")] \
        + c[names.index("barge2.heave"), names.index("barge2.heave")]
    c_spar = c[names.index("spar.heave"), names.index("spar.heave")]
    # a vertical-walled hull: rho g A_wp = g m / draft (mass = displacement; the polygonal
    # coarse mesh's A_wp is ~10% below pi R^2, the same on both sides)
    m_spar = mating_db.mass_matrix[names.index("spar.heave"), names.index("spar.heave")]
    assert c_spar == pytest.approx(9.81 * m_spar / 120.0, rel=1e-6)
    expected = delta / (1 / (4 * k_lmu) + 1 / c_barges + 1 / c_spar)
    # the four units share it equally (the pads are symmetric about the spar's axis);
    # the barges' roll under the inboard pads and the trusses' compliance add ~1e-4
    np.testing.assert_allclose(force[:4], expected / 4, rtol=1e-3)
    assert np.all(force[4:] == 0)
    # exactly: the settled motion is the static solution (C + K_c) X = R^T F at F = -k s
    s, _ = _hand_separation(case, mating_db, r.motion[-1], r.velocity[-1])
    np.testing.assert_allclose(force[:4], -k_lmu * s[:4], rtol=1e-9)
    applied = elements(0.0, r.motion[-1], 0 * r.motion[-1])
    residual = model.stiffness @ r.motion[-1] - applied
    # the rigid trusses' penalty puts up to 4.6e19 into K, so K x sums terms of up to 6e15 N m
    # (barge roll) whose round-off alone is ~1e-14 of them (255 N m measured; it was below 3
    # while the barges' roll damping was taken from the trusses' stiffness, 1.5e5 times too
    # large, which settled that direction harder): held to 1e-12 of those terms, far below what
    # an unsettled run or a load not transferred would leave
    terms = np.abs(model.stiffness) @ np.abs(r.motion[-1]) + np.abs(applied)
    assert np.all(np.abs(residual) <= 1e-12 * terms + 1e-6 * expected * 40), np.abs(residual).max()


@pytest.mark.slow
def test_case_runs_coarse_with_a_passive_memory(tmp_path) -> None:
    """The shipped case end to end on the coarse mesh (BEM, radiation fit, general path):
    the fitted memory with its D is passive, and the stored element forces obey the laws."""
    import h5py

    from simcat.app.pipeline import Pipeline

    overrides = {"simulations[0].duration": 120.0, "simulations[1].duration": 120.0,
                 "simulations[0].ramp": 20.0, "simulations[1].ramp": 20.0}
    case = shipped_case("float_over_mating", overrides, hydrodynamics={
        "omega": {"start": 0.2, "stop": 1.4, "num": 10}, "headings": [180.0, 135.0, 90.0],
        "infinite_frequency": True}, mesh={"panel_size": 8.0, "symmetry": True})
    path = tmp_path / "results.h5"
    pipeline = Pipeline(case, path)
    assert [o.name for o in pipeline.simulate()] == ["regular_beam_8s", "jonswap_quartering"]
    system = Pipeline(case, path).system()          # from the stored database and fit
    model = system.model
    w = np.linspace(0.01, 14.0, 1500)
    k_hat = model.kernel_transfer(w)
    herm = 0.5 * (k_hat + np.conj(np.swapaxes(k_hat, 1, 2))).real + model.damping[None]
    d = np.arange(model.n_dof)
    s = 1 / np.sqrt(np.abs(herm[:, d, d]).max(axis=0).clip(1e-300))
    lam = np.linalg.eigvalsh(s[None, :, None] * herm * s[None, None, :])
    assert lam.min() > -1e-8                       # passive (damping included) on the grid
    with h5py.File(path) as f:
        for name in ("regular_beam_8s", "jonswap_quartering"):
            force = f[f"simulations/{name}/element_force"][:]
            assert force.shape[1] == 6 and np.all(force >= 0)
            # the impact records of the chunked run: each element's located peak at or above
            # its sampled force, an engagement wherever the sampled force acts
            imp = f[f"simulations/{name}/impacts"]
            element, peak = imp["element"][:], imp["peak_force"][:]
            assert len(imp["element_names"]) == 6 and np.all(imp["duration"][:] > 0)
            for e in range(6):
                top = peak[element == e].max() if np.any(element == e) else 0.0
                assert top >= force[:, e].max() * (1 - 1e-9)


def test_chunk_far_from_zero_takes_the_discretisation() -> None:
    """run_simulation integrates long runs in chunks of np.arange(0, T, dt)[k:]; far from
    t = 0 their t[1] - t[0] carries the rounding of t (0.02500000000009095 at 900 s), which
    the exact step check refused. A chunk continues the run as one integration does."""
    from simcat.timedomain.integrate import discretise

    m, k = 2.0e6, 8.0e6
    model = CumminsModel(dof_names=("x",), mass=np.array([[m]]), damping=np.array([[1e5]]),
                         stiffness=np.array([[k]]), radiation_a=np.zeros((0, 0)),
                         radiation_b=np.zeros((0, 1)), radiation_c=np.zeros((1, 0)))
    dt = 0.025
    t = np.arange(0.0, 1200.0 + dt / 2, dt)
    assert t[36001] - t[36000] != dt                # the rounding this is about
    d = discretise(model, dt)
    whole = simulate_general(model, t, discretisation=d, motion0=np.array([0.1]))
    first = simulate_general(model, t[:36001], discretisation=d, motion0=np.array([0.1]))
    rest = simulate_general(model, t[36000:], discretisation=d, state0=first.final_state)
    # rounding of 12000 further steps (decayed motion ~1e-3 m)
    np.testing.assert_allclose(rest.motion[:, 0], whole.motion[36000:, 0], rtol=0, atol=1e-12)
