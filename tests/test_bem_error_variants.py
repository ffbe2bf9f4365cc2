"""``[mesh] error_estimate`` and ``[[variants]]`` (issue 28 item 3): a variant's RAOs use the
main configuration's database and errors with the variant's own connectors, so its
``variants/<v>/rao/motion_error`` is the same propagation through the variant's impedance;
``simcat info`` prints it; the variant figures draw it; a lid or probe case is refused before
any BEM, variants or not (simcat.app.bem_error)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import h5py
import numpy as np
import pytest

from simcat.app.loader import case_from_dict
from simcat.app.pipeline import Pipeline
from simcat.app.results.hydro import read_errors
from simcat.app.results.rao import bem_error_lines, variant_error_lines
from simcat.app.solvers import DEFAULT_SOLVERS
from simcat.errors import CaseError
from simcat.freqdomain import solve_rao

SOFT, STIFF = 2.0e4, 2.0e7     # [N/m] the tie's translational stiffness, base and variant


def _tied_boxes(**extra: object) -> dict:
    """Two 6 x 3 x 1.5 m boxes 6 m apart tied by a spring at the origin; the variant ``stiff``
    makes the spring a thousand times stiffer (1.5 m panels, two frequencies, beam seas)."""
    box = {"type": "box", "length": 6.0, "beam": 3.0, "draft": 1.5}
    raw = {"name": "bem_error_variants", "mesh": {"panel_size": 1.5, "error_estimate": True},
           "hydrodynamics": {"omega": [0.6, 1.3], "headings": [90.0]},
           "bodies": [{"name": n, "hull": box, "position": [0.0, y, 0.0], "center_of_gravity": [0.0, 0.0, -0.5],
                       "radii_of_gyration": [1.0, 1.8, 1.8]} for n, y in (("b1", -3.0), ("b2", 3.0))],
           "connectors": [{"name": "tie", "type": "spring", "body": "b1", "body_b": "b2",
                           "point": [0.0, 0.0, 0.0], "stiffness": [SOFT, SOFT, SOFT, 0.0, 0.0, 0.0]}],
           "frequency_domain": {"figures": False},
           "variants": [{"name": "stiff", "set": {"connectors[0].stiffness": [STIFF, STIFF, STIFF, 0.0, 0.0, 0.0]}}]}
    raw.update(extra)
    return raw


def _rao_derivative(db, conn, errors: dict[str, np.ndarray], eps: float = 1e-6) -> np.ndarray:
    """d X / d eps of the RAO solve on the database with its coefficients moved by eps times
    their stored errors (central difference): the linear propagation done by hand."""
    def moved(s: float):
        return dataclasses.replace(db, added_mass=db.added_mass + s * errors["added_mass"],
                                   radiation_damping=db.radiation_damping + s * errors["radiation_damping"],
                                   excitation_force=db.excitation_force + s * errors["excitation_force"])
    return (solve_rao(moved(eps), conn).motion - solve_rao(moved(-eps), conn).motion) / (2 * eps)


def test_a_variant_gets_the_motion_error_of_its_own_impedance(tmp_path: Path) -> None:
    """The stiff variant's stored motion error equals the derivative of its own RAO solve
    (its connectors) along the stored BEM errors, to 1e-5 of its largest entry (central
    difference at eps = 1e-6 of the errors: truncation ~eps^2, round-off ~1e-10 / eps); it
    differs from the base's by more than 10 % of the base's largest entry (the stiffer tie
    changes H; 81 % when written); a second run solves and writes nothing new."""
    case = case_from_dict(_tied_boxes(), path=tmp_path / "case.toml")
    path = tmp_path / "results.h5"
    p = Pipeline(case, path)
    run = p.raos()
    variant = case.stages.variants[0]
    with h5py.File(path, "r") as f:
        errors = read_errors(f)
        assert errors is not None
        base_dx = f["rao/motion_error"][()]
        var_dx = f["variants/stiff/rao/motion_error"][()]
        var_key = f["variants/stiff/rao/motion_error"].attrs["input_hash"]
        np.testing.assert_array_equal(f["variants/stiff/rao/motion"][()], run.variants["stiff"].motion)
    db = run.databases["main"]
    conn_v, conn_b = p.connectors("main", variant), p.connectors("main")
    assert conn_v is not None and conn_b is not None
    by_hand = _rao_derivative(db, conn_v, errors)
    scale = np.abs(by_hand).max()
    assert scale > 0
    np.testing.assert_allclose(var_dx, by_hand, rtol=0, atol=1e-5 * scale)
    np.testing.assert_allclose(base_dx, _rao_derivative(db, conn_b, errors), rtol=0,
                               atol=1e-5 * np.abs(base_dx).max())
    assert np.abs(var_dx - base_dx).max() > 0.1 * np.abs(base_dx).max()
    # rerun: nothing solved, the variant's error kept under the same key
    calls: list[str] = []
    solvers = dataclasses.replace(DEFAULT_SOLVERS, solve_case=lambda *a, **k: calls.append("bem"))
    Pipeline(case, path, solvers=solvers).raos()
    with h5py.File(path, "r") as f:
        assert calls == [] and f["variants/stiff/rao/motion_error"].attrs["input_hash"] == var_key


def _largest(motion: np.ndarray, error: np.ndarray, names: list[str], length: float) -> tuple[float, str]:
    """The largest max |dX| / max |X| of a DOF (over headings and frequencies), DOFs whose peak
    (rotations times the arm ``length``) is under 1 % of the largest left out."""
    peak = np.abs(motion).max(axis=(0, 1))
    rotation = np.array([n.rsplit(".", 1)[-1] in ("roll", "pitch", "yaw") for n in names])
    scaled = peak * np.where(rotation, length, 1.0)
    rel = np.where(scaled >= 1e-2 * scaled.max(), np.abs(error).max(axis=(0, 1)) / peak, -1.0)
    return float(rel.max()), names[int(np.argmax(rel))]


def test_info_prints_the_motion_error_of_the_configuration_and_each_variant(tmp_path: Path) -> None:
    """``simcat info``'s lines: the main configuration's and the variant's largest motion
    error relative to its DOF's peak, and the DOF, computed here from the stored arrays."""
    case = case_from_dict(_tied_boxes(), path=tmp_path / "case.toml")
    path = tmp_path / "results.h5"
    run = Pipeline(case, path).raos()
    db = run.databases["main"]
    length = sum(b.volume for b in db.bodies) ** (1 / 3)
    names = list(db.dof_names)
    with h5py.File(path, "r") as f:
        main_lines, var_lines = bem_error_lines(f), variant_error_lines(f)
        expected = {g: _largest(f[f"{g}rao/motion"][()], f[f"{g}rao/motion_error"][()], names, length)
                    for g in ("", "variants/stiff/")}
    rel, dof = expected[""]
    assert f"    motion_error: largest {100 * rel:.2g} % of the peak ({dof})" in main_lines
    rel, dof = expected["variants/stiff/"]
    assert var_lines == ["  variant 'stiff' (variants/stiff):",
                         f"    motion_error: largest {100 * rel:.2g} % of the peak ({dof})"]
    from simcat.app.cli import main

    assert main(["info", str(path)]) == 0


