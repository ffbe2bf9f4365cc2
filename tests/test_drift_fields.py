"""The drift's panel fields from the mesh's symmetry planes (simcat.hydro.drift_fields): equal to
the plain evaluation on the whole mesh to round-off, and so the whole drift operator."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import shipped_case

from simcat.hydro import drift_fields
from simcat.hydro.bem import prepare_bem
from simcat.hydro.blocks import block_problems, solve_problems
from simcat.hydro.drift import drift_operator
from simcat.hydro.green import bem_solver

ROUND_OFF = 1e-10
"""Relative to the largest value of each array: the two evaluations differ by the order of
the sums only (the Green function of a reflected pair is the same integral)."""


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.fixture(scope="module")
def solved():
    """The twin barges (two planes of symmetry) on 8 m panels at one frequency, two headings."""
    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 8.0, "symmetry": True},
                        hydrodynamics={"omega": [0.7], "headings": [180.0, 135.0], "mean_drift": True,
                                       "infinite_frequency": False})
    setup, bodies = prepare_bem(case, "twin")
    solver = bem_solver()
    problems = block_problems(setup, setup.omega)
    results = solve_problems(problems, solver, keep_details=True)
    return setup, bodies, solver, results


def test_symmetry_blocks_of_the_twin_barges(solved):
    """Two planes: four blocks, the reflections x -> -x, y -> -y and both, z kept; a mesh without
    a plane of symmetry has none."""
    setup, _, _, _ = solved
    mesh = setup.body.mesh_including_lid
    reference, sign = drift_fields.symmetry_blocks(mesh)
    assert sign.shape == (4, 3) and reference.nb_faces * 4 == mesh.nb_faces
    assert {tuple(s) for s in sign} == {(1, 1, 1), (-1, 1, 1), (1, -1, 1), (-1, -1, 1)}
    assert drift_fields.symmetry_blocks(mesh.merged()) is None


def test_fields_by_symmetry_equal_the_plain_evaluation(solved):
    """Potential and gradient of every problem at the hull centres, waterline-like points on
    z = 0 and points off every plane of symmetry with no mirror image among them (the added
    points' path), against the Green function of every panel."""
    setup, _, solver, results = solved
    mesh = setup.body.mesh_including_lid
    sigma = np.stack([np.asarray(r.sources) for r in results], axis=-1)
    pb = results[0]
    gf = dict(free_surface=pb.free_surface, water_depth=pb.water_depth, wavenumber=pb.encounter_wavenumber)
    rng = np.random.default_rng(3)
    lonely = np.column_stack([rng.uniform(10, 60, 7), rng.uniform(55, 80, 7), rng.uniform(-8, 0, 7)])
    points = np.concatenate([np.asarray(mesh.merged().faces_centers),
                             [[0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [-50.0, 12.0, 0.0]], lonely])
    green = solver.engine.green_function
    phi, grad = drift_fields.green_fields(green, sigma, points, mesh, gf)
    phi_ref, grad_ref = drift_fields.direct_fields(green, sigma, points, mesh, gf)
    assert phi.shape == phi_ref.shape and grad.shape == grad_ref.shape
    assert _rel(phi, phi_ref) < ROUND_OFF
    assert _rel(grad, grad_ref) < ROUND_OFF
    # each component on its own (a wrong sign of a reflection would leave the others right)
    for k in range(3):
        assert _rel(grad[:, k], grad_ref[:, k]) < ROUND_OFF


def test_drift_operator_by_symmetry_equals_the_plain_one(solved, monkeypatch):
    """The whole operator (pressure integration and control surfaces), the fields by symmetry
    against the fields on the whole mesh."""
    setup, bodies, solver, results = solved
    kw = dict(omega=setup.omega, heading=setup.heading,
              reference_points=np.array([b.reference_point for b in bodies]), rho=setup.rho, g=setup.g)
    fast = drift_operator(solver, results, **kw)
    monkeypatch.setattr(drift_fields, "green_fields", drift_fields.direct_fields)
    plain = drift_operator(solver, results, **kw)
    assert _rel(fast.quadratic, plain.quadratic) < ROUND_OFF
    assert fast.control_surface is not None and plain.control_surface is not None
    finite = np.isfinite(plain.control_surface)
    assert np.array_equal(finite, np.isfinite(fast.control_surface)) and finite.any()
    assert _rel(fast.control_surface[finite], plain.control_surface[finite]) < ROUND_OFF


def test_kochin_functions_of_all_problems_equal_capytaines_one_by_one(solved):
    """One product for every problem of the frequency against Capytaine's compute_kochin of
    each (the same sum; 1e-12 of the largest value)."""
    from capytaine.post_pro.kochin import compute_kochin

    from simcat.hydro.drift import kochin_theta

    _, _, _, results = solved
    theta = kochin_theta()
    ours = drift_fields.kochin_functions(results, theta)
    ref = np.stack([compute_kochin(r, theta) for r in results])
    assert ours.shape == (len(results), theta.size)
    assert _rel(ours, ref) < 1e-12
