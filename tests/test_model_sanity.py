"""No silent nonsense: a physically meaningless case is refused before any BEM work.

Each refusal is a one-line CaseError naming the case file, the dotted key and the value; the
pipeline's refusals come before anything is solved or written (no results file appears, and
the BEM is replaced by a stub that fails the test if it is ever reached). The statics are
checked against closed forms: a box of length L, beam B and draft T floating at its waterline
has KB = T/2, BM = B^2/(12 T) in roll and L^2/(12 T) in pitch, GM = KB + BM - KG.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import CASES, refusing_solvers, shipped_case

from simcat.app.cli import main
from simcat.app.loader import case_from_dict, load_case
from simcat.app.pipeline import Pipeline
from simcat.app.preflight import check_attachments, check_configuration
from simcat.errors import CaseError
from simcat.hydro import sanity
from simcat.hydro.bodies import configuration_bodies
from simcat.hydro.meshing import box_mesh, load_mesh_file

L, B, T = 20.0, 10.0, 2.0
RHO, G = 1025.0, 9.81
V = L * B * T
KB = T / 2
BM_ROLL, BM_PITCH = B**2 / (12 * T), L**2 / (12 * T)


def _box(name: str = "b", **extra) -> dict:
    body = {"name": name, "hull": {"type": "box", "length": L, "beam": B, "draft": T},
            "center_of_gravity": [0.0, 0.0, -1.0], "radii_of_gyration": [3.0, 6.0, 6.0]}
    body.update(extra)
    return body


def _raw(*bodies: dict, **tables) -> dict:
    raw = {"name": "sanity", "environment": {"water_depth": 100.0, "rho": RHO, "g": G},
           "mesh": {"panel_size": 2.0}, "hydrodynamics": {"omega": [0.5, 1.0], "headings": [180.0]},
           "bodies": list(bodies) or [_box()]}
    raw.update(tables)
    return raw


def _case(tmp_path: Path, raw: dict):
    return case_from_dict(raw, path=tmp_path / "sanity.toml")


def _refused(case, key: str, value, *, path: Path | None = None) -> str:
    """The pipeline's refusal of ``case`` (before its database): the message names the case
    file, ``key`` and ``value``, and no results file was written."""
    results = (path or Path(case.path).parent) / "results" / "results.h5"
    with pytest.raises(CaseError) as err:
        Pipeline(case, results, solvers=refusing_solvers()).database()   # no BEM may start
    message = str(err.value)
    assert "\n" not in message
    assert str(case.path) in message and f": {key}:" in message, message
    assert repr(value) in message, message
    assert not results.exists() and not results.parent.exists()
    return message


def _load_refused(tmp_path: Path, raw: dict, key: str, value) -> str:
    with pytest.raises(CaseError) as err:
        _case(tmp_path, raw)
    message = str(err.value)
    assert "\n" not in message
    assert str(tmp_path / "sanity.toml") in message and f": {key}:" in message, message
    assert repr(value) in message, message
    return message


def _gm(kg: float, bm: float = BM_ROLL) -> float:
    return KB + bm - kg


def _zg_for_roll_gm(gm: float) -> float:
    """The centre of gravity's z [m] in the hull frame giving a roll GM of ``gm`` [m]."""
    return KB + BM_ROLL - gm - T      # KG = T + z_G


# -- the shipped cases pass -------------------------------------------------------------------
@pytest.mark.parametrize("path", sorted(CASES.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_cases_pass_every_check(path):
    case = load_case(path)
    for configuration in case.configurations:
        check_configuration(case, configuration.name)
    check_attachments(case)


def test_box_metacentric_heights_are_the_closed_form(tmp_path):
    zg = -0.3
    case = _case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.0, zg])))
    (body,) = configuration_bodies(case)
    gm = sanity.metacentric_heights(body, rho=RHO, g=G)
    np.testing.assert_allclose(gm, [_gm(T + zg), _gm(T + zg, BM_PITCH)], rtol=1e-12)


