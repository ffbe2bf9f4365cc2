"""The hull's velocity for the drift from the BEM's own matrix build (simcat.hydro.hull_gradient),
the control surfaces' Gauss quadrature and the drift's matrix products (issue 31 item 2)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shipped_case

from simcat.hydro import drift_fields
from simcat.hydro.bem import prepare_bem
from simcat.hydro.blocks import block_problems, solve_problems
from simcat.hydro.drift import drift_operator
from simcat.hydro.drift_control import box_quadrature, weighted_products
from simcat.hydro.green import bem_solver

ROUND_OFF = 1e-10
"""Relative to an array's largest value: the same sums in another order."""


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.fixture(scope="module", params=[True, False], ids=["symmetric", "plain"])
def pair(request):
    """The twin barges on 8 m panels at two frequencies, two headings, solved twice: as before
    and keeping each frequency's gradient (two planes of symmetry, or none)."""
    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 8.0, "symmetry": request.param},
                        hydrodynamics={"omega": [0.5, 0.9], "headings": [180.0, 135.0], "mean_drift": True,
                                       "infinite_frequency": False})
    setup, _ = prepare_bem(case, "twin")
    plain_solver, kept_solver, velocity = bem_solver(), bem_solver(), {}
    plain = solve_problems(block_problems(setup, setup.omega), plain_solver, keep_details=True)
    kept = solve_problems(block_problems(setup, setup.omega), kept_solver, keep_details=True, velocity=velocity)
    return setup, (plain_solver, plain), (kept_solver, kept), velocity


def test_keeping_the_gradient_leaves_the_bem_bit_for_bit(pair):
    """K = n . G formed in numpy from the kept gradient: every problem's sources, potential and
    forces identical to Capytaine's own build, in the same order; each frequency kept."""
    setup, (_, plain), (_, kept), velocity = pair
    assert sorted(velocity) == sorted(float(w) for w in setup.omega)
    assert len(plain) == len(kept)
    for a, b in zip(plain, kept, strict=True):
        assert a.problem == b.problem
        assert np.array_equal(a.sources, b.sources) and np.array_equal(a.potential, b.potential)
        assert a.forces == b.forces


def test_kept_hull_velocity_equals_the_evaluated_one(pair):
    """The velocity at the hull's panel centres from the kept build (jump included) against the
    Green function evaluated there plus the jump sigma n / 2, each component."""
    setup, _, (solver, kept), velocity = pair
    mesh = setup.body.mesh_including_lid
    for w, (results, v) in velocity.items():
        assert all(float(r.omega) == w for r in results)
        pb = results[0]
        gf = dict(free_surface=pb.free_surface, water_depth=pb.water_depth, wavenumber=pb.encounter_wavenumber)
        sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)
        centres = np.asarray(setup.body.mesh.faces_centers)
        normals = np.asarray(setup.body.mesh.faces_normals)
        _, grad = drift_fields.direct_fields(solver.engine.green_function, sigma, centres, mesh, gf)
        ref = grad + 0.5 * normals[:, :, None] * sigma[:len(centres), None, :]
        for k in range(3):
            assert _rel(v[:, k], ref[:, k]) < ROUND_OFF


def test_drift_operator_with_the_kept_velocity_equals_the_evaluated_one(pair):
    """The whole operator (pressure integration and control surfaces) with the kept hull
    velocity against the one that evaluates the hull's gradient itself."""
    setup, (plain_solver, plain), (kept_solver, kept), velocity = pair
    kw = dict(omega=setup.omega, heading=setup.heading, reference_points=setup.reference_points,
              rho=setup.rho, g=setup.g)
    ref = drift_operator(plain_solver, plain, **kw)
    ours = drift_operator(kept_solver, kept, hull_velocity=velocity, **kw)
    assert _rel(ours.quadratic, ref.quadratic) < ROUND_OFF
    finite = np.isfinite(ref.control_surface)
    assert finite.any() and np.array_equal(finite, np.isfinite(ours.control_surface))
    assert _rel(ours.control_surface[finite], ref.control_surface[finite]) < ROUND_OFF


def test_a_build_too_large_keeps_no_gradient(monkeypatch):
    """Above KEEP_GRADIENT_BYTES the build is Capytaine's own and nothing is kept (the drift then
    evaluates the hull's gradient itself)."""
    from simcat.hydro import hull_gradient

    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 8.0, "symmetry": True},
                        hydrodynamics={"omega": [0.7], "headings": [180.0], "mean_drift": True,
                                       "infinite_frequency": False})
    setup, _ = prepare_bem(case, "twin")
    monkeypatch.setattr(hull_gradient, "KEEP_GRADIENT_BYTES", 1000)
    velocity: dict = {}
    solve_problems(block_problems(setup, setup.omega), bem_solver(), keep_details=True, velocity=velocity)
    assert velocity == {}


