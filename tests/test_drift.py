"""Mean drift: near-field pressure integration on each body against independent results.

References: the closed form on MacCamy-Fuchs' field for a fixed bottom-mounted cylinder
(:mod:`simcat.hydro.drift_reference`), its short-wave limit (specular reflection), Capytaine's
far-field (momentum) drift of the same problems, the mirror symmetry of a symmetric pair.
Coarse meshes; the measured errors are quoted at each tolerance.
"""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from conftest import shipped_case

from simcat.conventions import omega_from_wavenumber
from simcat.hydro.drift import _fields, drift_operator, far_field_drift, mean_drift
from simcat.hydro.drift_reference import fixed_cylinder_mean_drift

RHO, G = 1025.0, 9.81


def _bottom_mounted_cylinder(panel_size: float, omega: np.ndarray, *, radius: float = 5.0, depth: float = 10.0):
    """Capytaine problems of a vertical cylinder standing on the sea floor (no bottom panels)."""
    import capytaine as cpt

    from simcat.hydro.meshing import PanelMesh, cylinder_mesh

    full = cylinder_mesh(radius=radius, draft=depth, panel_size=panel_size)
    side = PanelMesh(full.vertices, full.faces[np.abs(full.centers[:, 2] + depth) > 1e-6])
    mesh = side.to_capytaine(name="cylinder")
    centres = np.asarray(mesh.faces_centers)
    names = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
    dofs = {f"c__{names[k]}": (np.broadcast_to(np.eye(3)[k], centres.shape).copy() if k < 3
                               else np.cross(np.eye(3)[k - 3], centres)) for k in range(6)}
    body = cpt.FloatingBody(mesh=mesh, dofs=dofs, name="c")
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=w, water_depth=depth)
                for w in omega for d in dofs]
    problems += [cpt.DiffractionProblem(body=body, wave_direction=0.0, omega=w, water_depth=depth) for w in omega]
    solver = cpt.BEMSolver()
    return solver, solver.solve_all(problems), mesh


@pytest.fixture(scope="module")
def bottom_cylinder():
    omega = np.array([0.6, 1.0, 1.4])
    solver, results, mesh = _bottom_mounted_cylinder(1.0, omega)
    op = drift_operator(solver, results, omega=omega, heading=np.array([0.0]),
                        reference_points=np.zeros((1, 3)), rho=RHO, g=G, control_surface=False)
    return omega, op, solver, results, mesh


def test_closed_form_tends_to_specular_reflection_in_short_waves():
    # (2/3) rho g A^2 R for kR -> inf (a wall reflecting each ray); measured 0.665 at kR = 1,
    # 0.644 at kR = 5, 0.659 at kR = 30 (the approach oscillates)
    radius, depth = 1.0, 60.0
    omega = omega_from_wavenumber(np.array([30.0]) / radius, depth)
    value = fixed_cylinder_mean_drift(omega, radius=radius, water_depth=depth)[0] / (RHO * G * radius)
    assert value == pytest.approx(2 / 3, rel=0.03)
    # and long waves are hardly reflected: the drift falls as (kR)^4 or faster
    low = fixed_cylinder_mean_drift(omega_from_wavenumber(np.array([0.05]), depth), radius=radius,
                                    water_depth=depth)[0]
    assert 0 < low / (RHO * G * radius) < 1e-3


def test_panel_velocity_meets_the_boundary_condition(bottom_cylinder):
    """The velocity on the panels (source gradient + sigma n / 2) has the prescribed normal
    component: the jump term's sign and the panel order are right."""
    from capytaine.bem.airy_waves import airy_waves_velocity

    omega, _, solver, results, mesh = bottom_cylinder
    at = [r for r in results if float(r.omega) == omega[1]]
    _, velocity, _ = _fields(solver, at, mesh, np.zeros((0, 3)), mesh.nb_faces)
    normals, centres = np.asarray(mesh.faces_normals), np.asarray(mesh.faces_centers)
    for j, res in enumerate(at):
        v = velocity[:, :, j]
        if not hasattr(res, "radiating_dof"):
            v = v + airy_waves_velocity(centres, res)     # the total field: no flux through the hull
        vn = np.sum(v * normals, axis=1)
        expected = np.asarray(res.boundary_condition)[: mesh.nb_faces] if hasattr(res, "radiating_dof") else 0.0
        assert np.abs(vn - expected).max() <= 1e-8 * max(np.abs(v).max(), 1.0)


