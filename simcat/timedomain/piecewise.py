"""The events path's closed loop, one LTI system per law, and its event search.

With the set A of engaged elements (and each one's segment of its force-deflection law) fixed,
the closed loop is one LTI system, yd = L_A y + G (u + c_A); :class:`_PiecewiseLTI` makes its
exact first-order-hold steps over h / 2**j (once per law A and level j) and, for the search,
its observations at :data:`SCAN` points of an interval at once (once per law and depth).

:func:`_advance` integrates one sub-step of length h with its events. An event (an element
engaging, releasing or crossing a point of its curve, or an engaged element's force passing a
maximum) is bracketed by scanning: the separations, their rates and the forces' rates at the
:data:`SCAN` points of the sub-step are one matrix product of the state and the two ends of
the input; the first point out of the law narrows the interval to one spacing, scanned again,
down to h / 2**:data:`LEVELS` after :data:`SCAN_DEPTH` scans; after the first scan the
event's time is predicted inside the bracket from the cubic Hermite of the scanned values and
rates and checked on the exact states, which spares the finer scans for most events. The
state is moved between the points by exact dyadic steps h / 2**j. While the law holds, whole
steps are checked :data:`SCAN` sub-steps at once (:func:`_engaged_steps`).
"""

from __future__ import annotations

import bisect
from typing import Protocol

import numpy as np

from .integrate import _phi_functions
from .model import CumminsModel
from .nonlinear import UnilateralElements

SCAN_BITS = 5
SCAN = 1 << SCAN_BITS
"""Points scanned at once in an interval (its end included): an event is bracketed to
1/SCAN of it by one matrix product."""

LEVELS = 20
"""An event is located to h / 2**LEVELS (h the sub-step): ~1e-6 h."""

SCAN_DEPTH = LEVELS // SCAN_BITS
"""Scans from the sub-step down to one unit h / 2**LEVELS."""

MAX_EVENTS_PER_SUBSTEP = 50


class _Records(Protocol):
    """What the search tells the impact records (``events._Tracker``)."""

    def switch(self, i: int, old: int, new: int, t: float, y: np.ndarray) -> None: ...

    def peaks(self, y: np.ndarray | None, g: np.ndarray | None = None) -> None: ...


