"""The tasks of a sweep (:func:`simcat.app.sweep.run_sweep`): what each returns
(:class:`TaskResult`), where they run (in this process, one after the other, or on Dask: a
given client, a running scheduler, or a local cluster, each variant's model scattered once to
every worker) and the side file each finished task is kept in at once.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import tempfile
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..post.sweeps import SweepSpec, SweepTask
    from .sweep import SweepModel

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TaskResult:
    """The statistics of one task's record after the ramp (arrays over outputs (m,) and
    elements (e,), SI units: m, rad, N, N m)."""

    maximum: np.ndarray
    minimum: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    absolute_maximum: np.ndarray
    impacts: np.ndarray
    time_in_contact: np.ndarray          # [s]
    wall_time: float                     # [s] of the task on its worker

    def arrays(self) -> dict[str, np.ndarray]:
        """The fields as arrays (for a side file)."""
        return {f.name: np.asarray(getattr(self, f.name)) for f in dataclasses.fields(self)}

    @classmethod
    def from_arrays(cls, data: Any) -> TaskResult:
        """The inverse of :meth:`arrays`."""
        kw = {f.name: np.asarray(data[f.name]) for f in dataclasses.fields(cls) if f.name != "wall_time"}
        return cls(**kw, wall_time=float(data["wall_time"]))


# -- side files ----------------------------------------------------------------------------------
def _side_folder(results_path: Path, name: str) -> Path:
    return results_path.parent / "partial" / "sweeps" / name


def _write_side(folder: Path, task: SweepTask, key: str, result: TaskResult) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=task.label + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, allow_pickle=False, input_hash=np.array(key), **result.arrays())
        os.replace(tmp, folder / f"{task.label}.npz")
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _read_side(folder: Path) -> dict[str, tuple[str, TaskResult]]:
    out: dict[str, tuple[str, TaskResult]] = {}
    if not folder.is_dir():
        return out
    for tmp in folder.glob("*.tmp"):
        with contextlib.suppress(OSError):
            tmp.unlink()
    for path in folder.glob("*.npz"):
        try:
            with np.load(path) as data:
                out[path.stem] = (str(data["input_hash"]), TaskResult.from_arrays(data))
        except Exception as exc:   # a side file that cannot be read: computed again
            log.warning("%s: unreadable (%s); the task will be computed again", path, exc)
    return out



def _run_here(models: dict[str, SweepModel], spec: SweepSpec, todo: Sequence[SweepTask],
              runner: Callable[..., TaskResult], finished: Callable[..., None],
              failed: Callable[..., None], progress: Callable[[int, int], None] | None) -> None:
    """Every task of ``todo`` in this process, one after the other.

    Parameters
    ----------
    models : dict
        Variant -> its :class:`simcat.app.sweep.SweepModel`.
    spec : SweepSpec
    todo : sequence of SweepTask
    runner : callable
        ``runner(model, task, sea) -> TaskResult``.
    finished, failed : callable
        ``finished(task, result)`` after a task, ``failed(task, exc, traceback_text)`` when it raises.
    progress : callable or None
        ``progress(done, total)``.
    """
    for i, task in enumerate(todo):
        try:
            result = runner(models[task.variant], task, spec.sea(task))
        except Exception as exc:
            failed(task, exc, traceback.format_exc())
        else:
            finished(task, result)
        if progress is not None:
            progress(i + 1, len(todo))