# -- hulls: waterline, sea floor, waterplane, volume -----------------------------------------
def test_hull_entirely_above_water_is_refused(tmp_path):
    # was: volume -480 m^3 stored and a negative "displacement" mass
    case = _case(tmp_path, _raw(_box(position=[0.0, 0.0, 4.0])))
    message = _refused(case, "bodies[0].position", [0.0, 0.0, 4.0])
    assert "lifts the whole hull out of the water" in message and "position z must be 0" in message


def test_hull_partly_above_the_waterline_is_refused(tmp_path):
    case = _case(tmp_path, _raw(_box(position=[0.0, 0.0, 0.5])))
    message = _refused(case, "bodies[0].position", [0.0, 0.0, 0.5])
    assert "top to z = +0.5 m" in message


def test_fully_submerged_hull_is_refused(tmp_path):
    # was: the volume of a 12 m column (6x the box's) and C33 as if it had a waterplane
    case = _case(tmp_path, _raw(_box(position=[0.0, 0.0, -10.0])))
    message = _refused(case, "bodies[0].position", [0.0, 0.0, -10.0])
    assert "fully submerged" in message and "no waterplane" in message


def _write_gdf(path: Path, mesh) -> Path:
    lines = ["simcat test", "1.0 9.81", "0 0", str(len(mesh.faces))]
    lines += [" ".join(f"{c:.9f}" for c in v) for v in mesh.corners.reshape(-1, 3)]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_mesh_hull_below_the_sea_floor_is_refused(tmp_path):
    gdf = _write_gdf(tmp_path / "deep.gdf", box_mesh(length=L, beam=B, draft=12.0, panel_size=2.0))
    raw = _raw({**_box(), "hull": {"type": "mesh", "file": str(gdf)}},
               environment={"water_depth": 10.0})
    message = _refused(_case(tmp_path, raw), "bodies[0].hull.file", str(gdf))
    assert "sea floor" in message and "z = -12 m" in message


def test_hull_touching_the_waterline_at_a_point_has_no_waterplane(tmp_path):
    # a closed tetrahedron standing on its apex at z = 0: a volume, but no waterplane
    apex, base = [0.0, 0.0, 0.0], [[5.0, 0.0, -4.0], [-2.5, 4.33, -4.0], [-2.5, -4.33, -4.0]]
    vertices = np.array([apex, *base])
    faces = [[0, 1, 2, 2], [0, 2, 3, 3], [0, 3, 1, 1], [1, 3, 2, 2]]   # outward
    corners = vertices[np.array(faces)]
    gdf = tmp_path / "tetra.gdf"
    lines = ["tetra", "1.0 9.81", "0 0", str(len(faces))] + [" ".join(map(str, v)) for v in corners.reshape(-1, 3)]
    gdf.write_text("\n".join(lines) + "\n")
    raw = _raw({**_box(center_of_gravity=[0.0, 0.0, -3.0]), "hull": {"type": "mesh", "file": str(gdf)}})
    message = _refused(_case(tmp_path, raw), "bodies[0].hull.file", str(gdf))
    assert "has no waterplane" in message


def test_mesh_volume_must_match_the_closed_form(tmp_path, monkeypatch):
    """A box whose panels hold another volume than L B T (simulated: the panels of a 2.5 m
    draft for a 2 m box, 25 % more) is refused; within 1 % it passes."""
    real = sanity.hull_mesh

    def wrong(spec, *, panel_size, grading="uniform"):
        return box_mesh(length=L, beam=B, draft=2.5, panel_size=panel_size).translated(spec.position)

    monkeypatch.setattr(sanity, "hull_mesh", wrong)
    message = _refused(_case(tmp_path, _raw()), "bodies[0].hull", "box")
    assert f"displaces {1.25 * V:.6g} m^3" in message and f"gives {V:.6g} m^3" in message
    assert "25.0% apart, more than 1%" in message

    def close(spec, *, panel_size, grading="uniform"):   # 0.5 % more: within the tolerance
        return box_mesh(length=L, beam=B, draft=T * 1.005, panel_size=panel_size).translated(spec.position)

    monkeypatch.setattr(sanity, "hull_mesh", close)
    sanity.check_geometry(_case(tmp_path, _raw()))
    monkeypatch.setattr(sanity, "hull_mesh", real)


