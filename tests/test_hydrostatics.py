"""Hydrostatics and inertia: mesh integration against closed forms and against Capytaine."""

from __future__ import annotations

import numpy as np
import pytest

from simcat.case import BodySpec, Hull
from simcat.conventions import point_transform
from simcat.errors import KeyedError
from simcat.hydro.hydrostatics import (
    closed_form_integrals,
    hydrostatic_stiffness,
    mesh_integrals,
    rigid_body_mass_matrix,
    transform_mass_matrix,
)
from simcat.hydro.meshing import box_mesh, cylinder_mesh, hull_mesh


def spec(hull: Hull, position=(0.0, 0.0, 0.0), cog=(0.0, 0.0, -1.0)) -> BodySpec:
    return BodySpec(name="b", hull=hull, position=np.array(position, float),
                    center_of_gravity=np.array(cog, float), reference_point=np.array(cog, float),
                    mass=None, radii_of_gyration=np.ones(3), inertia_matrix=None)


def as_vector(w):
    return np.concatenate([[w.volume, w.area], w.volume_moment, w.first_moment, w.second_moment])


@pytest.mark.parametrize("position", [(0.0, 0.0, 0.0), (13.0, -7.0, 0.0)])
def test_box_integrals_equal_closed_form(position):
    body = spec(Hull("box", length=30.0, beam=12.0, draft=3.5), position)
    mesh = hull_mesh(body, panel_size=2.0)
    # flat panels and a rule exact for quadratics: agreement to round-off
    np.testing.assert_allclose(as_vector(mesh_integrals(mesh)), as_vector(closed_form_integrals(body)),
                               rtol=1e-12, atol=1e-9)


def test_cylinder_integrals_equal_inscribed_polygon_and_approach_circle():
    R, T = 5.0, 4.0
    body = spec(Hull("cylinder", radius=R, draft=T))
    for panel in (2.0, 1.0, 0.5):
        mesh = cylinder_mesh(radius=R, draft=T, panel_size=panel)
        w = mesh_integrals(mesh)
        n = len(np.unique(np.round(np.arctan2(mesh.vertices[:, 1], mesh.vertices[:, 0]), 9)))
        polygon_area = 0.5 * n * R**2 * np.sin(2 * np.pi / n)
        # the mesh is the inscribed n-gon prism: exact for it
        assert w.area == pytest.approx(polygon_area, rel=1e-12)
        assert w.volume == pytest.approx(polygon_area * T, rel=1e-12)
        assert w.center_of_buoyancy[2] == pytest.approx(-T / 2, rel=1e-12)
        # and within the polygon's own error of the circle
        exact = closed_form_integrals(body)
        error = 1 - polygon_area / exact.area
        assert abs(w.volume / exact.volume - 1) <= error * 1.0001
        assert w.second_moment[0] == pytest.approx(exact.second_moment[0], rel=3 * error)


def test_omitted_vertical_face_leaves_hydrostatics_unchanged():
    # the cut face of a hinged barge half carries no n_z: volume and waterplane are unchanged
    full = mesh_integrals(box_mesh(length=40, beam=10, draft=5, panel_size=2.0))
    open_ = mesh_integrals(box_mesh(length=40, beam=10, draft=5, panel_size=2.0, omit=("aft",)))
    np.testing.assert_allclose(as_vector(open_), as_vector(full), rtol=1e-12, atol=1e-9)


def test_stiffness_of_box_matches_closed_form_and_capytaine():
    import capytaine as cpt

    L, B, T, rho, g = 40.0, 12.0, 3.0, 1025.0, 9.81
    zg, xoff = 1.2, 5.0
    body = spec(Hull("box", length=L, beam=B, draft=T), (xoff, 0.0, 0.0), (0.0, 0.0, zg))
    mesh = hull_mesh(body, panel_size=1.5)
    w = mesh_integrals(mesh)
    mass = rho * w.volume
    ref = body.reference_point_global
    C = hydrostatic_stiffness(w, reference_point=ref, mass=mass, center_of_gravity=ref, rho=rho, g=g)
    # closed form about the centre of gravity straight above the centre of buoyancy
    V = L * B * T
    gm_t = -T / 2 + B**2 / (12 * T) - zg  # KB + BM - KG measured from the waterline
    gm_l = -T / 2 + L**2 / (12 * T) - zg
    assert C[2, 2] == pytest.approx(rho * g * L * B, rel=1e-12)
    assert C[3, 3] == pytest.approx(rho * g * V * gm_t, rel=1e-10)
    assert C[4, 4] == pytest.approx(rho * g * V * gm_l, rel=1e-10)
    # Capytaine's own rigid-body hydrostatics on the same mesh
    cbody = cpt.FloatingBody(mesh=mesh.to_capytaine(), dofs=cpt.rigid_body_dofs(rotation_center=ref),
                             center_of_mass=ref, mass=mass)
    ref_C = np.asarray(cbody.compute_hydrostatic_stiffness(rho=rho, g=g))
    # Capytaine integrates with one point a panel: its waterplane inertia is low by exactly the
    # centroid rule's error, rho g A h^2 / 12 for panels of side h across the axis
    h = max(L / np.ceil(L / 1.5), B / np.ceil(B / 1.5 / 2) / 2)
    bound = rho * g * L * B * h**2 / 12
    assert np.abs(C[2:5, 2:5] - ref_C[2:5, 2:5]).max() <= 1.0001 * bound
    assert bound < 0.06 * C[3, 3]
    assert np.abs(C[[0, 1, 5]]).max() == 0.0 and np.abs(ref_C[[0, 1, 5]]).max() < 1e-6 * C[2, 2]


def test_mass_matrix_kinetic_energy_is_independent_of_reference_point():
    rng = np.random.default_rng(3)
    m = 2.0e6
    cog = np.array([1.0, -2.0, 0.5])
    a = rng.normal(size=(3, 3))
    inertia = m * (a @ a.T + 10 * np.eye(3))
    p, q = np.array([4.0, 1.0, -1.0]), np.array([-3.0, 2.5, 2.0])
    Mp = rigid_body_mass_matrix(mass=m, center_of_gravity=cog, reference_point=p, inertia_cog=inertia)
    Mq = rigid_body_mass_matrix(mass=m, center_of_gravity=cog, reference_point=q, inertia_cog=inertia)
    # moving the matrix from p to q equals building it at q
    np.testing.assert_allclose(transform_mass_matrix(Mp, p - q), Mq, rtol=1e-12, atol=1e-6)
    v_q = rng.normal(size=6)
    v_p = point_transform(p - q) @ v_q
    assert v_p @ Mp @ v_p == pytest.approx(v_q @ Mq @ v_q, rel=1e-12)
    # at the centre of gravity the blocks decouple
    Mg = rigid_body_mass_matrix(mass=m, center_of_gravity=cog, reference_point=cog, inertia_cog=inertia)
    np.testing.assert_allclose(Mg[:3, 3:], 0.0)
    np.testing.assert_allclose(Mg[3:, 3:], inertia)
    assert np.all(np.linalg.eigvalsh(Mp) > 0)


def test_a_mesh_hull_without_its_file_is_refused_by_key():
    # a Hull(kind="mesh") built by hand without a file (the case loader requires hull.file)
    with pytest.raises(KeyedError, match=r"^hull\.file: body 'b': a mesh hull needs its mesh file$"):
        hull_mesh(spec(Hull(kind="mesh")), panel_size=1.0)
