"""No silent nonsense, round 2 -- geometry and modes: a hinge line far from the hulls, faces
left unmeshed that no other hull closes, negative mode and hinge stiffness. Each is refused in
one line naming the case file, the dotted key and the value, before any BEM work."""

from __future__ import annotations

import numpy as np
import pytest
from checks_fixtures import L, box, case, load_refused, raw, refused
from conftest import refusing_solvers

from simcat.app.preflight import check_configuration
from simcat.hydro.sanity_geometry import line_box_distance


def _halves(gap: float = 0.0, *, fore_omit=("aft",), aft_omit=("fore",), aft_beam: float | None = None) -> list[dict]:
    """Two 20 m boxes end to end along x, ``gap`` [m] apart, their facing ends unmeshed."""
    aft_hull = {"omit_faces": list(aft_omit)} | ({"beam": aft_beam} if aft_beam else {})
    return [box("fore", (L / 2 + gap / 2, 0.0, 0.0), omit_faces=list(fore_omit)),
            box("aft", (-L / 2 - gap / 2, 0.0, 0.0), **aft_hull)]


def _hinged(point, axis=(0.0, 1.0, 0.0), stiffness: float = 0.0, **body_extra) -> dict:
    bodies = [{**b, **body_extra} for b in _halves()]
    group = {"name": "barge", "members": ["fore", "aft"],
             "modes": [{"name": "hinge", "kind": "hinge", "point": list(point), "axis": list(axis),
                        "body": "aft", "body_b": "fore", "stiffness": stiffness}]}
    return raw(*bodies, groups=[group])


# -- hinge lines ------------------------------------------------------------------------------
def test_line_box_distance_is_the_closed_form():
    box_ = np.array([[-20.0, -5.0, -2.0], [20.0, 5.0, 0.0]])
    assert line_box_distance([960.0, 0.0, 0.0], [0.0, 1.0, 0.0], box_) == pytest.approx(940.0, rel=1e-9)
    # a line along y through the box at any point of it: 0; a line along z beside a corner: the
    # horizontal distance to the corner, sqrt(3^2 + 4^2) = 5
    assert line_box_distance([0.0, 960.0, 0.0], [0.0, 1.0, 0.0], box_) == pytest.approx(0.0, abs=1e-9)
    assert line_box_distance([23.0, 9.0, 7.0], [0.0, 0.0, 1.0], box_) == pytest.approx(5.0, rel=1e-9)
    # skew line y = x + 40, z = 0: the box's nearest point is its corner (-20, 5) (largest
    # y - x, 25), at (40 - 25) / sqrt 2
    a = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    assert line_box_distance([0.0, 40.0, 0.0], a, box_) == pytest.approx(abs(-20 - 5 + 40) / np.sqrt(2), rel=1e-9)


def test_hinge_line_960_m_beyond_the_bodies_is_refused(tmp_path):
    message = refused(case(tmp_path, _hinged([960.0, 0.0, 0.0])), "groups[0].modes[0].point",
                      [960.0, 0.0, 0.0])
    assert "passes 960 m from the wetted hulls of ['aft']" in message and "allowed 5 m" in message


def test_hinge_line_is_measured_from_the_line_not_the_point(tmp_path):
    """The hinge along y through (0, 960, 0) is the line through the joint: it passes."""
    check_configuration(case(tmp_path, _hinged([0.0, 960.0, 0.0])))
    check_configuration(case(tmp_path, _hinged([0.0, 0.0, 0.0])))


# -- unmeshed faces ---------------------------------------------------------------------------
def test_halves_face_to_face_with_their_cut_open_pass(tmp_path):
    check_configuration(case(tmp_path, raw(*_halves())))
    # within 1 % of the 2 m panel size: a 1 cm slit is no opening
    check_configuration(case(tmp_path, raw(*_halves(0.01))))


@pytest.mark.parametrize("gap", [100.0, 0.5])
def test_hinged_halves_apart_with_their_cut_faces_open_are_refused(tmp_path, gap):
    message = refused(case(tmp_path, raw(*_halves(gap))), "bodies[0].hull.omit_faces", ["aft"])
    assert f"leaves its aft face (x = {gap / 2:.4g} m) unmeshed" in message
    assert "100% of it is open to the sea" in message


def test_omit_faces_on_a_lone_body_is_refused(tmp_path):
    message = refused(case(tmp_path, raw(box("b", omit_faces=["port"]))), "bodies[0].hull.omit_faces",
                      ["port"])
    assert "port face (y = 5 m)" in message and "100% of it is open" in message


