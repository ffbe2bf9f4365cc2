"""The lines' dynamic stiffness and damping about the moored equilibrium, from MoorDyn.

The quasi-static K_lin (:func:`simcat.timedomain.mooring_system.linearised_stiffness`) leaves
out the lines' inertia, added mass, drag and internal damping. Here each MoorDyn coupled DOF
(a fairlead's three translations; a coupled body's six DOFs) is driven, alone, about the
equilibrium by a small multi-sine motion holding every frequency of the grid at once,

    x_k(t) = x_eq,k + r(t) sum_j a_j cos(omega_j t + phi_j),

(r the half-cosine ramp, phi_j Schroeder's phases, a_j equal with a root-mean-square
``amplitude`` of the whole motion), MoorDyn integrating its lines; after the ramp and a settling
time the first harmonic at each omega_j of the force on every coupled object and of the motion
are taken by one least-squares fit, and their ratio is the column k of the fairleads'
impedance Z_md(omega) = dF/dx (m, m). Mapped to the DOFs (the lever arms at the equilibrium,
and the pretension's geometric stiffness, frequency independent),

    F(omega) = -(K_dyn(omega) - i omega B_dyn(omega)) X(omega)   (x(t) = Re{X e^{-i omega t}}).

Drag is quadratic in the line's velocity, so the result depends on the amplitude: it is the
equivalent linear (stochastic) linearisation of the lines under a broad-band motion of that
root-mean-square size. One run per coupled DOF, whatever the number of frequencies; the run's
length is set by the grid's longest period and closest spacing (:func:`drive_duration`).
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .mooring_system import MooringSystem

log = logging.getLogger(__name__)

AMPLITUDE = 0.1
"""Root-mean-square of the multi-sine fairlead motion the lines are linearised at [m]."""

ROTATION_ARM = 5.0
"""A coupled body's rotations are driven at ``amplitude / ROTATION_ARM`` [rad] (0.02 rad at
0.1 m): a point 5 m from the body's origin moves as much as in a translation's drive (at
1e-3 rad a 5-m fairlead's 5 mm left the rotation columns in the fit's noise)."""

DRIVE_STEP = 0.01
"""The largest step of a drive [s] (each a MoorDyn ``Step``, sub-stepped at its dtM): the force
MoorDyn returns at a step's end is biased to first order in the step when the coupled point's
velocity jumps between steps (a chain's dF_x/dx at 0.68 rad/s: -5.7, -2.9, -2.4 and -2.0 kN/m
at steps of 0.1, 0.037, 0.023 and 0.012 s; docs/moorings.md)."""


@dataclass(frozen=True)
class LineImpedance:
    """The lines' dynamic stiffness and damping on the DOFs, on a frequency grid.

    Attributes
    ----------
    omega : ndarray (nw,)
        [rad/s], increasing.
    stiffness : ndarray (nw, n, n)
        K_dyn [N/m, N, N m/rad].
    damping : ndarray (nw, n, n)
        B_dyn [kg/s, kg m/s, kg m^2/s].
    amplitude : float
        The root-mean-square fairlead motion it was taken at [m].
    """

    omega: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    amplitude: float = AMPLITUDE

    def at(self, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(K_dyn, B_dyn) (nw', n, n) at ``omega`` [rad/s]: linear in omega between the grid's
        frequencies, held at its first (last) one below (above) it."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        if len(self.omega) == 1:
            return (np.repeat(self.stiffness, len(w), axis=0), np.repeat(self.damping, len(w), axis=0))
        i = np.clip(np.searchsorted(self.omega, w) - 1, 0, len(self.omega) - 2)
        f = np.clip((w - self.omega[i]) / (self.omega[i + 1] - self.omega[i]), 0.0, 1.0)[:, None, None]
        k = self.stiffness[i] * (1 - f) + self.stiffness[i + 1] * f
        b = self.damping[i] * (1 - f) + self.damping[i + 1] * f
        return k, b

    def impedance(self, omega: np.ndarray, *, without: np.ndarray | None = None) -> np.ndarray:
        """K_dyn - i omega B_dyn (nw', n, n) complex at ``omega`` [rad/s], the term the lines
        add to the equation of motion's left-hand side; less ``without`` (n, n), a stiffness
        already in it (K_lin in the connectors)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        k, b = self.at(w)
        if without is not None:
            k = k - np.asarray(without, dtype=float)
        return k - 1j * w[:, None, None] * b


def drive_duration(omega: np.ndarray) -> tuple[float, float]:
    """(ramp and settling time, fitting window) [s] of one drive on the grid ``omega``: the
    ramp and the settling one longest period each (at least 20 s); the window the longer of
    three longest periods and twice 2 pi over the grid's closest spacing (so that the fit
    separates neighbouring frequencies)."""
    w = np.sort(np.asarray(omega, dtype=float))
    t_max = 2 * np.pi / w[0]
    window = 3 * t_max
    if len(w) > 1:
        window = max(window, 2 * 2 * np.pi / float(np.min(np.diff(w))))
    return max(t_max, 20.0), window


def _harmonics(t: np.ndarray, y: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Y (nw, m) complex with y(t) ~ c_0 + c_1 t + sum_j Re{Y_j exp(-i omega_j t)}, least
    squares (the trend takes a static solve's residual drift)."""
    tau = (t - t.mean()) / max(float(np.ptp(t)), 1e-12)
    basis = np.concatenate([np.ones((len(t), 1)), tau[:, None], np.cos(np.outer(t, omega)),
                            np.sin(np.outer(t, omega))], axis=1)
    coef = np.linalg.lstsq(basis, y, rcond=None)[0]
    nw = len(omega)
    return coef[2:2 + nw] + 1j * coef[2 + nw:]


def fairlead_impedance(system: MooringSystem, offset: np.ndarray, omega: np.ndarray, *,
                       amplitude: float = AMPLITUDE, rotation_amplitude: float | None = None,
                       steps_per_period: int = 40, max_step: float = DRIVE_STEP
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Z_md = dF/dx (nw, m, m) complex of one MoorDyn system's coupled objects about the
    bodies' ``offset`` (n,) [m, rad], and their mean force there (m,) [N, N m].

    Each of the m coupled DOFs is driven by its own multi-sine (see the module) from
    MoorDyn's static solve at the equilibrium, restored for each by ``Deserialize``;
    ``amplitude`` [m] (rms of a translation's drive), ``rotation_amplitude`` [rad] (a coupled
    body's rotations; default ``amplitude /`` :data:`ROTATION_ARM`);
    ``steps_per_period`` steps of the shortest period, at most ``max_step`` [s] each (MoorDyn
    sub-steps at its dtM; :data:`DRIVE_STEP`).
    Column k holds the forces per unit motion of coupled DOF k.
    """
    import moordyn

    w = np.asarray(omega, dtype=float)
    if rotation_amplitude is None:
        rotation_amplitude = amplitude / ROTATION_ARM
    ramp, window = drive_duration(w)
    dt = min(2 * np.pi / w.max() / steps_per_period, max_step)
    t = np.arange(0.0, 2 * ramp + window + dt / 2, dt)
    nw = len(w)
    phase = -np.pi * np.arange(nw) * (np.arange(nw) + 1) / nw        # Schroeder's phases
    env = np.where(t < ramp, 0.5 * (1 - np.cos(np.pi * np.minimum(t, ramp) / ramp)), 1.0)
    arg = np.outer(t, w) + phase
    unit = np.cos(arg).sum(axis=1) * np.sqrt(2.0 / nw)                   # rms 1 after the ramp
    shape = env * unit
    x_eq = system.x0 + system.gain @ np.asarray(offset, dtype=float)
    m = len(x_eq)
    turns = [i >= 3 and c.size == 6 for c in system.couplings for i in range(c.size)]
    md = system.create()
    try:
        system.init(md, offset)
        f_eq = np.asarray(moordyn.Step(md, x_eq.tolist(), np.zeros(m).tolist(), 0.0, 0.0))
        state = moordyn.Serialize(md)
        tail = t >= 2 * ramp
        z = np.zeros((nw, m, m), dtype=complex)
        for k in range(m):
            size = rotation_amplitude if turns[k] else amplitude
            moordyn.Deserialize(md, state)
            forces = np.empty((len(t), m))
            forces[0] = f_eq
            e = np.zeros(m)
            e[k] = size
            for i in range(len(t) - 1):
                v = e * (shape[i + 1] - shape[i]) / dt
                out = moordyn.Step(md, (x_eq + e * shape[i]).tolist(), v.tolist(), float(t[i]), dt)
                forces[i + 1] = out
            fx = _harmonics(t[tail], forces[tail], w)                       # (nw, m)
            xk = _harmonics(t[tail], size * shape[tail, None], w)[:, 0]       # (nw,)
            z[:, :, k] = fx / xk[:, None]
    finally:
        moordyn.Close(md)
    return z, f_eq


def dof_impedance(system: MooringSystem, offset: np.ndarray, z_md: np.ndarray,
                  f_eq: np.ndarray) -> np.ndarray:
    """K_dyn - i omega B_dyn (nw, n, n) on the DOFs from one system's fairlead impedance
    ``z_md`` (nw, m, m) and mean force ``f_eq`` (m,): -A Z_md G, A the map of the coupled
    forces to the DOFs at ``offset`` (the lever arms turned with the body,
    :meth:`MooringSystem.dof_force`), G the DOFs' map to the coupled motions, less the
    pretension's geometric stiffness (the lever arm turning under f_eq)."""
    x = np.asarray(offset, dtype=float)
    m, n = len(f_eq), len(x)
    a = np.stack([system.dof_force(x, np.eye(m)[k]) for k in range(m)], axis=1)      # (n, m)
    geo = np.zeros((n, n))
    h = 1e-3
    for j in range(n):
        if j % 6 >= 3 and np.any(system.gain[:, j] != 0):
            dx = np.zeros(n)
            dx[j] = h
            geo[:, j] = (system.dof_force(x + dx, f_eq) - system.dof_force(x - dx, f_eq)) / (2 * h)
    return -np.einsum("im,wmk,kj->wij", a, z_md, system.gain) - geo[None]


def line_impedance(systems: list[MooringSystem], offset: np.ndarray, omega: np.ndarray, *,
                   amplitude: float = AMPLITUDE, **options: Any) -> LineImpedance:
    """The lines' :class:`LineImpedance` on the grid ``omega`` [rad/s] about the bodies'
    ``offset`` (n,) [m, rad]: the sum over the systems of :func:`dof_impedance` of
    :func:`fairlead_impedance` (``options`` passed on)."""
    w = np.asarray(omega, dtype=float)
    order = np.argsort(w)
    w = w[order]
    n = len(offset)
    total = np.zeros((len(w), n, n), dtype=complex)
    start = time.perf_counter()
    for s in systems:
        z_md, f_eq = fairlead_impedance(s, offset, w, amplitude=amplitude, **options)
        total += dof_impedance(s, offset, z_md, f_eq)
    log.info("moorings: the lines' dynamic stiffness and damping at %d frequencies, %d MoorDyn "
             "drives, in %.1f s", len(w), sum(len(s.x0) for s in systems), time.perf_counter() - start)
    damping = passive(-total.imag / w[:, None, None])
    return LineImpedance(omega=w, stiffness=total.real.copy(), damping=damping, amplitude=float(amplitude))


def passive(damping: np.ndarray) -> np.ndarray:
    """B (nw, n, n) with the negative eigenvalues of its symmetric part set to zero (the lines
    are passive: a drive's unsettled transient and the drag's intermodulation leave small
    negative ones, measured at most 2e-4 of the largest at that frequency on the synthetic
    chains); the antisymmetric part, which does no work, kept."""
    b = np.asarray(damping, dtype=float)
    sym = 0.5 * (b + np.swapaxes(b, 1, 2))
    vals, vecs = np.linalg.eigh(sym)
    clipped = np.einsum("wij,wj,wkj->wik", vecs, np.maximum(vals, 0.0), vecs)
    return clipped + (b - sym)