def test_fixed_bottom_mounted_cylinder_matches_maccamy_fuchs(bottom_cylinder):
    omega, op, *_ = bottom_cylinder
    reference = fixed_cylinder_mean_drift(omega, radius=5.0, water_depth=10.0)
    near = mean_drift(op, np.zeros((1, omega.size, 6)))[0, :, 0]
    # measured +3.7 %, +3.4 %, +0.4 % on 1 m panels (+2.4, +2.2, 0.0 % on 0.6 m panels)
    np.testing.assert_allclose(near, reference, rtol=0.05)
    # Capytaine's far field agrees where kh is not small (kh = 2.06 at 1.4 rad/s: -1.0 %); in
    # shallower water it falls short (-17 % at kh = 1.2, -50 % at kh = 0.65): NaN there
    far = far_field_drift(op, np.zeros((1, omega.size, 6)), omega=omega, heading=np.array([0.0]),
                          water_depth=10.0, rho=RHO, g=G)[0, :, 0]
    assert far[2] == pytest.approx(reference[2], rel=0.02)
    assert np.isnan(far[:2]).all()
    raw = far_field_drift(op, np.zeros((1, omega.size, 6)), omega=omega, heading=np.array([0.0]),
                          water_depth=10.0, rho=RHO, g=G, kh_limit=False)[0, :, 0]
    assert raw[2] == far[2]
    assert raw[0] < 0.7 * reference[0]           # what the limit keeps out: -50 % at kh = 0.65


def _cylinders_case(panel_size: float, omega: list[float], positions: list[float], headings: list[float],
                    reference_point=None):
    bodies = []
    for i, y in enumerate(positions):
        b = {"name": f"c{i + 1}", "hull": {"type": "cylinder", "radius": 4.0, "draft": 3.0},
             "position": [0.0, y, 0.0], "center_of_gravity": [0.0, 0.0, -1.0],
             "radii_of_gyration": [2.5, 2.5, 3.0]}
        if reference_point is not None:
            b["reference_point"] = reference_point
        bodies.append(b)
    return shipped_case("catamaran_tow", {}, environment={"water_depth": "infinite"},
                        mesh={"panel_size": panel_size, "symmetry": True},
                        hydrodynamics={"omega": omega, "headings": headings, "mean_drift": True,
                                       "infinite_frequency": False},
                        bodies=bodies, groups=[],
                        configurations=[{"name": "all", "members": [b["name"] for b in bodies]}])


def _solve(case):
    from simcat.freqdomain.solve import solve_rao
    from simcat.hydro.bem import solve_case

    db = solve_case(case)
    return db, solve_rao(db)


def _total_about_origin(db, drift: np.ndarray) -> np.ndarray:
    """Sum over bodies of surge, sway and yaw (about the global z axis)."""
    total = np.zeros(drift.shape[:2] + (3,))
    for i, b in enumerate(db.bodies):
        f = drift[:, :, 6 * i:6 * i + 6]
        x, y = b.reference_point[:2]
        total[..., 0] += f[..., 0]
        total[..., 1] += f[..., 1]
        total[..., 2] += f[..., 5] + x * f[..., 1] - y * f[..., 0]
    return total


def test_single_floating_cylinder_near_field_equals_far_field():
    db, rao = _solve(_cylinders_case(1.5, [1.2, 1.6], [0.0], [180.0, 135.0]))
    near, far = rao.mean_drift_pressure, rao.mean_drift_far_field
    assert near.shape == (2, 2, 6)
    scale = np.abs(far[..., :2]).max()
    # free floating (heave resonance near 1.4 rad/s: the motion terms matter); measured <= 3.1 %
    np.testing.assert_allclose(near[..., :2], far[..., :2], atol=0.05 * scale)
    # and fixed: the wave terms alone, measured <= 2.5 %
    fixed = np.zeros_like(rao.motion)
    np.testing.assert_allclose(mean_drift(db.drift, fixed)[..., :2],
                               far_field_drift(db.drift, fixed, omega=db.omega, heading=db.heading,
                                               water_depth=db.water_depth, rho=RHO, g=G)[..., :2],
                               atol=0.05 * scale)
    # the waves push the body along their direction of travel (180 deg: towards -x)
    assert np.all(near[0, :, 0] < 0)


