"""``[mesh] error_estimate``: Richardson estimate of the BEM's discretisation error, its linear
propagation to the RAOs, the refined solve through the pipeline (simcat.app.bem_error)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest

from simcat.app.bem_error import (
    REFINEMENT,
    coefficient_errors,
    effective_ratio,
    motion_error,
    observed_order,
    refined_case,
    richardson_error,
)
from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.app.results.hydro import error_summary
from simcat.app.solvers import DEFAULT_SOLVERS
from simcat.errors import CaseError
from simcat.hydro.bem import solve_case


def test_richardson_is_exact_for_an_error_of_the_assumed_order() -> None:
    """Q(h) = Q0 + c h: the estimate from h and h/sqrt(2) is Q(h) - Q0 exactly (complex too);
    Q0 + c h^2 on three meshes gives the observed order 2."""
    q0, c, h = np.array([3.0 + 1j, -2.0]), np.array([0.7 - 0.2j, 5.0]), 0.4
    est = richardson_error(q0 + c * h, q0 + c * h / REFINEMENT)
    np.testing.assert_allclose(est, c * h, rtol=1e-12)
    q = [q0 + c * (h / REFINEMENT**k) ** 2 for k in range(3)]
    np.testing.assert_allclose(observed_order(*q), 2.0, rtol=1e-12)
    # assuming p = 1 where the error goes as h^2 errs on the large side
    assert np.all(np.abs(richardson_error(q[0], q[1])) > np.abs(q[0] - q0))


def test_motion_error_is_the_derivative_of_the_rao_solve() -> None:
    """dX of the linear propagation equals (X(A + e dA, B + e dB, F + e dF) - X) / e to O(e)."""
    rng = np.random.default_rng(3)
    nw, n, nb = 4, 3, 2
    omega = np.linspace(0.3, 1.2, nw)
    mass, stiff = np.diag([5.0, 4.0, 7.0]), np.diag([9.0, 3.0, 6.0])
    a = rng.normal(size=(nw, n, n)) + 10 * np.eye(n)
    b = rng.normal(size=(nw, n, n)) + 4 * np.eye(n)
    f = rng.normal(size=(nb, nw, n)) + 1j * rng.normal(size=(nb, nw, n))
    d = {"added_mass": rng.normal(size=(nw, n, n)), "radiation_damping": rng.normal(size=(nw, n, n)),
         "excitation_force": rng.normal(size=(nb, nw, n)) + 1j * rng.normal(size=(nb, nw, n))}

    def solve(eps: float) -> tuple[np.ndarray, np.ndarray]:
        w = omega[:, None, None]
        h = -w**2 * (mass + a + eps * d["added_mass"]) - 1j * w * (b + eps * d["radiation_damping"]) + stiff
        rhs = np.transpose(f + eps * d["excitation_force"], (1, 2, 0))
        return h, np.transpose(np.linalg.solve(h, rhs), (2, 0, 1))

    h, x = solve(0.0)
    eps = 1e-6
    fd = (solve(eps)[1] - x) / eps
    np.testing.assert_allclose(motion_error(h, omega, x, d), fd, rtol=1e-4, atol=1e-6 * np.abs(fd).max())


def _raw(**mesh: object) -> dict:
    return {"name": "bem_error_cylinder",
            "mesh": {"panel_size": 3.0, **mesh},
            "hydrodynamics": {"omega": [0.6, 1.0, 1.4], "headings": [0.0]},
            "bodies": [{"name": "c", "hull": {"type": "cylinder", "radius": 5.0, "draft": 4.0},
                        "center_of_gravity": [0.0, 0.0, -1.0], "radii_of_gyration": [3.0, 3.0, 3.5]}]}


def test_error_estimate_must_be_a_boolean(tmp_path: Path) -> None:
    path = tmp_path / "case.toml"
    path.write_text('[mesh]\npanel_size = 3.0\nerror_estimate = "yes"\n'
                    '[hydrodynamics]\nomega = [1.0]\nheadings = [0.0]\n'
                    '[[bodies]]\nname = "c"\nhull = {type = "cylinder", radius = 5.0, draft = 4.0}\n'
                    'center_of_gravity = [0.0, 0.0, -1.0]\nradii_of_gyration = [3.0, 3.0, 3.5]\n')
    from simcat.app.loader import load_case

    with pytest.raises(CaseError) as err:
        load_case(path)
    msg = str(err.value)
    assert str(path) in msg and "mesh.error_estimate" in msg and "yes" in msg


def test_error_estimate_refuses_a_mesh_file(tmp_path: Path) -> None:
    """A mesh file does not follow panel_size: refused naming the file, the key and the value."""
    from simcat.app.validate.closed_forms import hemisphere_mesh, write_gdf

    gdf = tmp_path / "hemisphere.gdf"
    write_gdf(hemisphere_mesh(5.0, 4, 16), gdf)
    raw = _raw(error_estimate=True)
    raw["bodies"][0]["hull"] = {"type": "mesh", "file": str(gdf), "format": "gdf"}
    raw["bodies"][0]["center_of_gravity"] = [0.0, 0.0, -2.5]
    case = case_from_dict(raw, path=tmp_path / "case.toml")

    def refuse(*args, **kwargs):
        raise AssertionError("no BEM before the refusal")

    p = Pipeline(case, tmp_path / "results.h5", solvers=dataclasses.replace(DEFAULT_SOLVERS, solve_case=refuse))
    with pytest.raises(CaseError) as err:
        p.database()
    msg = str(err.value)
    assert str(tmp_path / "case.toml") in msg and "mesh.error_estimate" in msg and "True" in msg
    assert "hemisphere.gdf" in msg


def test_error_estimate_through_the_pipeline(tmp_path: Path) -> None:
    """A small cylinder: the stored database equals the one without error_estimate (key off by
    default, numbers unchanged); hydro/*_error is the Richardson estimate from a solve at
    panel_size / sqrt(2); rao/motion_error is stored; a rerun solves nothing."""
    case = case_from_dict(_raw(error_estimate=True), path=tmp_path / "case.toml")
    calls: list[float] = []

    def spy(c, name, **kw):
        calls.append(c.mesh.panel_size)
        return solve_case(c, name, **kw)

    solvers = dataclasses.replace(DEFAULT_SOLVERS, solve_case=spy)
    p = Pipeline(case, tmp_path / "results.h5", solvers=solvers)
    db = p.database()
    p.raos()
    assert calls == pytest.approx([3.0, 3.0 / np.sqrt(2)])
    plain = solve_case(case_from_dict(_raw(), path=tmp_path / "case.toml"))
    np.testing.assert_array_equal(db.added_mass, plain.added_mass)
    from simcat.hydro.bem import bem_input_hash

    assert bem_input_hash(case) == bem_input_hash(case_from_dict(_raw(), path=tmp_path / "case.toml"))
    fine_case = refined_case(case)
    fine = solve_case(fine_case)
    # the cylinder's panel counts from meshing it: 2 pi R / h azimuthally, R / h radially, T / h down
    ratio = effective_ratio(case, fine_case)
    assert 1.2 < ratio < 1.6
    expected = coefficient_errors(plain, fine, ratio=ratio)
    np.testing.assert_allclose(expected["added_mass"],
                               3.0 * (plain.added_mass - fine.added_mass) * ratio / (ratio - 1), rtol=1e-12)
    with h5py.File(tmp_path / "results.h5", "r") as f:
        for q, value in expected.items():
            np.testing.assert_allclose(f[f"hydro/{q}_error"][()], value, rtol=1e-10,
                                       atol=1e-10 * np.abs(value).max())
        assert f["rao/motion_error"].shape == f["rao/motion"].shape
        assert np.all(np.isfinite(f["rao/motion_error"][()]))
    # simcat info: the largest error of the diagonal of A relative to each entry's peak
    with h5py.File(tmp_path / "results.h5", "r") as f:
        lines = error_summary(f)
    diag = np.diagonal(plain.added_mass, axis1=1, axis2=2)
    err = np.diagonal(expected["added_mass"], axis1=1, axis2=2)
    peak = np.abs(diag).max(axis=0)
    length = plain.bodies[0].volume ** (1 / 3)     # rotations (roll, pitch, yaw) scaled by L^-2
    scaled = peak * np.array([1, 1, 1, length**-2, length**-2, length**-2])
    keep = scaled >= 1e-2 * scaled.max()
    rel = (np.abs(err).max(axis=0)[keep] / peak[keep]).max()
    dof = np.array(plain.dof_names)[keep][np.argmax(np.abs(err).max(axis=0)[keep] / peak[keep])]
    assert f"added_mass_error: largest {100 * rel:.2g} % of the peak ({dof})" in lines[0]
    asym = np.abs(plain.added_mass - np.swapaxes(plain.added_mass, 1, 2)).max() / np.abs(plain.added_mass).max()
    assert f"|A - A^T| {100 * asym:.2g} %" in lines[0]
    calls.clear()
    p2 = Pipeline(case, tmp_path / "results.h5", solvers=solvers)
    p2.database()
    p2.raos()
    assert calls == []


@pytest.mark.slow
def test_the_true_error_lies_inside_the_estimate() -> None:
    """validation/bem_error_check.py: the floating hemisphere against Hulme's surge table (10x40
    mesh, estimate from it and the 14x57 mesh) and Newman's barge on 3, 2.12, 1.5 m panels (the
    truth extrapolated from the two finer): |true error| <= |stored error| at >= 90 % of the
    frequencies x entries."""
    import importlib.util
    import tempfile

    path = Path(__file__).resolve().parents[1] / "validation" / "bem_error_check.py"
    spec = importlib.util.spec_from_file_location("bem_error_check", path)
    assert spec is not None and spec.loader is not None
    check = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(check)
    with tempfile.TemporaryDirectory() as tmp:
        assert check.hemisphere(Path(tmp))["coverage"] >= 0.9
    barge = check.barge()
    for q in ("added_mass", "radiation_damping", "excitation_force"):
        assert barge[q] >= 0.9, (q, barge[q])


def _two_boxes(**mesh: object) -> dict:
    box = {"type": "box", "length": 6.0, "beam": 3.0, "draft": 1.5}
    return {"name": "bem_error_pair", "mesh": {"panel_size": 1.5, **mesh},
            "hydrodynamics": {"omega": [0.8, 1.4], "headings": [0.0, 90.0]},
            "bodies": [{"name": n, "hull": box, "position": [0.0, y, 0.0], "center_of_gravity": [0.0, 0.0, -0.5],
                        "radii_of_gyration": [1.0, 1.8, 1.8]} for n, y in (("b1", -3.0), ("b2", 3.0))],
            "groups": [{"name": "cat", "members": ["b1", "b2"]}],
            "configurations": [{"name": "twin", "members": ["b1", "b2"]}, {"name": "cat", "members": ["cat"]}]}


def test_derived_configuration_errors_are_the_transformed_source_errors(tmp_path: Path) -> None:
    """The catamaran derived from the twin's solution gets T^T E T of the twin's error estimate;
    the estimate solved directly on the catamaran (both meshes) agrees to the BEM's round-off."""
    from simcat.app.results.hydro import read_errors

    case = case_from_dict(_two_boxes(error_estimate=True), path=tmp_path / "case.toml")
    p = Pipeline(case, tmp_path / "results.h5")
    p.database("cat")
    with h5py.File(tmp_path / "results.h5", "r") as f:
        stored = read_errors(f["configurations/cat"])
        assert read_errors(f["/"]) is not None          # the source's, estimated first
    assert stored is not None
    fine_case = refined_case(case)
    direct = coefficient_errors(solve_case(case, "cat"), solve_case(fine_case, "cat"),
                                ratio=effective_ratio(case, fine_case, "cat"))
    for q, value in direct.items():
        scale = np.abs(value).max()
        assert scale > 0
        # derived and direct databases differ by the BEM's round-off (1e-10 of a quantity):
        # amplified by r / (r - 1) x 3 of the two-mesh difference, still far below 1e-6
        np.testing.assert_allclose(stored[q], value, rtol=0, atol=1e-6 * scale)


def test_error_estimate_refuses_a_directly_solved_configuration(tmp_path: Path) -> None:
    """A gap lid (the direct method) has no error estimate: refused before the solve, naming the
    file, the key, the configuration and the value."""
    raw = _two_boxes(error_estimate=True, gap_lid={"epsilon": 0.02})
    del raw["groups"], raw["configurations"]
    case = case_from_dict(raw, path=tmp_path / "case.toml")
    calls: list[str] = []
    solvers = dataclasses.replace(DEFAULT_SOLVERS, solve_case=lambda *a, **k: calls.append("x"),
                                  solve_sweep=lambda *a, **k: calls.append("x"))
    with pytest.raises(CaseError) as err:
        Pipeline(case, tmp_path / "results.h5", solvers=solvers).database()
    msg = str(err.value)
    assert str(tmp_path / "case.toml") in msg and "mesh.error_estimate" in msg and "'main'" in msg
    assert "gap lid" in msg and "True" in msg and calls == []
