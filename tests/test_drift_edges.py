"""The edge-aware quadrature of the drift's velocity terms and the graded hull meshes.

References: the exact integrals of a + b r^s over the panel next to an edge (closed form), the
edge count of a box mesh counted by hand, the box's and the cylinder's exact wetted areas, and
the far field of a fixed barge (the pressure integration on graded panels against uniform ones).
"""

from __future__ import annotations

import numpy as np
import pytest

from simcat.hydro.drift_edges import edge_rule, panel_average, squared_velocity
from simcat.hydro.meshing import box_mesh, cylinder_mesh, spacing, symmetric_half


def _rule_of(mesh):
    cm = mesh.to_capytaine(name="m")
    c, n, a = (np.asarray(x) for x in (cm.faces_centers, cm.faces_normals, cm.faces_areas))
    return edge_rule(np.asarray(cm.vertices), np.asarray(cm.faces), c, n, a), c, n, a


def test_box_edges_are_the_bilges_and_corners_not_the_waterline():
    """20 x 10 x 3 m box, 1 m panels (nx, ny, nz = 20, 10, 3): the rule's panels are the rows
    along the four bilges (bottom and side, corners left out: 2 (nx - 2) + 2 (ny - 2) each
    side of the bilge) and along the four vertical corners (each face, the keel's corner panel
    left out: 8 (nz - 1)); no waterline edge; exponent -1/3 (right-angle edges)."""
    rule, c, n, _ = _rule_of(box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=1.0))
    nx, ny, nz = 20, 10, 3
    assert len(rule) == 2 * (2 * (nx - 2) + 2 * (ny - 2)) + 8 * (nz - 1)
    np.testing.assert_allclose(rule.exponent, -1.0 / 3.0, atol=1e-12)
    # every panel of the rule touches a keel edge or a vertical corner, and its sample G is
    # its neighbour inward
    first, second = c[rule.first], c[rule.samples[:, 1]]
    near_keel = np.isclose(first[:, 2], -3.0) | np.isclose(first[:, 2], -2.5)
    near_corner = (np.isclose(np.abs(first[:, 0]), 9.5) | np.isclose(np.abs(first[:, 0]), 10.0)) & \
        (np.isclose(np.abs(first[:, 1]), 4.5) | np.isclose(np.abs(first[:, 1]), 5.0))
    assert np.all(near_keel | near_corner)
    np.testing.assert_allclose(np.linalg.norm(second - first, axis=1), 1.0, atol=1e-9)


def test_smooth_hull_has_no_edge_panels():
    """A faceted sphere (30 deg between neighbouring normals) has no sharp edge."""
    import capytaine as cpt

    mesh = cpt.mesh_sphere(radius=4.0, center=(0, 0, 0), resolution=(12, 12)).immersed_part()
    rule = edge_rule(np.asarray(mesh.vertices), np.asarray(mesh.faces), np.asarray(mesh.faces_centers),
                     np.asarray(mesh.faces_normals), np.asarray(mesh.faces_areas))
    assert len(rule) == 0


@pytest.mark.parametrize("grading", ["uniform", "cosine"])
def test_rule_integrates_the_singular_fit_exactly(grading):
    """A velocity a + b r^(-1/3) (r the distance from the keel edge, complex a, b per
    component) sampled at the panel centres: the rule's integral of |v|^2 and of v over each
    bottom panel next to the bilge of a box equals the closed form L (h |a|^2 + 3 Re(a* b)
    h^(2/3) + 3 |b|^2 h^(1/3)) and L (a h + 1.5 b h^(2/3)) to round-off; a constant velocity
    gives the midpoint value exactly."""
    rule, c, n, areas = _rule_of(box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=1.0, grading=grading))
    on_bottom = np.isclose(n[rule.first, 2], -1.0)
    y_far = np.abs(c[rule.first, 1])[on_bottom].max()
    rows = np.flatnonzero(on_bottom & np.isclose(np.abs(c[rule.first, 1]), y_far))   # along the bilges y = +-5
    assert len(rows) == 2 * (20 - 2)
    r = 5.0 - np.abs(c[:, 1])
    a = np.array([0.3 - 0.2j, 1.1 + 0.4j, -0.5j])
    b = np.array([0.7 + 0.1j, -0.2 + 0.9j, 0.05])
    V = (a[None, :] + b[None, :] * np.maximum(r, 1e-12)[:, None] ** (-1.0 / 3.0))[:, :, None]  # (p, 3, 1)
    nodes = spacing(10, grading)
    width = 10.0 * (nodes[1] - nodes[0])          # the bottom's first row across the bilge [m]
    for e in rows:
        f = rule.first[e]
        weight = np.zeros((len(c), 1))
        weight[f] = 1.0
        length = areas[f] / width
        got = squared_velocity(rule, areas, weight, V, V)[0, 0, 0]
        exact = length * np.sum(width * np.abs(a) ** 2 + 3 * np.real(np.conj(a) * b) * width ** (2 / 3)
                                + 3 * np.abs(b) ** 2 * width ** (1 / 3))
        assert got.real == pytest.approx(exact, rel=1e-10)
        assert abs(got.imag) < 1e-12 * abs(exact)
        mean = panel_average(rule, areas, V)[f, :, 0] * areas[f]
        np.testing.assert_allclose(mean, length * (a * width + 1.5 * b * width ** (2 / 3)), rtol=1e-10)
    U = np.broadcast_to(a[None, :, None], V.shape).copy()
    weight = np.ones((len(c), 1))
    got = squared_velocity(rule, areas, weight, U, U)[0, 0, 0]
    assert got.real == pytest.approx(areas.sum() * np.sum(np.abs(a) ** 2), rel=1e-12)
    np.testing.assert_allclose(panel_average(rule, areas, U), U, rtol=1e-12)


