"""A configuration's BEM over a Dask cluster: blocks of frequencies solved on the workers.

:class:`ClusterBEM` is a ``solve_case`` of :class:`simcat.app.solvers.Solvers` (``simcat bem
--workers N`` / ``--scheduler ADDRESS``, and ``simcat run``). It sets the configuration up in
this process (:func:`simcat.hydro.bem.prepare_bem`: the meshes and the Capytaine body),
scatters that setup once to every worker, sends contiguous blocks of frequencies to the workers
(:func:`simcat.hydro.blocks.solve_block`, one BLAS thread each; omega = inf is a block of its
own) and assembles the blocks in frequency order (:func:`simcat.hydro.blocks.assemble_blocks`).
Each frequency's numbers come from its own influence matrices and the seeded Green function,
so the database equals the one-process solve bit for bit at the same BLAS threads (one).

Safety, as for the sweeps (:mod:`simcat.app.sweep`): each finished block's frequencies go at
once into ``<results folder>/partial/bem/<configuration>/omega-<index>.npz`` (and
``omega-inf.npz``), with the BEM input key; a block that fails is reported with its
frequencies after the others finish, and the rerun takes every side file of the same key and
solves only the frequencies missing. The side files are removed once the database is
assembled (the pipeline stores it at once).

The mean drift (``[hydrodynamics] mean_drift``) is built in each block from its own problems'
panel fields (:func:`simcat.hydro.blocks.block_drift`: a frequency's drift needs that
frequency's problems only, the control surfaces are panelled for the case's shortest wave) and
travels with the block and its side files. The QTF (``[hydrodynamics] qtf``) pairs frequencies
across blocks and is refused here by name; configurations with a gap lid or wave probes go
through ``solve_sweep`` and are solved in this process.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import tempfile
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import BEMError, CaseError
from ..hydro.bem import bem_input_hash, prepare_bem, solve_case, uses_direct_solver
from ..hydro.blocks import BEMSetup, BlockResult, assemble_blocks, solve_block
from ..hydro.database import HydroDB
from ..hydro.drift import DriftOperator

log = logging.getLogger(__name__)

BLOCKS_PER_WORKER = 2
"""Blocks of frequencies sent per worker thread: a few, so that a slow block does not leave a
worker idle at the end and a failure loses little, while each task's overhead (a few ms) stays
negligible beside a frequency's solve (0.1-10 s)."""


def side_folder(results_path: str | Path, configuration: str) -> Path:
    """Where the finished frequencies of a configuration's BEM wait: ``<results folder>/
    partial/bem/<configuration>``."""
    return Path(results_path).parent / "partial" / "bem" / configuration


def _side_name(setup: BEMSetup, omega: float) -> str:
    if np.isinf(omega):
        return "omega-inf"
    index = int(np.flatnonzero(setup.omega == omega)[0])
    return f"omega-{index:04d}"


