"""One time-domain run, the one way simcat makes it: sea in, records out.

A :class:`RunSpec` holds a run's settings (the sea, the record's length and step, the ramp,
the integrator, the drift force, the wave probes, the nonlinear elements, the records wanted);
:func:`simulate` takes a coupled system and a spec and returns a :class:`Simulation`: time,
motions, velocities, accelerations, the excitation and drift forces, connector forces, node
motions, the elevation at the origin, the elements' forces and the probes' records.
``CoupledSystem.simulate``, ``simcat simulate`` (:mod:`simcat.app.simulations`, which writes the
records and keeps the side file of a long run), ``simcat check`` (:mod:`simcat.post.check`) and
every task of a sweep (:mod:`simcat.app.sweep`) run through it. Statistics of the records are
the post-processing stage's (:mod:`simcat.post`), taken from the :class:`Simulation`.

The steps, in order: the sea's components (:meth:`RunSpec.components`), the excitation
(:func:`simcat.timedomain.excitation.excitation_force`, ramp and first-order-hold compensation
included), the slow drift force (``CoupledSystem.drift_force``: none, Newman's or the imported
QTF's), the integration of excitation + drift on the fast (linear) or general path, in chunks
when asked (each chunk starts from the previous one's final state, so a chunked run continues
exactly), the connector forces, node motions and elevation of each chunk, then, over the whole
record, the elements' forces and the probes' records.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..waves import WaveComponents, elevation
from .events import ImpactRecords
from .excitation import excitation_force
from .integrate import TimeResponse, discretise, simulate_general, simulate_linear

log = logging.getLogger(__name__)

INTEGRATORS = ("linear", "general")

RECORDS = ("connector_force", "node_motion", "wave_elevation")
"""Records :attr:`RunSpec.outputs` may ask for beside the motions (always computed)."""

CHUNK_SERIES = ("motion", "velocity", "acceleration", "excitation_force", "connector_force",
                "node_motion", "wave_elevation")
"""The series :func:`simulate` hands to ``on_chunk`` (and :meth:`PreparedRun.response` takes)."""


@dataclass(frozen=True)
class RunSpec:
    """The settings of one time-domain run.

    Attributes
    ----------
    sea : SeaSpec or WaveComponents
        The sea as a case gives it (:class:`simcat.timedomain.case.SeaSpec`: its components
        are drawn for ``duration`` and ``dt``) or its components as they stand.
    duration : float
        [s].
    dt : float
        Time step [s].
    ramp : float
        Half-cosine ramp-in of the excitation (and of the drift force, squared) [s].
    integrator : str
        ``"linear"`` (fast path, no nonlinear force) or ``"general"`` (ETDRK4).
    interpolation : str
        Transfer interpolation (:func:`simcat.waves.interpolate_transfer`).
    drift_force : str
        ``"none"``, ``"newman"`` or ``"qtf"`` (:meth:`CoupledSystem.drift_force`).
    wave_probes : bool
        Also synthesise the records at the database's wave probes.
    relative_to : tuple of WaveProbe
        The case's ``[[wave_probes]]`` (their ``relative_to``), for ``wave_probes``.
    elements : NonlinearForce or None
        Contacts and slack lines (:class:`simcat.timedomain.nonlinear.UnilateralElements`);
        needs ``integrator = "general"``.
    outputs : tuple of str
        Which of :data:`RECORDS` to compute (the motions always are).
    hold_compensation : bool
        See :mod:`simcat.timedomain.excitation`.
    timepts : ndarray (nt,) or None
        Explicit uniform sample times from 0 [s]; by default ``arange(0, duration + dt/2, dt)``.
    """

    sea: Any
    duration: float
    dt: float
    ramp: float = 0.0
    integrator: str = "linear"
    interpolation: str = "dephased"
    drift_force: str = "none"
    wave_probes: bool = False
    relative_to: tuple[Any, ...] = ()
    elements: Any = None
    outputs: tuple[str, ...] = RECORDS
    hold_compensation: bool = True
    timepts: np.ndarray | None = None

    @classmethod
    def of_simulation(cls, sim: Any, *, sea: Any = None, elements: Any = None,
                      relative_to: Any = (), outputs: tuple[str, ...] = RECORDS) -> RunSpec:
        """The run of a ``[[simulations]]`` entry (:class:`simcat.timedomain.case.
        SimulationSpec`), optionally on another sea (a sweep's task)."""
        return cls(sea=sim.sea if sea is None else sea, duration=sim.duration, dt=sim.dt,
                   ramp=sim.ramp, integrator=sim.integrator, interpolation=sim.interpolation,
                   drift_force=sim.drift_force, wave_probes=sim.wave_probes,
                   relative_to=tuple(relative_to), elements=elements, outputs=tuple(outputs))

    def times(self) -> np.ndarray:
        """The sample times (nt,) [s]."""
        if self.timepts is not None:
            return np.asarray(self.timepts, dtype=float)
        return np.arange(0.0, self.duration + self.dt / 2, self.dt)

    def components(self) -> WaveComponents:
        """The sea's wave components for this run."""
        if isinstance(self.sea, WaveComponents):
            return self.sea
        return self.sea.components(duration=self.duration, dt=self.dt)


@dataclass(frozen=True)
class Simulation:
    """The outputs of one time-domain run.

    Attributes
    ----------
    response : TimeResponse
        Body motions, velocities, accelerations [m, rad, /s, /s^2].
    excitation_force : ndarray (nt, n)
        [N, N m], ramp included.
    connector_force : ndarray (nt, m)
        Forces on the connectors at their master nodes (seed Eq. 11) [N, N m] ((nt, 0) when
        not asked for).
    connector_force_names : tuple of str (m,)
    node_motion : ndarray (nt, k)
        Connector node motions [m, rad] ((nt, 0) when not asked for).
    node_names : tuple of str (k,)
    wave_elevation : ndarray (nt,) or None
        At the global origin [m] (None when not asked for).
    waves : WaveComponents
    ramp_duration : float
        [s].
    integrator : str
    drift_force : ndarray (nt, n) or None
        The slowly varying wave drift force [N, N m] (ramp included), when the run had one
        (:mod:`simcat.timedomain.drift`); the model felt excitation + drift force.
    element_force : ndarray (nt, e) or None
        Force of each nonlinear element on its body b along its axis [N] (contact >= 0,
        line <= 0), when the run had elements.
    element_names : tuple of str (e,)
    probes : ProbeRecords or None
        The wave probes' records (:meth:`CoupledSystem.probe_records`), with ``wave_probes``.
    complete : bool
        False for the finished part of an interrupted run.
    impacts : ImpactRecords or None
        Each engagement of a contact or line (onset, peak force, impulse, duration, closing
        speed; :mod:`simcat.timedomain.events`), when the run had elements.
    """

    response: TimeResponse
    excitation_force: np.ndarray
    connector_force: np.ndarray
    connector_force_names: tuple[str, ...]
    node_motion: np.ndarray
    node_names: tuple[str, ...]
    wave_elevation: np.ndarray | None
    waves: WaveComponents
    ramp_duration: float
    integrator: str
    drift_force: np.ndarray | None = None
    element_force: np.ndarray | None = None
    element_names: tuple[str, ...] = ()
    probes: Any = None
    complete: bool = True
    impacts: Any = None

    @property
    def timepts(self) -> np.ndarray:
        """[s]."""
        return self.response.timepts

    @property
    def after_ramp(self) -> np.ndarray:
        """(nt,) bool: the samples at or after the ramp, those statistics are taken of."""
        return self.timepts >= self.ramp_duration

    @property
    def mean_drift_force(self) -> np.ndarray | None:
        """The drift force's mean after the ramp (n,) [N, N m] (zeros when no sample lies
        after it), None without a drift force."""
        if self.drift_force is None:
            return None
        tail = self.after_ramp
        return self.drift_force[tail].mean(axis=0) if tail.any() else \
            np.zeros(self.drift_force.shape[1])


@dataclass(frozen=True)
class PreparedRun:
    """A run's inputs, made ready: the times, components, excitation, drift force and the
    discretisation (see :func:`prepare`)."""

    system: Any
    spec: RunSpec
    timepts: np.ndarray
    waves: WaveComponents
    excitation: np.ndarray
    drift: np.ndarray | None
    discretisation: Any

    def integrate(self, *, chunk_steps: int | None = None,
                  on_chunk: Callable[[slice, dict[str, np.ndarray]], None] | None = None,
                  progress: Callable[[int, int], None] | None = None) -> Simulation:
        """Integrate the run and return its :class:`Simulation`.

        Parameters
        ----------
        chunk_steps : int, optional
            Steps per chunk (None: one chunk); each chunk continues from the last one's state.
        on_chunk : callable, optional
            ``on_chunk(samples, series)`` after each chunk: ``samples`` the slice of the
            record it completes, ``series`` the :data:`CHUNK_SERIES` on those samples.
        progress : callable, optional
            ``progress(done_steps, total_steps)``: after each chunk when chunked, else from the
            general path's integrator.
        """
        t, spec, system = self.timepts, self.spec, self.system
        nt = len(t)
        step = nt - 1 if chunk_steps is None else int(chunk_steps)
        parts: dict[str, list[np.ndarray]] = {k: [] for k in CHUNK_SERIES}
        extra: dict[str, list[np.ndarray]] = {"radiation_force": [], "nonlinear_force": []}
        state = None
        motion0 = self.start_motion()
        impacts: list[ImpactRecords] = []
        for start in range(0, nt - 1, step):
            stop = min(start + step, nt - 1)
            tc, fc = t[start:stop + 1], self.excitation[start:stop + 1]
            total = fc if self.drift is None else fc + self.drift[start:stop + 1]
            if spec.integrator == "linear":
                r = simulate_linear(system.model, tc, total, discretisation=self.discretisation,
                                    state0=state)
            else:
                r = simulate_general(system.model, tc, total, nonlinear_force=spec.elements,
                                     motion0=motion0, discretisation=self.discretisation, state0=state,
                                     progress=progress if chunk_steps is None else None,
                                     carry=impacts[-1] if impacts else None)
                if r.impacts is not None:
                    impacts.append(r.impacts)
            state = r.final_state
            first = 0 if start == 0 else 1
            series = {k: v[first:] for k, v in self._chunk_series(r, fc).items()}
            for k, v in series.items():
                parts[k].append(v)
            for k in extra:
                value = getattr(r, k)
                if value is not None:
                    extra[k].append(value[first:])
            if on_chunk is not None:
                on_chunk(slice(start + first, stop + 1), series)
            if progress is not None and chunk_steps is not None:
                progress(stop, nt - 1)
        records = ImpactRecords.concatenate(impacts).finished() if impacts else None
        if len(parts["motion"]) == 1:   # one chunk: its arrays as they are
            return self.response({k: v[0] for k, v in parts.items()}, time_response=r,
                                 impacts=records)
        series = {k: np.concatenate(v) for k, v in parts.items()}
        whole = TimeResponse(dof_names=r.dof_names, timepts=t, motion=series["motion"],
                             velocity=series["velocity"], acceleration=series["acceleration"],
                             radiation_force=np.concatenate(extra["radiation_force"]),
                             nonlinear_force=np.concatenate(extra["nonlinear_force"])
                             if extra["nonlinear_force"] else None, final_state=state,
                             impacts=records)
        return self.response(series, time_response=whole, impacts=records)

    def start_motion(self) -> np.ndarray | None:
        """The motion the run starts from at rest [m, rad]: the elements' static equilibrium
        when they have one (moorings: under their pretension and the run's mean drift, the
        drift record's mean after the ramp; :meth:`simcat.timedomain.mooring_system.
        MooringElement.settle`), else None (X = 0)."""
        settle = getattr(self.spec.elements, "settle", None)
        if settle is None:
            return None
        mean = None
        if self.drift is not None:
            tail = self.timepts >= self.spec.ramp
            mean = self.drift[tail].mean(axis=0) if tail.any() else None
        return settle(mean, self.spec.ramp)

    def _chunk_series(self, r: TimeResponse, force: np.ndarray) -> dict[str, np.ndarray]:
        conn = self.system.connectors
        nt = len(r.timepts)
        wanted = self.spec.outputs
        out = {"motion": r.motion, "velocity": r.velocity, "acceleration": r.acceleration,
               "excitation_force": force,
               "connector_force": np.zeros((nt, 0)), "node_motion": np.zeros((nt, 0)),
               "wave_elevation": np.zeros((nt, 0))}
        if conn is not None and "connector_force" in wanted:
            out["connector_force"] = np.asarray(conn.forces(r.motion, r.acceleration,
                                                            velocity=r.velocity))
        if conn is not None and "node_motion" in wanted:
            out["node_motion"] = np.asarray(conn.node_motion(r.motion))
        if "wave_elevation" in wanted:
            out["wave_elevation"] = elevation(self.waves, r.timepts)
        return out

    def response(self, series: dict[str, np.ndarray], *, complete: bool = True,
                 time_response: TimeResponse | None = None, impacts: Any = None) -> Simulation:
        """The :class:`Simulation` of the record's first samples, given their
        :data:`CHUNK_SERIES` (an interrupted run's finished part: ``complete = False``): the
        elements' forces and the probes' records are taken on those samples.
        ``time_response``: the integrator's whole response, when there is one (else one of
        the motions alone, without the radiation force); ``impacts`` the run's
        :class:`~simcat.timedomain.events.ImpactRecords` (events path)."""
        spec, system = self.spec, self.system
        n = len(series["motion"])
        t = self.timepts[:n]
        motion, velocity = series["motion"], series["velocity"]
        r = time_response if time_response is not None else TimeResponse(
            dof_names=tuple(system.dof_names), timepts=t, motion=motion, velocity=velocity,
            acceleration=series["acceleration"], radiation_force=np.zeros((n, 0)))
        conn = system.connectors
        wanted = spec.outputs
        elements = spec.elements
        probes = None
        if spec.wave_probes:
            probes = system.probe_records(self.waves, t, motion, ramp_duration=spec.ramp,
                                          method=spec.interpolation, relative_to=spec.relative_to)
        eta = series["wave_elevation"] if "wave_elevation" in wanted else None
        return Simulation(
            response=r, excitation_force=series["excitation_force"],
            connector_force=series["connector_force"],
            connector_force_names=tuple(conn.force_names) if conn is not None
            and "connector_force" in wanted else (),
            node_motion=series["node_motion"],
            node_names=tuple(conn.node_names) if conn is not None and "node_motion" in wanted
            else (),
            wave_elevation=None if eta is None else np.asarray(eta).reshape(n),
            waves=self.waves, ramp_duration=spec.ramp, integrator=spec.integrator,
            drift_force=None if self.drift is None else self.drift[:n],
            element_force=None if elements is None or not hasattr(elements, "element_force")
            else elements.element_force(motion, velocity),
            element_names=tuple(getattr(elements, "names", ())), probes=probes, complete=complete,
            impacts=impacts)


def prepare(system: Any, spec: RunSpec, *, discretisation: Any = None,
            mean_drift: np.ndarray | None = None) -> PreparedRun:
    """A run's inputs: the sea's components, the excitation and drift forces, the
    discretisation.

    Parameters
    ----------
    system : CoupledSystem
    spec : RunSpec
    discretisation : Discretisation, optional
        Of ``system.model`` at ``spec.dt`` with the elements' extra states (reused across seas);
        by default made here (with explicit ``spec.timepts``: by the integrator, at their step).
    mean_drift : ndarray (nb, nw, n), optional
        ``system.mean_drift()`` computed once (a sweep's tasks share it), for
        ``drift_force = "newman"``.

    Raises
    ------
    ValueError
        An unknown integrator, or a nonlinear force on the linear path.
    """
    if spec.integrator not in INTEGRATORS:
        raise ValueError(f"integrator must be one of {INTEGRATORS} (got {spec.integrator!r})")
    if spec.integrator == "linear" and spec.elements is not None:
        raise ValueError("the linear fast path cannot take a nonlinear force; "
                         "use integrator = 'general'")
    t = spec.times()
    waves = spec.components()
    force = excitation_force(system.db, waves, t, ramp_duration=spec.ramp,
                             method=spec.interpolation, hold_compensation=spec.hold_compensation)
    drift = system.drift_force(waves, t, model=spec.drift_force, ramp_duration=spec.ramp,
                               mean_drift=mean_drift)
    disc = discretisation
    if disc is None and spec.timepts is None:
        n_extra = int(getattr(spec.elements, "n_states", 0) or 0)
        disc = discretise(system.model, spec.dt,
                          extra_states=n_extra if spec.integrator == "general" else 0)
    return PreparedRun(system=system, spec=spec, timepts=t, waves=waves, excitation=force,
                       drift=drift, discretisation=disc)


def simulate(system: Any, spec: RunSpec, *, discretisation: Any = None,
             mean_drift: np.ndarray | None = None, chunk_steps: int | None = None,
             on_chunk: Callable[[slice, dict[str, np.ndarray]], None] | None = None,
             progress: Callable[[int, int], None] | None = None) -> Simulation:
    """One run from rest: :func:`prepare`, then :meth:`PreparedRun.integrate`.

    Parameters
    ----------
    system : CoupledSystem
    spec : RunSpec
    discretisation, mean_drift
        See :func:`prepare`.
    chunk_steps, on_chunk, progress
        See :meth:`PreparedRun.integrate`.

    Returns
    -------
    Simulation
    """
    run = prepare(system, spec, discretisation=discretisation, mean_drift=mean_drift)
    return run.integrate(chunk_steps=chunk_steps, on_chunk=on_chunk, progress=progress)