def test_graded_meshes_keep_counts_area_and_symmetry():
    """cosine grading: the same number of faces, the exact wetted area (box 380 m^2; the
    cylinder's polygon area), both mid planes of symmetry, and an end panel of the side's
    (1 - cos(pi / n)) / 2."""
    uniform = box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=1.0)
    graded = box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=1.0, grading="cosine")
    assert len(graded.faces) == len(uniform.faces)
    area = graded.to_capytaine().faces_areas.sum()
    assert area == pytest.approx(20 * 10 + 2 * (20 + 10) * 3, rel=1e-12)
    for plane in ("xOz", "yOz"):
        assert symmetric_half(graded, plane) is not None
    xs = np.unique(np.round(graded.vertices[:, 0], 9))
    assert xs[1] - xs[0] == pytest.approx(20.0 * (1 - np.cos(np.pi / 20)) / 2, rel=1e-9)
    cu = cylinder_mesh(radius=4.0, draft=3.0, panel_size=1.0)
    cg = cylinder_mesh(radius=4.0, draft=3.0, panel_size=1.0, grading="cosine")
    assert len(cg.faces) == len(cu.faces)
    assert cg.to_capytaine().faces_areas.sum() == pytest.approx(cu.to_capytaine().faces_areas.sum(), rel=1e-12)
    with pytest.raises(ValueError, match="grading"):
        spacing(4, "geometric")


def test_edge_rule_leaves_a_smooth_hull_unchanged():
    """On a hemisphere (no sharp edge) the operator with the edge rule is the one without it,
    to round-off (1e-12 of the largest entry: the two branches sum the same products in another
    order)."""
    import capytaine as cpt

    from simcat.hydro.drift import drift_operator

    mesh = cpt.mesh_sphere(radius=2.0, center=(0, 0, 0), resolution=(8, 8)).immersed_part()
    centres = np.asarray(mesh.faces_centers)
    names = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
    dofs = {f"b__{names[k]}": (np.broadcast_to(np.eye(3)[k], centres.shape).copy() if k < 3
                               else np.cross(np.eye(3)[k - 3], centres)) for k in range(6)}
    body = cpt.FloatingBody(mesh=mesh, dofs=dofs, name="b")
    problems = [cpt.RadiationProblem(body=body, radiating_dof=d, omega=1.0) for d in body.dofs]
    problems.append(cpt.DiffractionProblem(body=body, wave_direction=0.0, omega=1.0))
    solver = cpt.BEMSolver()
    results = solver.solve_all(problems, keep_details=True)
    common = dict(omega=np.array([1.0]), heading=np.array([0.0]), reference_points=np.zeros((1, 3)),
                  rho=1025.0, g=9.81, control_surface=False)
    plain = drift_operator(solver, results, **common)
    edged = drift_operator(solver, results, **common, edge_quadrature=True)
    scale = np.abs(plain.quadratic).max()
    np.testing.assert_allclose(edged.quadratic, plain.quadratic, rtol=0.0, atol=1e-12 * scale)


@pytest.mark.slow
def test_cosine_grading_brings_the_fixed_barge_drift_towards_the_far_field():
    """Fixed barge 20 x 10 x 3 m, 380 panels, head waves at 1.2 rad/s (surge drift = the
    waterline and squared-velocity terms only): the pressure integration's error against the far
    field on cosine-graded panels is at most 0.6 of the error on uniform panels (measured +4.5 %
    against +10.2 %; validation/drift_edge_quadrature.py's barges for the free body)."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
    from drift_convergence import RHO, G, solved_free_floating

    from simcat.hydro.drift import drift_operator, far_field_drift, mean_drift

    omega = np.array([1.2])
    errors = []
    for grading in ("uniform", "cosine"):
        mesh = box_mesh(length=20.0, beam=10.0, draft=3.0, panel_size=1.0, grading=grading).to_capytaine(name="b")
        solver, results, motion, cog = solved_free_floating(mesh, omega)
        op = drift_operator(solver, results, omega=omega, heading=np.array([0.0]), reference_points=cog[None],
                            rho=RHO, g=G, control_surface=False)
        fixed = np.zeros_like(motion)
        far = far_field_drift(op, fixed, omega=omega, heading=np.array([0.0]), water_depth=np.inf, rho=RHO, g=G)
        errors.append(mean_drift(op, fixed)[0, 0, 0] / far[0, 0, 0] - 1.0)
    assert abs(errors[1]) <= 0.6 * abs(errors[0]), errors
