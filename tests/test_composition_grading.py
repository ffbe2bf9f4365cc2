"""``[mesh] grading = "cosine"`` x the features of the composition table (docs/composition.md)
whose check is not one of tests/test_composition*.py's parametrised ones, on the composition
case (two 20 x 8 x 2 m boxes 6 m apart, 4 m panels)."""

from __future__ import annotations

import numpy as np
import pytest
from composition_fixtures import pair_raw
from test_composition_bem import _close, _is_transform, transform

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline

GRADED: dict[tuple[str, str], tuple[str, str]] = {
    ("group", "grading"): ("test_a_graded_group_is_the_transform_of_its_graded_hulls",
                           "the group solved on the graded meshes has the rigid transform of its "
                           "graded hulls solved apart: A, B, F, M, C"),
    ("hinge", "grading"): ("test_a_graded_group_is_the_transform_of_its_graded_hulls",
                           "the hinged group solved on the graded meshes has the rigid and hinge "
                           "transform of its graded hulls solved apart: A, B, F, M, C"),
    ("gap_lid", "grading"): ("test_the_gap_lid_on_graded_hulls_is_the_uniform_hulls_lid",
                             "the lid's panels and eps are the uniform hulls' (grading keeps every "
                             "hull corner, so the waterline boxes the gap is found from)"),
    ("probes", "grading"): ("test_graded_probes_are_capytaines_and_mirror_symmetric",
                            "the graded database with probes (direct method) equals Capytaine's on "
                            "the same meshes; the radiated elevation at the gap's centre is mirror "
                            "symmetric between the boxes"),
    ("mean_drift", "grading"): ("test_the_graded_drift_is_mirror_symmetric",
                                "head seas: box a's surge drift is b's, its sway and yaw b's mirrored "
                                "(pressure integration and control surface); beam seas: no surge"),
    ("moorings", "grading"): ("test_the_lines_act_on_the_graded_database",
                              "the moored RAOs are the graded database's with the spring tie and the "
                              "lines' K_lin at equilibrium and their dynamics, which moves sway"),
}
"""grading x feature -> (the test here, what it checks): rows of tests/test_composition.py."""

_MIRROR = 1e-6
"""Relative tolerance of a mirror symmetry of the graded pair (its meshes are mirror images to
round-off; the symmetric solve's results to ~1e-10 measured on the lid case, 1e-6 allowed as
tests/test_drift_compose.py does)."""


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    root = tmp_path_factory.mktemp("composition_grading")
    out: dict[tuple[str, ...], tuple[Pipeline, object]] = {}

    def get(*features: str) -> tuple[Pipeline, object]:
        if features not in out:
            folder = root / "_".join(features)
            folder.mkdir()
            p = Pipeline(case_from_dict(pair_raw(*features), path=folder / "pair.toml"), folder / "results.h5")
            out[features] = (p, p.database())
        return out[features]
    return get


@pytest.mark.parametrize("group", ["group", "hinge"])
def test_a_graded_group_is_the_transform_of_its_graded_hulls(group, solved) -> None:
    """group x grading, hinge x grading: the group (its own BEM of the joined graded hulls)
    equals the rigid (and hinge) transform of the two graded boxes solved apart, to round-off;
    the graded database is not the uniform one."""
    _, hulls = solved("grading")
    _, grouped = solved(group, "grading")
    T = transform(group == "hinge")
    assert len(grouped.dof_names) == T.shape[1]
    _is_transform(grouped, hulls, T, f"{group} x grading")
    _, uniform = solved(group)
    assert np.abs(grouped.added_mass - uniform.added_mass).max() > 1e-4 * np.abs(uniform.added_mass).max()


def test_the_gap_lid_on_graded_hulls_is_the_uniform_hulls_lid(tmp_path) -> None:
    from simcat.hydro.gaplid import configuration_lid

    uniform = case_from_dict(pair_raw("gap_lid"), path=tmp_path / "u.toml")
    graded = case_from_dict(pair_raw("gap_lid", "grading"), path=tmp_path / "g.toml")
    assert graded.mesh.grading == "cosine"
    a, b = configuration_lid(uniform), configuration_lid(graded)
    assert a is not None and b is not None
    np.testing.assert_array_equal(b.mesh.vertices, a.mesh.vertices)
    np.testing.assert_array_equal(b.weight, a.weight)
    assert b.rectangles == a.rectangles and len(a.rectangles) == 1
    assert graded.mesh.gap_lid == uniform.mesh.gap_lid             # the same eps


