"""Refusals before expensive or empty work: the BEM's cost, and sea states the database misses.

The stage libraries estimate and check; the decision to refuse is the application's:

- **BEM cost.** Before a configuration's BEM (before its hulls are meshed, when the results file
  holds no database of it), :func:`guard_bem` estimates its panels, memory and time
  (:func:`simcat.hydro.cost.estimate_bem_cost`) and refuses, unless ``force`` (``simcat bem
  --force``, ``simcat run --force``), a mesh of more than :data:`PANEL_LIMIT` panels or one
  whose dense matrices need more memory than the machine has (:func:`machine_memory`). The
  estimate is logged at the start of every BEM run.
- **Sea states.** The load-time checks of ``[[simulations]]`` and ``[check]`` use the case's
  ``[hydrodynamics]`` frequencies and headings; an imported database (``[hydrodynamics]
  source``) is known only once read, so :func:`guard_seas` repeats them on it before the
  radiation fit, and logs the warnings of seas whose loss a case accepted
  (``allow_outside_band = true``).
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import CaseError, SimcatError, show_value

if TYPE_CHECKING:   # the stages are imported where they are used: `simcat --help` reads
    # PANEL_LIMIT from here and imports no numpy
    from ..hydro.cost import BEMCost
    from ..timedomain.case import Coverage
    from .loader import LoadedCase

log = logging.getLogger(__name__)

PANEL_LIMIT = 20_000
"""Largest mesh (hull and lid panels) solved without ``--force``. At 20,000 panels the dense
matrices take 15-20 GB at their peak (two planes of symmetry to none, simcat.hydro.cost) and a
frequency some 5-30 min in finite depth on a 2-core machine, 12-40x the shipped cases
(500-1,600 panels); beyond it a case is far more often a panel size in the wrong unit than a
mesh someone meant."""


def machine_memory() -> float | None:
    """Physical memory of the machine [bytes], or the control group's limit when lower; None
    when neither is known."""
    sizes: list[float] = []
    try:
        sizes.append(float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")))
    except (ValueError, OSError, AttributeError):
        pass
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(limit).read_text().strip()
        except OSError:
            continue
        if text.isdigit() and 0 < int(text) < 2**62:
            sizes.append(float(text))
    return min(sizes) if sizes else None


def _key_and_value(case: LoadedCase, cost: BEMCost) -> tuple[str, Any]:
    """The case entry a user changes to shrink the mesh: the panel size, or the largest mesh file."""
    if any(cost.hull_panels.get(b.name, 0) and b.hull.kind != "mesh" for b in case.bodies):
        return "mesh.panel_size", case.mesh.panel_size
    name = max(cost.hull_panels, key=lambda hull: cost.hull_panels[hull])
    index = [b.name for b in case.bodies].index(name)
    return f"bodies[{index}].hull.file", str(case.bodies[index].hull.file)


def bem_refusal(case: LoadedCase, cost: BEMCost, *, configuration: str,
                memory: float | None) -> CaseError | None:
    """The error refusing a BEM of this cost (None when it is within the limits).

    Parameters
    ----------
    case : Case
    cost : BEMCost
    configuration : str
        Its name, for the message.
    memory : float or None
        The machine's memory [bytes] (:func:`machine_memory`).
    """
    from ..hydro.cost import format_bytes

    reasons = []
    if cost.panels > PANEL_LIMIT:
        reasons.append(f"{cost.panels:,} panels, above the limit of {PANEL_LIMIT:,}")
    if memory is not None and cost.memory > memory:
        reasons.append(f"{format_bytes(cost.memory)} of dense matrices, more than the machine's "
                       f"{format_bytes(memory)}")
    if not reasons:
        return None
    key, value = _key_and_value(case, cost)
    return CaseError(str(case.path), key,
                     f"the BEM of configuration {configuration!r} would need "
                     + " and ".join(reasons) + f" ({cost.describe()}); use a coarser mesh (a larger "
                     "panel_size), or pass --force to simcat bem / simcat run to solve it anyway",
                     value)


def guard_bem(case: LoadedCase, configuration: str, *, force: bool = False, solving: bool = True,
              cost: BEMCost | None = None, shared: Sequence[str] = ()) -> BEMCost:
    """Estimate a configuration's BEM and refuse it when it is too large (unless ``force``).

    Parameters
    ----------
    case : Case
    configuration : str
    force : bool
        Solve above the limits (logged as a warning).
    solving : bool
        The BEM is about to run: the estimate is logged.
    cost : BEMCost, optional
        An estimate made earlier for the same configuration.
    shared : sequence of str
        Configurations solved with it from its influence matrices (:mod:`simcat.hydro.shared`):
        their part is added to the estimate (:func:`simcat.hydro.cost.with_shared`).

    Raises
    ------
    CaseError
        Naming the case file, ``mesh.panel_size`` (or the mesh file) and its value.
    """
    from ..hydro.cost import estimate_bem_cost

    cost = cost if cost is not None else estimate_bem_cost(case, configuration)
    refusal = bem_refusal(case, cost, configuration=configuration, memory=machine_memory())
    if refusal is not None:
        if not force:
            raise refusal
        if solving:
            log.warning("--force: solving a BEM above the limits: %s", refusal)
    if solving:   # the time from this machine's rates, measured now (simcat.hydro.calibration)
        from ..hydro.calibration import calibrated_cost
        from ..hydro.cost import with_shared

        cost = calibrated_cost(case, configuration, with_shared(case, cost, shared))
        log.info("configuration %r: BEM of %s", configuration, cost.describe())
    return cost


class BEMMeter:
    """Wall time and peak resident memory of a BEM from the moment it is made (its start).

    The memory is the process's peak resident set during the BEM above the resident set at its
    start, what :func:`simcat.hydro.cost.estimate_bem_cost` estimates: the BEM's own data (its
    Green function's table, the influence matrices, the factors, the problems). So that it is
    that and nothing else, at the start: Capytaine is imported (its modules, ~60 MB, are the
    library's whatever the mesh: counted when no probe had imported it, they made the same solve
    measure 1.6x its estimate without a probe and 0.5x with one); the earlier solvers'
    caches are dropped (:func:`simcat.hydro.calibration.release_green_caches`) and the heap's
    free pages handed back to the system (a garbage collection, glibc's ``malloc_trim``), so
    that the BEM's allocations are not served unseen from pages an earlier step freed but kept;
    and the kernel's high-water mark is reset (``/proc/self/clear_refs``, Linux), so that an
    earlier step's higher peak does not hide the BEM's (``getrusage``'s peak is the process's
    lifetime one). Where the mark cannot be reset, the lifetime peak is used: then a lower bound.
    """

    def __init__(self) -> None:
        import gc

        import capytaine  # noqa: F401  (its import, ~60 MB of modules, is the library's, not the BEM's)

        from ..hydro.calibration import _release_freed_memory, release_green_caches

        release_green_caches()
        gc.collect()
        _release_freed_memory()
        self.reset = _reset_peak()
        self.start, self.rss = time.perf_counter(), _resident()

    def seconds(self) -> float:
        """[s] since the start."""
        return time.perf_counter() - self.start

    def peak_added(self) -> float | None:
        """[bytes] the peak resident memory since the start above what the process held then
        (a lower bound where the peak could not be reset); None where the system does not say."""
        peak = _status_bytes("VmHWM") if self.reset else None
        if peak is None:
            try:
                import resource

                peak = float(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024.0   # kB on Linux
            except (ImportError, OSError):
                return None
        return None if self.rss is None else max(0.0, peak - self.rss)


def _reset_peak() -> bool:
    """Reset the process's resident high-water mark (VmHWM; Linux 4.0 and later): True if done."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return _status_bytes("VmHWM") is not None


def _status_bytes(key: str) -> float | None:
    """[bytes] a ``kB`` line of ``/proc/self/status`` (VmHWM, VmRSS), None where there is none."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return float(line.split()[1]) * 1024.0
    except (OSError, ValueError, IndexError):
        return None
    return None


def _resident() -> float | None:
    try:
        return float(Path("/proc/self/statm").read_text().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def report_bem_time(configuration: str, cost: BEMCost, meter: BEMMeter) -> None:
    """Log a BEM's measured wall time and peak memory beside their estimates (``cost``, from
    :func:`guard_bem`)."""
    from ..hydro.cost import format_bytes

    seconds, added = meter.seconds(), meter.peak_added()
    memory = ("" if added is None else f", peak memory +{format_bytes(added)} (estimated "
              f"{format_bytes(cost.memory)}: measured/estimated {added / cost.memory:.2f})")
    with_ = "".join(f" (with {n!r} from its matrices)" for n, *_ in cost.shared)
    log.info("configuration %r%s: BEM solved in %.1f s; estimated %.1f s (%s): measured/estimated %.2f%s",
             configuration, with_, seconds, cost.seconds, cost.calibration or "default rates",
             seconds / cost.seconds, memory)


def coverage_of(case: LoadedCase, db: Any | None = None) -> Coverage:
    """The frequency band and headings the time domain may use: the database's when given,
    else the case's ``[hydrodynamics]``."""
    from ..timedomain.case import Coverage

    if db is not None:
        return Coverage.of_database(db, source=str(case.hydrodynamics.source or "the database"))
    return Coverage.of_case(case)