@pytest.fixture(scope="module")
def two_cylinders():
    return {ps: _solve(_cylinders_case(ps, [1.1, 1.7, 2.2], [-7.0, 7.0], [180.0, 135.0, 90.0]))
            for ps in (1.5, 0.9)}


def test_sum_over_bodies_equals_far_field(two_cylinders):
    """The sum rule: surge, sway and yaw of the two bodies together equal the momentum flux.

    Measured max |near - far| / max |far| per heading (yaw scaled by the 7 m half spacing):
    6.0 %, 9.1 %, 4.2 % (1.5 m panels), 7.8 %, 5.5 %, 6.8 % (0.9 m)."""
    for ps, (db, rao) in two_cylinders.items():
        total = _total_about_origin(db, rao.mean_drift_pressure)
        far = rao.mean_drift_far_field
        for m in range(len(db.heading)):
            scale = np.abs(far[m, :, :2]).max()
            err = np.abs(total[m] - far[m]) / (scale * np.array([1.0, 1.0, 7.0]))
            assert err.max() < 0.10, (ps, m, err)


def test_control_surface_sum_equals_far_field(two_cylinders):
    """The control surfaces around each cylinder: their sum meets the far field closer than
    the hull pressure integration. Measured max error over the headings (surge, sway; yaw scaled
    by 7 m): 0.21 % on 1.5 m panels and on 0.9 m alike (the surfaces' Gauss rule does not follow
    the hull's panels; the panel rule before issue 31 gave 2.9, 2.8, 1.9 % and 1.7, 1.5, 1.1 %,
    its own quadrature error; pressure integration: 5.9, 9.1, 4.2 % and 7.8, 5.5, 6.8 %)."""
    worst = {}
    for ps, (db, rao) in two_cylinders.items():
        total = _total_about_origin(db, rao.mean_drift_control_surface)
        far = rao.mean_drift_far_field
        worst[ps] = 0.0
        for m in range(len(db.heading)):
            scale = np.abs(far[m, :, :2]).max()
            err = np.abs(total[m] - far[m]) / (scale * np.array([1.0, 1.0, 7.0]))
            assert err.max() < 0.005, (ps, m, err)
            worst[ps] = max(worst[ps], err.max())
    # the two meshes' sums agree: what is left is not the surfaces' quadrature
    assert abs(worst[0.9] - worst[1.5]) < 0.001


def test_default_drift_is_the_control_surface_with_the_spread_as_uncertainty(two_cylinders):
    """rao/mean_drift: the control surface on all six DOFs of the wall-sided cylinders (heave,
    roll and pitch with the free surface inside it), the spread |CS - PI| stored beside it."""
    db, rao = two_cylinders[0.9]
    assert np.isfinite(rao.mean_drift_control_surface).all()
    np.testing.assert_array_equal(rao.mean_drift, rao.mean_drift_control_surface)
    np.testing.assert_allclose(rao.mean_drift_spread, np.abs(rao.mean_drift_control_surface - rao.mean_drift_pressure))
    assert rao.mean_drift_method == ("control_surface",) * 12


def test_rao_stage_reports_the_spread(two_cylinders):
    from simcat.app.freqstage import drift_summary

    _, rao = two_cylinders[0.9]
    share = 100 * np.abs(rao.mean_drift_control_surface - rao.mean_drift_pressure).max() \
        / np.abs(rao.mean_drift_control_surface).max()
    text = drift_summary(rao)
    assert "control surface on 12 of 12 DOFs" in text
    assert f"{share:.3g} %" in text


def test_time_domain_takes_the_default_drift(two_cylinders):
    """Newman's drift of the time domain is built on rao/mean_drift (the same one answer)."""
    from simcat.timedomain.system import CoupledSystem

    db, rao = two_cylinders[1.5]
    system = CoupledSystem(db=db, connectors=None, extra_damping=np.zeros((db.n_dof, db.n_dof)), model=None)
    np.testing.assert_array_equal(system.mean_drift(), rao.mean_drift)