def test_coarse_cylinder_polygon_is_a_warning_not_a_refusal(tmp_path, caplog):
    """The 8-sided polygon of a coarse cylinder mesh holds 10 % less than the circle: that is
    the discretisation (mass = displacement follows it), logged, not refused."""
    raw = _raw({"name": "c", "hull": {"type": "cylinder", "radius": 2.0, "draft": 4.0},
                "center_of_gravity": [0.0, 0.0, -3.0], "radii_of_gyration": [1.0, 1.0, 1.0]},
               mesh={"panel_size": 2.0})
    case = _case(tmp_path, raw)
    (spec,) = case.bodies
    mesh = sanity.hull_mesh(spec, panel_size=2.0)
    factor = sanity.polygon_factor(spec, mesh)
    assert factor == pytest.approx(8 * np.sin(2 * np.pi / 8) / (2 * np.pi), rel=1e-12)
    with caplog.at_level(logging.WARNING, logger="simcat.hydro.sanity"):
        sanity.check_geometry(case)
    assert "10.0% less volume" in caplog.text


# -- overlaps ---------------------------------------------------------------------------------
def test_overlapping_hulls_are_refused(tmp_path):
    raw = _raw(_box("a"), _box("b", position=[5.0, 2.0, 0.0]))
    message = _refused(_case(tmp_path, raw), "bodies[1].position", [5.0, 2.0, 0.0])
    assert "overlaps hull" in message and "inside it" in message


def test_two_bodies_at_the_same_place_are_refused(tmp_path):
    raw = _raw(_box("a"), _box("b"))
    message = _refused(_case(tmp_path, raw), "bodies[1].position", [0.0, 0.0, 0.0])
    assert "stands where hull 'b' stands" in message and "coincident panels" in message


def test_touching_faces_are_refused_unless_left_unmeshed(tmp_path):
    """Two boxes end to end (the hinged halves of Newman's barge): with both end faces meshed
    the panels coincide and the BEM is singular; with them omitted, the case passes."""
    fore = {**_box("fore", position=[L / 2, 0.0, 0.0])}
    aft = {**_box("aft", position=[-L / 2, 0.0, 0.0])}
    _refused(_case(tmp_path, _raw(fore, aft)), "bodies[1].position", [-L / 2, 0.0, 0.0])
    fore["hull"] = {**fore["hull"], "omit_faces": ["aft"]}
    aft["hull"] = {**aft["hull"], "omit_faces": ["fore"]}
    sanity.check_geometry(_case(tmp_path, _raw(fore, aft)))


def test_mesh_hull_inside_a_box_is_refused(tmp_path):
    """A mesh hull (winding-number test) inside a box hull's volume."""
    gdf = _write_gdf(tmp_path / "small.gdf", box_mesh(length=4.0, beam=4.0, draft=1.0, panel_size=1.0))
    small = {**_box("small", position=[1.0, 0.0, 0.0]), "hull": {"type": "mesh", "file": str(gdf)},
             "center_of_gravity": [0.0, 0.0, -0.5], "radii_of_gyration": [1.0, 1.0, 1.0]}
    raw = _raw(small, _box("big"))
    message = _refused(_case(tmp_path, raw), "bodies[1].position", [0.0, 0.0, 0.0])
    assert "overlaps hull 'big'" in message
    inside = sanity.winding_number(np.array([[1.0, 0.0, -0.5], [9.0, 0.0, -0.5]]),
                                   load_mesh_file(gdf).translated([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(inside, [1.0, 0.0], atol=1e-9)


# -- statics ----------------------------------------------------------------------------------
def test_centre_of_gravity_10_m_above_the_waterline_capsizes(tmp_path):
    case = _case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.0, 10.0])))
    message = _refused(case, "bodies[0].center_of_gravity", [0.0, 0.0, 10.0])
    assert f"roll metacentric height (KB + BM - KG) GM = {_gm(T + 10.0):.4g} m" in message   # -6.833 m
    assert "allow_unstable = true" in message


