"""The BEM stage as a user runs it: stored database reused, atomic results, the CLI."""

from __future__ import annotations

import re

import h5py
import numpy as np
import pytest
from conftest import COARSE_TWIN, refusing_solvers, shipped_case

from simcat.app.cli import main
from simcat.app.pipeline import Pipeline
from simcat.app.results.file import update
from simcat.app.results.hydro import read_hydrodb
from simcat.app.solvers import Solvers
from simcat.hydro.bem import solve_case

TINY = {**COARSE_TWIN, "hydrodynamics": {"omega": [0.5, 0.9], "headings": [180.0]}}


def test_rerun_reuses_database_and_changed_case_recomputes(tmp_path):
    path = tmp_path / "results.h5"
    case = shipped_case("catamaran_tow", **TINY)
    calls = []

    def counting(*args, **kwargs):
        calls.append(args[1] if len(args) > 1 else None)
        return solve_case(*args, **kwargs)

    solvers = Solvers(solve_case=counting)
    first = Pipeline(case, path, solvers=solvers).database("single")
    again = Pipeline(case, path, solvers=solvers).database("single")
    assert calls == ["single"]
    assert len(calls) == 1
    np.testing.assert_array_equal(first.added_mass, again.added_mass)
    # mass properties are not BEM inputs: no new BEM run, but the stored matrices follow
    heavier = shipped_case("catamaran_tow", {"bodies[0].radii_of_gyration": [10.0, 22.9, 23.8]}, **TINY)
    db = Pipeline(heavier, path, solvers=solvers).database("single")
    assert len(calls) == 1
    assert db.mass_matrix[3, 3] == pytest.approx(db.bodies[0].mass * 10.0**2)
    assert read_hydrodb(path, group="configurations/single").mass_matrix[3, 3] == pytest.approx(db.mass_matrix[3, 3])
    # a new frequency is a BEM input: solved again
    changed = shipped_case("catamaran_tow", **{**TINY, "hydrodynamics": {"omega": [0.5, 1.0], "headings": [180.0]}})
    Pipeline(changed, path, solvers=solvers).database("single")
    assert len(calls) == 2


def test_results_file_layout_and_units(tmp_path):
    path = tmp_path / "results.h5"
    case = shipped_case("catamaran_tow", **TINY)
    Pipeline(case, path).database("twin")
    Pipeline(case, path).database("single")
    with h5py.File(path, "r") as f:
        assert f.attrs["time_convention"] == "x(t) = Re{X exp(-i omega t)}"
        assert "case_toml" in f.attrs and "simcat_version" in f.attrs
        assert [s.decode() for s in f["dof_names"][()]][:3] == ["barge1.surge", "barge1.sway", "barge1.heave"]
        assert f["hydro/added_mass"].shape == (2, 12, 12)
        assert f["hydro/excitation_force"].shape == (1, 2, 12)
        np.testing.assert_allclose(f["hydro/heading"][()], [180.0])
        assert f["hydro/heading"].attrs["units"] == "deg"
        assert f["configurations/single/hydro/added_mass"].shape == (2, 6, 6)
        np.testing.assert_allclose(f["bodies/barge2/reference_point"][()], [0.0, 34.215, -0.95])
        f.visititems(lambda n, o: None if not isinstance(o, h5py.Dataset) or "units" in o.attrs
                     else pytest.fail(f"{n} has no units"))


def test_interrupted_write_leaves_previous_file_intact(tmp_path):
    path = tmp_path / "results.h5"
    with update(path) as f:
        f["x"] = np.arange(3)
    with pytest.raises(RuntimeError), update(path) as f:
        f["y"] = np.ones(1000)
        del f["x"]
        raise RuntimeError("crash in the middle of a stage")
    with h5py.File(path, "r") as f:
        assert list(f) == ["x"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results.h5", "results.h5.lock"]   # no .tmp


def test_cli_bem_and_info(tmp_path, capsys):
    case_file = tmp_path / "tiny.toml"
    text = (shipped_case.__globals__["CASES"] / "catamaran_tow.toml").read_text()
    text = text.replace("panel_size = 3.0", "panel_size = 8.0")
    text = text.replace("omega = {start = 0.2, stop = 1.5, num = 27}", "omega = [0.6]")
    text = re.sub(r"^refine = .*$", "", text, flags=re.MULTILINE)
    case_file.write_text(text)
    out = tmp_path / "out"
    assert main(["--quiet", "bem", str(case_file), "--out", str(out), "--configuration", "single"]) == 0
    assert main(["info", str(out / "results.h5")]) == 0
    shown = capsys.readouterr().out
    assert "added_mass: float64 (1, 6, 6)" in shown


def test_cli_error_is_one_line_and_nonzero(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('[environment]\nwater_depth = -3.0\n')
    assert main(["bem", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "environment.water_depth" in err[0] and "-3.0" in err[0]


def test_case_with_imported_database_runs_without_bem(tmp_path, twin_barge_db):
    """[hydrodynamics] source = a BEMIO file: the stage reads it, no BEM is run."""
    import tomllib

    from simcat.app.loader import case_from_dict
    from simcat.io.bemio import write_bemio

    source = write_bemio(twin_barge_db, tmp_path / "twin.h5")
    raw = tomllib.loads((shipped_case.__globals__["CASES"] / "catamaran_tow.toml").read_text())
    raw["hydrodynamics"] = {"source": str(source), "source_format": "bemio"}
    raw["configurations"] = raw["configurations"][:1]
    raw.pop("groups")   # a group of imported bodies is refused on load (docs/composition.md)
    case = case_from_dict(raw, path=tmp_path / "imported.toml")
    db = Pipeline(case, tmp_path / "results.h5", solvers=refusing_solvers("BEM run")).database()
    np.testing.assert_allclose(db.added_mass, twin_barge_db.added_mass, rtol=1e-12)
    np.testing.assert_allclose(db.excitation_force, twin_barge_db.excitation_force, rtol=1e-12)
    np.testing.assert_allclose(read_hydrodb(tmp_path / "results.h5").radiation_damping,
                               twin_barge_db.radiation_damping, rtol=1e-12)


def test_solvers_are_the_pipelines_own_and_its_case_is_fixed(tmp_path):
    """The injected solvers are the ones called (the BEM, then the fit on its database), and
    the pipeline's case cannot be rebound (a calibrated eps is resolved beside it)."""
    case = shipped_case("catamaran_tow", **TINY)
    seen = []

    def bem(case, configuration, **kwargs):
        seen.append(("bem", configuration))
        return solve_case(case, configuration, **kwargs)

    def fit(db, **kwargs):
        seen.append(("fit", db.n_dof))
        raise RuntimeError("fake fit")

    p = Pipeline(case, tmp_path / "results.h5", solvers=Solvers(solve_case=bem, fit=fit))
    with pytest.raises(RuntimeError, match="fake fit"):
        p.radiation("single")
    assert seen == [("bem", "single"), ("fit", 6)]
    with pytest.raises(AttributeError):
        p.case = case   # type: ignore[misc]