def test_box_quadrature_integrates_polynomials_exactly():
    """Gauss q per side integrates x^a y^b z^c (a, b, c <= 2 q - 1) on each face of the box
    exactly: the moments of the bottom and the sides and the waterline's against the integrals
    in closed form; one wrong weight or node would miss them."""
    x, y, d = (-7.0, 5.0), (2.0, 11.0), 4.0
    for order in (1, 2, 3):
        c = box_quadrature(0, x, y, d, 2.5, order)
        deg = 2 * order - 1

        def mono(lo, hi, k):
            return (hi ** (k + 1) - lo ** (k + 1)) / (k + 1)

        bottom = c.normals[:, 2] < -0.5
        side = np.abs(c.normals[:, 0]) > 0.5        # x = const faces: y and z vary
        got = np.sum(c.areas[bottom] * c.centres[bottom, 0] ** deg * c.centres[bottom, 1] ** deg)
        assert got == pytest.approx(mono(*x, deg) * mono(*y, deg), rel=1e-12)
        got = np.sum(c.areas[side] * c.centres[side, 1] ** deg * c.centres[side, 2] ** deg)
        assert got == pytest.approx(2 * mono(*y, deg) * mono(-d, 0.0, deg), rel=1e-12)
        wl_x = np.abs(c.wl_normals[:, 1]) > 0.5    # y = const edges: x varies
        got = np.sum(c.wl_lengths[wl_x] * c.wl_points[wl_x, 0] ** deg)
        assert got == pytest.approx(2 * mono(*x, deg), rel=1e-12)
        assert np.all(c.wl_points[:, 2] == 0.0) and np.all(c.centres[:, 2] < 0.0)
        # the outward normals: each face's points on its side of the box
        assert np.all(c.centres[c.normals[:, 0] > 0.5, 0] == x[1])
        assert np.all(c.centres[c.normals[:, 1] < -0.5, 1] == y[0])


def test_weighted_products_equal_the_einsum():
    """One matrix product against the four-index einsum it replaces, with and without a
    component axis (random complex fields)."""
    rng = np.random.default_rng(5)
    w = rng.normal(size=(40, 6))
    left = rng.normal(size=(40, 3, 7)) + 1j * rng.normal(size=(40, 3, 7))
    right = rng.normal(size=(40, 3, 7)) + 1j * rng.normal(size=(40, 3, 7))
    ref = np.einsum("pi,pka,pkc->iac", w, left.conj(), right)
    assert _rel(weighted_products(w, left, right), ref) < 1e-13
    ref = np.einsum("pi,pa,pc->iac", w, left[:, 0].conj(), right[:, 1])
    assert _rel(weighted_products(w, left[:, 0], right[:, 1]), ref) < 1e-13


def test_free_surface_cells_follow_a_rectangular_waterline():
    """The free surface between a box (x, y in [-10, 14] x [-6, 9]) and a rectangular waterline
    inside it ([-4, 5] x [-1, 3], a barge's) not on the cells' grid: with the cells' sides
    through the waterline's corners, Gauss 2 x 2 integrates x^3 y^2 and the area exactly (the
    cells of a plain grid cut the waterline and miss by O(step))."""
    from simcat.hydro.drift_vertical import free_surface_points

    corners = np.array([[-4.0, -1.0], [5.0, -1.0], [5.0, 3.0], [-4.0, 3.0]])
    segments = np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)          # (4, 2, 2)

    def box(a, b, c, d, i, j):
        return (b ** (i + 1) - a ** (i + 1)) / (i + 1) * (d ** (j + 1) - c ** (j + 1)) / (j + 1)

    pts, w = free_surface_points(np.array([-10.0, -6.0]), np.array([14.0, 9.0]), 2.3, segments, order=2)
    assert np.all(pts[:, 2] == 0.0)
    for i, j in ((0, 0), (3, 2), (1, 3)):
        exact = box(-10, 14, -6, 9, i, j) - box(-4, 5, -1, 3, i, j)
        assert np.sum(w * pts[:, 0] ** i * pts[:, 1] ** j) == pytest.approx(exact, rel=1e-12)
