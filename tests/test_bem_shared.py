"""One hull alone solved from the twin's influence matrices (simcat.hydro.shared).

cases/catamaran_tow.toml on a coarse mesh: the single barge's S and K are the leading blocks of
the twin's (a horizontal translate of the twin's reference half), so solving both together
must give the single barge its independent solve's numbers to round-off, and the twin exactly
its own (nothing of its solve changes), while the single's matrices are never evaluated.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pytest
from conftest import shipped_case

from simcat.app.pipeline import Pipeline, configuration_group
from simcat.app.results.hydro import read_hydrodb
from simcat.app.solvers import DEFAULT_SOLVERS
from simcat.hydro.bem import bem_input_hash, prepare_bem, solve_case
from simcat.hydro.reuse import sub_configurations
from simcat.hydro.shared import leading_blocks, solve_shared

ROUND_OFF = 1e-12
"""Largest difference between the shared and the independent solve of the single barge,
relative to the array's largest entry: S and K of a translated mesh agree to ~1e-15 (the
coordinates differ by the 68.43 m translation), measured 1e-16 to 7e-16 on the results."""

FIELDS = ("added_mass", "radiation_damping", "added_mass_inf", "excitation_force",
          "froude_krylov_force", "diffraction_force", "mass_matrix", "hydrostatic_stiffness")

OMEGA = [0.4, 0.9, 1.3]


def _case(**mesh):
    return shipped_case("catamaran_tow", mesh={"panel_size": 8.0, "symmetry": True, **mesh},
                        hydrodynamics={"omega": OMEGA, "headings": [180.0, 90.0], "infinite_frequency": True})


@pytest.fixture(scope="module")
def solved():
    case = _case()
    return case, solve_shared(case, ["twin", "single"]), {n: solve_case(case, n) for n in ("twin", "single")}


def test_single_from_the_twin_matrices_equals_its_own_solve(solved):
    case, shared, own = solved
    for name in ("twin", "single"):
        assert shared[name].dof_names == own[name].dof_names
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(shared["twin"], field), getattr(own["twin"], field))
        got, expected = getattr(shared["single"], field), getattr(own["single"], field)
        scale = np.abs(expected).max()
        assert scale > 0, field
        assert np.abs(got - expected).max() / scale < ROUND_OFF, field


def test_with_a_lid_the_single_still_takes_the_twin_blocks(caplog):
    """[mesh] lid = true: hull and lid panels are joined into one symmetric mesh, still the
    translate of the twin's half; the single's database is its own solve's to round-off."""
    case = shipped_case("catamaran_tow", mesh={"panel_size": 8.0, "symmetry": True, "lid": True},
                        hydrodynamics={"omega": [0.4, 1.3], "headings": [180.0, 90.0], "infinite_frequency": True})
    with caplog.at_level(logging.INFO, logger="simcat"):
        got = solve_shared(case, ["twin", "single"])["single"]
    assert "3 influence-matrix builds evaluated, 3 taken from configuration 'twin'" in caplog.text
    own = solve_case(case, "single")
    for field in FIELDS:
        expected = getattr(own, field)
        assert np.abs(getattr(got, field) - expected).max() / np.abs(expected).max() < ROUND_OFF, field


def test_the_single_evaluates_no_matrix(caplog):
    """The twin's 3 frequencies and omega = inf are evaluated; the single's 4 are taken."""
    case = _case()
    with caplog.at_level(logging.INFO, logger="simcat"):
        solve_shared(case, ["twin", "single"])
    n = len(OMEGA) + 1
    assert f"{n} influence-matrix builds evaluated, {n} taken from configuration 'twin'" in caplog.text


def test_leading_blocks_of_the_twin_mesh():
    case = _case()
    twin = prepare_bem(case, "twin")[0].body.mesh_including_lid
    single = prepare_bem(case, "single")[0].body.mesh_including_lid
    assert leading_blocks(twin, single) == 2          # nested xOz + yOz -> the yOz pair of blocks
    assert leading_blocks(single, twin) is None
    assert leading_blocks(twin, twin) is None
    plain = _case(symmetry=False)                      # no symmetry: no block structure to take
    assert leading_blocks(prepare_bem(plain, "twin")[0].body.mesh_including_lid,
                          prepare_bem(plain, "single")[0].body.mesh_including_lid) is None