def test_graded_probes_are_capytaines_and_mirror_symmetric(solved) -> None:
    """probes x grading: the probes send the case to the direct method; its radiation damping
    equals Capytaine's ordinary solve on the same graded meshes (rtol 1e-6, as
    tests/test_gap_lid_case.py::test_probes_without_a_lid); at the probe on y = 0 the wave
    radiated by box a's heave is box b's, by a's sway minus b's."""
    _, plain = solved("grading")
    _, db = solved("probes", "grading")
    assert db.probe_names == ("p1",)
    np.testing.assert_allclose(db.radiation_damping, plain.radiation_damping, rtol=1e-6,
                               atol=1e-9 * np.abs(plain.radiation_damping).max())
    names = list(db.dof_names)
    eta = db.radiation_elevation[..., 0]           # (omega, dof) at p1
    tol = _MIRROR * np.abs(eta).max()
    np.testing.assert_allclose(eta[:, names.index("a.heave")], eta[:, names.index("b.heave")], rtol=0, atol=tol)
    np.testing.assert_allclose(eta[:, names.index("a.sway")], -eta[:, names.index("b.sway")], rtol=0, atol=tol)
    assert np.abs(eta[:, names.index("a.heave")]).max() > 1e-3 * np.abs(eta).max()


def test_the_graded_drift_is_mirror_symmetric(solved) -> None:
    """mean_drift x grading: the graded boxes are mirror images about y = 0 and each symmetric
    about x = 0. Head seas (180 deg): box a's surge drift equals b's, its sway and yaw are b's
    mirrored; beam seas (90 deg): no surge on either box; per method, to 1e-6 of the largest."""
    p, db = solved("mean_drift", "grading")
    r = p.raos().raos["main"]
    heading = list(np.round(np.rad2deg(db.heading)))
    head, beam = heading.index(180.0), heading.index(90.0)
    for q in ("mean_drift_pressure", "mean_drift_control_surface", "mean_drift"):
        d = getattr(r, q)
        tol = _MIRROR * np.nanmax(np.abs(d))
        np.testing.assert_allclose(d[head, :, 0], d[head, :, 6], rtol=0, atol=tol, err_msg=q)
        np.testing.assert_allclose(d[head, :, 1], -d[head, :, 7], rtol=0, atol=tol, err_msg=q)
        np.testing.assert_allclose(d[head, :, 5], -d[head, :, 11], rtol=0, atol=tol, err_msg=q)
        np.testing.assert_allclose(d[beam, :, [0, 6]], 0.0, rtol=0, atol=tol, err_msg=q)
        assert np.abs(d[head, :, 0]).max() > 1e-3 * np.nanmax(np.abs(d)), q


def test_the_lines_act_on_the_graded_database(tmp_path) -> None:
    """moorings x grading: the moored RAOs are the graded database's solved with the spring tie
    plus the lines' linearised stiffness at their equilibrium and their dynamics beyond it (the
    stored ``mooring_dynamics/``), to 1e-9, and the lines move sway
    (by more than 5 % of its peak, as on the lid's database)."""
    from simcat.app.moorings import mooring_impedance, mooring_statics, with_mooring_stiffness
    from simcat.freqdomain import extra_damping, solve_rao

    p = Pipeline(case_from_dict(pair_raw("moorings", "grading"), path=tmp_path / "pair.toml"),
                 tmp_path / "results.h5")
    assert p.case.mesh.grading == "cosine"
    rao = p.raos().raos["main"]
    db, conn = p.database(), p.connectors()
    _, k_lines = mooring_statics(p)
    damping = extra_damping(p.case, db, conn)
    excess = mooring_impedance(p).impedance(db.omega, without=k_lines)     # the lines' dynamics
    moored = solve_rao(db, with_mooring_stiffness(conn, k_lines, tuple(db.dof_names)), extra_damping=damping,
                       extra_impedance=excess)
    free = solve_rao(db, conn, extra_damping=damping)
    _close(rao.motion, moored.motion, "moorings x grading: motions", tol=1e-9)
    sway = [db.dof_names.index("a.sway"), db.dof_names.index("b.sway")]
    change = np.abs(rao.motion[..., sway] - free.motion[..., sway]).max()
    assert change > 0.05 * np.abs(free.motion[..., sway]).max()