def guard_seas(case: LoadedCase, coverage: Coverage, *, simulations: Iterable[Any] = (),
               check: Any | None = None) -> None:
    """Check the given ``[[simulations]]`` entries and ``[check]`` against ``coverage``; raise
    on a sea the database cannot drive, log the loss of a sea that allows it."""
    from ..timedomain.case import check_coverage, simulation_coverage

    file = str(case.path)
    every = tuple(case.stages.simulations)
    warnings: list[str] = []
    for spec in simulations:
        index = next(i for i, s in enumerate(every) if s is spec)
        warnings += simulation_coverage(spec, index, coverage, file=file)
    if check is not None:
        warnings += check_coverage(check, coverage, file=file)
    for text in warnings:
        log.warning("%s", text)


def _fit_figures(model: Any) -> dict[str, Any]:
    """The target figures of a fresh fit (its report) or a stored one (the dict of
    :func:`simcat.app.results.radiation.read_radiation`)."""
    report = getattr(model, "report", None)
    if report is not None:
        return dict(accuracy_met=report.accuracy_met, weighting=report.weighting,
                    accuracy=report.accuracy, motion_accuracy=report.motion_accuracy,
                    motion_error=report.motion_error, entry_names=report.entry_names,
                    frequency_error=report.frequency_error, significant=report.significant)
    attrs = model if isinstance(model, dict) else {}
    return dict(accuracy_met=bool(attrs.get("accuracy_met", True)),
                weighting=str(attrs.get("weighting", "peak")),
                accuracy=float(attrs.get("accuracy", float("nan"))),
                motion_accuracy=float(attrs.get("motion_accuracy", float("nan"))),
                motion_error=float(attrs.get("motion_error", float("nan"))),
                entry_names=tuple(attrs.get("entry_names", ())),
                frequency_error=attrs.get("frequency_error", ()),
                significant=attrs.get("significant", ()))


