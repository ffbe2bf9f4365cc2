"""The two integrators of the Cummins model: one answer, two speeds.

Both discretise the linear part exactly once, y_{k+1} = Phi y_k + ..., Phi = exp(L dt), and
take the external force as piecewise linear between the samples (first-order hold):

- :func:`simulate_linear`, the fast path: with no nonlinear force the closed loop is one LTI
  system, y_{k+1} = Phi y_k + Gamma_0 u_k + Gamma_1 u_{k+1}, exact for a piecewise-linear
  input. It is stepped in blocks of :data:`BLOCK` steps (:class:`BlockOperators`): the state
  at each block start follows from the previous one by Phi^L and the block's inputs (the only
  loop, one step in L), and the outputs of all steps are two matrix products, the free
  response C Phi^j y of each block start and the forced response of the block's own inputs
  (its Markov parameters C Phi^d Gamma). No eigen-decomposition (the realisation's repeated
  and nearly repeated poles make one ill-conditioned), nothing but exact algebra.
- :func:`simulate_general`, for nonlinear forces F_nl(t, X, Xd): contacts and slack lines by
  the events path (:mod:`simcat.timedomain.events`: piecewise exact between events located
  in time); any other force by the exponential Runge-Kutta of Cox & Matthews (2002, ETDRK4):
  the linear part exact, the force (excitation and nonlinear) integrated at fourth order.
  With F_nl = 0 it reproduces the fast path to rounding (ETDRK4's quadrature is exact for a
  force linear in time within the step).

The phi-functions phi_k(L dt) G are read off one matrix exponential of an augmented block
matrix (Al-Mohy & Higham 2011, Saad 1992), which has no cancellation at small L dt.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import scipy.linalg

from ..errors import show_value
from .model import CumminsModel

BLOCK = 32
"""Steps per block of the fast path: the forced response of a block costs ~L per step, the
step from block to block N^2 / L (measured on the 427-state beams case, 3 h at dt 0.1 s:
0.36, 0.34, 0.30 s with L = 16, 32, 64; the operators cost 0.03, 0.11, 0.23 s once)."""


class NonlinearForce(Protocol):
    """A force on the DOFs that depends on time and motion.

    Stateless elements are callables ``f(t, motion, velocity) -> force`` with t [s],
    motion (n,) [m, rad], velocity (n,) [m/s, rad/s] and force (n,) [N, N m] acting on the
    DOFs (as F_nl on the right-hand side). An element with its own state sets the attribute
    ``n_states > 0`` and ``initial_state`` (n_states,), and is called
    ``f(t, motion, velocity, state) -> (force, state_rate)``; its state is integrated with the
    model (ETDRK4 reduces to classical RK4 for it). An element that steps its own model
    (MoorDyn's lines, :class:`simcat.timedomain.mooring_system.MooringElement`) has a method
    ``accept(t, motion, velocity)``, called once after each accepted step with its end time and
    state, in increasing t.
    """

    def __call__(self, t: float, motion: np.ndarray, velocity: np.ndarray,
                 *state: np.ndarray) -> Any: ...


@dataclass(frozen=True)
class TimeResponse:
    """A time-domain solution.

    Attributes
    ----------
    dof_names : tuple of str (n,)
    timepts : ndarray (nt,)
        [s].
    motion, velocity, acceleration : ndarray (nt, n)
        [m, rad], [m/s, rad/s], [m/s^2, rad/s^2].
    radiation_force : ndarray (nt, n)
        mu = C_r z, the radiation memory force [N, N m].
    nonlinear_force : ndarray (nt, n) or None
        F_nl at the samples [N, N m] (general path).
    radiation_state : ndarray (nt, n_r) or None
        z, when asked for with ``keep_radiation_state=True``.
    final_state : ndarray or None
        The whole state vector at the last time point (to continue a run in chunks).
    impacts : ImpactRecords or None
        The contacts' and lines' engagements (:mod:`simcat.timedomain.events`).
    """

    dof_names: tuple[str, ...]
    timepts: np.ndarray
    motion: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    radiation_force: np.ndarray
    nonlinear_force: np.ndarray | None = None
    radiation_state: np.ndarray | None = None
    final_state: np.ndarray | None = None
    impacts: Any = None


@dataclass(frozen=True)
class Discretisation:
    """The exact discretisation of a model at one time step.

    Attributes
    ----------
    dt : float
        [s].
    state_matrix, input_matrix : ndarray
        L (N, N), G (N, n) of the continuous model.
    phi : ndarray (N, N)
        exp(L dt).
    gamma0, gamma1 : ndarray (N, n)
        First-order-hold input matrices: y_{k+1} = Phi y_k + Gamma_0 u_k + Gamma_1 u_{k+1}.
    half_phi : ndarray (N, N)
        exp(L dt/2) (ETDRK4 stages).
    half_phi1 : ndarray (N, n)
        (dt/2) phi_1(L dt/2) G.
    weights : ndarray (3, N, n)
        dt [phi1 - 3 phi2 + 4 phi3, 2 phi2 - 4 phi3, 4 phi3 - phi2](L dt) G (ETDRK4 update).
    """

    dt: float
    state_matrix: np.ndarray
    input_matrix: np.ndarray
    phi: np.ndarray
    gamma0: np.ndarray
    gamma1: np.ndarray
    half_phi: np.ndarray
    half_phi1: np.ndarray
    weights: np.ndarray
    _blocks: dict = field(default_factory=dict, repr=False, compare=False)

    def block_operators(self, output: np.ndarray, block: int = BLOCK) -> BlockOperators:
        """The fast path's operators for outputs ``output @ y`` (made once, then cached)."""
        key = (output.shape, output.tobytes(), block)
        if key not in self._blocks:
            self._blocks[key] = BlockOperators.make(self.phi, self.gamma0, self.gamma1,
                                                    output, block)
        return self._blocks[key]


@dataclass(frozen=True)
class BlockOperators:
    """y_{k+1} = Phi y_k + Gamma_0 u_k + Gamma_1 u_{k+1} over blocks of L steps.

    With y_b the state at the start of block b and U_b = (u_{bL}, ..., u_{bL+L}):
    y_{b+1} = Phi^L y_b + P U_b, and the outputs of the block's steps j = 0..L-1 are
    o_{bL+j} = C Phi^j y_b + sum_{i<j} C Phi^(j-1-i) Gamma_0 u_{bL+i}
    + sum_{1<=i<=j} C Phi^(j-i) Gamma_1 u_{bL+i}.

    Attributes
    ----------
    block : int
        L.
    phi_block : ndarray (N, N)
        Phi^L.
    drive : ndarray (N, (L+1) n)
        P, acting on U_b flattened step-major.
    free : ndarray (L p, N)
        C Phi^j, j = 0..L-1, stacked.
    forced : ndarray (L p, L n)
        The block's lower block-triangular Markov matrix (inputs u_{bL..bL+L-1}).
    """

    block: int
    phi_block: np.ndarray
    drive: np.ndarray
    free: np.ndarray
    forced: np.ndarray

    @classmethod
    def make(cls, phi: np.ndarray, gamma0: np.ndarray, gamma1: np.ndarray,
             output: np.ndarray, block: int) -> BlockOperators:
        """The operators for C = ``output`` (p, N) and L = ``block``."""
        n_s, n_u = gamma0.shape
        p = output.shape[0]
        big_l = int(block)
        if big_l < 1:
            raise ValueError(f"block must be >= 1 (got {show_value(block)})")
        cp = np.empty((big_l, p, n_s))          # C Phi^j
        cp[0] = output
        for j in range(1, big_l):
            cp[j] = cp[j - 1] @ phi
        m0, m1 = cp @ gamma0, cp @ gamma1       # (L, p, n): C Phi^d Gamma_0,1
        forced = np.zeros((big_l, p, big_l, n_u))
        for j in range(big_l):
            for i in range(j):
                forced[j, :, i] += m0[j - 1 - i]
            for i in range(1, j + 1):
                forced[j, :, i] += m1[j - i]
        pg = np.empty((big_l + 1, n_s, 2 * n_u))   # Phi^d [Gamma_0 Gamma_1]
        pg[0] = np.hstack((gamma0, gamma1))
        for d in range(big_l):
            pg[d + 1] = phi @ pg[d]
        drive = np.zeros((n_s, big_l + 1, n_u))
        for i in range(big_l):
            drive[:, i] += pg[big_l - 1 - i][:, :n_u]
            drive[:, i + 1] += pg[big_l - 1 - i][:, n_u:]
        return cls(block=big_l, phi_block=np.linalg.matrix_power(phi, big_l),
                   drive=drive.reshape(n_s, (big_l + 1) * n_u),
                   free=cp.reshape(big_l * p, n_s),
                   forced=forced.reshape(big_l * p, big_l * n_u))


def _phi_functions(big_l: np.ndarray, big_g: np.ndarray, h: float, order: int
                   ) -> list[np.ndarray]:
    """[exp(L h), phi_1(L h) G, ..., phi_order(L h) G] from one augmented exponential."""
    n_s, n_u = big_g.shape
    size = n_s + order * n_u
    aug = np.zeros((size, size))
    aug[:n_s, :n_s] = big_l * h
    aug[:n_s, n_s:n_s + n_u] = big_g
    for k in range(1, order):
        aug[n_s + (k - 1) * n_u:n_s + k * n_u, n_s + k * n_u:n_s + (k + 1) * n_u] = np.eye(n_u)
    e = scipy.linalg.expm(aug)
    return [e[:n_s, :n_s]] + [e[:n_s, n_s + k * n_u:n_s + (k + 1) * n_u] for k in range(order)]


def discretise(model: CumminsModel, dt: float, *, extra_states: int = 0) -> Discretisation:
    """Discretise the model exactly at step ``dt`` [s] (done once per model and step).

    ``extra_states`` appends that many states with zero dynamics and identity input (the
    internal states of nonlinear elements). Without them the fast path's block operators for the
    model's outputs are made here too.
    """
    if not dt > 0:
        raise ValueError(f"time step dt must be > 0 (got {show_value(dt)})")
    big_l, big_g = model.state_space()
    if extra_states:
        n_s, n_u = big_g.shape
        big_l = scipy.linalg.block_diag(big_l, np.zeros((extra_states, extra_states)))
        g2 = np.zeros((n_s + extra_states, n_u + extra_states))
        g2[:n_s, :n_u] = big_g
        g2[n_s:, n_u:] = np.eye(extra_states)
        big_g = g2
    e, p1, p2, p3 = _phi_functions(big_l, big_g, dt, 3)
    eh, q1 = _phi_functions(big_l, big_g, dt / 2, 1)
    weights = dt * np.array([p1 - 3 * p2 + 4 * p3, 2 * p2 - 4 * p3, 4 * p3 - p2])
    d = Discretisation(dt=float(dt), state_matrix=big_l, input_matrix=big_g, phi=e,
                       gamma0=dt * (p1 - p2), gamma1=dt * p2, half_phi=eh,
                       half_phi1=dt / 2 * q1, weights=weights)
    if not extra_states:
        d.block_operators(_output_matrix(model))     # the fast path's, made here once
    return d


def _initial_state(model: CumminsModel, motion: np.ndarray | None,
                   velocity: np.ndarray | None) -> np.ndarray:
    y0 = np.zeros(model.n_states)
    n = model.n_dof
    if motion is not None:
        y0[:n] = motion
    if velocity is not None:
        y0[n:2 * n] = velocity
    return y0


def _check_force(force: np.ndarray | None, nt: int, n: int) -> np.ndarray:
    if force is None:
        return np.zeros((nt, n))
    f = np.asarray(force, dtype=float)
    if f.shape != (nt, n):
        raise ValueError(f"force must have shape (nt, n) = {(nt, n)} (got {f.shape})")
    return f


def _response(model: CumminsModel, timepts: np.ndarray, x: np.ndarray, v: np.ndarray,
              mu: np.ndarray, force: np.ndarray, nonlinear: np.ndarray | None = None, *,
              radiation_state: np.ndarray | None = None,
              final_state: np.ndarray | None = None) -> TimeResponse:
    minv = np.linalg.inv(model.mass)
    total = force if nonlinear is None else force + nonlinear
    acc = (total - v @ model.damping.T - mu - x @ model.stiffness.T) @ minv.T
    return TimeResponse(dof_names=model.dof_names, timepts=timepts, motion=x, velocity=v,
                        acceleration=acc, radiation_force=mu, nonlinear_force=nonlinear,
                        radiation_state=radiation_state, final_state=final_state)


def _output_matrix(model: CumminsModel) -> np.ndarray:
    """(3n, N): X, Xd and mu = C_r z from the state."""
    n, nr = model.n_dof, model.n_radiation_states
    out = np.zeros((3 * n, 2 * n + nr))
    out[:2 * n, :2 * n] = np.eye(2 * n)
    out[2 * n:, 2 * n:] = model.radiation_c
    return out


def simulate_linear(model: CumminsModel, timepts: np.ndarray, force: np.ndarray | None = None,
                    *, motion0: np.ndarray | None = None, velocity0: np.ndarray | None = None,
                    discretisation: Discretisation | None = None,
                    keep_radiation_state: bool = False,
                    state0: np.ndarray | None = None) -> TimeResponse:
    """The fast path: the linear model under a sampled external force.

    Parameters
    ----------
    model : CumminsModel
    timepts : ndarray (nt,)
        Uniform time points [s].
    force : ndarray (nt, n), optional
        External force at the time points (excitation) [N, N m], linear between samples.
    motion0, velocity0 : ndarray (n,), optional
        Initial motion [m, rad] and velocity [m/s, rad/s]; radiation states start at rest.
    discretisation : Discretisation, optional
        Reuse one made by :func:`discretise` at the same step.
    keep_radiation_state : bool
        Return the radiation states z as well.
    state0 : ndarray (2n + n_r,), optional
        The whole initial state (a previous chunk's ``final_state``); overrides motion0 and
        velocity0.
    """
    t, dt = _uniform(timepts)
    n = model.n_dof
    f = _check_force(force, len(t), n)
    d = discretisation if discretisation is not None else discretise(model, dt)
    _check_step(d, dt)
    y0 = _initial_state(model, motion0, velocity0) if state0 is None else _full_state(state0,
                                                                                    model.n_states)
    out, z, y_end = _step_linear(d, f, y0, _output_matrix(model), keep_radiation_state)
    return _response(model, t, out[:, :n], out[:, n:2 * n], out[:, 2 * n:], f,
                     radiation_state=z, final_state=y_end)


def _full_state(state0: np.ndarray, size: int) -> np.ndarray:
    y = np.asarray(state0, dtype=float)
    if y.shape != (size,):
        raise ValueError(f"state0 must have shape ({size},) (got {y.shape})")
    return y.copy()


def _step_linear(d: Discretisation, f: np.ndarray, y0: np.ndarray, output: np.ndarray,
                 keep_radiation_state: bool) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """Outputs ``output @ y`` at every step, the radiation states if asked, the last state."""
    n_dof = output.shape[0] // 3
    n_r = len(y0) - 2 * n_dof
    if keep_radiation_state:
        z_rows = np.zeros((n_r, len(y0)))
        z_rows[:, 2 * n_dof:] = np.eye(n_r)
        output = np.vstack((output, z_rows))
    out, y_end = _block_recursion(d, f, y0, output)
    if keep_radiation_state:
        return out[:, :3 * n_dof], out[:, 3 * n_dof:], y_end
    return out, None, y_end


def _block_recursion(d: Discretisation, u: np.ndarray, y0: np.ndarray, output: np.ndarray,
                     *, block: int = BLOCK) -> tuple[np.ndarray, np.ndarray]:
    """``output @ y_k`` for every k (nt, p) and y_{nt-1}, by :class:`BlockOperators`."""
    nt, n_u = u.shape
    ops = d.block_operators(output, block)
    big_l = ops.block
    nb = -(-nt // big_l)
    up = np.zeros((nb * big_l + 1, n_u))
    up[:nt] = u
    # U_b = u_{bL..bL+L}: overlapping rows of the padded inputs (a view, no copy)
    s0, s1 = up.strides
    ext = np.lib.stride_tricks.as_strided(up, shape=(nb, (big_l + 1) * n_u),
                                          strides=(big_l * s0, s1), writeable=False)
    drive = ext @ ops.drive.T
    starts = np.empty((nb, len(y0)))
    starts[0] = y0
    phi_l = ops.phi_block
    for b in range(nb - 1):
        starts[b + 1] = phi_l @ starts[b] + drive[b]
    out = starts @ ops.free.T
    out += up[:nb * big_l].reshape(nb, big_l * n_u) @ ops.forced.T
    out = out.reshape(nb * big_l, -1)[:nt]
    # the last state: from its block's start, at most L - 1 plain steps
    b = (nt - 1) // big_l
    y = starts[b].copy()
    for k in range(b * big_l, nt - 1):
        y = d.phi @ y + d.gamma0 @ u[k] + d.gamma1 @ u[k + 1]
    return out, y


def simulate_general(model: CumminsModel, timepts: np.ndarray, force: np.ndarray | None = None,
                     *, nonlinear_force: Callable[..., Any] | None = None,
                     motion0: np.ndarray | None = None, velocity0: np.ndarray | None = None,
                     discretisation: Discretisation | None = None,
                     progress: Callable[[int, int], None] | None = None,
                     keep_radiation_state: bool = False,
                     state0: np.ndarray | None = None, method: str = "auto",
                     carry: Any = None) -> TimeResponse:
    """The general path: contacts and lines piecewise exact between located events
    (:func:`simcat.timedomain.events.simulate_events`), any other force by ETDRK4 with the
    linear part exact (fourth order in dt).

    Parameters
    ----------
    model : CumminsModel
    timepts : ndarray (nt,)
        Uniform time points [s].
    force : ndarray (nt, n), optional
        External force [N, N m], linear between samples.
    nonlinear_force : NonlinearForce, optional
        F_nl (see :class:`NonlinearForce`).
    motion0, velocity0 : ndarray (n,), optional
        Initial conditions.
    discretisation : Discretisation, optional
        Reuse one made by :func:`discretise` at the same step (with the element's states).
    progress : callable, optional
        Called as ``progress(done_steps, total_steps)`` every few thousand steps.
    keep_radiation_state : bool
        Return the radiation states z as well.
    state0 : ndarray, optional
        The whole initial state, element states included (a previous chunk's
        ``final_state``); overrides motion0 and velocity0.
    method : str
        ``"auto"`` (events for :class:`~simcat.timedomain.nonlinear.UnilateralElements`,
        alone or with the moorings beside them (a
        :class:`~simcat.timedomain.mooring_system.CombinedForce` of the two:
        :mod:`simcat.timedomain.events_moored`), ETDRK4 otherwise), ``"events"`` or
        ``"etdrk4"``.
    carry : ImpactRecords, optional
        The previous chunk's impact records (events path).
    """
    if method not in ("auto", "events", "etdrk4"):
        raise ValueError(f"method must be 'auto', 'events' or 'etdrk4' (got {method!r})")
    from .nonlinear import UnilateralElements

    if isinstance(nonlinear_force, UnilateralElements) and method != "etdrk4":
        from .events import simulate_events

        return simulate_events(model, timepts, force, elements=nonlinear_force, motion0=motion0,
                               velocity0=velocity0, discretisation=discretisation,
                               progress=progress, keep_radiation_state=keep_radiation_state,
                               state0=state0, carry=carry)
    split = getattr(nonlinear_force, "events_parts", None)
    parts = split() if split is not None else None
    if parts is not None and method != "etdrk4":
        from .events_moored import simulate_moored_events

        return simulate_moored_events(model, timepts, force, elements=parts[0], mooring=parts[1],
                                      motion0=motion0, velocity0=velocity0, progress=progress,
                                      keep_radiation_state=keep_radiation_state, state0=state0,
                                      carry=carry)
    if method == "events":
        raise ValueError("method 'events' needs contacts and lines (UnilateralElements), "
                         "alone or with the moorings")
    t, dt = _uniform(timepts)
    n = model.n_dof
    f = _check_force(force, len(t), n)
    n_extra = int(getattr(nonlinear_force, "n_states", 0) or 0)
    d = discretisation if discretisation is not None else discretise(model, dt,
                                                                     extra_states=n_extra)
    _check_step(d, dt)
    n_s = model.n_states
    if d.phi.shape[0] != n_s + n_extra:
        raise ValueError("the discretisation was made for another number of element states")
    if state0 is not None:
        y = _full_state(state0, n_s + n_extra)
    else:
        y = np.concatenate((_initial_state(model, motion0, velocity0),
                            np.asarray(getattr(nonlinear_force, "initial_state", np.zeros(0)),
                                       dtype=float).reshape(n_extra)))

    if nonlinear_force is None:
        # no nonlinear force: ETDRK4's quadrature of a force linear in time is the exact
        # first-order hold, i.e. the fast path's recursion
        states = _matrix_recursion(d, f, y)
        mu = states[:, 2 * n:n_s] @ model.radiation_c.T
        return _response(model, t, states[:, :n], states[:, n:2 * n], mu, f, None,
                         radiation_state=states[:, 2 * n:n_s] if keep_radiation_state else None,
                         final_state=states[-1].copy())
    states, fnl_out, y, force_of, obs = _etdrk4(d, t, f, y, nonlinear_force, n, n_s, n_extra,
                                                progress)
    fnl_out[-1] = force_of(t[-1], y[obs])[:n]
    mu = states[:, 2 * n:n_s] @ model.radiation_c.T
    return _response(model, t, states[:, :n], states[:, n:2 * n], mu, f, fnl_out,
                     radiation_state=states[:, 2 * n:n_s] if keep_radiation_state else None,
                     final_state=y.copy())


def _etdrk4(d: Discretisation, t: np.ndarray, f: np.ndarray, y: np.ndarray,
            nonlinear_force: Callable[..., Any], n: int, n_s: int, n_extra: int,
            progress: Callable[[int, int], None] | None) -> tuple:
    """ETDRK4's steps: the states, F_nl at the samples (the last one left to the caller), the
    last state, the force evaluation and the observed indices."""
    nt, dt = len(t), d.dt
    n_all = n_s + n_extra
    # the force sees the motion, the velocity and the element states only
    obs = slice(0, 2 * n) if not n_extra else np.r_[np.arange(2 * n), np.arange(n_s, n_all)]
    eh, q1, e = d.half_phi, d.half_phi1, d.phi
    both = np.vstack((e, eh))                 # exp(L dt) y and exp(L dt/2) y in one product
    weights = np.hstack(tuple(d.weights))     # [w0 | w1 | w2]
    eh_obs, q1_obs = eh[obs], q1[obs]
    g0, g1 = d.gamma0[:, :n], d.gamma1[:, :n]
    # an element with its own time stepping (MoorDyn's lines) is told each accepted step
    accept = getattr(nonlinear_force, "accept", None)

    if n_extra:
        def force_of(tk: float, z: np.ndarray) -> np.ndarray:
            fnl, rate = nonlinear_force(tk, z[:n], z[n:2 * n], z[2 * n:])
            return np.concatenate((np.asarray(fnl, dtype=float), np.asarray(rate, dtype=float)))
    else:
        def force_of(tk: float, z: np.ndarray) -> np.ndarray:
            return np.asarray(nonlinear_force(tk, z[:n], z[n:]), dtype=float)

    states = np.empty((nt, n_all))
    fnl_out = np.zeros((nt, n))
    states[0] = y
    block = 2048
    for start in range(0, nt - 1, block):
        stop = min(start + block, nt - 1)
        u0, u1 = f[start:stop], f[start + 1:stop + 1]
        uh = 0.5 * (u0 + u1)
        # the excitation's part of every stage and of the update, for the whole block at once
        lin_a = u0 @ q1[:, :n].T
        lin_b = uh @ q1_obs[:, :n].T
        lin_c = (2 * uh - u0) @ q1_obs[:, :n].T
        lin_y = u0 @ g0.T + u1 @ g1.T
        for k in range(start, stop):
            i = k - start
            tk = t[k]
            na = force_of(tk, y[obs])
            fnl_out[k] = na[:n]
            py = both @ y
            ey = py[n_all:]
            a = ey + lin_a[i] + q1 @ na
            nb = force_of(tk + dt / 2, a[obs])
            nc = force_of(tk + dt / 2, ey[obs] + lin_b[i] + q1_obs @ nb)
            nd = force_of(tk + dt, eh_obs @ a + lin_c[i] + q1_obs @ (2 * nc - na))
            y = py[:n_all] + lin_y[i] + weights @ np.concatenate((na, nb + nc, nd))
            states[k + 1] = y
            if accept is not None:
                accept(t[k + 1], y[:n], y[n:2 * n])
        if progress is not None:
            progress(stop, nt - 1)
    return states, fnl_out, y, force_of, obs


def _matrix_recursion(d: Discretisation, f: np.ndarray, y0: np.ndarray) -> np.ndarray:
    """y_{k+1} = Phi y_k + Gamma_0 u_k + Gamma_1 u_{k+1}, stepped (element states held)."""
    n = f.shape[1]
    w = f[:-1] @ d.gamma0[:, :n].T + f[1:] @ d.gamma1[:, :n].T
    states = np.empty((len(f), len(y0)))
    states[0] = y0
    y = y0
    phi = d.phi
    for k in range(len(f) - 1):
        y = phi @ y + w[k]
        states[k + 1] = y
    return states


def _uniform(timepts: np.ndarray) -> tuple[np.ndarray, float]:
    t = np.asarray(timepts, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError("timepts must be a 1-D array of at least two times")
    # the mean step: t[1] - t[0] of a chunk far from t = 0 (np.arange(0, T, dt)[k:]) carries
    # the rounding of t itself (seen 0.02500000000009095 at t = 900 s)
    dt = float(t[-1] - t[0]) / (len(t) - 1)
    if dt <= 0 or not np.allclose(np.diff(t), dt, rtol=1e-8, atol=0):
        raise ValueError("timepts must be uniformly spaced and increasing")
    return t, dt


def _check_step(d: Discretisation, dt: float) -> None:
    if abs(d.dt - dt) > 1e-8 * dt:              # the uniformity tolerance of _uniform
        raise ValueError(f"the discretisation was made at dt = {d.dt} s, not {dt} s")
