"""The BEM's frequency blocks on a Dask cluster (simcat.app.bemcluster): the same database
bit for bit as the one-process solve, a failed block named and the rest kept, the rerun
solving only the missing frequencies."""

from __future__ import annotations

import functools
import socket
import sys

import numpy as np
import pytest
from conftest import shipped_case

from simcat.app.bemcluster import ClusterBEM, frequency_blocks, side_folder
from simcat.app.cli import main
from simcat.errors import BEMError, CaseError
from simcat.hydro.bem import solve_case
from simcat.hydro.blocks import solve_block

OMEGA = [0.3, 0.5, 0.7, 0.9, 1.1, 1.3]
FIELDS = ("added_mass", "radiation_damping", "excitation_force", "froude_krylov_force",
          "diffraction_force", "added_mass_inf")


def _case(overrides=None, **hydro):
    """The twin barges (two boxes) on a coarse mesh: six frequencies, two headings, A(inf)."""
    return shipped_case("catamaran_tow", overrides, mesh={"panel_size": 8.0, "symmetry": True},
                        hydrodynamics={"omega": OMEGA, "headings": [180.0, 90.0],
                                       "infinite_frequency": True, **hydro})


@pytest.fixture(scope="module")
def client():
    """A local Dask cluster of two single-threaded worker processes."""
    distributed = pytest.importorskip("distributed")
    cloudpickle = pytest.importorskip("cloudpickle")
    cloudpickle.register_pickle_by_value(sys.modules[__name__])   # the faulty solver below
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


@pytest.fixture(scope="module")
def reference():
    """The one-process solve at one BLAS thread (as each worker task runs)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return solve_case(_case(), "twin")


def _faulty(setup, omega, *, infinite, blas_threads, bad):
    if bad in omega:
        raise RuntimeError(f"injected fault at omega = {bad}")
    return solve_block(setup, omega, infinite=infinite, blas_threads=blas_threads)


def _assert_bitwise(db, ref):
    np.testing.assert_array_equal(db.omega, ref.omega)
    for name in FIELDS:
        a, b = getattr(db, name), getattr(ref, name)
        assert np.array_equal(a, b), f"{name} differs: max |diff| {np.nanmax(np.abs(a - b)):.3g}"


def test_two_workers_give_the_one_process_database_bit_for_bit(client, reference, tmp_path):
    bem = ClusterBEM(tmp_path / "results.h5", client=client)
    db = bem(_case(), "twin")
    _assert_bitwise(db, reference)
    assert sorted(bem.solved) == sorted([*OMEGA, np.inf])          # all of them, each once
    assert len(bem.solved) == len(set(bem.solved))
    assert not (tmp_path / "partial").exists()                 # side files removed once assembled


def test_a_failed_block_is_named_the_others_kept_and_the_rerun_solves_only_it(client, reference, tmp_path):
    bad = OMEGA[2]
    results = tmp_path / "results.h5"
    faulty = ClusterBEM(results, client=client, block_solver=functools.partial(_faulty, bad=bad))
    with pytest.raises(BEMError) as info:
        faulty(_case(), "twin")
    text = str(info.value)
    assert "catamaran_tow.toml" in text and "'twin'" in text and "injected fault" in text
    assert f"{bad:.4g}" in text.split("omega = ")[1].split("rad/s")[0]   # the block's frequencies
    folder = side_folder(results, "twin")
    kept = {p.stem for p in folder.glob("*.npz")}
    assert "omega-inf" in kept and f"omega-{OMEGA.index(bad):04d}" not in kept
    lost = [w for i, w in enumerate(OMEGA) if f"omega-{i:04d}" not in kept]
    assert bad in lost and len(lost) < len(OMEGA)              # only the failed block is missing
    rerun = ClusterBEM(results, client=client)
    db = rerun(_case(), "twin")
    assert sorted(rerun.solved) == lost                      # nothing solved twice
    _assert_bitwise(db, reference)


def test_side_files_of_another_input_key_are_not_used(tmp_path, client, reference):
    results = tmp_path / "results.h5"
    faulty = ClusterBEM(results, client=client, block_solver=functools.partial(_faulty, bad=OMEGA[0]))
    other = _case({"environment.rho": 1000.0})
    with pytest.raises(BEMError):
        faulty(other, "twin")
    rerun = ClusterBEM(results, client=client)
    db = rerun(_case(), "twin")                           # another rho: every frequency again
    assert sorted(rerun.solved) == sorted([*OMEGA, np.inf])
    _assert_bitwise(db, reference)


def test_frequency_blocks_are_contiguous_cover_each_frequency_once_and_none_is_empty():
    omega = list(np.linspace(0.2, 1.5, 7))
    for slots in (1, 2, 3, 10):
        blocks = frequency_blocks(omega, slots)
        assert [w for b in blocks for w in b] == omega
        assert all(blocks) and len(blocks) == min(len(omega), 2 * slots)
        sizes = [len(b) for b in blocks]
        assert max(sizes) - min(sizes) <= 1
    assert frequency_blocks([], 2) == []


DRIFT_FIELDS = ("quadratic", "theta", "kochin_diffraction", "kochin_radiation", "wavenumber", "control_surface")


def _drift_case():
    """The coarse twin barges with the mean drift: four frequencies, two headings, no A(inf)."""
    return _case(mean_drift=True, omega=OMEGA[1:5], infinite_frequency=False)


def test_mean_drift_on_two_workers_is_the_one_process_drift_bit_for_bit(client, tmp_path):
    """Each block builds its frequencies' drift operator: assembled, the database and every
    array of the operator equal the one-process solve's (one BLAS thread) exactly, the side
    files carrying the drift of a kept block to the rerun."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        ref = solve_case(_drift_case(), "twin")
    results = tmp_path / "results.h5"
    bad = OMEGA[3]
    faulty = ClusterBEM(results, client=client, block_solver=functools.partial(_faulty, bad=bad))
    with pytest.raises(BEMError):
        faulty(_drift_case(), "twin")
    assert any(side_folder(results, "twin").glob("*.npz"))      # some blocks kept, with their drift
    bem = ClusterBEM(results, client=client)
    db = bem(_drift_case(), "twin")
    assert bad in bem.solved and len(bem.solved) < len(OMEGA[1:5])
    for name in FIELDS[:-1]:
        assert np.array_equal(getattr(db, name), getattr(ref, name)), name
    assert db.drift is not None and ref.drift is not None
    for name in DRIFT_FIELDS:
        a, b = getattr(db.drift, name), getattr(ref.drift, name)
        assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), name
    assert np.isfinite(db.drift.quadratic).all()