@pytest.mark.parametrize(("gm", "refused"), [(0.0, True), (0.005, True), (0.02, False), (-0.3, True)])
def test_near_zero_metacentric_height_is_refused(tmp_path, gm, refused):
    """GM at or below 0.05 % of the 20 m waterplane (0.01 m) counts as none."""
    zg = _zg_for_roll_gm(gm)
    case = _case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.0, zg])))
    (body,) = configuration_bodies(case)
    assert sanity.metacentric_heights(body, rho=RHO, g=G)[0] == pytest.approx(gm, abs=1e-9)
    if refused:
        _refused(case, "bodies[0].center_of_gravity", [0.0, 0.0, zg])
    else:
        check_configuration(case)


def test_allow_unstable_waives_the_statics(tmp_path):
    case = _case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.0, 10.0], allow_unstable=True)))
    assert case.bodies[0].allow_unstable
    check_configuration(case)


def _roll_spring(body: str, k: float, body_b: str = "earth") -> dict:
    return {"name": f"roll_{body}", "type": "spring", "body": body, "body_b": body_b,
            "point": [0.0, 0.0, 0.0], "stiffness": [0.0, 0.0, 0.0, k, 0.0, 0.0]}


@pytest.mark.parametrize(("k_gm", "refused"), [(1.0, False), (0.4, True)])
def test_connector_stiffness_counts_in_the_metacentric_height(tmp_path, k_gm, refused):
    """GM = -0.5 m alone; a roll spring to the earth of k = rho g V x 1.0 m gives an effective
    GM = -0.5 + 1.0 = +0.5 m (kept); of rho g V x 0.4 m, -0.1 m (refused)."""
    zg = _zg_for_roll_gm(-0.5)
    raw = _raw(_box(center_of_gravity=[0.0, 0.0, zg]),
               connectors=[_roll_spring("b", RHO * G * V * k_gm)])
    case = _case(tmp_path, raw)
    if refused:
        message = _refused(case, "bodies[0].center_of_gravity", [0.0, 0.0, zg])
        assert "with the connectors' and moorings' stiffness, (C + K)/(m g)) GM = -0.1 m" in message
    else:
        check_configuration(case)


def test_bodies_tied_together_are_checked_as_one_system(tmp_path):
    """Two boxes of GM = -0.5 m tied by a relative roll spring of rho g V x 1.0 m: each passes
    alone (-0.5 + 1.0 m, the other held), but rolling together the spring does nothing and the
    pair has GM = -0.5 m."""
    zg = _zg_for_roll_gm(-0.5)
    raw = _raw(_box("b1", position=[0.0, -8.0, 0.0], center_of_gravity=[0.0, 0.0, zg]),
               _box("b2", position=[0.0, 8.0, 0.0], center_of_gravity=[0.0, 0.0, zg]),
               connectors=[_roll_spring("b1", RHO * G * V, "b2")])
    message = _refused(_case(tmp_path, raw), "bodies[0].center_of_gravity", [0.0, 0.0, zg])
    assert "have a mode without restoring, mostly b1.roll: effective GM -0.5 m" in message


