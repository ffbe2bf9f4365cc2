"""No silent nonsense: refusals that name their cause, before any work, and numbers shown
as numbers (issue 27, round 2)."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import shipped_case
from test_formats import synthetic  # noqa: F401  (the fixture)
from test_sweeps import CASE as SWEEP_CASE

from simcat.app.cli import main
from simcat.errors import CaseError, show_value


# -- numbers as numbers ----------------------------------------------------------------------
@pytest.mark.parametrize(("value", "shown"), [
    (np.float64(3.15), "3.15"),
    (np.float32(0.1), "0.1"),
    (np.int64(7), "7"),
    ([np.float64(1.5), np.float64(2.0)], "[1.5, 2.0]"),
    ((np.float64(0.25),), "(0.25,)"),
    (np.array([0.5, 1.0]), "[0.5, 1.0]"),
    ({"hs": np.float64(2.5)}, "{'hs': 2.5}"),
    (np.inf, "inf"),
    ("deep", "'deep'"),
    (True, "True"),
])
def test_show_value_prints_numbers_as_numbers(value, shown) -> None:
    assert show_value(value) == shown


def _no_numpy_repr(text: str) -> None:
    for token in ("np.float", "np.int", "np.bool", "array(", "np.str_"):
        assert token not in text, text


def test_refusals_show_numpy_values_as_numbers() -> None:
    from simcat.timedomain.integrate import discretise
    from simcat.waves.spectra import jonswap, pierson_moskowitz

    messages = [str(CaseError("case.toml", "environment.water_depth", "must be > 0",
                              np.float64(-3.15))),
                str(CaseError("case.toml", "mesh.gap_lid.extent[0]", "overlaps",
                              [np.float64(1.0), np.float64(-2.5)]))]
    omega = np.linspace(0.2, 2.0, 5)
    for call in (lambda: jonswap(omega, hs=np.float64(2.0), tp=np.float64(8.0), gamma=np.float64(0.5)),
                 lambda: pierson_moskowitz(omega, hs=np.float64(-1.0), tp=np.float64(8.0)),
                 lambda: pierson_moskowitz(omega, hs=np.float64(1.0), tp=np.float64(-8.0)),
                 lambda: discretise(None, np.float64(-0.1))):
        with pytest.raises(ValueError) as exc:
            call()
        messages.append(str(exc.value))
    assert "(got -3.15)" in messages[0] and "(got [1.0, -2.5])" in messages[1]
    assert "(got 0.5)" in messages[2] and "(got -1.0)" in messages[3] and "(got -8.0)" in messages[4]
    assert "(got -0.1)" in messages[5]
    for text in messages:
        _no_numpy_repr(text)


# -- sweep: workers and scheduler before any work -------------------------------------------
def _sweep_case(tmp_path: Path) -> Path:
    path = tmp_path / "sweepcase.toml"
    path.write_text(SWEEP_CASE)
    return path


def test_negative_workers_are_refused_before_any_work(tmp_path, capsys) -> None:
    case = _sweep_case(tmp_path)
    out = tmp_path / "out"
    t0 = time.perf_counter()
    assert main(["--quiet", "sweep", str(case), "--out", str(out), "--workers", "-1"]) == 1
    err = capsys.readouterr().err
    assert "--workers" in err and "(got -1)" in err
    assert time.perf_counter() - t0 < 5.0
    assert not (out / "results.h5").exists()     # no BEM, no fit


def _dead_address() -> str:
    with socket.socket() as s:          # a port nothing listens on once this socket closes
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"tcp://127.0.0.1:{port}"


def test_a_port_that_is_no_dask_scheduler_is_refused(tmp_path) -> None:
    """A port that accepts TCP but answers otherwise (another service, or a proxy that accepts
    every connection, as some networks have) is refused after the handshake, in seconds."""
    import threading

    from simcat.app.guards import guard_scheduler
    from simcat.errors import SimcatError

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"

    def answer() -> None:
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")

    threading.Thread(target=answer, daemon=True).start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(SimcatError, match=rf"--scheduler {address}: .*did not answer as a "
                                              r"Dask scheduler"):
            guard_scheduler(address, timeout=2.0)
    finally:
        server.close()
    assert time.perf_counter() - t0 < 10.0


def test_unreachable_scheduler_is_refused_before_any_work(tmp_path, capsys) -> None:
    case = _sweep_case(tmp_path)
    out = tmp_path / "out"
    address = _dead_address()
    t0 = time.perf_counter()
    assert main(["--quiet", "sweep", str(case), "--out", str(out), "--scheduler", address]) == 1
    err = capsys.readouterr().err
    assert f"--scheduler {address}" in err and "no Dask scheduler reachable" in err
    assert time.perf_counter() - t0 < 10.0
    assert not (out / "results.h5").exists()


# -- a radiation fit below its own target ---------------------------------------------------
TINY = """
name = "tiny"
[environment]
water_depth = 20.0
[mesh]
panel_size = 2.0
[hydrodynamics]
omega = {start = 0.3, stop = 4.0, num = 24}
headings = [180.0]
[[bodies]]
name = "box"
hull = {type = "box", length = 8.0, beam = 4.0, draft = 2.0}
position = [0.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [1.5, 2.5, 2.5]
[radiation]
accuracy = 0.005
max_order = 4
"""


def _tiny(tmp_path: Path, extra: str = "", name: str = "tiny.toml") -> Path:
    path = tmp_path / name
    path.write_text(TINY + extra)
    return path


def test_a_fit_below_its_target_is_an_error_naming_file_key_and_entries(tmp_path, capsys) -> None:
    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline

    case_path = _tiny(tmp_path)
    out = tmp_path / "out"
    assert main(["--quiet", "fit", str(case_path), "--out", str(out), "--no-figures"]) == 1
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()[-1]
    assert str(case_path) in err and "radiation.accuracy" in err and "(got 0.005)" in err
    assert "misses its 0.50 % target" in err and "accept_below_target" in err
    assert "FAILED" in captured.out                          # the report's table is printed too
    # the worst entries with their errors, as the stored report has them
    p = Pipeline(load_case(case_path), out / "results.h5")
    import h5py

    with h5py.File(out / "results.h5", "r") as f:
        names = [s.decode() for s in f["radiation/entry_names"][()]]
        fe, sig = f["radiation/frequency_error"][()], f["radiation/significant"][()].astype(bool)
    worst = int(np.argmax(np.where(sig, fe, -1.0)))
    assert f"{names[worst]} {100 * fe[worst]:.2f} %" in err
    # the stored fit is refused as well (no refit: it is reused and checked)
    with pytest.raises(CaseError, match=r"radiation\.accuracy"):
        p.radiation()


def test_an_accepted_fit_below_target_warns_once_per_run(tmp_path, caplog) -> None:
    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline

    refused = load_case(_tiny(tmp_path))
    accepted = load_case(_tiny(tmp_path, "accept_below_target = true\n", "accepted.toml"))
    path = tmp_path / "out" / "results.h5"
    with pytest.raises(CaseError):
        Pipeline(refused, path).radiation()
    p = Pipeline(accepted, path)
    with caplog.at_level("INFO"):
        p.radiation()
        p.radiation()
        p.system()
    texts = [r.getMessage() for r in caplog.records]
    assert any("stored radiation fit reused" in t for t in texts)   # the key ignores acceptance
    warned = [t for t in texts if "accept_below_target = true" in t]
    assert len(warned) == 1 and "misses its 0.50 % target" in warned[0]


def test_fit_shortfall_names_the_worst_entries_worst_first() -> None:
    from simcat.app.guards import fit_shortfall
    def stored(errors, met, weighting="peak"):   # what read_radiation returns of a stored fit
        return {"accuracy_met": met, "weighting": weighting, "accuracy": 0.02, "motion_accuracy": 0.01,
                "motion_error": 0.015, "entry_names": ("e0", "e1", "e2", "e3"),
                "frequency_error": np.array(errors), "significant": np.array([True, True, False, True])}

    assert fit_shortfall(stored([0.01, 0.019, 0.5, 0.0], True)) is None
    key, target, what = fit_shortfall(stored([0.03, 0.01, 0.5, 0.05], False))
    assert (key, target) == ("accuracy", 0.02)
    # e2 is not significant: not named; e3 (5 %) before e0 (3 %)
    assert what == "2 significant entries above it: e3 5.00 %, e0 3.00 %"
    key, target, what = fit_shortfall(stored([0.0] * 4, False, "response"))
    assert (key, target, what) == ("motion_accuracy", 0.01, "motion error 1.50 %")


# -- drift refusals: the real cause and remedy, in the order a user can act on -------------
def _with_drift(name: str, **tables):
    """A shipped case with ``[hydrodynamics] mean_drift = true`` added."""
    import tomllib

    from conftest import CASES

    from simcat.case import resolve_extends

    path = CASES / f"{name}.toml"
    raw = resolve_extends(tomllib.loads(path.read_text()), CASES, file=str(path))
    return shipped_case(name, {}, hydrodynamics={**raw["hydrodynamics"], "mean_drift": True}, **tables)


def test_gap_lid_and_wave_probes_with_mean_drift_load() -> None:
    # refused before (the lid / probe path kept no sources); now composed (tests/test_drift_compose.py)
    case = _with_drift("catamaran_tow_gap_lid")
    assert case.hydrodynamics.mean_drift and case.mesh.gap_lid is not None
    probes = [{"name": "p1", "position": [0.0, 0.0]}]
    assert _with_drift("catamaran_tow", wave_probes=probes).hydrodynamics.mean_drift


def _drift_simulation(model: str) -> dict:
    return {"name": "slow", "waves": "jonswap", "hs": 2.0, "tp": 9.0, "heading": 180.0,
            "duration": 600.0, "dt": 0.5, "drift_force": model, "allow_outside_band": True}


def test_qtf_on_simcat_bem_names_the_imported_qtf_not_mean_drift() -> None:
    # before: "needs the mean drift: set mean_drift = true", then, once set, "'qtf' needs an imported .12d"
    with pytest.raises(CaseError) as exc:
        shipped_case("catamaran_tow", {}, simulations=[_drift_simulation("qtf")])
    text = str(exc.value)
    assert "simulations[0].drift_force" in text and ".12d" in text and "(got 'qtf')" in text
    assert "set [hydrodynamics] mean_drift = true" not in text
    assert "mean_drift = true and qtf = {strip" in text          # simcat's own QTF: both keys


def test_newman_drift_with_a_gap_lid_asks_for_mean_drift_only() -> None:
    # the lid is no longer a cause: the one remedy left is the drift itself
    with pytest.raises(CaseError) as exc:
        shipped_case("catamaran_tow_gap_lid", {}, simulations=[_drift_simulation("newman")])
    text = str(exc.value)
    assert "simulations[0].drift_force" in text and "set [hydrodynamics] mean_drift = true" in text
    assert "mesh.gap_lid" not in text


def test_newman_drift_without_mean_drift_still_asks_for_it() -> None:
    with pytest.raises(CaseError, match=r"set \[hydrodynamics\] mean_drift = true"):
        shipped_case("catamaran_tow", {}, simulations=[_drift_simulation("newman")])


IMPORTED = """
name = "imported"
[hydrodynamics]
source = "run.out"
[[bodies]]
name = "barge"
hull = {type = "box", length = 90.0, beam = 27.0, draft = 4.0}
position = [0.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [9.0, 23.0, 24.0]
[[simulations]]
name = "slow"
waves = "jonswap"
hs = 2.0
tp = 9.0
duration = 600.0
drift_force = "MODEL"
"""


@pytest.mark.parametrize(("model", "remedy"), [("newman", ".7, .8 or .9"), ("qtf", ".12d")])
def test_imported_database_without_drift_names_the_wamit_files(tmp_path, model, remedy) -> None:
    from types import SimpleNamespace

    from simcat.app.guards import guard_drift
    from simcat.app.loader import load_case

    (tmp_path / "run.out").write_text("")
    path = tmp_path / "imported.toml"
    path.write_text(IMPORTED.replace("MODEL", model))
    case = load_case(path)
    bare = SimpleNamespace(drift=None, imported_mean_drift=None, qtf=None)
    with pytest.raises(CaseError) as exc:
        guard_drift(case, bare, case.stages.simulations)
    text = str(exc.value)
    assert str(path) in text and "simulations[0].drift_force" in text and remedy in text
    assert str(tmp_path / "run.out") in text and "set [hydrodynamics] mean_drift = true" not in text
    full = SimpleNamespace(drift=None, imported_mean_drift=np.zeros((1, 1, 6)), qtf=np.zeros((1, 1, 1, 6)))
    guard_drift(case, full, case.stages.simulations)     # what the files give: accepted


# -- gap-resonance and fit-grid refusals: the case file and the key -------------------------
def test_gap_resonance_of_unequal_drafts_is_refused_naming_the_bodies() -> None:
    from simcat.freqdomain.gap import gap_geometry

    case = shipped_case("catamaran_tow", {"bodies[1].hull.draft": 5.0})
    with pytest.raises(CaseError) as exc:       # before: a ValueError without file or key
        gap_geometry(case)
    text = str(exc.value)
    assert "catamaran_tow.toml" in text and "frequency_domain.gap_resonance" in text
    assert "bodies[0].hull.draft and bodies[1].hull.draft" in text and "(got [4.0, 5.0])" in text


def test_gap_resonance_of_a_cylinder_names_its_hull_type() -> None:
    from simcat.freqdomain.gap import gap_geometry

    cylinder = {"type": "cylinder", "radius": 10.0, "draft": 4.0}
    case = shipped_case("catamaran_tow", {"bodies[1].hull": cylinder})
    with pytest.raises(CaseError, match=r"catamaran_tow\.toml: frequency_domain\.gap_resonance: "
                                        r".*bodies\[1\]\.hull\.type of 'barge2' is \(got 'cylinder'\)"):
        gap_geometry(case)


def test_a_grid_too_short_for_the_fit_is_refused_on_load(tmp_path) -> None:
    from simcat.app.loader import load_case

    path = tmp_path / "short.toml"
    path.write_text(TINY.replace("num = 24", "num = 5"))
    with pytest.raises(CaseError) as exc:       # before: after the BEM, without file or key
        load_case(path)
    text = str(exc.value)
    assert str(path) in text and "hydrodynamics.omega" in text and "at least 8 frequencies" in text
    assert "(got [0.3, 1.225, 2.15, 3.075, 4.0])" in text


def test_response_weighting_with_a_tail_weight_is_refused_on_load(tmp_path) -> None:
    from simcat.app.loader import load_case

    path = _tiny(tmp_path, 'weighting = "response"\ntail_weight = 0.5\n', "tail.toml")
    with pytest.raises(CaseError, match=r"radiation\.tail_weight: must be 0 with weighting = "
                                        r"'response' .* \(got 0\.5\)"):
        load_case(path)


def test_a_database_grid_the_fit_cannot_take_is_named_with_the_case_file(tmp_path) -> None:
    import dataclasses

    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline
    from simcat.hydro.bem import solve_case

    case = load_case(_tiny(tmp_path))
    short = dataclasses.replace(case, hydrodynamics=dataclasses.replace(
        case.hydrodynamics, omega=np.linspace(0.3, 2.0, 5), infinite_frequency=False))
    db = solve_case(short)
    p = Pipeline(case, tmp_path / "out" / "results.h5", databases={"main": db})
    with pytest.raises(CaseError) as exc:
        p.radiation()
    text = str(exc.value)
    assert text.startswith(f"{case.path}: hydrodynamics.omega: the radiation fit needs at least 8")
    _no_numpy_repr(text)


# -- WAMIT: IPEROUT named when it is the cause ------------------------------------------------
@pytest.mark.parametrize(("iperout", "expect"), [
    (2, r"IPEROUT = 2 \(its \.cfg\) reads -1 as rad/s: check IPEROUT"),
    (4, r"IPEROUT: \(the run's \.cfg\) only 1 .* are read \(got 4\)"),
])
def test_wamit_iperout_is_named_when_it_is_the_cause(synthetic, tmp_path, iperout, expect) -> None:  # noqa: F811
    from simcat.io.wamit import read_wamit, write_wamit

    db, a0 = synthetic
    write_wamit(db, tmp_path, stem="run", added_mass_zero=a0)
    cfg = tmp_path / "run.cfg"
    assert "IPEROUT=1" in cfg.read_text()
    cfg.write_text(cfg.read_text().replace("IPEROUT=1", f"IPEROUT={iperout}"))
    # before: "a finite period needs both Abar and Bbar" on the PER = -1 row, IPEROUT unnamed
    with pytest.raises(CaseError, match=expect) as exc:
        read_wamit(tmp_path / "run.out")
    assert "run.1" in str(exc.value)


def test_mean_drift_with_hinge_modes_loads_and_a_slow_drift_is_refused_on_load() -> None:
    # before: refused (the drift was built for rigid bodies); now built for the group's rigid DOFs
    # (tests/test_drift_modes.py), but a hinge mode's own drift is not: the time domain refuses it
    case = _with_drift("newman_hinged_barge_mode")
    assert case.hydrodynamics.mean_drift
    with pytest.raises(CaseError, match=r"simulations\[0\]\.drift_force: with groups\[0\]\.modes"):
        _with_drift("newman_hinged_barge_mode", simulations=[_drift_simulation("newman")])