def fit_shortfall(model: Any) -> tuple[str, float, str] | None:
    """How a radiation fit misses its own target, or None when it meets it.

    Parameters
    ----------
    model : RadiationFit or dict
        A fresh fit (its ``report``) or one read back
        (:func:`simcat.app.results.radiation.read_radiation`).

    Returns
    -------
    (key, target, what) or None
        The ``[radiation]`` key of the target missed (``accuracy``, or ``motion_accuracy`` with
        ``weighting = "response"``), its value [-] and the worst entries with their errors
        (at most five, worst first) or the motion error.
    """
    f = _fit_figures(model)
    if f["accuracy_met"]:
        return None
    if f["weighting"] == "response":
        return ("motion_accuracy", f["motion_accuracy"],
                f"motion error {100 * f['motion_error']:.2f} %")
    errors = [(float(e), str(nm)) for nm, e, sg in
              zip(f["entry_names"], f["frequency_error"], f["significant"], strict=True)
              if sg and e > f["accuracy"]]
    errors.sort(reverse=True)
    worst = ", ".join(f"{nm} {100 * e:.2f} %" for e, nm in errors[:5])
    more = f" and {len(errors) - 5} more" if len(errors) > 5 else ""
    return ("accuracy", f["accuracy"],
            f"{len(errors)} significant entries above it: {worst}{more}")


