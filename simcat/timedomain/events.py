"""The general path for contacts and slack lines: piecewise-exact between located events.

A contact or a line acts on the bodies with F = -(k s + c s') along its axis while it is
engaged (see :mod:`simcat.timedomain.nonlinear`): a force linear in the state. With the set A of
engaged elements fixed, the closed loop is therefore one LTI system, yd = L_A y + G (u + c_A),
and its first-order-hold step (the fast path's discretisation, Phi_A, Gamma_0A, Gamma_1A) is exact
for the piecewise-linear excitation. The only approximations left are the hold of the sampled
excitation (second order in dt) and the location of the events, found to h / 2**:data:`LEVELS`:

- element i is engaged iff h_i = min(sigma s_i, sigma (k s_i + c s_i')) > 0 (sigma = -1 for a
  contact, +1 for a line: the gap closed and the force pushing, or the line taut and pulling);
- an event is a sign change of some h_i against A inside a step: it is bracketed on a sub-grid
  of :func:`substeps` per step (fine enough that no contact can open and close inside one
  sub-step) and its time found by scanning (:mod:`simcat.timedomain.piecewise`): the
  separations and the forces' rates at 32 points of the sub-step in one matrix product, then
  at 32 points of the bracketing interval, down to h / 2**20, the state moved between them by
  exact first-order-hold steps of the linear part over h / 2**j (the operators of each set A
  and level j made once); the state is advanced exactly to the event, A switched, and the rest
  of the sub-step integrated with the new law;
- where no element is engaged or near (the gap's cubic Hermite bound over each step stays
  open), whole blocks of steps are advanced by the fast path's block operators.

Each impact (an engagement from onset to release) is recorded: onset time, peak force (its time
located where the force's rate changes sign), impulse (exact, from an integrator state of the
separation), duration and closing speed (:class:`ImpactRecords`).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .integrate import (
    BLOCK,
    Discretisation,
    TimeResponse,
    _check_force,
    _check_step,
    _full_state,
    _initial_state,
    _output_matrix,
    _response,
    _uniform,
    discretise,
)
from .model import CumminsModel
from .nonlinear import UnilateralElements
from .piecewise import LEVELS, _advance, _engaged_steps, _PiecewiseLTI

log = logging.getLogger(__name__)

SUBSTEPS_PER_PERIOD = 16
"""Sub-steps per contact period 2 pi sqrt(m_eff / k) in a step near or in contact: an
engagement lasts at least half a period, so it spans >= 8 sub-steps and its onset, peak and
release are each bracketed alone."""

SPAN = 128
"""Blocks advanced at once on the free recursion before their steps are checked for an
element near engagement (the work thrown away when one is)."""


@dataclass(frozen=True)
class ImpactRecords:
    """The impacts of a run, one row per engagement of an element (onset to release).

    Attributes
    ----------
    names : tuple of str (e,)
        The elements.
    element : ndarray (r,) int
        Index into ``names``.
    time : ndarray (r,)
        Onset [s] (NaN when the element was engaged at the start of the record).
    peak_force : ndarray (r,)
        Largest force magnitude during the engagement [N].
    impulse : ndarray (r,)
        Integral of the force magnitude over the engagement [N s].
    duration : ndarray (r,)
        Release minus onset [s] (to the end of the record when still engaged).
    closing_speed : ndarray (r,)
        |s'| at onset [m/s]: the speed the points approached (contact) or separated (line).
    pending : tuple
        The engagements still open at the record's end, (row so far, continuation) each: the
        row has the duration and impulse up to the end; the continuation lets the next chunk
        of a run go on with them (``carry`` of :func:`simulate_events`).
    """

    names: tuple[str, ...]
    element: np.ndarray
    time: np.ndarray
    peak_force: np.ndarray
    impulse: np.ndarray
    duration: np.ndarray
    closing_speed: np.ndarray
    pending: tuple = ()

    FIELDS = ("element", "time", "peak_force", "impulse", "duration", "closing_speed")

    @classmethod
    def of_rows(cls, names: tuple[str, ...], rows: list[tuple[float, ...]]) -> ImpactRecords:
        """From rows (element, time, peak, impulse, duration, closing speed)."""
        a = np.array(rows, dtype=float).reshape(len(rows), 6)
        return cls(names=tuple(names), element=a[:, 0].astype(int), time=a[:, 1],
                   peak_force=a[:, 2], impulse=a[:, 3], duration=a[:, 4], closing_speed=a[:, 5])

    @classmethod
    def concatenate(cls, parts: list[ImpactRecords]) -> ImpactRecords:
        """The records of consecutive chunks of one run (the last one's pending kept)."""
        joined = {k: np.concatenate([getattr(p, k) for p in parts]) for k in cls.FIELDS}
        return cls(names=parts[0].names, element=joined["element"], time=joined["time"],
                   peak_force=joined["peak_force"], impulse=joined["impulse"],
                   duration=joined["duration"], closing_speed=joined["closing_speed"],
                   pending=parts[-1].pending)

    def finished(self) -> ImpactRecords:
        """All rows, the pending engagements closed at the record's end."""
        if not self.pending:
            return self
        rows = [tuple(getattr(self, k)[j] for k in self.FIELDS) for j in range(len(self))]
        rows += [row for row, _ in self.pending]
        return ImpactRecords.of_rows(self.names, rows)

    def __len__(self) -> int:
        return len(self.element)


def substeps(model: CumminsModel, elements: UnilateralElements, dt: float) -> int:
    """Sub-steps per step so that each covers <= 1/:data:`SUBSTEPS_PER_PERIOD` of the shortest
    contact period 2 pi sqrt(m_eff / k), m_eff = 1 / (R_i M^-1 R_i^T) [kg], k the element's
    stiffest slope [N/m]."""
    minv = np.linalg.inv(model.mass)
    r = elements.relative
    mob = np.einsum("ij,jk,ik->i", r, minv, r)
    k = np.array([np.max(np.abs(elements.segments(i)[2])) for i in range(len(elements.names))])
    rate = np.sqrt(k * mob)                      # 2 pi / period [1/s]
    if not np.any(rate > 0):
        return 1
    return max(1, int(np.ceil(dt * SUBSTEPS_PER_PERIOD * np.max(rate) / (2 * np.pi))))


class _Tracker:
    """The open engagements and the finished records.

    An open one is [onset, start, segment start time, q there, delta there, closing speed,
    peak, impulse so far]; the impulse adds each finished segment's
    int (k_j delta + b_j + c delta') dt = k_j sigma (s0 dT + dq) + b_j dT + c d(delta).
    """

    def __init__(self, sys: _PiecewiseLTI, law: tuple[int, ...], t0: float, y: np.ndarray,
                 carry: ImpactRecords | None = None):
        self.sys = sys
        self.rows: list[tuple[float, ...]] = []
        self.open: dict[int, list[float]] = {}
        delta, rate, _ = sys.values(y)
        going_on = {int(c[0]): list(c[1:]) for _, c in (carry.pending if carry is not None else ())}
        for i, v in enumerate(law):
            if v and i in going_on:     # the previous chunk's engagement (q restarts at 0)
                self.open[i] = going_on[i]
            elif v:                     # engaged at the start: onset unknown
                self.open[i] = [np.nan, t0, t0, y[sys.ns + i], delta[i], abs(rate[i]), 0.0, 0.0]
        self.peaks(y)

    def _segment(self, i: int, law: int, t: float, y: np.ndarray) -> None:
        rec = self.open[i]
        delta, _, _ = self.sys.values(y)
        k, b = self.sys.slope(i, law)
        dt_seg, dq = t - rec[2], y[self.sys.ns + i] - rec[3]
        rec[7] += (k * self.sys.sigma[i] * (self.sys.el.offset[i] * dt_seg + dq) + b * dt_seg
                   + self.sys.el.damping[i] * (delta[i] - rec[4]))
        rec[2], rec[3], rec[4] = t, y[self.sys.ns + i], delta[i]

    def switch(self, i: int, old: int, new: int, t: float, y: np.ndarray) -> None:
        """Element i goes from law ``old`` to ``new`` at t (state y)."""
        if old:
            self._segment(i, old, t, y)
        if not old and new:
            delta, rate, _ = self.sys.values(y)
            self.open[i] = [t, t, t, y[self.sys.ns + i], delta[i], abs(rate[i]), 0.0, 0.0]
        elif old and not new:
            t_on, t_start, _, _, _, speed, peak, impulse = self.open.pop(i)
            self.rows.append((i, t_on, peak, impulse, t - t_start, speed))

    def pending(self, law: tuple[int, ...], t: float, y: np.ndarray) -> tuple:
        """The open engagements: (row to t, continuation) each, q made relative to y's."""
        out = []
        for i in sorted(self.open):
            self._segment(i, law[i], t, y)
            t_on, t_start, _, q, delta, speed, peak, impulse = self.open[i]
            row = (i, t_on, peak, impulse, t - t_start, speed)
            out.append((row, (i, t_on, t_start, t, q - y[self.sys.ns + i], delta, speed, peak,
                              impulse)))
        return tuple(out)

    def peaks(self, y: np.ndarray | None, g: np.ndarray | None = None) -> None:
        """Raise the open engagements' peaks to the forces at y (``g`` when known)."""
        if not self.open:
            return
        if g is None:
            if y is None:
                raise ValueError("the peaks need the state or the forces")
            g = self.sys.law_and_force(y)[1]
        for i, rec in self.open.items():
            rec[6] = max(rec[6], float(g[i]))


def _near(s0: np.ndarray, s1: np.ndarray, sd0: np.ndarray, sd1: np.ndarray, sigma: np.ndarray,
          dt: float) -> np.ndarray:
    """Whether sigma s may exceed 0 inside a step (..., e): the cubic Hermite through the ends
    lies within max(ends) + 4/27 dt (|s'_0| + |s'_1|); 1/4 leaves room for the quartic term."""
    top = np.maximum(sigma * s0, sigma * s1) + 0.25 * dt * (np.abs(sd0) + np.abs(sd1))
    return top > 0


@dataclass
class _BlockData:
    """The fast path's block operators for a run, with the observed rows [R x; R v]."""

    ops: Any
    free_obs: np.ndarray
    forced_obs: np.ndarray      # (nb, L 2e): the excitation's part of each block's observations
    drive: np.ndarray           # (nb, N)
    u_blocks: np.ndarray        # (nb, L n)

    @classmethod
    def make(cls, d: Discretisation, f: np.ndarray, output: np.ndarray, relative: np.ndarray
             ) -> _BlockData:
        big_l, (nt, n), ns = BLOCK, f.shape, d.phi.shape[0]
        ne = len(relative)
        nb = (nt - 1) // big_l                      # whole blocks; the rest is stepped
        ops = d.block_operators(output, big_l)
        # the observed [R x; R v] are combinations of the output's first 2n rows [x; v]
        r2 = np.kron(np.eye(2), relative)           # (2e, 2n)
        p_out = output.shape[0]
        free_obs = np.einsum("ij,ljs->lis", r2, ops.free.reshape(big_l, p_out, ns)[:, :2 * n]
                             ).reshape(big_l * 2 * ne, ns)
        forced_op = np.einsum("ij,ljm->lim", r2,
                              ops.forced.reshape(big_l, p_out, big_l * n)[:, :2 * n]
                              ).reshape(big_l * 2 * ne, big_l * n)
        # U_b = u_{bL..bL+L}: overlapping rows of the inputs
        ext = np.lib.stride_tricks.as_strided(f, shape=(nb, (big_l + 1) * n),
                                              strides=(big_l * f.strides[0], f.strides[1]),
                                              writeable=False)
        u_blocks = f[:nb * big_l].reshape(nb, big_l * n)
        return cls(ops=ops, free_obs=free_obs, forced_obs=u_blocks @ forced_op.T,
                   drive=ext @ ops.drive.T, u_blocks=u_blocks)


def simulate_events(model: CumminsModel, timepts: np.ndarray, force: np.ndarray | None = None,
                    *, elements: UnilateralElements, motion0: np.ndarray | None = None,
                    velocity0: np.ndarray | None = None,
                    discretisation: Discretisation | None = None,
                    progress: Callable[[int, int], None] | None = None,
                    keep_radiation_state: bool = False,
                    state0: np.ndarray | None = None,
                    carry: ImpactRecords | None = None) -> TimeResponse:
    """The general path for contacts and slack lines (see the module's docstring).

    Parameters are those of :func:`simcat.timedomain.integrate.simulate_general`;
    ``elements`` the contacts and lines; ``carry`` the previous chunk's records (its
    engagements still open go on). The response's ``impacts`` holds the
    :class:`ImpactRecords` (the engagements open at the end in ``pending``).
    """
    t, dt = _uniform(timepts)
    n, ns, nt = model.n_dof, model.n_states, len(t)
    f = np.ascontiguousarray(_check_force(force, nt, n))
    d = _checked(model, dt, discretisation)
    y = _initial_state(model, motion0, velocity0) if state0 is None else _full_state(state0, ns)
    sys = _PiecewiseLTI(model, elements)
    ne, sigma = sys.ne, sys.sigma
    m_sub = substeps(model, elements, dt)
    h = dt / m_sub
    log.debug("events path: %d sub-steps per step, events to %.2g s", m_sub, h / 2**LEVELS)
    output = _outputs(model, keep_radiation_state)
    obs = sys.obs[:, :ns]
    big_l = BLOCK
    nb = (nt - 1) // big_l
    bd = _BlockData.make(d, f, output, elements.relative)
    out = np.empty((nt, output.shape[0]))
    fast = np.zeros(nb, dtype=bool)
    starts = np.zeros((nb, ns))
    yq = np.concatenate((y, np.zeros(ne)))
    active = sys.law(yq)
    tr = _Tracker(sys, active, float(t[0]), yq, carry)

    def events(k: int, yq: np.ndarray, active: tuple[int, ...]
               ) -> tuple[np.ndarray, tuple[int, ...]]:
        for j in range(m_sub):
            ua = f[k] + (f[k + 1] - f[k]) * (j / m_sub)
            ub = f[k] + (f[k + 1] - f[k]) * ((j + 1) / m_sub)
            yq, active = _advance(sys, tr, yq, active, float(t[k] + j * h), ua, ub, h)
        return yq, active

    def advance(k: int, count: int, yq: np.ndarray, active: tuple[int, ...]
                ) -> tuple[np.ndarray, tuple[int, ...]]:
        # steps k .. k + count - 1, their outputs written: a free step plain; else SCAN
        # sub-steps scanned at once while the law holds at their ends, the step where it does
        # not by _advance
        end = k + count
        while k < end:
            y1 = None if any(active) else _free_step(d, f, k, yq, obs, elements, dt)
            if y1 is not None:
                out[k], yq, k = output @ yq[:ns], y1, k + 1
                continue
            states, done, held = _engaged_steps(sys, tr, yq, active, f, k, end - k, m_sub, h)
            out[k:k + done] = states[:done, :ns] @ output.T
            yq, k = states[done], k + done
            if held or k >= end:
                continue
            out[k] = output @ yq[:ns]
            yq, active = events(k, yq, active)
            k += 1
        return yq, active

    k, b = 0, 0
    while b < nb:
        if not any(active):
            # optimistic: the free recursion of up to SPAN blocks, kept up to the first near step
            good, st = _free_span(bd, yq[:ns], b, min(nb - b, SPAN), obs, elements.offset,
                                  sigma, dt)
            starts[b:b + good] = st[:good]
            fast[b:b + good] = True
            yq = np.concatenate((st[good], yq[ns:]))
            b += good
            k = b * big_l
            if good == len(st) - 1:
                continue
        starts[b] = yq[:ns]
        yq, active = advance(k, big_l, yq, active)
        k += big_l
        b += 1
        if progress is not None and b % 64 == 0:
            progress(k, nt - 1)
    yq, active = advance(k, nt - 1 - k, yq, active)
    out[nt - 1] = output @ yq[:ns]
    _fill_blocks(out, bd, np.flatnonzero(fast), starts)
    if progress is not None:
        progress(nt - 1, nt - 1)
    x, v, mu = out[:, :n], out[:, n:2 * n], out[:, 2 * n:3 * n]
    r = _response(model, t, x, v, mu, f, elements(0.0, x, v),
                  radiation_state=out[:, 3 * n:] if keep_radiation_state else None,
                  final_state=yq[:ns].copy())
    pending = tr.pending(active, float(t[-1]), yq)
    impacts = ImpactRecords(**{**ImpactRecords.of_rows(elements.names, tr.rows).__dict__, "pending": pending})
    return TimeResponse(**{**r.__dict__, "impacts": impacts})


def _checked(model: CumminsModel, dt: float, d: Discretisation | None) -> Discretisation:
    """The run's discretisation (made when not given), checked against the step and states."""
    d = d if d is not None else discretise(model, dt)
    _check_step(d, dt)
    if d.phi.shape[0] != model.n_states:
        raise ValueError("the discretisation was made for another number of states")
    return d


def _free_step(d: Any, f: np.ndarray, k: int, yq: np.ndarray, obs: np.ndarray,
               elements: UnilateralElements, dt: float) -> np.ndarray | None:
    """Step k on the free model when no element is engaged or near in it (None when one is);
    ``d`` has the one-step operators ``phi``, ``gamma0``, ``gamma1`` (a
    :class:`~simcat.timedomain.integrate.Discretisation`)."""
    ns, ne = d.phi.shape[0], len(elements.names)
    y1 = d.phi @ yq[:ns] + d.gamma0 @ f[k] + d.gamma1 @ f[k + 1]
    o0, o1 = obs @ yq[:ns], obs @ y1
    sigma = np.where(np.array(elements.kinds) == "contact", -1.0, 1.0)
    near = _near(o0[:ne] + elements.offset, o1[:ne] + elements.offset, o0[ne:], o1[ne:],
                 sigma, dt).any()
    return None if near else np.concatenate((y1, yq[ns:]))


def _outputs(model: CumminsModel, keep_radiation_state: bool) -> np.ndarray:
    """The rows [x; v; mu] (and z with ``keep_radiation_state``) of the model's state."""
    output = _output_matrix(model)
    if keep_radiation_state:
        ns, n = model.n_states, model.n_dof
        z_rows = np.zeros((model.n_radiation_states, ns))
        z_rows[:, 2 * n:] = np.eye(model.n_radiation_states)
        output = np.vstack((output, z_rows))
    return output


def _fill_blocks(out: np.ndarray, bd: _BlockData, idx: np.ndarray, starts: np.ndarray) -> None:
    """The outputs of the blocks ``idx`` advanced on the free recursion, from their starts."""
    if len(idx):
        big_l = BLOCK
        block_out = starts[idx] @ bd.ops.free.T + bd.u_blocks[idx] @ bd.ops.forced.T
        out[(idx[:, None] * big_l + np.arange(big_l)).ravel()] = block_out.reshape(
            len(idx) * big_l, -1)


def _free_span(bd: _BlockData, y: np.ndarray, b: int, span: int, obs: np.ndarray,
               offset: np.ndarray, sigma: np.ndarray, dt: float) -> tuple[int, np.ndarray]:
    """The free block recursion from block b over ``span`` blocks: (the number of blocks
    before the first with a step near engagement, the block starts (span + 1, N))."""
    big_l, ne = BLOCK, len(offset)
    st = np.empty((span + 1, len(y)))
    st[0] = y
    for j in range(span):
        st[j + 1] = bd.ops.phi_block @ st[j] + bd.drive[b + j]
    o = (st[:span] @ bd.free_obs.T + bd.forced_obs[b:b + span]).reshape(span * big_l, 2 * ne)
    o = np.vstack((o, obs @ st[span]))
    s_all = o[:, :ne] + offset
    near = _near(s_all[:-1], s_all[1:], o[:-1, ne:], o[1:, ne:], sigma, dt).any(axis=1)
    return (int(np.argmax(near)) // big_l if near.any() else span), st