def _write_side(folder: Path, setup: BEMSetup, key: str, block: BlockResult) -> None:
    """One side file a frequency of the block (written aside and renamed)."""
    folder.mkdir(parents=True, exist_ok=True)
    parts: list[tuple[float, dict[str, Any]]] = [
        (float(w), {"added_mass": block.added_mass[k], "radiation_damping": block.radiation_damping[k],
                    "diffraction_force": block.diffraction_force[:, k],
                    "froude_krylov_force": block.froude_krylov_force[:, k]})
        for k, w in enumerate(block.omega)]
    if block.added_mass_inf is not None:
        parts.append((math.inf, {"added_mass_inf": block.added_mass_inf}))
    if block.drift is not None:
        op = block.drift
        for k, (_, arrays) in enumerate(parts[:len(block.omega)]):
            arrays.update(drift_quadratic=op.quadratic[:, k], drift_theta=op.theta,
                          drift_kochin_diffraction=op.kochin_diffraction[:, k],
                          drift_kochin_radiation=op.kochin_radiation[k], drift_wavenumber=op.wavenumber[k])
            if op.control_surface is not None:
                arrays["drift_control_surface"] = op.control_surface[:, k]
    for w, arrays in parts:
        name = _side_name(setup, w)
        fd, tmp = tempfile.mkstemp(prefix=name + ".", suffix=".tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, input_hash=np.array(key), omega=np.array(w), **arrays)
            os.replace(tmp, folder / f"{name}.npz")
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise


def _read_side(folder: Path, setup: BEMSetup, key: str) -> list[BlockResult]:
    """The side files of this key, one block each; those of another key are removed."""
    out: list[BlockResult] = []
    if not folder.is_dir():
        return out
    n, nb = len(setup.dof_names), len(setup.heading)
    for path in sorted(folder.glob("*")):
        if path.suffix != ".npz":
            with contextlib.suppress(OSError):
                path.unlink()
            continue
        try:
            with np.load(path) as data:
                stale = str(data["input_hash"]) != key
                w = float(data["omega"])
                arrays = {k: data[k] for k in data.files if k not in ("input_hash", "omega")}
        except Exception as exc:   # a side file that cannot be read: solved again
            log.warning("%s: unreadable (%s); its frequency will be solved again", path, exc)
            stale = True
        if stale:
            with contextlib.suppress(OSError):
                path.unlink()
            continue
        empty = np.zeros((nb, 0, n), dtype=complex)
        if np.isinf(w):
            out.append(BlockResult(omega=np.zeros(0), added_mass=np.zeros((0, n, n)),
                                   radiation_damping=np.zeros((0, n, n)), diffraction_force=empty,
                                   froude_krylov_force=empty, added_mass_inf=arrays["added_mass_inf"],
                                   failed=(), n_problems=n))
        elif np.any(setup.omega == w):
            if setup.mean_drift and "drift_quadratic" not in arrays:
                with contextlib.suppress(OSError):
                    path.unlink()       # solved without the drift: solved again
                continue
            out.append(BlockResult(omega=np.array([w]), added_mass=arrays["added_mass"][None],
                                   radiation_damping=arrays["radiation_damping"][None],
                                   diffraction_force=arrays["diffraction_force"][:, None],
                                   froude_krylov_force=arrays["froude_krylov_force"][:, None],
                                   added_mass_inf=None, failed=(), n_problems=n + nb,
                                   drift=_side_drift(arrays) if setup.mean_drift else None))
    return out


def _side_drift(arrays: dict[str, np.ndarray]) -> DriftOperator:
    """The drift operator of one frequency from its side file's arrays."""
    cs = arrays.get("drift_control_surface")
    return DriftOperator(quadratic=arrays["drift_quadratic"][:, None], theta=arrays["drift_theta"],
                         kochin_diffraction=arrays["drift_kochin_diffraction"][:, None],
                         kochin_radiation=arrays["drift_kochin_radiation"][None],
                         wavenumber=np.atleast_1d(arrays["drift_wavenumber"]),
                         control_surface=None if cs is None else cs[:, None])


def frequency_blocks(omega: Sequence[float], slots: int, *, per_slot: int = BLOCKS_PER_WORKER
                     ) -> list[list[float]]:
    """Contiguous blocks of ``omega`` (in its order), about ``per_slot`` for each of ``slots``
    worker threads, none empty."""
    omega = list(omega)
    if not omega:
        return []
    count = min(len(omega), max(1, slots * per_slot))
    edges = np.linspace(0, len(omega), count + 1).round().astype(int)
    return [omega[a:b] for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a]


def _describe(block: Sequence[float]) -> str:
    return ", ".join("inf" if np.isinf(w) else f"{w:.4g}" for w in block) + " rad/s"


@dataclass
class ClusterBEM:
    """``solve_case`` on a Dask cluster (module docstring); one cluster for all the
    configurations of a command, closed by :meth:`close`.

    Attributes
    ----------
    results_path : Path
        The results file (its folder holds ``partial/bem/``).
    workers : int
        Local worker processes when no ``scheduler`` nor ``client`` is given; 0 solves the
        blocks in this process (with the side files).
    scheduler : str, optional
        Address of an existing Dask scheduler.
    client : distributed.Client, optional
        A client to use (not closed here).
    block_solver : callable
        ``(setup, omega, *, infinite, blas_threads) -> BlockResult``
        (:func:`simcat.hydro.blocks.solve_block`; a test passes one that fails).
    solved : list of float
        [rad/s] the frequencies sent to be solved by the last call (inf for A(inf)).
    transfer : dict
        The last call's setup size [bytes] (pickled) and scatter time [s].
    """

    results_path: Path
    workers: int = 0
    scheduler: str | None = None
    client: Any = None
    block_solver: Callable[..., BlockResult] = solve_block
    solved: list[float] = field(default_factory=list)
    transfer: dict[str, float] = field(default_factory=dict)
    _stack: contextlib.ExitStack = field(default_factory=contextlib.ExitStack, repr=False)

    def _client(self) -> Any:
        if self.client is None:
            from distributed import Client, LocalCluster

            if self.scheduler is not None:
                self.client = self._stack.enter_context(Client(self.scheduler))
            else:
                cluster = self._stack.enter_context(LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True,
                    dashboard_address=None, silence_logs=logging.CRITICAL))
                self.client = self._stack.enter_context(Client(cluster))
        return self.client

    def close(self) -> None:
        """Close the cluster and client this object started."""
        self._stack.close()

    def __call__(self, case: Any, configuration: str | None = None, *, progress: bool = False) -> HydroDB:
        """The configuration's database (the signature of :func:`simcat.hydro.bem.solve_case`).

        Raises
        ------
        CaseError
            For ``hydrodynamics.qtf`` (its frequency pairs span the blocks).
        BEMError
            When a block failed: its frequencies and error are named, the others are kept.
        """
        if case.hydrodynamics.mean_drift and case.hydrodynamics.qtf_strip is not None:
            raise CaseError(str(case.path), "hydrodynamics.qtf",
                            "the QTF pairs the panel fields of neighbouring frequencies, which the "
                            "cluster solves in different blocks: solve this case without --workers / "
                            "--scheduler, or drop qtf", {"strip": case.hydrodynamics.qtf_strip})
        config = case.configuration(configuration)
        name = config.name
        if case.hydrodynamics.mean_drift and any(g.modes and g.name in config.members for g in case.groups):
            raise CaseError(str(case.path), "hydrodynamics.mean_drift", "with hinge modes "
                            "([[groups.modes]]) the drift solves the hulls again as rigid pieces, in one "
                            "process: solve this case without --workers / --scheduler", True)
        if uses_direct_solver(case, name):   # the gap lid / probes' direct solve: in this process
            log.info("configuration %r: a gap lid or wave probes: solved in this process", name)
            return solve_case(case, name, progress=progress)
        key = bem_input_hash(case, case.configuration(name))
        setup, _ = prepare_bem(case, name)
        folder = side_folder(self.results_path, name)
        kept = _read_side(folder, setup, key)
        have = {float(w) for b in kept for w in b.omega}
        todo = [float(w) for w in setup.omega if float(w) not in have]
        blocks = frequency_blocks(todo, self._slots())
        if setup.infinite_frequency and not any(b.added_mass_inf is not None for b in kept):
            blocks.append([math.inf])
        self.solved = [w for b in blocks for w in b]
        if kept:
            log.info("configuration %r: %d frequencies kept from an earlier run (%s), %d to solve",
                     name, len(have), folder, len(self.solved))
        failures = self._run(setup, key, folder, blocks, kept, name)
        if failures:
            shown = "; ".join(f"omega = {_describe(b)}: {exc}" for b, exc in failures[:3])
            more = f"; and {len(failures) - 3} more blocks" if len(failures) > 3 else ""
            raise BEMError(f"{case.path}: configuration {name!r}: {len(failures)} of {len(blocks)} BEM "
                           f"blocks failed ({shown}{more}); the other frequencies are kept in {folder}: "
                           "run again to solve only the missing ones")
        db = assemble_blocks(setup, kept)
        with contextlib.suppress(OSError):
            for path in folder.glob("*"):
                path.unlink()
            for empty in (folder, folder.parent, folder.parent.parent):   # partial/bem/<name>
                empty.rmdir()
        return db

    def _slots(self) -> int:
        if self.client is None and self.scheduler is None:
            return max(1, self.workers)
        return max(1, sum(self._client().nthreads().values()))

    def _run(self, setup: BEMSetup, key: str, folder: Path, blocks: list[list[float]],
             kept: list[BlockResult], name: str) -> list[tuple[list[float], str]]:
        """Solve ``blocks``; each finished one is appended to ``kept`` and its side files
        written. Returns the failed blocks with their errors."""
        failures: list[tuple[list[float], str]] = []

        def done(i: int, block: list[float], result: BlockResult) -> None:
            if result.failed:
                failures.append((block, "non-finite values for " + "; ".join(result.failed[:3])))
                return
            _write_side(folder, setup, key, result)
            kept.append(result)
            log.info("configuration %r: BEM block %d/%d (omega = %s) done", name, i + 1, len(blocks),
                     _describe(block))

        def args(block: list[float]) -> tuple[list[float], bool]:
            finite = [w for w in block if np.isfinite(w)]
            return finite, len(finite) < len(block)

        if not blocks:
            return failures
        if self.client is None and self.scheduler is None and self.workers == 0:
            for i, block in enumerate(blocks):
                finite, inf = args(block)
                try:
                    done(i, block, self.block_solver(setup, finite, infinite=inf, blas_threads=None))
                except Exception as exc:
                    log.debug("block %s failed:\n%s", block, traceback.format_exc())
                    failures.append((block, f"{type(exc).__name__}: {exc}"))
            return failures
        import cloudpickle
        from distributed import as_completed

        client = self._client()
        t0 = time.perf_counter()
        shipped = client.scatter(setup, broadcast=True, hash=False)
        self.transfer = {"setup_bytes": float(len(cloudpickle.dumps(setup))),
                         "scatter_seconds": time.perf_counter() - t0}
        log.info("configuration %r: setup (%.1f MB) sent to the workers in %.2f s (with Capytaine's "
                 "import there, the first time); %d blocks", name,
                 self.transfer["setup_bytes"] / 1e6, self.transfer["scatter_seconds"], len(blocks))
        futures = {}
        for i, block in enumerate(blocks):
            finite, inf = args(block)
            fut = client.submit(self.block_solver, shipped, finite, infinite=inf, blas_threads=1,
                                pure=False, key=f"simcat-bem-{name}-{i}-{time.monotonic_ns()}")
            futures[fut] = (i, block)
        try:
            for fut in as_completed(futures):
                i, block = futures[fut]
                if fut.status == "error":
                    error = fut.exception()
                    log.debug("block %s failed:\n%s", block,
                              "".join(traceback.format_tb(fut.traceback())) if fut.traceback() else "")
                    failures.append((block, f"{type(error).__name__}: {error}"))
                else:
                    done(i, block, fut.result())
        finally:
            client.cancel(list(futures))
        return failures