def guard_fit(case: LoadedCase, configuration: str, model: Any, *, accept: bool) -> None:
    """Refuse a radiation fit below its own target unless the case accepts it by name.

    Called by the pipeline wherever a fit is used (fresh or stored): a fit that misses
    ``[radiation] accuracy`` (or ``motion_accuracy``) is an error naming the case file, the
    key, its value and the worst entries; with ``[radiation] accept_below_target = true`` it
    is used and the run says so once, as a warning.

    Parameters
    ----------
    case : Case
    configuration : str
        The configuration the fit belongs to (named in the message).
    model : RadiationFit or dict
        A fresh fit or one read back (:func:`simcat.app.results.radiation.read_radiation`).
    accept : bool
        ``[radiation] accept_below_target``.

    Raises
    ------
    CaseError
        When the fit misses its target and ``accept`` is false.
    """
    short = fit_shortfall(model)
    if short is None:
        return
    key, target, what = short
    text = (f"the radiation fit of configuration {configuration!r} misses its "
            f"{100 * target:.2f} % target: {what}")
    if accept:
        log.warning("%s: %s; used because radiation.accept_below_target = true (set it to false, "
                    "raise [radiation] max_order or refine [hydrodynamics] to meet the target)",
                    case.path, text)
        return
    raise CaseError(str(case.path), f"radiation.{key}",
                    f"{text}. What to do: raise [radiation] max_order, refine [hydrodynamics] "
                    "where the peaks are, or accept the fit by name with [radiation] "
                    "accept_below_target = true", target)


SCHEDULER_PORT = 8786
"""Dask's default scheduler port, for an address given without one."""

SCHEDULER_TIMEOUT = 3.0
"""[s] How long :func:`guard_scheduler` waits for the scheduler's port to answer (a live
scheduler on a network answers in milliseconds; Dask's own client waits 30 s)."""


def guard_workers(workers: int) -> None:
    """Refuse a negative number of sweep workers (``simcat sweep --workers``).

    Parameters
    ----------
    workers : int
        0: the tasks in this process; N >= 1: a local cluster of N processes.

    Raises
    ------
    SimcatError
        When ``workers`` < 0.
    """
    if workers < 0:
        raise SimcatError(f"--workers: must be 0 (the tasks in this process) or a number of worker "
                          f"processes >= 1 (got {show_value(workers)})")


def _host_port(address: str) -> tuple[str, int]:
    """Host and port of a Dask address (``tcp://host:port``, ``host:port``, ``[::1]:port``)."""
    rest = address.split("://", 1)[-1].rstrip("/")
    if rest.startswith("["):                      # IPv6 literal
        host, _, tail = rest[1:].partition("]")
        port = tail.lstrip(":")
    elif rest.count(":") == 1:
        host, port = rest.split(":")
    else:
        host, port = rest, ""
    if not host:
        raise SimcatError(f"--scheduler {address}: names no host (e.g. tcp://host:{SCHEDULER_PORT})")
    try:
        return host, int(port) if port else SCHEDULER_PORT
    except ValueError:
        raise SimcatError(f"--scheduler {address}: port {port!r} is not a number") from None