def test_variant_connectors_are_checked_too(tmp_path):
    zg = _zg_for_roll_gm(-0.5)
    raw = _raw(_box(center_of_gravity=[0.0, 0.0, zg]),
               connectors=[_roll_spring("b", RHO * G * V)],
               frequency_domain={},
               variants=[{"name": "soft", "set": {"connectors[0].stiffness": [0, 0, 0, RHO * G * V * 0.4, 0, 0]}}])
    message = _refused(_case(tmp_path, raw), "bodies[0].center_of_gravity", [0.0, 0.0, zg])
    assert "(variant 'soft')" in message


def test_centre_of_gravity_50_m_outside_the_hull_is_no_equilibrium(tmp_path):
    """G 50 m forward of B on a 20 m box: the linear restoring would trim it by
    50 m / GM_L = 3 rad (GM_L = BM_L = 16.7 m with KG = KB)."""
    case = _case(tmp_path, _raw(_box(center_of_gravity=[50.0, 0.0, -1.0])))
    message = _refused(case, "bodies[0].center_of_gravity", [50.0, 0.0, -1.0])
    assert f"static trim of {np.rad2deg(50.0 / BM_PITCH):.3g} deg" in message   # 172 deg


def test_small_transverse_offset_of_the_centre_of_gravity(tmp_path):
    """G 0.5 m off the centre line: heel 0.5 / GM = 0.12 rad = 6.9 deg (refused); 0.05 m gives
    0.69 deg (kept)."""
    case = _case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.5, -1.0])))
    message = _refused(case, "bodies[0].center_of_gravity", [0.0, 0.5, -1.0])
    assert f"static heel of {np.rad2deg(0.5 / BM_ROLL):.3g} deg" in message
    check_configuration(_case(tmp_path, _raw(_box(center_of_gravity=[0.0, 0.05, -1.0]))))


# -- attachment points ------------------------------------------------------------------------
def test_connector_point_far_from_its_body_is_refused(tmp_path):
    spring = {"name": "mooring", "type": "spring", "body": "b", "point": [100.0, 0.0, 0.0],
              "stiffness": [1e4, 1e4, 0.0, 0.0, 0.0, 1e6]}
    message = _refused(_case(tmp_path, _raw(connectors=[spring])), "connectors[0].point", [100.0, 0.0, 0.0])
    assert "stands 90 m from its wetted hulls" in message and "allowed 5 m" in message


def test_hinge_and_superelement_nodes_near_both_bodies(tmp_path):
    """A hinge's point attaches to both bodies; a superelement's nodes (positions in its file)
    each to its own."""
    from simcat.connectors import Superelement, write_superelement

    pair = (_box("fore", position=[12.0, 0.0, 0.0]), _box("aft", position=[-12.0, 0.0, 0.0]))
    hinge = {"name": "hinge", "type": "hinge", "body": "fore", "body_b": "aft", "point": [0.0, 0.0, 0.0],
             "axis": [0.0, 1.0, 0.0]}
    check_attachments(_case(tmp_path, _raw(*pair, connectors=[hinge])))
    far = {**hinge, "point": [0.0, 30.0, 0.0]}
    message = _refused(_case(tmp_path, _raw(*pair, connectors=[far])), "connectors[0].point", [0.0, 30.0, 0.0])
    assert "connector 'hinge' attaches to body 'fore'" in message
    write_superelement(tmp_path / "tie.npz", Superelement(
        node_names=("a", "b"), node_positions=np.array([[-3.0, 0.0, 1.0], [200.0, 0.0, 1.0]]),
        stiffness=np.eye(12), mass=np.zeros((12, 12)), damping=np.zeros((12, 12))))
    tie = {"name": "tie", "type": "matrix", "file": "tie.npz", "bodies": ["aft", "fore"]}
    message = _refused(_case(tmp_path, _raw(*pair, connectors=[tie])), "connectors[0].file", [200.0, 0.0, 1.0])
    assert "connector 'tie' node 'b' attaches to body 'fore' but stands 178 m" in message