def test_the_qtf_is_refused_on_the_cluster_by_name(tmp_path):
    case = _case(mean_drift=True, qtf={"strip": 0.5})
    with pytest.raises(CaseError, match=r"catamaran_tow\.toml: hydrodynamics\.qtf: .*"
                                        r"different blocks.*\(got \{'strip': 0\.5\}\)"):
        ClusterBEM(tmp_path / "results.h5", workers=2)(case, "twin")


def test_the_drift_of_hinge_modes_is_refused_on_the_cluster_by_name(tmp_path):
    case = shipped_case("newman_hinged_barge_mode", hydrodynamics={"omega": OMEGA, "mean_drift": True})
    with pytest.raises(CaseError, match=r"newman_hinged_barge_mode\.toml: hydrodynamics\.mean_drift: "
                                        r"with hinge modes .*in one process.*\(got True\)"):
        ClusterBEM(tmp_path / "results.h5", workers=2)(case, None)


def test_bem_refuses_negative_workers_and_a_dead_scheduler_before_any_work(tmp_path, capsys):
    case = str(shipped_case("catamaran_tow").path)
    out = tmp_path / "out"
    assert main(["--quiet", "bem", case, "--out", str(out), "--workers", "-1"]) == 1
    assert "--workers" in capsys.readouterr().err
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    assert main(["--quiet", "run", case, "--out", str(out), "--scheduler", address]) == 1
    assert f"--scheduler {address}: no Dask scheduler reachable" in capsys.readouterr().err
    assert not (out / "results.h5").exists()


def test_the_pipeline_stores_the_cluster_database_and_reuses_it(client, reference, tmp_path):
    from simcat.app.pipeline import Pipeline
    from simcat.app.results.hydro import read_hydrodb
    from simcat.app.solvers import Solvers

    path = tmp_path / "results.h5"
    bem = ClusterBEM(path, client=client)
    case = _case()
    first = Pipeline(case, path, solvers=Solvers(solve_case=bem)).database("twin")
    _assert_bitwise(first, reference)
    assert case.configurations[0].name == "twin"              # the main one: at the file's root
    stored = read_hydrodb(path)
    _assert_bitwise(stored, reference)
    bem.solved = []
    Pipeline(case, path, solvers=Solvers(solve_case=bem)).database("twin")
    assert bem.solved == []                                   # stored and unchanged: no block


def test_cluster_solvers_wraps_the_bem_only_when_asked(tmp_path):
    import argparse

    from simcat.app.clusteropts import cluster_solvers

    path = tmp_path / "results.h5"
    with cluster_solvers(argparse.Namespace(bem_workers=0, bem_scheduler=None), path) as solvers:
        assert solvers is None                                # the stages' own
    with cluster_solvers(argparse.Namespace(bem_workers=3, bem_scheduler=None), path) as solvers:
        assert isinstance(solvers.solve_case, ClusterBEM)
        assert solvers.solve_case.workers == 3 and solvers.solve_case.results_path == path
        assert solvers.solve_case.client is None              # no cluster before a BEM needs one
        assert solvers.solve_sweep is solve_case.__globals__["solve_sweep"]


def test_a_gap_lid_configuration_is_solved_in_this_process(monkeypatch, tmp_path):
    import simcat.app.bemcluster as bemcluster

    case = shipped_case("catamaran_tow_gap_lid")
    calls = []
    monkeypatch.setattr(bemcluster, "solve_case", lambda c, name, **kw: calls.append(name) or "db")
    bem = ClusterBEM(tmp_path / "results.h5", workers=2)
    assert bem(case, "twin") == "db" and calls == ["twin"]      # the direct solve, not blocks
    assert bem.client is None and bem.solved == []              # no cluster started