def test_control_surface_holds_for_any_motion():
    """Momentum flux holds for any prescribed motion, not only the RAO: heave alone, sway and
    heave, all six against the far field of the same motion (measured <= 3.6 % of the
    largest). The hull pressure integration is much worse with heave (-29 %, -50 % heave
    alone; +386 % all six at 1 rad/s, where the drift is small)."""
    db, rao = _solve(_cylinders_case(2.0, [1.0, 1.2], [0.0], [90.0]))
    for keep in ([2], [1, 2], [0, 1, 2, 3, 4, 5]):
        x = np.zeros_like(rao.motion)
        x[..., keep] = rao.motion[..., keep]
        cs = mean_drift(db.drift, x, method="control_surface")[0, :, 1]
        far = far_field_drift(db.drift, x, omega=db.omega, heading=db.heading, water_depth=np.inf,
                              rho=RHO, g=G)[0, :, 1]
        np.testing.assert_allclose(cs, far, atol=0.04 * np.abs(far).max())


def test_mirror_pair_splits_the_drift_symmetrically(two_cylinders):
    """Two equal cylinders at y = -7 and +7 m in head seas: equal surge, opposite sway and yaw;
    in beam seas the weather body (y = -7 m) is pushed harder than the lee one.

    The mesh and the RAOs are mirror images to round-off; the panel fields are not quite (the
    Green function's panel integrals of mirrored panels differ in their last digits, measured
    1.4e-4 of the fixed-body drift): tolerance 1e-3 of the wave terms' drift."""
    db, rao = two_cylinders[1.5]
    d = rao.mean_drift_pressure
    head = 0
    scale = np.abs(mean_drift(db.drift, np.zeros_like(rao.motion))[head]).max()
    np.testing.assert_allclose(d[head, :, 0], d[head, :, 6], atol=1e-3 * scale)
    np.testing.assert_allclose(d[head, :, 1], -d[head, :, 7], atol=1e-3 * scale)
    np.testing.assert_allclose(d[head, :, 5], -d[head, :, 11], atol=1e-3 * scale * 4.0)
    beam = 2
    assert np.all(d[beam, 1:, 1] > d[beam, 1:, 7])


def test_drift_force_does_not_depend_on_the_reference_point():
    """The same physical body with its DOFs about another point: the RAOs change, the
    horizontal force does not, the moment moves by r x F. The body turns about its reference
    point (the convention of the heave, roll and pitch rows), so about A it stands H d higher
    than about B (d = B - A, H = (alpha x)^2 / 2): the buoyancy of that second-order
    translation, -rho g A_w <(H d)_z> at the waterplane's centre and <H d> x F0, is the whole
    difference."""
    a_db, a = _solve(_cylinders_case(2.0, [1.3], [0.0], [150.0]))
    b_db, b = _solve(_cylinders_case(2.0, [1.3], [0.0], [150.0], reference_point=[1.5, -2.0, 0.5]))
    fa, fb = a.mean_drift_pressure[0, 0], b.mean_drift_pressure[0, 0]
    scale = np.abs(fa[:3]).max()
    point_a, point_b = a_db.bodies[0].reference_point, b_db.bodies[0].reference_point
    r = point_b - point_a
    alpha = a.motion[0, 0, 3:6]
    h_d = (np.real(alpha * np.vdot(alpha, r)) - np.vdot(alpha, alpha).real * r) / 4     # <H d>
    lift = -a_db.hydrostatic_stiffness[2, 2] * h_d[2]          # rho g A_w = C33
    buoyancy = np.array([0.0, 0.0, a_db.mass_matrix[0, 0] * G])  # floating: weight = buoyancy
    waterplane = np.array([0.0, 0.0, 0.0])                      # the cylinder's axis
    fa_as_b = fa[:3] - np.array([0.0, 0.0, lift])
    np.testing.assert_allclose(fb[:3], fa_as_b, atol=1e-6 * scale)
    assert abs(lift) > 1e-3 * scale                              # the convention matters here
    m_a_as_b = fa[3:] - np.cross(h_d, buoyancy) - np.cross(waterplane - point_a, [0.0, 0.0, lift])
    # M_b = M_a - r x F (moments about the new point)
    np.testing.assert_allclose(fb[3:], m_a_as_b - np.cross(r, fa_as_b), atol=1e-6 * scale * 10)