def test_beam_node_on_the_wrong_barge_is_refused(tmp_path):
    """twin_barges_beams with the aft beam's end at barge2's deck edge attached to barge1."""
    case = shipped_case("twin_barges_beams", {"connectors[0].nodes[3].body": "barge1"},
                        mesh={"panel_size": 6.0, "symmetry": True})
    message = _refused(case, "connectors[0].nodes[3].position", [-22.86, 20.5, 2.1], path=tmp_path)
    assert "connector 'beam_aft' node 'end2' attaches to body 'barge1'" in message


def test_contact_point_far_from_its_body_is_refused(tmp_path):
    """float_over_mating with barge1's fender attached to barge2, 41 m away."""
    case = shipped_case("float_over_mating", {"nonlinear_forces[4].body": "barge2"},
                        mesh={"panel_size": 8.0, "symmetry": True})
    message = _refused(case, "nonlinear_forces[4].point", [0.0, -20.5, 1.0], path=tmp_path)
    assert "contact 'fender_1' attaches to body 'barge2'" in message


def test_contact_gap_must_agree_in_sign_with_the_geometry(tmp_path):
    """The LMU pads stand 0.15 m above the receptacles; a normal pointing up makes the
    geometry's gap -0.15 m against the stated +0.15 m."""
    with pytest.raises(CaseError) as err:
        shipped_case("float_over_mating", {"nonlinear_forces[0].normal": [0.0, 0.0, 1.0]})
    message = str(err.value)
    assert "float_over_mating.toml: nonlinear_forces[0].gap:" in message and "(got 0.15)" in message
    assert "-0.15 m" in message
    # a preload (gap < 0) needs the points to overlap along the normal
    case = shipped_case("float_over_mating", {"nonlinear_forces[0].gap": -0.05,
                                              "nonlinear_forces[0].point_b": [-6.0, -6.0, 8.2]})
    assert case.stages.nonlinear_forces[0].offset == -0.05


# -- the case file: name, headings, frequencies ----------------------------------------------
@pytest.mark.parametrize("name", ["", ".", "..", "a/b", "../up", "/abs", "-x", "two words", "x\n"])
def test_case_name_must_be_one_safe_folder(tmp_path, name):
    _load_refused(tmp_path, _raw(name=name), "name", name)


def test_case_name_from_an_unsafe_file_stem(tmp_path):
    raw = _raw()
    del raw["name"]
    with pytest.raises(CaseError, match="defaults to the file's stem"):
        case_from_dict(raw, path=tmp_path / "my case.toml")
    assert case_from_dict(raw, path=tmp_path / "my_case-2.toml").name == "my_case-2"


def test_empty_headings_are_refused(tmp_path):
    _load_refused(tmp_path, _raw(hydrodynamics={"omega": [0.5, 1.0], "headings": []}),
                  "hydrodynamics.headings", [])


@pytest.mark.parametrize(("grid", "refine", "key", "value"), [
    ({"omega": {"start": 0.2, "stop": 1.5, "num": 27}}, [{"from": 1.4, "to": 1.8, "step": 0.02}],
     "hydrodynamics.refine[0].to", 1.8),
    ({"omega": [0.5, 1.0]}, [{"from": 0.1, "to": 0.6, "step": 0.1}], "hydrodynamics.refine[0].from", 0.1),
    ({"periods": [4.0, 20.0]}, [{"from": 2.0, "to": 6.0, "step": 1.0}], "hydrodynamics.refine[0].from", 2.0),
])
def test_refinement_outside_the_band_is_refused(tmp_path, grid, refine, key, value):
    message = _load_refused(tmp_path, _raw(hydrodynamics={**grid, "refine": refine}), key, value)
    assert "outside the band" in message