def test_a_mesh_that_is_not_a_translate_is_solved_from_its_own_matrices(caplog):
    """barge1 0.5 m deeper: the single's panels differ from the twin's half, so it is solved
    from its own matrices (and equals its own solve exactly)."""
    case = _case()
    deeper = dataclasses.replace(case.bodies[0], hull=dataclasses.replace(case.bodies[0].hull, draft=4.5))
    other = dataclasses.replace(case, bodies=(deeper, case.bodies[1]))
    twin = prepare_bem(other, "twin")[0].body.mesh_including_lid
    assert leading_blocks(twin, prepare_bem(other, "single")[0].body.mesh_including_lid) is None
    with caplog.at_level(logging.INFO, logger="simcat"):
        got = solve_shared(other, ["twin", "single"])["single"]
    assert "solved from its own influence matrices" in caplog.text
    np.testing.assert_array_equal(got.added_mass, solve_case(other, "single").added_mass)


def test_which_configurations_are_solved_together():
    case = shipped_case("catamaran_tow")
    assert sub_configurations(case, "twin") == ["single"]
    assert sub_configurations(case, "single") == []
    assert sub_configurations(case, "catamaran") == []          # derived from the twin, not solved
    drift = dataclasses.replace(case, hydrodynamics=dataclasses.replace(case.hydrodynamics, mean_drift=True))
    assert sub_configurations(drift, "twin") == []


def test_pipeline_solves_twin_and_single_together_and_stores_both(tmp_path, caplog):
    case = _case()
    path = tmp_path / "results.h5"
    with caplog.at_level(logging.INFO, logger="simcat"):
        twin = Pipeline(case, path).database("twin")
    assert "configurations ['twin', 'single']: solving the BEM problems together" in caplog.text
    single = read_hydrodb(path, group=configuration_group(case, "single"))
    np.testing.assert_array_equal(read_hydrodb(path).added_mass, twin.added_mass)

    def refuse(*args, **kwargs):
        raise AssertionError("no BEM expected: both databases are stored")

    again = Pipeline(case, path, solvers=dataclasses.replace(DEFAULT_SOLVERS, solve_case=refuse))
    np.testing.assert_array_equal(again.database("single").added_mass, single.added_mass)
    assert again.database_key("single") == bem_input_hash(case, "single")   # keyed as its own solve
    again.database("twin")


def test_the_estimate_counts_the_single_without_a_green_function():
    """with_shared adds the single's LU factorisations (two blocks of 244 panels a frequency),
    its problems and its matrices' memory to the twin's estimate; nothing for none."""
    from simcat.hydro import cost as costs

    case = shipped_case("catamaran_tow")
    twin = costs.estimate_bem_cost(case, "twin")
    assert costs.with_shared(case, twin, []) is twin
    both = costs.with_shared(case, twin, ["single"])
    single = costs.estimate_bem_cost(case, "single")
    assert (single.panels, single.planes, twin.frequencies) == (488, ("yOz",), 102)   # 101 and omega = inf
    lu = 102 * costs.LU_SECONDS_PER_CUBE * 488.0**3 / 4      # one plane: the LU of K goes as n^3 / 4
    assert both.seconds - twin.seconds == pytest.approx(lu + single.problems * costs.OVERHEAD_SECONDS_PER_PROBLEM,
                                                        rel=1e-12)
    assert both.seconds - twin.seconds < single.seconds   # its own solve less the Green function
    assert both.memory > twin.memory
    assert both.shared == (("single", 488, 1, single.problems),)
    assert "with configuration 'single' from its matrices (488 panels" in both.describe()


def test_the_single_solved_with_the_twin_keeps_its_error_estimate(tmp_path):
    """[mesh] error_estimate = true: the single barge, solved with the twin, is read back when it
    is asked for, and its refined solve and hydro/*_error are made then, as for a solve of its own."""
    import h5py

    case = _case(error_estimate=True)
    path = tmp_path / "results.h5"
    p = Pipeline(case, path)
    p.database("twin")
    p.database("single")
    with h5py.File(path, "r") as f:
        group = f[configuration_group(case, "single").strip("/")]
        assert "added_mass_error" in group["hydro"]
        assert np.all(np.isfinite(group["hydro/added_mass_error"][()]))