def test_operator_is_hermitian_and_survives_the_results_file(tmp_path, two_cylinders):
    from simcat.app.results.hydro import read_hydrodb, write_hydrodb
    from simcat.app.results.rao import read_rao, write_rao

    db, rao = two_cylinders[1.5]
    q = db.drift.quadratic
    np.testing.assert_allclose(q, np.conj(np.swapaxes(q, -1, -2)), atol=1e-12 * np.abs(q).max())
    path = tmp_path / "r.h5"
    with h5py.File(path, "w") as f:
        write_hydrodb(f, db)
        write_rao(f, rao)
    with h5py.File(path, "r") as f:
        back, back_rao = read_hydrodb(f), read_rao(f)
        assert "kh < 2" in f["rao/mean_drift_far_field"].attrs["nan_reason"]
        assert "wall-sided" in f["rao/mean_drift_control_surface"].attrs["nan_reason"]
        assert list(f["rao/mean_drift"].attrs["method"]) == ["control_surface"] * 12
    np.testing.assert_array_equal(back.drift.quadratic, q)
    for key in ("mean_drift", "mean_drift_pressure", "mean_drift_spread", "mean_drift_control_surface"):
        np.testing.assert_array_equal(getattr(back_rao, key), getattr(rao, key))
    assert back_rao.mean_drift_method == rao.mean_drift_method
    np.testing.assert_array_equal(back_rao.mean_drift_far_field, rao.mean_drift_far_field)


def test_drift_files_round_trip(tmp_path, two_cylinders):
    """WAMIT .7/.8/.9 and BEMIO mean_drift datasets written by `simcat export` read back."""
    from simcat.app.export import export_results
    from simcat.app.results.hydro import write_hydrodb
    from simcat.app.results.rao import write_rao
    from simcat.io.drift import read_bemio_drift, read_wamit_drift

    db, rao = two_cylinders[1.5]
    db = db.replace(added_mass_inf=db.added_mass[-1])     # BEMIO needs one; its value is not tested
    results = tmp_path / "case" / "results.h5"
    results.parent.mkdir()
    with h5py.File(results, "w") as f:
        write_hydrodb(f, db)
        write_rao(f, rao)
    files = export_results(results, "wamit", tmp_path / "wamit")
    names = {p.name for p in files}
    assert {"case.7", "case.8", "case.9"} <= names
    omega, heading, modes, drift = read_wamit_drift(tmp_path / "wamit" / "case.9", rho=db.rho, g=db.g)
    np.testing.assert_allclose(omega, db.omega, rtol=1e-6)
    np.testing.assert_allclose(np.mod(heading, 2 * np.pi), np.mod(db.heading, 2 * np.pi), atol=1e-6)
    np.testing.assert_array_equal(modes, np.arange(1, 13))
    # 7 significant digits in the file
    pi = rao.mean_drift_pressure     # .9 is the pressure integration, not the default drift
    np.testing.assert_allclose(drift, pi, rtol=1e-6, atol=1e-6 * np.abs(pi).max())
    _, _, modes8, far = read_wamit_drift(tmp_path / "wamit" / "case.8", rho=db.rho, g=db.g)
    np.testing.assert_array_equal(modes8, [1, 2, 6])
    np.testing.assert_allclose(far, rao.mean_drift_far_field, rtol=1e-6,
                               atol=1e-6 * np.abs(rao.mean_drift_far_field).max())
    [h5] = export_results(results, "bemio", tmp_path / "bemio")
    with h5py.File(h5, "r") as f:
        assert f["body1/hydro_coeffs/mean_drift/pressure_integration/val"].shape == (6, 3, 3)
        assert "momentum_conservation" not in f["body1/hydro_coeffs/mean_drift"]   # two bodies
    back = read_bemio_drift(h5)
    np.testing.assert_allclose(back["pressure"], rao.mean_drift_pressure, rtol=1e-12)
    np.testing.assert_allclose(back["control_surface"], rao.mean_drift_control_surface, rtol=1e-12)