def test_duplicate_frequencies(tmp_path, caplog):
    _load_refused(tmp_path, _raw(hydrodynamics={"omega": [0.5, 0.7, 0.5]}), "hydrodynamics.omega", 0.5)
    _load_refused(tmp_path, _raw(hydrodynamics={"periods": [8.0, 6.0, 8.0]}), "hydrodynamics.periods", 8.0)
    _load_refused(tmp_path, _raw(hydrodynamics={"omega": {"start": 1.0, "stop": 1.0, "num": 3}}),
                  "hydrodynamics.omega.stop", 1.0)
    # refinement points on the grid's own are merged, and the log says so
    with caplog.at_level(logging.INFO, logger="simcat.case"):
        case = _case(tmp_path, _raw(hydrodynamics={"omega": {"start": 0.2, "stop": 1.0, "num": 5},
                                                   "refine": [{"from": 0.4, "to": 0.6, "step": 0.1}]}))
    np.testing.assert_allclose(case.hydrodynamics.omega, [0.2, 0.4, 0.5, 0.6, 0.8, 1.0])
    assert "2 refinement frequencies coincide with others of the grid and were merged; 6 BEM" in caplog.text


def test_refinement_never_passes_its_end(tmp_path):
    case = _case(tmp_path, _raw(hydrodynamics={"omega": [0.5, 1.2],
                                               "refine": [{"from": 0.9, "to": 1.0, "step": 0.06}]}))
    np.testing.assert_allclose(case.hydrodynamics.omega, [0.5, 0.9, 0.96, 1.2])


# -- mesh files (checked when the case loads) ------------------------------------------------
def _mesh_raw(path: Path, **hull) -> dict:
    return _raw({**_box(), "hull": {"type": "mesh", "file": str(path), **hull}})


def _write_stl(path: Path, mesh) -> Path:
    import meshio

    tris = np.concatenate([mesh.faces[:, [0, 1, 2]], mesh.faces[:, [0, 2, 3]]])
    tris = tris[(tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 2] != tris[:, 0])]
    meshio.write(path, meshio.Mesh(mesh.vertices, [("triangle", tris)]), binary=True)
    return path


def test_stl_mesh_loads_and_equals_the_box(tmp_path):
    """An STL file (meshio) of a closed box cut by the waterline gives the box's hydrostatics."""
    from simcat.hydro.meshing import _grid

    wetted = box_mesh(length=L, beam=B, draft=T + 3.0, panel_size=2.0).translated([0.0, 0.0, 3.0])
    deck = _grid(np.array([-L / 2, -B / 2, 3.0]), np.eye(3)[0] * L, np.eye(3)[1] * B, 10, 5)
    stl = _write_stl(tmp_path / "box.stl", wetted.join(deck))
    case = _case(tmp_path, _mesh_raw(stl))
    check_configuration(case)
    (body,) = configuration_bodies(case)
    assert body.integrals.volume == pytest.approx(V, rel=1e-9)
    assert body.integrals.area == pytest.approx(L * B, rel=1e-9)
    np.testing.assert_allclose(sanity.metacentric_heights(body, rho=RHO, g=G),
                               [_gm(T - 1.0), _gm(T - 1.0, BM_PITCH)], rtol=1e-9)


def test_symmetric_gdf_loads_whole(tmp_path):
    """A GDF with a plane of symmetry (ISY = 1) holding the half y > 0: Capytaine's symmetric
    mesh is merged, so both halves are there (the plain ``faces`` numbered the second half's
    vertices as the first's)."""
    full = box_mesh(length=L, beam=B, draft=T, panel_size=2.0)
    half = full.subset(full.centers[:, 1] > 0)
    lines = ["half box", "1.0 9.81", "0 1", str(len(half.faces))]
    lines += [" ".join(f"{c:.9f}" for c in v) for v in half.corners.reshape(-1, 3)]
    (tmp_path / "half.gdf").write_text("\n".join(lines) + "\n")
    mesh = load_mesh_file(tmp_path / "half.gdf")
    assert len(mesh.faces) == len(full.faces)
    np.testing.assert_allclose(np.sort(mesh.centers, axis=0), np.sort(full.centers, axis=0), atol=1e-8)


