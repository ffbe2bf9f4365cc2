"""The coupled frequency-domain solve: against Capytaine's own RAO, limits, extra damping."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from freqdomain_fixtures import box_body, dataset_to_hydrodb, solve_dataset

from simcat.app.loader import case_from_dict
from simcat.conventions import wavenumber
from simcat.errors import CaseError
from simcat.freqdomain import extra_damping, move_motion, solve_rao
from simcat.freqdomain.solve import natural_frequency, wave_elevation
from simcat.hydro.database import BodyInfo, HydroDB

OMEGA = np.concatenate([[0.04, 0.08], np.linspace(0.3, 1.6, 12)])
HEADING = np.deg2rad([180.0, 135.0, 90.0])


@pytest.fixture(scope="module")
def single_box():
    body = box_body("barge", length=40.0, beam=10.0, draft=5.0, resolution=(8, 4, 2), zg=-2.5)
    ds = solve_dataset(body, OMEGA, HEADING)
    return ds, dataset_to_hydrodb(ds, [body])


def test_free_body_equals_capytaine_rao(single_box):
    from capytaine.post_pro.rao import rao as cpt_rao

    ds, db = single_box
    ours = solve_rao(db).motion                                 # (nb, nw, 6)
    theirs = cpt_rao(ds).transpose("wave_direction", "omega", "radiating_dof").values
    # Same linear system solved two ways: only round-off separates them.
    scale = np.max(np.abs(theirs), axis=1, keepdims=True)
    np.testing.assert_allclose(ours, theirs, rtol=1e-8, atol=1e-8 * scale.max())
    np.testing.assert_allclose(ours, theirs, rtol=1e-8, atol=1e-12)


def test_extra_damping_matrix_matches_capytaine_dissipation(single_box):
    from capytaine.post_pro.rao import rao as cpt_rao

    ds, db = single_box
    b_v = np.diag([1e4, 2e4, 3e5, 4e6, 5e7, 6e6])
    ours = solve_rao(db, extra_damping=b_v).motion
    dofs = ds["radiating_dof"].values
    dissipation = xr.DataArray(b_v, dims=("influenced_dof", "radiating_dof"),
                               coords={"influenced_dof": dofs, "radiating_dof": dofs})
    theirs = cpt_rao(ds, dissipation=dissipation).transpose("wave_direction", "omega", "radiating_dof").values
    np.testing.assert_allclose(ours, theirs, rtol=1e-8, atol=1e-12)


def test_low_frequency_limits(single_box):
    _, db = single_box
    motion = solve_rao(db).motion
    head = int(np.argmin(np.abs(db.heading - np.pi)))
    # The body follows the wave as omega -> 0: heave -> 1 m/m, pitch -> wave slope k [rad/m].
    # At omega = 0.04 rad/s the departures are O(omega^2 (m + A)/C) ~ 1e-3 and O(k L) ~ 1e-2.
    assert abs(motion[head, 0, 2]) == pytest.approx(1.0, abs=3e-3)
    assert abs(motion[head, 1, 2]) == pytest.approx(1.0, abs=1e-2)
    k = wavenumber(db.omega[0])
    assert abs(motion[head, 0, 4]) / k == pytest.approx(1.0, abs=2e-2)
    # Convergence towards the limit: the error shrinks with omega.
    err = np.abs(np.abs(motion[head, :3, 2]) - 1.0)
    assert err[0] < err[1] < err[2]


def _one_dof_db(*, mass, added_mass, stiffness, omega, force):
    """A hand-built database: one body, heave only coupled, no radiation damping."""
    n = 6
    nw = len(omega)
    a = np.zeros((nw, n, n))
    a[:, 2, 2] = added_mass
    for i in (0, 1, 3, 4, 5):
        a[:, i, i] = 1.0
    m = np.eye(n) * mass
    c = np.zeros((n, n))
    c[2, 2] = stiffness
    f = np.zeros((1, nw, n), complex)
    f[0, :, 2] = force
    body = BodyInfo(name="buoy", reference_point=np.zeros(3), center_of_gravity=np.zeros(3),
                    center_of_buoyancy=np.zeros(3), volume=1.0, mass=mass)
    return HydroDB(dof_names=tuple(f"buoy.{d}" for d in ("surge", "sway", "heave", "roll", "pitch", "yaw")),
                   bodies=(body,), omega=np.asarray(omega, float), heading=np.array([0.0]),
                   added_mass=a, radiation_damping=np.zeros((nw, n, n)), excitation_force=f,
                   hydrostatic_stiffness=c, mass_matrix=m)


def _case(damping: dict) -> object:
    hull = {"type": "cylinder", "radius": 1.0, "draft": 1.0}
    raw = {"name": "buoy", "bodies": [{"name": "buoy", "hull": hull, "center_of_gravity": [0, 0, 0],
                                       "radii_of_gyration": [1, 1, 1], "extra_damping": damping}],
           "hydrodynamics": {"omega": [1.0]}}
    return case_from_dict(raw, path=Path("buoy.toml"))


def test_fraction_of_critical_gives_dynamic_amplification():
    m, a, k, zeta = 1000.0, 500.0, 2.0e4, 0.05
    w_n = np.sqrt(k / (m + a))
    omega = np.sort(np.concatenate([np.linspace(0.5, 6.0, 23), [w_n]]))
    db = _one_dof_db(mass=m, added_mass=a, stiffness=k, omega=omega, force=k)
    case = _case({"fraction_of_critical": [0, 0, zeta, 0, 0, 0]})
    b_v = extra_damping(case, db)
    assert b_v[2, 2] == pytest.approx(2 * zeta * np.sqrt(k * (m + a)), rel=1e-10)
    assert np.count_nonzero(b_v) == 1
    x = solve_rao(db, extra_damping=b_v).motion[0, :, 2]
    # Static response F/k = 1; at resonance the amplification of a damped oscillator is 1/(2 zeta).
    j = int(np.argmin(np.abs(omega - w_n)))
    assert abs(x[j]) == pytest.approx(1 / (2 * zeta), rel=1e-9)
    assert np.angle(x[j]) == pytest.approx(np.pi / 2, abs=1e-9)   # velocity in phase with force


def test_natural_frequency_uses_added_mass_at_that_frequency():
    omega = np.linspace(0.2, 3.0, 50)
    a = 800.0 + 400.0 * np.cos(omega)                 # strongly frequency-dependent A(omega)
    w_n = natural_frequency(omega, a, mass=1000.0, stiffness=3000.0)
    assert w_n**2 * (1000.0 + np.interp(w_n, omega, a)) == pytest.approx(3000.0, rel=1e-10)


def test_fraction_of_critical_without_stiffness_is_an_error():
    db = _one_dof_db(mass=1.0, added_mass=1.0, stiffness=1.0, omega=[1.0, 2.0], force=1.0)
    with pytest.raises(CaseError, match=r"bodies\[0\]\.extra_damping\.fraction_of_critical.*surge"):
        extra_damping(_case({"fraction_of_critical": [0.1, 0, 0, 0, 0, 0]}), db)


def test_extra_damping_matrix_is_placed_in_the_body_block():
    db = _one_dof_db(mass=1.0, added_mass=1.0, stiffness=1.0, omega=[1.0, 2.0], force=1.0)
    mat = np.arange(36.0).reshape(6, 6)
    np.testing.assert_array_equal(extra_damping(_case({"matrix": mat.tolist()}), db), mat)


def test_move_motion_is_rigid_body_kinematics():
    x = np.array([0.1, 0.2, 0.3, 0.01, 0.02, 0.03])
    r = np.array([1.0, -2.0, 0.5])
    moved = move_motion(x, np.zeros(3), r)
    np.testing.assert_allclose(moved[:3], x[:3] + np.cross(x[3:], r), rtol=1e-14)
    np.testing.assert_allclose(moved[3:], x[3:], rtol=0)
    np.testing.assert_allclose(move_motion(moved, r, np.zeros(3)), x, rtol=1e-14)


def test_wave_elevation_refuses_probes_without_their_radiated_wave():
    # a database with probes and their diffracted wave but no radiated wave cannot give the
    # elevation of a moving body (it was a TypeError inside einsum)
    omega = np.array([0.5, 1.0])
    db = _one_dof_db(mass=1.0, added_mass=0.5, stiffness=2.0, omega=omega, force=1.0).replace(
        probe_names=("p",), probe_positions=np.zeros((1, 3)),
        diffraction_elevation=np.ones((1, 2, 1), complex))
    with pytest.raises(ValueError, match=r"wave probes .* but no radiated wave \(radiation_elevation\)"):
        wave_elevation(db, np.zeros((1, 2, 6), complex))


def _two_body_roll_db(c44: float, inertia: float, a44: float, omega: np.ndarray) -> HydroDB:
    """Two bodies 20 m apart in y (reference points at y = 0 and 20 m), roll with stiffness c44."""
    n, nw = 12, len(omega)
    a = np.zeros((nw, n, n))
    c = np.zeros((n, n))
    for s in (0, 6):
        for i in range(6):
            a[:, s + i, s + i] = 1.0
        a[:, s + 3, s + 3] = a44
        c[s + 3, s + 3] = c44
    bodies = tuple(BodyInfo(name=nm, reference_point=np.array([0.0, y, 0.0]), center_of_gravity=np.array([0.0, y, 0.0]),
                            center_of_buoyancy=np.array([0.0, y, 0.0]), volume=1.0, mass=1.0)
                   for nm, y in (("a", 0.0), ("b", 20.0)))
    dofs = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    return HydroDB(dof_names=tuple(f"{b}.{d}" for b in "ab" for d in dofs), bodies=bodies,
                   omega=np.asarray(omega, float), heading=np.array([0.0]), added_mass=a,
                   radiation_damping=np.zeros((nw, n, n)), excitation_force=np.zeros((1, nw, n), complex),
                   hydrostatic_stiffness=c, mass_matrix=np.diag([1.0, 1.0, 1.0, inertia, 1.0, 1.0] * 2))


def test_fraction_of_critical_counts_springs_to_the_earth_not_connectors_between_bodies():
    # A stiff heave spring between the bodies at (0, 10, 0) resists relative motion only: the
    # critical damping of each body's roll is that of its own hydrostatics (2 sqrt(c (I + A)));
    # a roll spring from body a to the earth adds to a's restoring stiffness.
    from types import SimpleNamespace

    from simcat.freqdomain.solve import rigid_motion

    c44, inertia, a44, zeta, k_earth = 4.0e8, 2.0e9, 5.0e8, 0.05, 1.0e8
    omega = np.linspace(0.05, 2.0, 80)
    db = _two_body_roll_db(c44, inertia, a44, omega)
    v = np.zeros(12)
    v[[2, 3, 8, 9]] = [1.0, 10.0, -1.0, 10.0]         # heave at (0, 10, 0): body a minus body b
    for name in "ab":
        for j in range(6):
            assert v @ rigid_motion(db, name, j) == pytest.approx(0.0, abs=1e-12)
    k_c = 1.0e12 * np.outer(v, v)
    k_c[3, 3] += k_earth
    conn = SimpleNamespace(dof_names=db.dof_names, mass=np.zeros((12, 12)), stiffness=k_c)
    roll = {"fraction_of_critical": [0, 0, 0, zeta, 0, 0]}
    hull = {"type": "box", "length": 10.0, "beam": 5.0, "draft": 2.0}
    raw = {"name": "pair", "hydrodynamics": {"omega": [1.0]},
           "bodies": [{"name": nm, "hull": hull, "position": [0, y, 0], "center_of_gravity": [0, 0, 0],
                       "radii_of_gyration": [1, 1, 1], "extra_damping": roll} for nm, y in (("a", 0), ("b", 20))]}
    b_v = extra_damping(case_from_dict(raw, path=Path("pair.toml")), db, conn)
    assert b_v[9, 9] == pytest.approx(2 * zeta * np.sqrt(c44 * (inertia + a44)), rel=1e-6)
    assert b_v[3, 3] == pytest.approx(2 * zeta * np.sqrt((c44 + k_earth) * (inertia + a44)), rel=1e-6)