def test_drift_with_wave_probes_loads():
    """Wave probes (or a gap lid) send the BEM to the lid / probe path, which keeps the sources
    the drift needs (simcat.hydro.drift_direct; its physics in tests/test_drift_compose.py):
    the case loads with the drift on (it was refused before)."""
    case = shipped_case("catamaran_tow", {}, environment={"water_depth": "infinite"},
                        mesh={"panel_size": 2.0}, hydrodynamics={"omega": [1.0], "mean_drift": True},
                        bodies=[{"name": "c1", "hull": {"type": "cylinder", "radius": 4.0, "draft": 3.0},
                                 "center_of_gravity": [0.0, 0.0, -1.0],
                                 "radii_of_gyration": [2.5, 2.5, 3.0]}],
                        groups=[], configurations=[{"name": "all", "members": ["c1"]}],
                        wave_probes=[{"position": [10.0, 0.0]}])
    assert case.hydrodynamics.mean_drift and len(case.wave_probes) == 1


def _floating_hemisphere(resolution: int, omega: float, heading: float, reference_point: np.ndarray):
    """Drift operator of a floating hemisphere (radius 4 m, deep water): a hull without a sharp
    bilge, so the pressure integration converges like the panels (O(h))."""
    import capytaine as cpt

    mesh = cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(resolution, resolution)).immersed_part()
    centres = np.asarray(mesh.faces_centers)
    names = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
    dofs = {f"h__{names[k]}": (np.broadcast_to(np.eye(3)[k], centres.shape).copy() if k < 3
                               else np.cross(np.eye(3)[k - 3], centres - reference_point)) for k in range(6)}
    body = cpt.FloatingBody(mesh=mesh, dofs=dofs, name="h")
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=omega) for d in dofs]
    problems.append(cpt.DiffractionProblem(body=body, wave_direction=heading, omega=omega))
    solver = cpt.BEMSolver()
    return drift_operator(solver, solver.solve_all(problems, keep_details=True), omega=np.array([omega]),
                          heading=np.array([heading]), reference_points=reference_point[None], rho=RHO, g=G,
                          control_surface=False)


def test_pressure_integration_with_heave_roll_pitch_yaw_converges_to_the_far_field():
    """Prescribed heave, roll, pitch and all six motions (rotations about a point off the axis,
    waves at 30 deg): surge, sway and yaw about the origin against the far field of the same
    motion. Without the hydrostatic second-order terms (H F0, X x (alpha x F0), H M0 and the
    second-order displacement H a: :func:`simcat.hydro.drift._static_quadratic`) all six was
    off by 115 / 120 % (yaw) and did not converge. Measured max |near - far| / max |far| (yaw
    scaled by the 4 m radius) on 72 / 350 panels: heave 13.7 / 6.8 %, roll 11.9 / 4.7 %,
    pitch 3.7 / 2.1 %, all six 7.1 / 3.2 % (the O(h) rate)."""
    omega, heading, ref = 1.0, np.deg2rad(30.0), np.array([0.5, 0.3, -1.0])
    rng = np.random.default_rng(1)
    motions = {"heave": np.eye(6)[2], "roll": 0.25 * np.eye(6)[3], "pitch": 0.25 * np.eye(6)[4],
               "all six": (rng.normal(size=6) + 1j * rng.normal(size=6)) * np.array([1, 1, 1, .25, .25, .25])}
    tolerance = {12: {"heave": 0.16, "roll": 0.14, "pitch": 0.05, "all six": 0.09},
                 25: {"heave": 0.08, "roll": 0.06, "pitch": 0.03, "all six": 0.045}}
    errors = {}
    for resolution in (12, 25):
        op = _floating_hemisphere(resolution, omega, heading, ref)
        for name, X in motions.items():
            x = np.asarray(X, dtype=complex)[None, None, :]
            f = mean_drift(op, x)[0, 0]
            near = np.array([f[0], f[1], f[5] + ref[0] * f[1] - ref[1] * f[0]])
            far = far_field_drift(op, x, omega=np.array([omega]), heading=np.array([heading]),
                                  water_depth=np.inf, rho=RHO, g=G)[0, 0]
            errors[resolution, name] = (np.abs(near - far) / np.array([1.0, 1.0, 4.0])).max() / np.abs(far[:2]).max()
            assert errors[resolution, name] < tolerance[resolution][name], (resolution, name, errors)
    for name in motions:
        assert errors[25, name] < errors[12, name], (name, errors)