class _PiecewiseLTI:
    """The model with the engaged elements' forces in the loop, per law A.

    A law is a tuple of ints, one an element: 0 disengaged, j + 1 engaged on segment j of its
    force-deflection law (one segment for a linear spring).
    """

    def __init__(self, model: CumminsModel, el: UnilateralElements) -> None:
        self.n, self.ns, self.ne = model.n_dof, model.n_states, len(el.names)
        n, ns, ne = self.n, self.ns, self.ne
        self.el = el
        self.sigma = np.where(np.array(el.kinds) == "contact", -1.0, 1.0)
        self.segs = [el.segments(i) for i in range(ne)]
        big_l, big_g = model.state_space()
        self.big_l = np.zeros((ns + ne, ns + ne))
        self.big_l[:ns, :ns] = big_l
        self.big_l[ns:, :n] = el.relative            # q' = R x (impulse integrator)
        self.big_g = np.zeros((ns + ne, n))
        self.big_g[:ns] = big_g
        self.obs = np.zeros((2 * ne, ns + ne))       # [R x; R v]
        self.obs[:ne, :n] = el.relative
        self.obs[ne:, n:2 * n] = el.relative
        self._cache: dict = {}

    def values(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Deflection sigma s, its rate, and the engagement function h (each (e,))."""
        o = self.obs[:, :len(y)] @ y
        delta = self.sigma * (self.el.offset + o[:self.ne])
        rate = self.sigma * o[self.ne:]
        g = self.el.spring_force(delta) + self.el.damping * rate
        return delta, rate, np.minimum(delta, g)

    def law(self, y: np.ndarray) -> tuple[int, ...]:
        """The law the state is in."""
        return self.law_and_force(y)[0]

    def law_and_force(self, y: np.ndarray) -> tuple[tuple[int, ...], np.ndarray]:
        """The law the state is in, and the force magnitudes F(delta) + c delta' (e,)."""
        o = self.obs[:, :len(y)] @ y
        delta = self.sigma * (self.el.offset + o[:self.ne])
        g = self.el.spring_force(delta) + self.el.damping * (self.sigma * o[self.ne:])
        law = [int(v) for v in (delta > 0) & (g > 0)]
        for i in self.el._curved:  # the elements with a curve
            if law[i]:
                d = self.segs[i][0]
                law[i] = max(1, min(bisect.bisect_right(d, float(delta[i])), len(d)))
        return tuple(law), g

    def slope(self, i: int, law: int) -> tuple[float, float]:
        """k_j [N/m] and b_j = f_j - k_j d_j [N] of element i's segment in ``law``."""
        d, f, k = self.segs[i]
        j = law - 1
        return float(k[j]), float(f[j] - k[j] * d[j])

    def _rate_rows(self, law: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ry (e, N+e), ru (e, n), c_A): the force magnitudes' rate is ry y + ru (u + c_A)."""
        key = ("rate", law)
        if key not in self._cache:
            big_l, big_g, c_a = self.system(law)
            n = self.n
            sr = self.sigma[:, None] * self.el.relative            # delta' = sigma R v
            # (a disengaged element: the rate of its first segment's law, for the search)
            k = np.array([self.slope(i, max(v, 1))[0] for i, v in enumerate(law)])
            c = self.el.damping[:, None]
            ry = c * (sr @ big_l[n:2 * n])
            ry[:, n:2 * n] += k[:, None] * sr
            self._cache[key] = (ry, c * (sr @ big_g[n:2 * n]), c_a)
        return self._cache[key]

    def force_rate(self, y: np.ndarray, law: tuple[int, ...], u: np.ndarray) -> np.ndarray:
        """d/dt of the force magnitude k_j delta + b_j + c delta' while engaged (e,): linear in
        the state and the input, its matrices made once per law."""
        ry, ru, c_a = self._rate_rows(law)
        return ry[:, :len(y)] @ y + ru @ (u + c_a)

    def observe(self, y: np.ndarray, law: tuple[int, ...], u: np.ndarray) -> np.ndarray:
        """[R x; R v; force rate] (3, e) at the state y, input u (as one scanned point)."""
        ry, ru, c_a = self._rate_rows(law)
        o = self.obs[:, :len(y)] @ y
        return np.concatenate((o, ry[:, :len(y)] @ y + ru @ (u + c_a))).reshape(3, self.ne)

    def system(self, law: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """L_A (N+e, N+e), G (N+e, n) and the constant force c_A (n,) of the law."""
        key = ("sys", law)
        if key not in self._cache:
            n = self.n
            on = np.array(law) > 0
            r = self.el.relative[on]
            kb = np.array([self.slope(i, v) for i, v in enumerate(law) if v]).reshape(-1, 2)
            k, b, c = kb[:, 0], kb[:, 1], self.el.damping[on]
            big_l = self.big_l.copy()
            big_l[:, :n] -= self.big_g @ (r.T * k) @ r
            big_l[:, n:2 * n] -= self.big_g @ (r.T * c) @ r
            # F = -R^T (k (s0 + R x) + sigma b + c R v)
            c_a = -(r.T @ (k * self.el.offset[on] + self.sigma[on] * b))
            self._cache[key] = (big_l, self.big_g, c_a)
        return self._cache[key]

    def _step(self, law: tuple[int, ...], level: int, h: float
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(Phi, Gamma_0, Gamma_1, c_A) of the law's first-order-hold step over h / 2**level."""
        key = ("step", law, level)
        if key not in self._cache:
            # from the nearest finer level within SCAN_BITS doublings, else made at the next
            # multiple of SCAN_BITS (the levels the scans use) and doubled up from there
            top = min(LEVELS, -(-level // SCAN_BITS) * SCAN_BITS)
            finer = next((j for j in range(level + 1, top + 1)
                          if ("step", law, j) in self._cache), None)
            if finer is None:
                finer = top
                big_l, big_g, c_a = self.system(law)
                d = h / 2**top
                e, p1, p2 = _phi_functions(big_l, big_g, d, 2)
                self._cache[("step", law, top)] = (e, d * (p1 - p2), d * p2, c_a)
            for j in range(finer - 1, level - 1, -1):
                # two steps of the finer level, the input's midpoint v1 = (v0 + v2) / 2:
                # Phi^2 y + Phi G0 v0 + (Phi G1 + G0) v1 + G1 v2
                phi, g0, g1, c_a = self._cache[("step", law, j + 1)]
                mid = 0.5 * (phi @ g1 + g0)
                self._cache[("step", law, j)] = (phi @ phi, phi @ g0 + mid, g1 + mid, c_a)
        return self._cache[key]

    def piece(self, y: np.ndarray, law: tuple[int, ...], level: int, ua: np.ndarray,
              ub: np.ndarray, h: float) -> np.ndarray:
        """The exact state after h / 2**level from y, the input linear from ua to ub over it."""
        key = ("piece", law, level)
        if key not in self._cache:
            phi, g0, g1, c_a = self._step(law, level, h)
            self._cache[key] = (np.hstack((phi, g0, g1)), (g0 + g1) @ c_a)
        w, const = self._cache[key]
        return w @ np.concatenate((y, ua, ub)) + const

    def drives(self, law: tuple[int, ...], h: float, u: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        """(Phi, the input's part of each step Gamma_0 (u_j + c_A) + Gamma_1 (u_(j+1) + c_A)
        (m, N+e)) of m steps of h, the input ``u`` (m + 1, n) at their bounds."""
        phi, g0, g1, c_a = self._step(law, 0, h)
        v = u + c_a
        return phi, v[:-1] @ g0.T + v[1:] @ g1.T

    def _powers(self, law: tuple[int, ...], level: int, h: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(O Phi^m (SCAN, 3e, N+e) for m = 1..SCAN, O Phi^m Gamma_0 and O Phi^m Gamma_1
        (SCAN, 3e, n) for m = 0..SCAN-1) of the law's step over h / 2**level, O the observed
        rows [R x; R v; force rate]. The observations at the ends of SCAN consecutive steps
        are then O y_j = O Phi^j y + sum_(i<j) O Phi^(j-1-i) (Gamma_0 v_i + Gamma_1 v_(i+1)),
        v_i = u_i + c_A the input at the steps' bounds (linear over each step)."""
        key = ("powers", law, level)
        if key not in self._cache:
            phi, g0, g1, _ = self._step(law, level, h)
            rows = np.vstack((self.obs, self._rate_rows(law)[0]))
            p = np.empty((SCAN + 1, *rows.shape))
            p[0] = rows
            for m in range(SCAN):
                p[m + 1] = p[m] @ phi
            self._cache[key] = (p[1:], p[:SCAN] @ g0, p[:SCAN] @ g1)
        return self._cache[key]

    def scan_linear(self, y: np.ndarray, law: tuple[int, ...], depth: int, h: float,
                    ua: np.ndarray, ub: np.ndarray) -> np.ndarray:
        """[R x; R v; force rate] (SCAN, 3, e) at the SCAN points k H / SCAN (k = 1..SCAN) of
        an interval H = h / SCAN**depth from y, the input linear from ua to ub over it
        (v_i = (1 - i/SCAN) a + (i/SCAN) b in :meth:`_powers`)."""
        key = ("linear", law, depth)
        if key not in self._cache:
            py, q0, q1 = self._powers(law, SCAN_BITS * (depth + 1), h)
            k = np.arange(1, SCAN + 1)[:, None]
            m = np.arange(SCAN)[None, :]
            inside = (m < k).astype(float)
            al0 = inside * (k - m - 1) / SCAN                # weight of b in v_(k-1-m)
            al1 = inside * (k - m) / SCAN                    # and in v_(k-m)
            wa = (np.einsum("km,mrn->krn", inside - al0, q0)
                  + np.einsum("km,mrn->krn", inside - al1, q1))
            wb = np.einsum("km,mrn->krn", al0, q0) + np.einsum("km,mrn->krn", al1, q1)
            ne, ru = self.ne, self._rate_rows(law)[1]
            alpha = (k / SCAN)[:, :, None]
            wa[:, 2 * ne:] += (1 - alpha) * ru               # ru (u_k + c_A)
            wb[:, 2 * ne:] += alpha * ru
            rows = SCAN * 3 * ne
            w_all = np.hstack((py.reshape(rows, -1), wa.reshape(rows, -1), wb.reshape(rows, -1)))
            self._cache[key] = (w_all, (wa + wb).reshape(rows, -1) @ self.system(law)[2])
        w_all, const = self._cache[key]
        return (w_all @ np.concatenate((y, ua, ub)) + const).reshape(SCAN, 3, self.ne)

    def scan_steps(self, y: np.ndarray, law: tuple[int, ...], h: float, u: np.ndarray,
                   points: int = SCAN) -> np.ndarray:
        """[R x; R v; force rate] (points, 3, e) at the ends of the first ``points`` of SCAN
        steps of h from y, the input ``u`` (SCAN + 1, n) at their bounds (fewer points: the
        rows of the full scan's operator that they need, made once)."""
        if points < SCAN:
            trimmed = ("steps", law, points)
            if trimmed not in self._cache:
                self.scan_steps(y, law, h, u)           # the full operator, cached
                w_full, c_full = self._cache[("steps", law)]
                rows, cols = points * 3 * self.ne, len(y) + (points + 1) * self.n
                self._cache[trimmed] = (np.ascontiguousarray(w_full[:rows, :cols]), c_full[:rows])
            w_all, const = self._cache[trimmed]
            v = np.concatenate((y, u[:points + 1].ravel()))
            return (w_all @ v + const).reshape(points, 3, self.ne)
        key = ("steps", law)
        if key not in self._cache:
            py, q0, q1 = self._powers(law, 0, h)
            ne, n = self.ne, self.n
            wu = np.zeros((SCAN, 3 * ne, SCAN + 1, n))       # [j - 1, :, i]: v_i at end j
            for m in range(SCAN):
                j = np.arange(m + 1, SCAN + 1)
                wu[j - 1, :, j - 1 - m] += q0[m]             # i = j - 1 - m
                wu[j - 1, :, j - m] += q1[m]                 # i = j - m
            wu[np.arange(SCAN), 2 * ne:, np.arange(1, SCAN + 1)] += self._rate_rows(law)[1]
            rows = SCAN * 3 * ne
            self._cache[key] = (np.hstack((py.reshape(rows, -1), wu.reshape(rows, -1))),
                                wu.sum(axis=2).reshape(rows, n) @ self.system(law)[2])
        w_all, const = self._cache[key]
        return (w_all @ np.concatenate((y, u.ravel())) + const).reshape(SCAN, 3, self.ne)

    def _bounds(self, law: tuple[int, ...]) -> tuple[np.ndarray, ...]:
        """Per element (e,): the spring k and b of its segment in ``law`` (the first one when
        disengaged), the deflections bounding that segment, and whether it is engaged."""
        key = ("bounds", law)
        if key not in self._cache:
            kb = np.array([self.slope(i, max(v, 1)) for i, v in enumerate(law)])
            lo = np.full(self.ne, -np.inf)
            hi = np.full(self.ne, np.inf)
            for i, v in enumerate(law):
                d = self.segs[i][0]
                if v > 1:
                    lo[i] = d[v - 1]
                if 0 < v < len(d):
                    hi[i] = d[v]
            self._cache[key] = (kb[:, 0], kb[:, 1], lo, hi, np.array(law) > 0)
        return self._cache[key]

    def flagged(self, z: np.ndarray, law: tuple[int, ...], rate0: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """(flags (k,), forces (k, e)) of scanned points z (k, 3, e): a point out of ``law``
        (an element engaging or releasing, or leaving its segment of the curve), or one where
        an engaged element's force stopped rising since the point before (the first's rate
        ``rate0``). The forces are those of the law's segments (exact where it holds)."""
        k, b, lo, hi, on = self._bounds(law)
        delta = self.sigma * (self.el.offset + z[:, 0])
        g = k * delta + b + self.el.damping * (self.sigma * z[:, 1])
        bad = (((delta > 0) & (g > 0)) != on) | (on & ((delta < lo) | (delta >= hi)))
        if on.any():
            rate = z[:, 2]
            before = np.concatenate((rate0[None], rate[:-1]))
            bad |= on & (before > 0) & (rate <= 0)
        return bad.any(axis=1), g


def _advance(sys: _PiecewiseLTI, tr: _Records, y: np.ndarray, law: tuple[int, ...],
             t0: float, ua: np.ndarray, ub: np.ndarray, h: float
             ) -> tuple[np.ndarray, tuple[int, ...]]:
    """One sub-step [t0, t0 + h] with its events; returns the state and the law.

    Positions are counted in units of h / 2**:data:`LEVELS`. From the current one an interval
    of h / SCAN**depth is scanned (depth 0 first, the points beyond the sub-step left out); at
    the first point out of the law (an element engaging, releasing or crossing a point of its
    curve; or a rising force that stopped rising: its peak) the state is moved to the point
    before it. At depth 0 the event's unit is then predicted inside the bracket
    (:func:`_predict`) and taken when the exact states say so (the unit before it in the law,
    it or the next one out); else the spacing is scanned one depth finer, until it is one
    unit. There the law switches (or the peak is recorded). A scan without such a point moves
    the state to its last point; a tail shorter than one spacing of depth 0 is taken whole
    when its end is in the law.
    """
    full = 1 << LEVELS
    slope = ub - ua

    def u(p: int) -> np.ndarray:
        return ub if p == full else ua + slope * (p / full)

    def move(y: np.ndarray, pos: int, units: int) -> np.ndarray:
        start = u(pos)
        while units:                       # exact dyadic steps, the largest first
            size = 1 << (units.bit_length() - 1)
            end = u(pos + size)
            y = sys.piece(y, law, LEVELS - size.bit_length() + 1, start, end, h)
            pos, units, start = pos + size, units - size, end
        return y

    def rising(y: np.ndarray, u: np.ndarray) -> np.ndarray:
        return (lawv > 0) & (sys.force_rate(y, law, u) > 0)

    pos, events, depth = 0, 0, 0
    lawv = np.array(law)
    while pos < full:
        spacing = 1 << (LEVELS - SCAN_BITS * (depth + 1))
        count = min(SCAN, (full - pos) // spacing)
        if count == 0 and depth == 0:      # a tail after an event: its end in the law?
            y_end = move(y, pos, full - pos)
            if _holds(sys, law, y_end, ub, rising(y, u(pos))):
                tr.peaks(y_end)
                return y_end, law
        if count == 0:
            depth += 1
            continue
        z = sys.scan_linear(y, law, depth, h, u(pos), u(pos + SCAN * spacing))[:count]
        bad, g = sys.flagged(z, law, sys.force_rate(y, law, u(pos)))
        good = int(np.argmax(bad)) if bad.any() else count
        if good:
            tr.peaks(None, g[:good].max(axis=0))
            y = move(y, pos, good * spacing)
            pos += good * spacing
        if good == count:
            depth = 0
            continue
        if spacing > 1:
            z0 = z[good - 1] if good else sys.observe(y, law, u(pos))
            unit = _predict(sys, law, z0, z[good], spacing * h / full) if depth == 0 else 0
            y_try = move(y, pos, unit - 1) if unit > 1 else y
            if unit and _holds(sys, law, y_try, u(pos + unit - 1), rising(y, u(pos))):
                y, pos = y_try, pos + unit - 1          # the unit before the predicted event
            else:
                depth += 1
                continue
        going_up = rising(y, u(pos)) if spacing > 1 else None
        for _ in range(2 if spacing > 1 else 1):
            y_prev = y
            y = move(y, pos, 1)            # the event, located to one unit
            pos += 1
            found, g1 = sys.law_and_force(y)
            if going_up is None or found != law or np.any(
                    going_up & (sys.force_rate(y, law, u(pos)) <= 0)):
                break
        else:
            y, pos, depth = y_prev, pos - 1, 1         # predicted early: scan on from there
            continue
        tr.peaks(y, g1)
        for i in np.flatnonzero(np.array(found) != lawv):
            tr.switch(int(i), law[i], found[i], t0 + h * pos / full, y)
            events += 1
        law, lawv, depth = found, np.array(found), 0
        if events > MAX_EVENTS_PER_SUBSTEP:
            raise RuntimeError(f"more than {MAX_EVENTS_PER_SUBSTEP} contact events in one "
                               f"sub-step at t = {t0:.6g} s: an element chatters (add damping "
                               "or refine dt)")
    return y, law


def _engaged_steps(sys: _PiecewiseLTI, tr: _Records, y: np.ndarray, law: tuple[int, ...],
                   f: np.ndarray, k: int, count: int, m_sub: int, h: float, *,
                   trim: bool = False) -> tuple[np.ndarray, int, bool]:
    """Whole steps from step k (at most ``count``, at most :data:`SCAN` sub-steps of h) while
    the law holds: one scan of their sub-step ends (the test :func:`_advance` makes at each
    sub-step's end first), the state moved by the law's exact steps over h.

    ``trim``: scan only the sub-steps of those steps (the moored path's one step at a time),
    not all SCAN points.

    Returns the states at the starts of the steps advanced and after the last one
    (done + 1, N+e), the number done, and whether all that were scanned held (else the next
    step holds an event or a peak: :func:`_advance` it sub-step by sub-step).
    """
    steps = min(count, SCAN // m_sub)
    if steps == 0:
        return y[None], 0, False
    n_sub = steps * m_sub
    i = np.arange(n_sub + 1)
    base = k + i // m_sub
    nxt = np.minimum(base + 1, len(f) - 1)
    u = f[base] + (f[nxt] - f[base]) * ((i % m_sub) / m_sub)[:, None]
    upad = np.zeros((SCAN + 1, f.shape[1]))
    upad[:n_sub + 1] = u
    z = sys.scan_steps(y, law, h, upad, n_sub if trim else SCAN)[:n_sub]
    bad, g = sys.flagged(z, law, sys.force_rate(y, law, u[0]))
    done = (int(np.argmax(bad)) if bad.any() else n_sub) // m_sub
    states = np.empty((done + 1, len(y)))
    states[0] = y
    if done:
        tr.peaks(None, g[:done * m_sub].max(axis=0))
        phi, drive = sys.drives(law, h, u[:done * m_sub + 1])
        for j in range(done * m_sub):
            y = phi @ y + drive[j]
            if (j + 1) % m_sub == 0:
                states[(j + 1) // m_sub] = y
    return states, done, done == steps


def _hermite_root(f0: np.ndarray, f1: np.ndarray, d0: np.ndarray, d1: np.ndarray
                  ) -> np.ndarray:
    """The root in [0, 1] of the cubic Hermite through f0, f1 with slopes d0, d1 (per unit
    interval), each (m,) with f0 f1 < 0: Newton from the secant (to 1e-13 or 8 iterations),
    kept inside the bracket."""
    s = np.clip(f0 / (f0 - f1), 0.0, 1.0)
    for _ in range(8):
        s2, s3 = s * s, s * s * s
        val = ((2 * s3 - 3 * s2 + 1) * f0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * f1
               + (s3 - s2) * d1)
        der = ((6 * s2 - 6 * s) * f0 + (3 * s2 - 4 * s + 1) * d0 + (-6 * s2 + 6 * s) * f1
               + (3 * s2 - 2 * s) * d1)
        s_new = np.clip(s - val / np.where(der == 0, np.inf, der), 0.0, 1.0)
        if np.abs(s_new - s).max() < 1e-13:
            return s_new
        s = s_new
    return s


def _predict(sys: _PiecewiseLTI, law: tuple[int, ...], z0: np.ndarray, z1: np.ndarray,
             span: float) -> int:
    """The first unit (1..units in the bracket) predicted out of the law between two scanned
    points z0 (in the law) and z1 (out of it), ``span`` [s] apart (0: none).

    Each function that changed sign (an element's deflection and force against 0 and its
    segment's bounds, by the cubic Hermite of their values and rates; an engaged force's rate,
    linearly) has its root; an engaged element leaves its law at the first of its roots, a
    disengaged one that engages at the last; the earliest element counts; the unit is the
    first after it."""
    k, b, lo, hi, on = sys._bounds(law)
    c, ne = sys.el.damping, sys.ne
    vals, ders = [], []
    for z in (z0, z1):
        delta = sys.sigma * (sys.el.offset + z[0])
        rate = sys.sigma * z[1]
        g = k * delta + b + c * rate
        vals.append(np.concatenate((delta, g, delta - lo, hi - delta, z[2])))
        ders.append(np.concatenate((rate, z[2], rate, -rate)) * span)
    (f0, f1), (d0, d1) = vals, ders
    d_rate = f1[4 * ne:] - f0[4 * ne:]                      # the rate: linear
    d0, d1 = np.concatenate((d0, d_rate)), np.concatenate((d1, d_rate))
    changed = ((f0 > 0) != (f1 > 0)) & np.isfinite(f0) & np.isfinite(f1)
    changed[4 * ne:] &= on & (f0[4 * ne:] > 0)              # the peaks of engaged forces
    engages = ~on & (f1[:ne] > 0) & (f1[ne:2 * ne] > 0)
    if not (changed.reshape(5, ne) & (on | engages)).any():
        return 0
    roots = np.full(5 * ne, np.nan)
    roots[changed] = _hermite_root(f0[changed], f1[changed], d0[changed], d1[changed])
    r = roots.reshape(5, ne)
    with np.errstate(all="ignore"):
        first = np.where(on, np.nanmin(np.where(np.isnan(r), np.inf, r), axis=0), np.inf)
        last = np.where(engages, np.nanmax(np.where(np.isnan(r[:2]), -np.inf, r[:2]), axis=0),
                        np.inf)
    t = float(min(first.min(), last.min()))
    if not np.isfinite(t) or t < 0:
        return 0
    units = 1 << (LEVELS - SCAN_BITS)
    return int(min(units, np.floor(t * units) + 1))


def _holds(sys: _PiecewiseLTI, law: tuple[int, ...], y: np.ndarray, u: np.ndarray,
           rising: np.ndarray) -> bool:
    """Whether the state y (input u) is in the law, no ``rising`` force having stopped."""
    if sys.law_and_force(y)[0] != law:
        return False
    return not np.any(rising & (sys.force_rate(y, law, u) <= 0))