def test_a_face_only_partly_closed_is_refused(tmp_path):
    """The aft half half as wide: half of the fore half's cut is open to the sea."""
    message = refused(case(tmp_path, raw(*_halves(aft_beam=5.0))), "bodies[0].hull.omit_faces", ["aft"])
    assert "50% of it is open" in message


def test_a_face_closed_by_a_meshed_face_is_refused(tmp_path):
    """One half leaves the cut open, the other meshes it: a single sheet of panels with water
    on both sides."""
    message = refused(case(tmp_path, raw(*_halves(aft_omit=()))), "bodies[0].hull.omit_faces", ["aft"])
    assert "hull 'aft' closes it with its fore face meshed: omit that face too" in message


def test_a_configuration_with_one_half_alone_is_refused(tmp_path):
    table = raw(*_halves(), configurations=[{"name": "both", "members": ["fore", "aft"]},
                                            {"name": "fore_only", "members": ["fore"]}])
    the_case = case(tmp_path, table)
    check_configuration(the_case, "both")
    with pytest.raises(Exception, match=r"bodies\[0\]\.hull\.omit_faces: .*configuration 'fore_only'"):
        check_configuration(the_case, "fore_only")


def test_a_later_configurations_fault_is_refused_before_the_first_ones_bem(tmp_path):
    """The first configuration is sound and the second leaves a face open: the pipeline's first
    database request refuses the second before any BEM (the injected BEM would fail the test)."""
    from simcat.app.pipeline import Pipeline

    table = raw(*_halves(), configurations=[{"name": "both", "members": ["fore", "aft"]},
                                            {"name": "fore_only", "members": ["fore"]}])
    results = tmp_path / "results.h5"
    with pytest.raises(Exception, match=r"bodies\[0\]\.hull\.omit_faces: .*configuration 'fore_only'"):
        Pipeline(case(tmp_path, table), results, solvers=refusing_solvers()).database("both")
    assert not results.exists()


# -- stiffness of modes and hinges ------------------------------------------------------------
def test_negative_hinge_stiffness_is_refused_when_the_case_loads(tmp_path):
    message = load_refused(tmp_path, _hinged([0.0, 0.0, 0.0], stiffness=-1e6),
                           "groups[0].modes[0].stiffness", -1e6)
    assert "C77 < 0" in message and "allow_unstable" in message
    case(tmp_path, _hinged([0.0, 0.0, 0.0], stiffness=1e6))
    case(tmp_path, _hinged([0.0, 0.0, 0.0], stiffness=-1e6, allow_unstable=True))


def test_negative_mode_stiffness_of_an_imported_database_is_refused(tmp_path):
    (tmp_path / "w.1").write_text("")    # read only later, by the pipeline
    flex = box("barge") | {"modes": [{"name": "flex", "mass": 1e5, "stiffness": -4e6}]}
    table = raw(flex, hydrodynamics={"source": "w.1", "source_format": "wamit"})
    del table["hydrodynamics"]["omega"], table["hydrodynamics"]["headings"]
    load_refused(tmp_path, table, "bodies[0].modes[0].stiffness", -4e6)
    flex["modes"][0]["stiffness"] = 0.0
    case(tmp_path, table)


def test_imported_mode_with_negative_total_restoring_is_refused(tmp_path):
    """The database's own C77 = -2e6 with a structural 1e6: C77 = -1e6 < 0 is refused once the
    database is read, before anything is written; 3e6 gives +1e6 and passes."""
    from test_generalised_modes import CASE, _db

    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline
    from simcat.errors import CaseError
    from simcat.io.wamit import write_wamit

    db = _db((("mode7",),), coupled=False)
    c = db.hydrostatic_stiffness.copy()
    c[6, 6] = -2e6
    write_wamit(db.replace(hydrostatic_stiffness=c), tmp_path, stem="w", digits=17)
    (tmp_path / "c.toml").write_text(CASE.replace("stiffness = 4.0e6", "stiffness = 1.0e6"))
    results = tmp_path / "results" / "results.h5"
    with pytest.raises(CaseError) as err:
        Pipeline(load_case(tmp_path / "c.toml"), results, solvers=refusing_solvers()).database()
    message = str(err.value)
    assert str(tmp_path / "c.toml") in message and ": bodies[0].modes[0].stiffness:" in message
    assert "C77 = -1e+06 (the database's -2e+06 plus this stiffness)" in message and "(got 1000000.0)" in message
    assert not results.exists()
    (tmp_path / "c.toml").write_text(CASE.replace("stiffness = 4.0e6", "stiffness = 3.0e6"))
    Pipeline(load_case(tmp_path / "c.toml"), results, solvers=refusing_solvers()).database()
