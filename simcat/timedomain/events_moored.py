"""The events path with MoorDyn's lines beside the contacts: one MoorDyn step a simcat step.

Within a step the moorings' force is that of the staggered coupling
(:class:`simcat.timedomain.mooring_system.MooringElement`): F(t, X) = F_k - K_lin (X - X_k)
(+ the mean force the element holds during the ramp), F_k MoorDyn's force after the last
accepted step. It is affine in the state, F = c_k(t) - K_lin X, so the closed loop with the
contacts stays piecewise LTI: K_lin goes into the model's stiffness (its exact
first-order-hold operators made once per run and step) and c_k into the input, constant over
the step (the hold linear in t between the step's ends). The contacts' events are located
inside the step as without moorings (:mod:`simcat.timedomain.events`), exactly for that
law; after the step MoorDyn advances its lines over it with the step's accepted motion
(``accept``), as on ETDRK4.

MoorDyn's step is therefore not cut at an event: the events are located on the lines'
linearised force within the step, the lines' own dynamics (inertia, drag) enter once a step
as on ETDRK4. Nothing is redone: the events path accepts every step it integrates (an event
is located by scanning the exact law, not by rejecting a trial step), so MoorDyn needs no
``Serialize``/``Deserialize``. What the moorings cost here is the free blocks: the input of a
step depends on MoorDyn's state after the step before, so the steps are taken one by one
(the free model's one-step operator where no contact is near) instead of the fast path's
block operators.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .events import ImpactRecords, _free_step, _outputs, _Tracker, substeps
from .integrate import (
    TimeResponse,
    _check_force,
    _full_state,
    _initial_state,
    _phi_functions,
    _response,
    _uniform,
)
from .model import CumminsModel
from .nonlinear import UnilateralElements
from .piecewise import _advance, _engaged_steps, _PiecewiseLTI

log = logging.getLogger(__name__)


def with_lines(model: CumminsModel, mooring: Any) -> CumminsModel:
    """The model with the lines' linearised stiffness K_lin (``mooring.stiffness``) added to
    its stiffness [N/m, N, N m/rad]."""
    return dataclasses.replace(model, stiffness=np.asarray(model.stiffness)
                               + np.asarray(mooring.stiffness, dtype=float))


@dataclass(frozen=True)
class _OneStep:
    """The exact first-order-hold step of the model with K_lin over dt (what the free steps
    use of a :class:`~simcat.timedomain.integrate.Discretisation`)."""

    phi: np.ndarray
    gamma0: np.ndarray
    gamma1: np.ndarray


def _operators(model: CumminsModel, mooring: Any, elements: UnilateralElements, dt: float
               ) -> tuple[CumminsModel, _OneStep, _PiecewiseLTI]:
    """The model with K_lin, its one-step operators at dt and its closed loops with the
    contacts (their per-law operators made as the run meets the laws), kept in
    ``mooring.cache`` while the model, the contacts, dt and K_lin are the same: a run's chunks
    reuse them."""
    cache = mooring.cache
    key = (float(dt), np.asarray(mooring.stiffness, dtype=float).tobytes())
    held = cache.get("events")
    if held is not None and held[0] is model and held[1] is elements and held[2] == key:
        return held[3], held[4], held[5]
    lin = with_lines(model, mooring)
    big_l, big_g = lin.state_space()
    e, p1, p2 = _phi_functions(big_l, big_g, dt, 2)
    step = _OneStep(phi=e, gamma0=dt * (p1 - p2), gamma1=dt * p2)
    sys = _PiecewiseLTI(lin, elements)
    cache["events"] = (model, elements, key, lin, step, sys)
    return lin, step, sys


def simulate_moored_events(model: CumminsModel, timepts: np.ndarray,
                           force: np.ndarray | None = None, *, elements: UnilateralElements,
                           mooring: Any, motion0: np.ndarray | None = None,
                           velocity0: np.ndarray | None = None,
                           progress: Callable[[int, int], None] | None = None,
                           keep_radiation_state: bool = False,
                           state0: np.ndarray | None = None,
                           carry: ImpactRecords | None = None) -> TimeResponse:
    """The events path for the contacts with the moorings beside them (see the module).

    Parameters are those of :func:`simcat.timedomain.events.simulate_events`; ``mooring`` the
    :class:`~simcat.timedomain.mooring_system.MooringElement` (its ``accept`` called after
    each step). The response's ``nonlinear_force`` holds the contacts' and the lines' forces
    at the samples [N, N m]; ``impacts`` the contacts' :class:`ImpactRecords`.
    """
    t, dt = _uniform(timepts)
    n, ns, nt = model.n_dof, model.n_states, len(t)
    f = np.ascontiguousarray(_check_force(force, nt, n))
    lin, d, sys = _operators(model, mooring, elements, dt)
    y = _initial_state(model, motion0, velocity0) if state0 is None else _full_state(state0, ns)
    m_sub = substeps(lin, elements, dt)
    h = dt / m_sub
    output = _outputs(model, keep_radiation_state)
    obs = sys.obs[:, :ns]
    out = np.empty((nt, output.shape[0]))
    lines = np.empty((nt, n))
    yq = np.concatenate((y, np.zeros(sys.ne)))
    active = sys.law(yq)
    tr = _Tracker(sys, active, float(t[0]), yq, carry)
    for k in range(nt - 1):
        x, v = yq[:n], yq[n:2 * n]
        lines[k] = mooring(float(t[k]), x, v)          # F_k (+ the hold): MoorDyn started
        u = f[k:k + 2] + np.vstack((mooring.affine(float(t[k])), mooring.affine(float(t[k + 1]))))
        out[k] = output @ yq[:ns]
        y1 = None if any(active) else _free_step(d, u, 0, yq, obs, elements, dt)
        if y1 is None:
            states, done, _ = _engaged_steps(sys, tr, yq, active, u, 0, 1, m_sub, h, trim=True)
            if done:
                y1 = states[1]
            else:
                y1 = yq
                for j in range(m_sub):
                    ua = u[0] + (u[1] - u[0]) * (j / m_sub)
                    ub = u[0] + (u[1] - u[0]) * ((j + 1) / m_sub)
                    y1, active = _advance(sys, tr, y1, active, float(t[k] + j * h), ua, ub, h)
        yq = y1
        mooring.accept(float(t[k + 1]), yq[:n], yq[n:2 * n])
        if progress is not None and (k + 1) % 4096 == 0:
            progress(k + 1, nt - 1)
    out[nt - 1] = output @ yq[:ns]
    lines[nt - 1] = mooring(float(t[-1]), yq[:n], yq[n:2 * n])
    if progress is not None:
        progress(nt - 1, nt - 1)
    x, v, mu = out[:, :n], out[:, n:2 * n], out[:, 2 * n:3 * n]
    r = _response(model, t, x, v, mu, f, elements(0.0, x, v) + lines,
                  radiation_state=out[:, 3 * n:] if keep_radiation_state else None,
                  final_state=yq[:ns].copy())
    pending = tr.pending(active, float(t[-1]), yq)
    impacts = ImpactRecords(**{**ImpactRecords.of_rows(elements.names, tr.rows).__dict__,
                               "pending": pending})
    return TimeResponse(**{**r.__dict__, "impacts": impacts})
