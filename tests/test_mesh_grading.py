"""``[mesh] grading``: read and refused by name, part of the BEM's key, passed to every hull
built from the case, and composed with symmetry, the error estimate, the gap lid and the
shared-block solve."""

from __future__ import annotations

import dataclasses
import logging
import textwrap
from pathlib import Path

import numpy as np
import pytest
from conftest import shipped_case

from simcat.app.bem_error import refined_case
from simcat.app.loader import case_from_dict, load_case
from simcat.errors import CaseError
from simcat.hydro.bem import bem_input_hash, build_bem_model, solve_case
from simcat.hydro.bodies import configuration_bodies
from simcat.hydro.meshing import box_mesh

CASE = """
name = "t"
[environment]
water_depth = 100.0
[mesh]
panel_size = 2.0
{grading}
[hydrodynamics]
omega = [0.5, 1.0]
headings = [180.0]
[[bodies]]
name = "b"
hull = {hull}
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.0, 6.0, 6.0]
"""
BOX = '{type = "box", length = 20.0, beam = 10.0, draft = 2.0}'


def _case(tmp_path: Path, grading: str | None = None, hull: str = BOX):
    line = "" if grading is None else f"grading = {grading!r}".replace("'", '"')
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent(CASE.format(grading=line, hull=hull)))
    return load_case(path)


def _cosine(n: int) -> np.ndarray:
    return (1 - np.cos(np.pi * np.arange(n + 1) / n)) / 2


def test_default_and_uniform_meshes_are_todays(tmp_path):
    """No key and ``grading = "uniform"``: the same BEM key (stored databases stay valid) and a
    mesh whose nodes are the uniform lattice x = -L/2 + L k/n, y likewise, z in {-T, 0}
    (n even panels a side, the fewest of at most 2 m, on 20 x 10 x 2 m)."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    none, uniform = _case(tmp_path / "a"), _case(tmp_path / "b", "uniform")
    assert none.mesh.grading == uniform.mesh.grading == "uniform"
    assert bem_input_hash(none) == bem_input_hash(uniform)
    mesh = configuration_bodies(uniform)[0].meshes[0]
    plain = box_mesh(length=20.0, beam=10.0, draft=2.0, panel_size=2.0)   # the call before the key
    np.testing.assert_array_equal(mesh.vertices, plain.vertices)
    np.testing.assert_array_equal(mesh.faces, plain.faces)
    np.testing.assert_array_equal(configuration_bodies(none)[0].meshes[0].vertices, plain.vertices)
    for axis, length in enumerate([20.0, 10.0]):      # n even panels a side, each <= 2 m
        nodes = np.unique(np.round(mesh.vertices[:, axis], 12))
        n = len(nodes) - 1
        assert n % 2 == 0 and length / n <= 2.0 < length / (n - 2)
        np.testing.assert_allclose(nodes, -length / 2 + length * np.arange(n + 1) / n, atol=1e-12)
    np.testing.assert_array_equal(np.unique(mesh.vertices[:, 2]), [-2.0, 0.0])


def test_cosine_reaches_the_bodies_and_changes_the_key(tmp_path):
    """``grading = "cosine"``: the body's BEM mesh has its nodes at (1 - cos(pi k/n))/2 of each
    side, the same panel count, and the BEM key differs from the uniform mesh's."""
    (tmp_path / "u").mkdir()
    (tmp_path / "c").mkdir()
    uniform, graded = _case(tmp_path / "u"), _case(tmp_path / "c", "cosine")
    assert bem_input_hash(graded) != bem_input_hash(uniform)
    mu, mc = configuration_bodies(uniform)[0].meshes[0], configuration_bodies(graded)[0].meshes[0]
    assert len(mc.faces) == len(mu.faces)
    for axis, length in enumerate([20.0, 10.0]):
        n = len(np.unique(np.round(mu.vertices[:, axis], 12))) - 1       # the uniform mesh's count
        nodes = np.unique(np.round(mc.vertices[:, axis], 12))
        np.testing.assert_allclose(nodes, -length / 2 + length * _cosine(n), atol=1e-12)


def test_an_unknown_grading_is_refused_naming_file_key_value_and_choices(tmp_path):
    with pytest.raises(CaseError) as err:
        _case(tmp_path, "geometric")
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith(f"{tmp_path / 'case.toml'}: mesh.grading: "), message
    assert "'uniform'" in message and "'cosine'" in message and "'geometric'" in message, message


def test_grading_a_mesh_file_hull_is_refused(tmp_path):
    """A mesh file's panels are its own: refused naming the key, the value and the body's file."""
    (tmp_path / "hull.stl").write_text("solid x\nendsolid x\n")
    with pytest.raises(CaseError) as err:
        _case(tmp_path, "cosine", hull='{type = "mesh", file = "hull.stl"}')
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'case.toml'}: mesh.grading: "), message
    assert "bodies[0].hull.file" in message and message.endswith("(got 'cosine')"), message