def test_unloadable_mesh_file_is_refused_when_the_case_loads(tmp_path):
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"this is no mesh")
    message = _load_refused(tmp_path, _mesh_raw(junk), "bodies[0].hull.file", str(junk))
    assert "Capytaine cannot load it" in message
    odd = tmp_path / "box.xyz"
    odd.write_text("1 2 3\n")
    _load_refused(tmp_path, _mesh_raw(odd), "bodies[0].hull.file", str(odd))


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_unreadable_mesh_file_is_refused(tmp_path):
    stl = _write_stl(tmp_path / "box.stl", box_mesh(length=L, beam=B, draft=T, panel_size=2.0))
    stl.chmod(0)
    try:
        message = _load_refused(tmp_path, _mesh_raw(stl), "bodies[0].hull.file", str(stl))
    finally:
        stl.chmod(0o644)
    assert "cannot be read" in message


@pytest.mark.parametrize(("defect", "words"), [
    ("inward", "normals pointing into the hull"),
    ("flipped", "normals point opposite ways"),
    ("hole", "is not closed below the waterline"),
    ("lid", "panels on the waterline z = 0"),
    ("above", "has no panel below the waterline"),
])
def test_defective_mesh_file_is_refused_when_the_case_loads(tmp_path, defect, words):
    from simcat.hydro.meshing import PanelMesh, _grid

    mesh = box_mesh(length=L, beam=B, draft=T, panel_size=2.0)
    if defect == "inward":
        mesh = PanelMesh(mesh.vertices, mesh.faces[:, ::-1])
    elif defect == "flipped":
        faces = mesh.faces.copy()
        faces[3] = faces[3][::-1]
        mesh = PanelMesh(mesh.vertices, faces)
    elif defect == "hole":
        mesh = mesh.subset(np.arange(len(mesh.faces)) != 3)
    elif defect == "lid":
        mesh = mesh.join(_grid(np.array([-L / 2, -B / 2, 0.0]), np.eye(3)[0] * L, np.eye(3)[1] * B, 10, 5))
    else:
        mesh = mesh.translated([0.0, 0.0, T + 1.0])
    stl = _write_stl(tmp_path / f"{defect}.stl", mesh)
    message = _load_refused(tmp_path, _mesh_raw(stl), "bodies[0].hull.file", str(stl))
    assert words in message, message


def test_mesh_hull_with_hanging_nodes_passes(tmp_path):
    """A box whose bottom is panelled finer than its sides (edges not shared one to one) is
    closed all the same: the geometric test passes it."""
    coarse = box_mesh(length=L, beam=B, draft=T, panel_size=4.0)
    fine = box_mesh(length=L, beam=B, draft=T, panel_size=1.0)
    bottom = np.isclose(fine.centers[:, 2], -T)
    mesh = coarse.subset(~np.isclose(coarse.centers[:, 2], -T)).join(fine.subset(bottom))
    check_configuration(_case(tmp_path, _mesh_raw(_write_gdf(tmp_path / "hanging.gdf", mesh))))


# -- the command line -------------------------------------------------------------------------
def test_cli_refuses_an_unstable_case_in_one_line_without_results(tmp_path, capsys):
    text = (f'name = "sanity"\n[environment]\nwater_depth = 100.0\n[mesh]\npanel_size = 2.0\n'
            f'[hydrodynamics]\nomega = [0.5, 1.0]\nheadings = [180.0]\n[[bodies]]\nname = "b"\n'
            f'hull = {{type = "box", length = {L}, beam = {B}, draft = {T}}}\n'
            'center_of_gravity = [0.0, 0.0, 10.0]\n'
            'radii_of_gyration = [3.0, 6.0, 6.0]\n')
    path = tmp_path / "sanity.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert main(["--quiet", "bem", str(path), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert str(path) in err[0] and "bodies[0].center_of_gravity" in err[0] and "[0.0, 0.0, 10.0]" in err[0]
    assert not (out / "results.h5").exists()