def guard_scheduler(address: str, *, timeout: float = SCHEDULER_TIMEOUT) -> None:
    """Check, before any work, that a Dask scheduler's port answers (``simcat sweep
    --scheduler``): a TCP connection to its host and port within ``timeout``.

    Parameters
    ----------
    address : str
        ``tcp://host:port``, ``tls://host:port`` or ``host:port`` (port 8786 when absent);
        other schemes (``inproc://``, ``ucx://``) are left to Dask.
    timeout : float
        [s].

    Raises
    ------
    SimcatError
        When the address cannot be parsed or nothing accepts the connection; the message names
        the address.
    """
    import socket

    scheme = address.split("://", 1)[0] if "://" in address else "tcp"
    if scheme not in ("tcp", "tls"):     # inproc://, ucx://: no TCP port to knock on
        return
    host, port = _host_port(address)
    advice = "start one there (dask scheduler) or drop --scheduler to run on a local cluster"
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as exc:
        reason = "no answer" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise SimcatError(f"--scheduler {address}: no Dask scheduler reachable at {host}:{port} "
                          f"({reason} within {timeout:g} s); {advice}") from None
    problem = _dask_handshake(address, timeout)
    if problem is not None:
        raise SimcatError(f"--scheduler {address}: no Dask scheduler reachable at {host}:{port} "
                          f"(the port accepts connections but {problem}); {advice}")


def _dask_handshake(address: str, timeout: float) -> str | None:
    """Open and close a Dask comm to ``address`` (its handshake): None when a Dask scheduler
    answered, else what went wrong. A port that accepts TCP need not be a scheduler (another
    service, or a proxy that accepts every connection)."""
    import asyncio

    from distributed.comm import connect

    async def knock() -> None:
        comm = await connect(address, timeout=timeout)
        await comm.close()

    try:
        asyncio.get_running_loop()
        return None              # inside an event loop (a notebook): left to Dask's client
    except RuntimeError:
        pass
    try:
        asyncio.run(asyncio.wait_for(knock(), timeout=timeout + 1.0))
    except Exception as exc:     # timeouts, refused handshakes, a peer speaking another protocol
        return f"did not answer as a Dask scheduler within {timeout:g} s ({type(exc).__name__})"
    return None


def guard_drift(case: LoadedCase, db: Any, simulations: Iterable[Any]) -> None:
    """Refuse, once an imported database is read and before any fit, a simulation whose
    ``drift_force`` the database cannot drive (the case's own BEM is checked on load).

    Parameters
    ----------
    case : Case
        With ``[hydrodynamics] source``.
    db : HydroDB
        The database read from it.
    simulations : iterable of SimulationSpec
        The entries to check (their index in ``[[simulations]]`` is named).

    Raises
    ------
    CaseError
        Naming the case file, ``simulations[i].drift_force``, the value and the file to add.
    """
    every = tuple(case.stages.simulations)
    source = case.hydrodynamics.source
    for spec in simulations:
        model = getattr(spec, "drift_force", "none")
        index = next((i for i, s in enumerate(every) if s is spec or s.name == spec.name), 0)
        key = f"simulations[{index}].drift_force"
        if model == "qtf" and db.qtf is None:
            raise CaseError(str(case.path), key, f"needs a difference-frequency QTF, which the "
                            f"imported database {source} lacks: put the WAMIT run's .12d beside "
                            "it (same stem), or use 'newman' (with its .7, .8 or .9)", model)
        if model == "newman" and db.drift is None and db.imported_mean_drift is None:
            raise CaseError(str(case.path), key, f"needs the mean drift, which the imported "
                            f"database {source} lacks: put the WAMIT run's .7, .8 or .9 beside it "
                            "(same stem) ([hydrodynamics] mean_drift is for simcat's own BEM)",
                            model)
