"""Mean drift in heave, roll and pitch, the default drift and its spread, the far field's limit.

References: the exact hydrostatic force and moment on a sphere moved rigidly through still water
(Archimedes on the spherical cap below z = 0, averaged over a cycle), which the second-order
hydrostatic and rotation terms of the pressure integration must reproduce on every DOF.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from simcat.hydro.drift import _displacement, _pinkster, _static_quadratic, _waterline

RHO, G = 1025.0, 9.81


def _cross_matrix(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _sphere_exact_mean(X: np.ndarray, ref: np.ndarray, radius: float, eps: float = 1e-3) -> np.ndarray:
    """Mean second-order hydrostatic force and moment (about ref) per unit motion amplitude
    squared on a sphere centred at the origin, moved by X (6,) complex about ``ref``."""
    t = np.linspace(0.0, 2 * np.pi, 96, endpoint=False)
    out = []
    for s in t:
        x = eps * np.real(X * np.exp(-1j * s))
        c = ref + x[:3] + expm(_cross_matrix(x[3:])) @ (-ref)        # the centre's position
        h = radius - c[2]                                              # cap height below z = 0
        volume = np.pi * h ** 2 * (3 * radius - h) / 3
        force = RHO * G * volume * np.array([0.0, 0.0, 1.0])
        moment = np.cross(np.array([c[0], c[1], 0.0]) - ref, force)
        out.append(np.concatenate([force, moment]))
    static = RHO * G * 2 * np.pi * radius ** 3 / 3
    mean = np.mean(out, axis=0) - np.concatenate([[0, 0, static], np.cross(-ref * [1, 1, 0], [0, 0, static])])
    return mean / eps ** 2


def _static_form(mesh, ref: np.ndarray) -> np.ndarray:
    """Q (6, 7, 7) of the pressure integration with no fluid motion (still water: the
    hydrostatic parts of terms I, IV and the second-order terms V)."""
    centres, normals = np.asarray(mesh.faces_centers), np.asarray(mesh.faces_normals)
    areas = np.asarray(mesh.faces_areas)
    owner = np.zeros(len(centres), dtype=int)
    wl_face, wl_mid, wl_len = _waterline(mesh)
    arm, wl_arm = centres - ref, wl_mid - ref
    gen = np.concatenate([normals, np.cross(arm, normals)], axis=1)
    wl_gen = np.concatenate([normals[wl_face], np.cross(wl_arm, normals[wl_face])], axis=1)
    zero = np.zeros((len(centres), 7), dtype=complex)
    q = _pinkster(zero, np.zeros((len(centres), 3, 7), dtype=complex), np.zeros((len(wl_mid), 7), dtype=complex),
                  _displacement(owner, arm, 6), _displacement(owner[wl_face], wl_arm, 6), owner,
                  owner[wl_face], gen, wl_gen, normals, areas, wl_len, omega=1.0, rho=RHO, g=G)
    return q + _static_quadratic(owner, arm, centres[:, 2], normals, areas, 6, rho=RHO, g=G)


@pytest.mark.parametrize("ref", [np.array([0.5, 0.3, -1.0]), np.zeros(3)])
def test_still_water_terms_give_archimedes_on_a_moving_sphere(ref):
    """All six rows of the hydrostatic and rotation terms against the exact buoyancy of the
    displaced sphere (R = 4 m; random complex motion, rotations about ``ref``). Without the
    heave/roll/pitch rows of the second-order terms the heave row is off by O(1) (5e5 against
    9e4 N/m^2 here). Measured worst error relative to the largest component on 288 / 1250 / 5000
    panels: 8.7 / 4.3 / 2.1 % about the off-axis point, 8.0 / 3.8 / 1.9 % about the centre
    (O(h), the faceted waterline)."""
    import capytaine as cpt

    radius = 4.0
    rng = np.random.default_rng(3)
    X = (rng.normal(size=6) + 1j * rng.normal(size=6)) * np.array([1, 1, 1, 0.25, 0.25, 0.25])
    exact = _sphere_exact_mean(X, ref, radius)
    errors = []
    for n in (24, 50):
        mesh = cpt.mesh_sphere(radius=radius, center=(0, 0, 0), resolution=(n, n)).immersed_part()
        q = _static_form(mesh, ref)
        x = np.concatenate([[0.0], X])
        form = np.einsum("a,iac,c->i", x.conj(), q, x).real
        errors.append(np.abs(form - exact).max() / np.abs(exact).max())
    assert errors[1] < 0.05, (errors, exact)
    assert errors[1] < 0.6 * errors[0], errors        # O(h): halves with h


def _cylinder_exact_mean(X: np.ndarray, ref: np.ndarray, radius: float, draft: float,
                         eps: float = 1e-3) -> np.ndarray:
    """Mean second-order hydrostatic force and moment (about ref) per unit motion amplitude
    squared on a vertical circular cylinder (walls above the waterline), moved by X (6,) about
    ``ref``. A cylinder cut by its bottom and by the water plane z' = h0 + a x' + b y' (body
    axes, origin at the bottom centre) holds V = pi R^2 h0, first moments (a, b) pi R^4 / 4 and
    (pi R^2 h0^2 + (a^2 + b^2) pi R^4 / 4) / 2 along the axis: exact for any tilt."""
    area, inertia = np.pi * radius ** 2, np.pi * radius ** 4 / 4
    bottom = np.array([0.0, 0.0, -draft])
    out = []
    for s in np.linspace(0.0, 2 * np.pi, 96, endpoint=False):
        x = eps * np.real(X * np.exp(-1j * s))
        rot = expm(_cross_matrix(x[3:]))
        c = ref + x[:3] + rot @ (bottom - ref)                          # the bottom centre
        u = rot.T @ np.array([0.0, 0.0, 1.0])                           # e_z in body axes
        h0, a, b = -c[2] / u[2], -u[0] / u[2], -u[1] / u[2]
        volume = area * h0
        centroid = np.array([a * inertia, b * inertia, 0.5 * (area * h0 ** 2 + (a * a + b * b) * inertia)]) / volume
        force = RHO * G * volume * np.array([0.0, 0.0, 1.0])
        out.append(np.concatenate([force, np.cross(c + rot @ centroid - ref, force)]))
    f0 = RHO * G * area * draft * np.array([0.0, 0.0, 1.0])
    still = np.concatenate([f0, np.cross(np.array([0.0, 0.0, -draft / 2]) - ref, f0)])
    return (np.mean(out, axis=0) - still) / eps ** 2


@pytest.mark.parametrize("ref", [np.array([0.0, 0.0, -1.5]), np.array([0.5, 0.3, -1.0])])
@pytest.mark.parametrize("motion", ["heave and pitch", "all six"])
def test_still_water_terms_give_archimedes_on_a_moving_cylinder(ref, motion):
    """The sharp-bilged hull of the pitch-resonance case (R = 4 m, T = 3 m): all six rows of the
    hydrostatic and rotation terms (the products of heave and pitch among them) against the
    exact buoyancy of the moved cylinder. These terms are shared by both methods' heave, roll
    and pitch (the control surface adds the hull's still-water part), so PI - CS cannot test
    them. Measured worst error relative to the largest component on 128 / 512 / 2048 panels:
    2.6-2.8 / 0.64-0.71 / 0.16-0.18 %, O(h^2) (the polygon's area); a missing or wrong product
    would stay at O(1)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
    from drift_sharp_edges import ring_cylinder

    rng = np.random.default_rng(3)
    X = (np.array([0, 0, 1.0, 0, 0.25 * np.exp(0.6j), 0]) if motion == "heave and pitch"
         else (rng.normal(size=6) + 1j * rng.normal(size=6)) * np.array([1, 1, 1, 0.25, 0.25, 0.25]))
    exact = _cylinder_exact_mean(X, ref, 4.0, 3.0)
    errors = []
    for m in (1, 2):
        q = _static_form(ring_cylinder(4.0, 3.0, 16 * m, 4 * m, graded=True), ref)
        x = np.concatenate([[0.0], X])
        errors.append(np.abs(np.einsum("a,iac,c->i", x.conj(), q, x).real - exact).max() / np.abs(exact).max())
    assert errors[1] < 0.01, (errors, exact)
    assert errors[1] < 0.35 * errors[0], errors        # O(h^2): a quarter with h


def test_design_drift_falls_back_per_body_and_dof():
    """Body 1 with a control surface (surge, sway, yaw), body 2 without (all NaN): the drift is
    the control surface where it is finite, the pressure integration elsewhere; the spread
    |CS - PI| only where both exist."""
    from simcat.hydro.drift import design_drift

    rng = np.random.default_rng(0)
    pressure = rng.normal(size=(2, 3, 12))
    surface = rng.normal(size=(2, 3, 12))
    surface[..., [2, 3, 4]] = np.nan
    surface[..., 6:] = np.nan
    drift, spread, method = design_drift(pressure, surface)
    cs = [0, 1, 5]
    np.testing.assert_array_equal(drift[..., cs], surface[..., cs])
    others = [k for k in range(12) if k not in cs]
    np.testing.assert_array_equal(drift[..., others], pressure[..., others])
    np.testing.assert_array_equal(spread[..., cs], np.abs(surface - pressure)[..., cs])
    assert np.isnan(spread[..., others]).all()
    assert [k for k, m in enumerate(method) if m == "control_surface"] == cs
    # without control surfaces at all: the pressure integration, no spread
    drift, spread, method = design_drift(pressure, None)
    np.testing.assert_array_equal(drift, pressure)
    assert np.isnan(spread).all() and set(method) == {"pressure_integration"}


def test_far_field_limit_and_its_export(tmp_path):
    """far_field_valid: kh >= 2 (deep water always); the .8 export leaves NaN frequencies out."""
    from simcat.conventions import omega_from_wavenumber
    from simcat.hydro.drift import FAR_FIELD_KH, far_field_valid
    from simcat.io.drift import read_wamit_drift, write_wamit_drift

    depth = 10.0
    omega = omega_from_wavenumber(np.array([0.9, 1.1]) * FAR_FIELD_KH / depth, depth)
    np.testing.assert_array_equal(far_field_valid(omega, depth, g=G), [False, True])
    assert far_field_valid(omega, np.inf, g=G).all()
    far = np.array([[[np.nan] * 3, [1e3, 2e3, 3e3]]])
    write_wamit_drift(tmp_path, "run", omega=omega, heading=np.array([0.0]), drift={"far_field": far},
                      rho=RHO, g=G)
    w, _, modes, back = read_wamit_drift(tmp_path / "run.8", rho=RHO, g=G)
    np.testing.assert_allclose(w, omega[1:], rtol=1e-6)
    np.testing.assert_allclose(back[0, 0], far[0, 1], rtol=1e-6)


def test_centre_of_gravity_transform_keeps_nan_to_its_own_dofs():
    """Moving the drift to G (BEMIO): the control surface's NaN heave, roll and pitch do not
    spread into surge, sway and yaw; a moment that needs the NaN force is NaN."""
    from simcat.io.formats import _apply_nan_safe

    d = np.array([1.0, -2.0, 0.5, 0.0, 0.0, 0.0])
    p = np.eye(6)                          # F P with P the point transform: M_G = M - d x F
    p[:3, 3:] = -_cross_matrix(d).T
    values = np.array([[[10.0, 20.0, np.nan, np.nan, np.nan, 5.0]]])
    out = _apply_nan_safe(values, p)
    expected_yaw = 5.0 - (d[0] * 20.0 - d[1] * 10.0)
    np.testing.assert_allclose(out[0, 0, [0, 1]], [10.0, 20.0])
    assert out[0, 0, 5] == pytest.approx(expected_yaw)
    assert np.isnan(out[0, 0, 2:5]).all()


@pytest.fixture(scope="module")
def free_hemisphere():
    import sys
    from pathlib import Path

    import capytaine as cpt

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
    import drift_convergence

    drift_convergence.OMEGA = np.array([0.6, 1.0])
    mesh = cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(24, 24)).immersed_part()
    return drift_convergence.free_floating(mesh)


def test_control_surface_heave_meets_the_pressure_integration(free_hemisphere):
    """Freely floating hemisphere R = 4 m, 288 panels, head waves: the heave drift by the
    complete momentum balance (flux, free surface inside, moving waterline, displaced volume)
    against the hull pressure integration, two independent field integrals. Measured: all
    motions 8.009 / 8.026 and 18.645 / 18.738 kN/m^2 (0.2, 0.5 %), the fixed body -6.06 /
    -5.81 and -15.72 / -15.46 (4.3, 1.7 %), heave alone -2.34 / -2.29 and -2.55 / -2.61."""
    from simcat.hydro.drift import mean_drift

    op, motion = free_hemisphere
    pi = mean_drift(op, motion)[0, :, 2]
    cs = mean_drift(op, motion, method="control_surface")[0, :, 2]
    np.testing.assert_allclose(cs, pi, rtol=0.015)
    fixed = np.zeros_like(motion)
    np.testing.assert_allclose(mean_drift(op, fixed, method="control_surface")[0, :, 2],
                               mean_drift(op, fixed)[0, :, 2], rtol=0.05)
    heave = np.zeros_like(motion)
    heave[..., 2] = motion[..., 2]
    np.testing.assert_allclose(mean_drift(op, heave, method="control_surface")[0, :, 2],
                               mean_drift(op, heave)[0, :, 2], atol=0.05 * np.abs(pi).max())


@pytest.mark.slow
def test_cylinder_pitch_resonance_methods_meet_at_first_order(monkeypatch):
    """Freely floating truncated cylinder (R = 4 m, T = 3 m, panels graded to the bilge) at its
    pitch resonance (1.5 rad/s, pitch RAO 7.4 k rad/m): the difference d = PI - CS of the two
    methods (the same first-order solution) in surge, heave and pitch falls by a factor of at
    least 1.6 from 128 to 512 panels (measured 2.06 / 1.87 / 1.88; 1.84 / 2.11 / 2.18 from 512 to
    2048, validation/drift_convergence.py): a first-order error that vanishes halves. A term
    missing from either method would leave d at a constant; one of 8 % of the control surface's
    pitch drift or more would bring the factor below 1.6 here (two meshes cannot see smaller)."""
    import sys
    from pathlib import Path

    from simcat.hydro.drift import mean_drift

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
    import drift_convergence
    from drift_sharp_edges import ring_cylinder

    monkeypatch.setattr(drift_convergence, "OMEGA", np.array([1.5]))
    d = []
    for m in (1, 2):
        op, motion = drift_convergence.free_floating(ring_cylinder(4.0, 3.0, 16 * m, 4 * m, graded=True))
        d.append((mean_drift(op, motion) - mean_drift(op, motion, method="control_surface"))[0, 0, [0, 2, 4]])
    ratio = d[0] / d[1]
    assert np.all(ratio >= 1.6), ratio