def test_the_variant_figure_draws_each_variants_band(tmp_path: Path, monkeypatch) -> None:
    """``variants_<heading>deg.png``: the base line shaded by the main configuration's motion
    error, the variant's by its own (the figures' key carries the variant's error key)."""
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_rgb

    from simcat.app import freqstage
    from simcat.freqdomain import figures

    drawn: list = []
    monkeypatch.setattr(figures, "_save", lambda fig, path: drawn.append((fig, Path(path))) or Path(path))
    case = case_from_dict(_tied_boxes(frequency_domain={"figures": True}), path=tmp_path / "case.toml")
    p = Pipeline(case, tmp_path / "results.h5")
    run = p.raos()
    errors, keys = freqstage.figure_errors(p, run)
    assert keys["variant:stiff"][0] and "variant:stiff" in errors
    freqstage.write_figures(p, run, None, tmp_path / "figures")
    (fig,) = [fig for fig, path in drawn if path.name == "variants_90deg.png"]
    (ax,) = [ax for ax in fig.axes if ax.get_title() == "b1 sway"]      # [m/m]
    lines = {line.get_label(): line for line in ax.get_lines()}
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert set(lines) == {"free floating", "base", "stiff"} and len(bands) == 2   # none for free floating
    x = 2 * np.pi / run.databases["main"].omega
    b1 = run.databases["main"].body_slice("b1")
    for label, result, dx in (("base", run.raos["main"], errors["main"]["motion"]),
                              ("stiff", run.variants["stiff"], errors["variant:stiff"]["motion"])):
        curve, err = np.abs(result.motion[0, :, b1][:, 1]), np.abs(dx[0, :, b1][:, 1])
        colour = lines[label].get_color()
        (band,) = [c for c in bands if np.allclose(c.get_facecolor()[0][:3], to_rgb(colour))]
        v = band.get_paths()[0].vertices
        for xi, lo, hi in zip(x, curve - err, curve + err, strict=True):
            at = np.isclose(v[:, 0], xi)
            assert np.isclose(v[at, 1].min(), lo) and np.isclose(v[at, 1].max(), hi), (label, xi)


@pytest.mark.parametrize("feature, why", [({"mesh": {"panel_size": 1.5, "error_estimate": True,
                                                     "gap_lid": {"epsilon": 0.02}}}, "gap lid"),
                                          ({"wave_probes": [{"name": "p1", "position": [0.0, 0.0]}]},
                                           "wave probes")])
def test_a_lid_or_probe_case_with_variants_is_refused_before_any_bem(tmp_path: Path, feature: dict,
                                                                     why: str) -> None:
    """A gap lid or wave probes (the direct method): the variants' RAOs share the main
    configuration's database, so ``simcat rao`` is refused by that configuration's check,
    before any BEM, naming the case file, ``mesh.error_estimate``, the configuration, the
    reason and the value."""
    case = case_from_dict(_tied_boxes(**feature), path=tmp_path / "case.toml")
    assert case.stages.variants and case.mesh.error_estimate
    calls: list[str] = []
    solvers = dataclasses.replace(DEFAULT_SOLVERS, solve_case=lambda *a, **k: calls.append("x"),
                                  solve_sweep=lambda *a, **k: calls.append("x"))
    with pytest.raises(CaseError) as err:
        Pipeline(case, tmp_path / "results.h5", solvers=solvers).raos()
    msg = str(err.value)
    assert str(tmp_path / "case.toml") in msg and "mesh.error_estimate" in msg and "'main'" in msg
    assert why in msg and "True" in msg and "\n" not in msg and calls == []
    assert not (tmp_path / "results.h5").exists()
