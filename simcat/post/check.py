"""The frequency-/time-domain cross-validation of ``simcat check``.

Three comparisons of the same bodies, connectors and extra damping:

(a) regular waves at each period of ``[check] periods`` (moved to the nearest BEM frequency,
    so that the frequency domain uses the BEM's own coefficients): the steady-state
    amplitude and phase of every significant DOF and connector force, fitted by least squares
    over the last ``cycles`` periods, against the RAO;
(b) an irregular sea: the response standard deviation against sqrt(int |RAO|^2 S d omega)
    (tolerance ``std_tolerance``), and the Welch spectrum against |RAO|^2 S (the relative
    RMS difference over the band holding 99% of the variance, reported, no tolerance: a
    Welch estimate of 16 segments scatters by ~+/-35% per bin);
(c) the same realisation synthesised in the frequency domain (RAO x each component, summed
    by FFT) against the time-domain record, sample by sample after ``ramp + settle``:
    normalised RMS difference (tolerance ``rms_tolerance``).

A quantity is significant when its amplitude (std) is at least ``significance`` times the
largest of its kind in that comparison (motions: translations and rotations times an arm L;
loads: forces and moments over L; L the largest distance of a body from the origin, >= 10 m).

Beside (a), each period gets a line "fitted model": the time-domain steady state against the
frequency response of the time-domain model itself (the fitted radiation included), the
largest error over the significant quantities. It separates the integrators (this line) from
the radiation fit (the difference between this line and the others).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..timedomain.recipe import RunSpec, simulate
from ..waves import regular_wave
from .statistics import response_spectrum

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class CheckRow:
    """One line of the check table.

    Attributes
    ----------
    test : str
        ``"regular T=8.00 s"``, ``"irregular std"``, ``"irregular spectrum"``, ``"realisation"``.
    quantity : str
        DOF or connector-force name; with ``":amplitude"`` or ``":phase"`` for (a).
    frequency_domain, time_domain : float
        The two values compared (amplitudes [unit per m], std [unit], phase [deg]).
    error : float
        Relative error, phase difference [deg] or normalised RMS difference.
    tolerance : float
        NaN when the line is reported without a tolerance.
    """

    test: str
    quantity: str
    frequency_domain: float
    time_domain: float
    error: float
    tolerance: float

    @property
    def passed(self) -> bool:
        """Within tolerance (always True for a line without one)."""
        return bool(np.isnan(self.tolerance) or abs(self.error) <= self.tolerance)


def _kind(name: str) -> tuple[str, bool]:
    """(kind, is angular): translations and rotations are one kind, forces and moments one."""
    tail = name.rsplit(".", 1)[-1]
    if tail in ("surge", "sway", "heave", "x", "y", "z"):
        return "motion", False
    if tail in ("roll", "pitch", "yaw", "rx", "ry", "rz"):
        return "motion", True
    if tail in ("fx", "fy", "fz"):
        return "force", False
    if tail in ("mx", "my", "mz"):
        return "force", True
    return tail, False


def significant(names: tuple[str, ...], size: np.ndarray, fraction: float, *,
                length: float = 10.0) -> np.ndarray:
    """Mask of the quantities at least ``fraction`` of the largest of their kind.

    Rotations count as the displacement they give at ``length`` [m] and moments as a force at
    that arm, so that a rotation (moment) zero by symmetry is not compared to its own noise.
    """
    size = np.asarray(size, dtype=float)
    kinds = [_kind(n) for n in names]
    scaled = np.array([v * length if ang and k == "motion" else v / length if ang else v
                       for v, (k, ang) in zip(size, kinds, strict=True)])
    labels = np.array([k for k, _ in kinds])
    out = np.zeros(len(names), dtype=bool)
    for k in set(labels):
        sel = labels == k
        top = scaled[sel].max() if sel.any() else 0.0
        out[sel] = (scaled[sel] >= fraction * top) & (top > 0)
    return out


def length_scale(db: Any) -> float:
    """Arm of :func:`significant`: the largest distance of a body's reference point from the
    origin, at least 10 m [m]."""
    r = [float(np.linalg.norm(b.reference_point)) for b in db.bodies]
    return max([10.0, *r])


def _harmonic_fit(t: np.ndarray, x: np.ndarray, omega: float) -> np.ndarray:
    """X with x(t) ~ Re{X exp(-i omega t)} + c, least squares; (m,) complex."""
    basis = np.stack([np.cos(omega * t), np.sin(omega * t), np.ones_like(t)], axis=1)
    coef = np.linalg.lstsq(basis, x, rcond=None)[0]
    return coef[0] + 1j * coef[1]


def _run(system: Any, run: RunSpec) -> Any:
    """One check run; its elements' own models (MoorDyn's) released after it, so the next
    run starts afresh."""
    try:
        return simulate(system, run)
    finally:
        close = getattr(run.elements, "close", None)
        if close is not None:
            close()


def regular_checks(system: Any, spec: Any, *, elements: Any = None,
                   fd_system: Any = None) -> list[CheckRow]:
    """(a) Steady state in regular waves against the RAO, at each period of the spec.

    With ``elements`` (the moorings: MoorDyn's lines) the time domain runs them on the
    general path from their static equilibrium, and the frequency domain is ``fd_system``'s
    (the same bodies with the lines' linearised stiffness K_lin in their connectors); the
    harmonic fit's constant takes the static offset."""
    rows: list[CheckRow] = []
    fd_sys = system if fd_system is None else fd_system
    db = system.db
    dt = spec.dt
    a = spec.wave_height / 2
    for period in spec.periods:
        i = int(np.argmin(np.abs(db.omega - 2 * np.pi / period)))
        w = float(db.omega[i])
        t_w = 2 * np.pi / w
        label = f"regular T={t_w:.2f} s"
        if abs(t_w - period) > 1e-6 * period:
            log.info("check period %.3f s moved to the BEM frequency %.4f rad/s (T = %.3f s)",
                     period, w, t_w)
        waves = regular_wave(height=spec.wave_height, period=t_w, heading=spec.heading)
        t = np.arange(0.0, spec.regular_duration + dt / 2, dt)
        sim = _run(system, RunSpec(sea=waves, duration=spec.regular_duration, dt=dt,
                                   ramp=spec.ramp, interpolation=spec.interpolation,
                                   timepts=t, elements=elements,
                                   integrator="linear" if elements is None else "general"))
        rao = fd_sys.frequency_response(np.array([w]), np.array([spec.heading]),
                                        method=spec.interpolation, reciprocal=True)
        rows.append(_reciprocity_row(fd_sys, rao, w, label, spec))
        tail = t >= t[-1] - spec.cycles * t_w
        rows.extend(_model_rows(fd_sys, sim, t, tail, w, waves, label, spec))
        for names, td_series, fd in (
                (system.dof_names, sim.response.motion, rao.motion[0, 0] * a),
                (sim.connector_force_names, sim.connector_force, rao.connector_force[0, 0] * a)):
            if not len(names):
                continue
            td = _harmonic_fit(t[tail], td_series[tail], w)
            keep = significant(tuple(names), np.abs(fd), spec.significance,
                               length=length_scale(db))
            for j in np.flatnonzero(keep):
                amp_err = abs(td[j]) / abs(fd[j]) - 1
                ph = np.rad2deg(np.angle(td[j] / fd[j]))
                rows.append(CheckRow(label, f"{names[j]}:amplitude", abs(fd[j]) / a,
                                     abs(td[j]) / a, amp_err, spec.amplitude_tolerance))
                rows.append(CheckRow(label, f"{names[j]}:phase",
                                     float(np.rad2deg(np.angle(fd[j]))),
                                     float(np.rad2deg(np.angle(td[j]))), ph,
                                     spec.phase_tolerance))
    return rows


def _reciprocity_row(system: Any, rao: Any, w: float, label: str, spec: Any) -> CheckRow:
    """How much the BEM's own reciprocity error moves the RAO at ``w``: the largest relative
    change of a significant motion between the raw and the symmetrised coefficients (reported,
    no tolerance: a property of the BEM mesh, not of the time domain)."""
    raw = system.frequency_response(np.array([w]), np.array([spec.heading]),
                                    method=spec.interpolation).motion[0, 0]
    sym = rao.motion[0, 0]
    keep = significant(system.dof_names, np.abs(sym), spec.significance,
                       length=length_scale(system.db))
    change = np.abs(raw[keep] - sym[keep]) / np.abs(sym[keep])
    return CheckRow(f"{label}, BEM reciprocity", "max over DOFs:amplitude", float("nan"),
                    float("nan"), float(change.max()) if keep.any() else 0.0, float("nan"))


def _model_rows(system: Any, sim: Any, t: np.ndarray, tail: np.ndarray, w: float, waves: Any,
                label: str, spec: Any) -> list[CheckRow]:
    """TD steady state against the fitted model's own frequency response (one row a kind)."""
    from ..timedomain.excitation import excitation_coefficients

    force = excitation_coefficients(system.db, waves, method=spec.interpolation)[0]
    transfer = system.model.transfer(np.array([w]))[0]
    excess = getattr(system, "line_excess", lambda _: None)(np.array([w]))
    if excess is not None:       # the lines' dynamic stiffness and damping beyond K_lin
        transfer = np.linalg.inv(np.linalg.inv(transfer) + excess[0])
    motion = transfer @ force
    td = _harmonic_fit(t[tail], sim.response.motion[tail], w)
    keep = significant(system.dof_names, np.abs(motion), spec.significance,
                       length=length_scale(system.db))
    amp = np.abs(np.abs(td[keep]) / np.abs(motion[keep]) - 1).max()
    ph = np.abs(np.rad2deg(np.angle(td[keep] / motion[keep]))).max()
    return [CheckRow(f"{label}, fitted model", "max over DOFs:amplitude", float("nan"),
                     float("nan"), float(amp), spec.amplitude_tolerance),
            CheckRow(f"{label}, fitted model", "max over DOFs:phase", float("nan"),
                     float("nan"), float(ph), spec.phase_tolerance)]


def irregular_checks(system: Any, spec: Any, *, integrator: str = "linear", elements: Any = None,
                     fd_system: Any = None) -> tuple[list[CheckRow], dict[str, np.ndarray]]:
    """(b) and (c): one irregular realisation in both domains.

    ``elements`` and ``fd_system`` as in :func:`regular_checks` (the general path then); the
    time-domain records are taken about their first sample, the static equilibrium the run
    starts from at rest.

    Returns the rows and the records compared (``time``, ``td_motion``, ``fd_motion``,
    ``td_connector_force``, ``fd_connector_force``).
    """
    sea = spec.irregular
    dt = spec.dt
    t = np.arange(0.0, spec.irregular_duration, dt)
    waves = sea.components(duration=spec.irregular_duration, dt=dt)
    if elements is not None:
        integrator = "general"
    sim = _run(system, RunSpec(sea=waves, duration=spec.irregular_duration, dt=dt,
                               ramp=spec.ramp, integrator=integrator, elements=elements,
                               interpolation=spec.interpolation, timepts=t))
    fd_sys = system if fd_system is None else fd_system
    fd = fd_sys.synthesise(waves, t, method=spec.interpolation, reciprocal=True)
    td_motion = sim.response.motion - sim.response.motion[0]
    td_force = sim.connector_force - sim.connector_force[:1]
    start = spec.ramp + spec.settle
    tail = t >= start
    tt = t[tail]
    # |RAO|^2 S on the components: variance = sum |X_j|^2 / 2 (deterministic amplitudes)
    rao = fd_sys.frequency_response(waves.omega, waves.heading, method=spec.interpolation,
                                    reciprocal=True)
    rows: list[CheckRow] = []
    label_std = f"irregular std ({(t[-1] - start) / 3600:.2g} h)"
    for names, td_all, fd_all, resp in (
            (system.dof_names, td_motion, fd["motion"], rao.motion),
            (sim.connector_force_names, td_force, fd["connector_force"],
             rao.connector_force)):
        if not len(names):
            continue
        coeff = np.einsum("bwn,bw->bwn", resp, waves.amplitude)
        var_theory = 0.5 * np.sum(np.abs(coeff) ** 2, axis=(0, 1))
        std_theory = np.sqrt(var_theory)
        td_rec, fd_rec = td_all[tail], fd_all[tail]
        std_td = td_rec.std(axis=0)
        keep = significant(tuple(names), std_theory, spec.significance,
                           length=length_scale(system.db))
        omega_w, s_td = response_spectrum(tt, td_rec)
        s_theory = _binned_theory(waves, coeff, omega_w)
        for j in np.flatnonzero(keep):
            rows.append(CheckRow(label_std, names[j], float(std_theory[j]), float(std_td[j]),
                                 float(std_td[j] / std_theory[j] - 1), spec.std_tolerance))
            band = _energy_band(omega_w, s_theory[:, j])
            diff = np.sqrt(np.mean((s_td[band, j] - s_theory[band, j]) ** 2)
                           / np.mean(s_theory[band, j] ** 2))
            rows.append(CheckRow("irregular spectrum", names[j], float(s_theory[band, j].max()),
                                 float(s_td[band, j].max()), float(diff), float("nan")))
            nrms = np.sqrt(np.mean((td_rec[:, j] - fd_rec[:, j]) ** 2) / np.mean(fd_rec[:, j] ** 2))
            rows.append(CheckRow("realisation (FD synthesis)", names[j],
                                 float(np.sqrt(np.mean(fd_rec[:, j] ** 2))),
                                 float(np.sqrt(np.mean(td_rec[:, j] ** 2))), float(nrms),
                                 spec.rms_tolerance))
    records = {"time": t, "td_motion": td_motion, "fd_motion": fd["motion"],
               "td_connector_force": td_force,
               "fd_connector_force": fd["connector_force"]}
    return rows, records


def _binned_theory(waves: Any, coeff: np.ndarray, omega_w: np.ndarray) -> np.ndarray:
    """|RAO|^2 S averaged over each Welch bin: sum of |X_j|^2/2 in the bin / bin width."""
    power = 0.5 * np.sum(np.abs(coeff) ** 2, axis=0)            # (nw, m)
    dw = omega_w[1] - omega_w[0]
    idx = np.rint(waves.omega / dw).astype(int)
    out = np.zeros((len(omega_w), power.shape[1]))
    ok = idx < len(omega_w)
    np.add.at(out, idx[ok], power[ok])
    return out / dw


def _energy_band(omega: np.ndarray, s: np.ndarray) -> np.ndarray:
    c = np.cumsum(s)
    if c[-1] <= 0:
        return np.ones_like(s, dtype=bool)
    c = c / c[-1]
    return (c >= 0.005) & (c <= 0.995)


def format_table(rows: list[CheckRow]) -> str:
    """The check table as fixed-width text."""
    head = (f"{'test':<28} {'quantity':<34} {'freq. domain':>13} {'time domain':>13} "
            f"{'error':>10} {'tolerance':>9}  ok")
    lines = [head, "-" * len(head)]
    for r in rows:
        tol = "-" if np.isnan(r.tolerance) else f"{r.tolerance:.3g}"
        lines.append(f"{r.test:<28} {r.quantity:<34} {r.frequency_domain:>13.5g} "
                     f"{r.time_domain:>13.5g} {r.error:>10.3g} {tol:>9}  "
                     f"{'yes' if r.passed else 'NO'}")
    n_bad = sum(not r.passed for r in rows)
    lines.append(f"{len(rows)} lines, {n_bad} beyond tolerance")
    return "\n".join(lines)