def test_the_error_estimates_refined_mesh_is_graded_too(tmp_path):
    graded = _case(tmp_path, "cosine")
    fine = refined_case(graded)
    assert fine.mesh.grading == "cosine"
    mesh = configuration_bodies(fine)[0].meshes[0]
    xs = np.unique(np.round(mesh.vertices[:, 0], 12))
    n = len(xs) - 1
    assert n > 10
    np.testing.assert_allclose(xs, -10.0 + 20.0 * _cosine(n), atol=1e-12)


def test_the_gap_lid_is_the_uniform_meshes_lid():
    """The gap lid is meshed on its own over the rectangles between the hulls' waterline boxes,
    which grading leaves as they are (it keeps every corner): the same lid panels and eps."""
    from simcat.hydro.gaplid import configuration_lid

    base = shipped_case("catamaran_tow_gap_lid", overrides={"mesh.panel_size": 6.0})
    graded = dataclasses.replace(base, mesh=dataclasses.replace(base.mesh, grading="cosine"))
    a, b = configuration_lid(base), configuration_lid(graded)
    assert a is not None and b is not None
    np.testing.assert_array_equal(a.mesh.vertices, b.mesh.vertices)
    np.testing.assert_array_equal(a.mesh.faces, b.mesh.faces)


def _graded_twin():
    return shipped_case("catamaran_tow", mesh={"panel_size": 6.0, "symmetry": True, "grading": "cosine"},
                        hydrodynamics={"omega": [0.5, 1.1], "headings": [180.0, 135.0]})


def test_the_graded_symmetric_solve_is_the_full_one():
    """The graded twin keeps both planes of symmetry; its symmetric solve equals the plain one
    (to 1e-6 relative: the same mesh, the same integrals, only the linear algebra differs)."""
    case = _graded_twin()
    assert build_bem_model(case, configuration_bodies(case, "twin")).planes == ("xOz", "yOz")
    fast = solve_case(case, "twin", symmetry=True)
    plain = solve_case(case, "twin", symmetry=False)
    for name in ("added_mass", "radiation_damping", "excitation_force", "added_mass_inf"):
        x, y = getattr(fast, name), getattr(plain, name)
        assert np.abs(x - y).max() / np.abs(y).max() < 1e-6, name


def test_the_graded_single_takes_the_graded_twins_blocks(caplog):
    """hydro/shared.py: the graded single hull's influence blocks are the graded twin's half
    (a translate), and its database equals its own solve's to round-off (1e-12 of the largest
    entry, tests/test_bem_shared.py's ROUND_OFF: S and K of a translated mesh agree to ~1e-15)."""
    from simcat.hydro.shared import solve_shared

    case = _graded_twin()
    with caplog.at_level(logging.INFO, logger="simcat"):
        got = solve_shared(case, ["twin", "single"])["single"]
    assert "taken from configuration 'twin'" in caplog.text
    own = solve_case(case, "single")
    for name in ("added_mass", "radiation_damping", "excitation_force"):
        x, y = getattr(got, name), getattr(own, name)
        assert np.abs(x - y).max() / np.abs(y).max() < 1e-12, name


def test_an_imported_database_refuses_grading(tmp_path):
    (tmp_path / "x.1").write_text("")          # not read: refused before
    raw = {"name": "t", "hydrodynamics": {"source": str(tmp_path / "x.1")}, "mesh": {"grading": "cosine"},
           "bodies": [{"name": "b", "hull": {"type": "box", "length": 20.0, "beam": 10.0, "draft": 2.0},
                       "center_of_gravity": [0.0, 0.0, -1.0], "radii_of_gyration": [3.0, 6.0, 6.0]}]}
    with pytest.raises(CaseError) as err:
        case_from_dict(raw, path=tmp_path / "case.toml")
    message = str(err.value)
    assert message.startswith(f"{tmp_path / 'case.toml'}: mesh.grading: "), message
    assert "hydrodynamics.source" in message and message.endswith("(got 'cosine')"), message


def test_the_irregular_frequency_lid_keeps_both_planes_with_grading():
    """``lid = true``: the interior lid is meshed as on the uniform hull (its panels share no
    node with the hull's), so the graded arrangement keeps both planes of symmetry."""
    mesh = {"panel_size": 6.0, "symmetry": True, "lid": True}
    uniform = shipped_case("catamaran_tow", mesh=mesh)
    graded = shipped_case("catamaran_tow", mesh={**mesh, "grading": "cosine"})
    mu = build_bem_model(uniform, configuration_bodies(uniform, "twin"))
    mc = build_bem_model(graded, configuration_bodies(graded, "twin"))
    assert mc.planes == mu.planes == ("xOz", "yOz")
    lid_u, lid_c = mu.body.lid_mesh.merged(), mc.body.lid_mesh.merged()
    np.testing.assert_array_equal(np.asarray(lid_c.vertices), np.asarray(lid_u.vertices))
    assert mc.nb_faces == mu.nb_faces
    hull_u, hull_c = np.asarray(mu.body.mesh.merged().vertices), np.asarray(mc.body.mesh.merged().vertices)
    assert hull_u.shape == hull_c.shape and np.abs(hull_u - hull_c).max() > 0.1     # the hulls are graded
