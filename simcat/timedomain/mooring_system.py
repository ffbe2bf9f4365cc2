"""MoorDyn v2 coupled to simcat's DOFs: static forces, equilibrium, linearised stiffness and
the time-domain element.

A :class:`MooringSystem` is one MoorDyn input (simcat's own file of one ``[[moorings]]`` line
or hawser, or a user's file) with its coupled objects: MoorDyn *coupled points* (3 DOFs, the
line ends simcat writes) or *coupled bodies* (6 DOFs, a user's file), each attached to a simcat
body. With small motions a coupled object at rest at p_0 moves by T(p_0 - r) X of its body's
DOFs X (reference point r, :func:`simcat.conventions.point_transform`): the map
x_md = x_0 + G X, v_md = G Xd; the forces MoorDyn returns (on the coupled objects, global
frame) act on the DOFs with their moments about each displaced reference point, the lever arm
turned with the body (:meth:`MooringSystem.dof_force`: G^T f at rest, plus the pretension's
geometric stiffness when the body turns).

Time domain (:class:`MooringElement`, a :class:`~simcat.timedomain.integrate.NonlinearForce`):
staggered, one MoorDyn ``Step`` per simcat step. After each accepted step the integrator calls
``accept(t, X, Xd)`` and MoorDyn advances its lines from the previous step to t with the
bodies' accepted motion (sub-stepping at its own dtM); within the next step the force at any
stage is that step-start force corrected by the linearised stiffness,
F(X) = F_k - K_lin (X - X_k), so the stiffness acts at the integrator's order and only the
lines' own dynamics lag one step.
"""

from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..conventions import point_transform
from .mooring_map import StackedMap
from .moorings import EARTH, MooringSpec, coupled_bodies, moordyn_text

log = logging.getLogger(__name__)



@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence MoorDyn's C++ output on the process's stdout (file descriptor 1)."""
    import sys
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b of two 3-vectors (np.cross costs ~20 times more on one pair: it dominated a
    coupled step of the mating case's 12 MoorDyn systems)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


@dataclass(frozen=True)
class Coupling:
    """One MoorDyn coupled object: ``size`` 3 (point) or 6 (body) at ``position`` [m] at rest,
    attached to simcat body ``body``."""

    body: str
    position: np.ndarray
    size: int


class MooringSystem:
    """One MoorDyn input and the map of its coupled objects to simcat's DOFs.

    Parameters
    ----------
    path : Path
        The MoorDyn v2 input file.
    couplings : list of Coupling
        In MoorDyn's order of coupled DOFs.
    db : HydroDB-like
        ``n_dof``, ``body_names``, ``bodies[i].reference_point`` (and ``n_dof`` per body).
    """

    def __init__(self, path: Path, couplings: list[Coupling], db: Any, *, name: str = "moorings",
                 line_names: tuple[str, ...] = (), specs: tuple[MooringSpec, ...] = (),
                 rho: float = 1025.0, g: float = 9.81, text: str | None = None) -> None:
        self.path = Path(path)
        self.text = text         # simcat's own file, written again where it is missing
        self.specs = specs
        self.rho, self.g = rho, g
        self.name = name
        self.couplings = couplings
        self.line_names = line_names
        names = tuple(db.body_names)
        rows = []
        x0 = []
        self._levers: list[tuple[int, np.ndarray]] = []    # (first DOF, rest lever arm) a coupling
        for c in couplings:
            i = names.index(c.body)
            ref = np.asarray(db.bodies[i].reference_point, dtype=float)
            start = sum(getattr(bd, "n_dof", 6) for bd in db.bodies[:i])
            self._levers.append((start, c.position - ref))
            block = np.zeros((c.size, db.n_dof))
            block[:, start:start + 6] = point_transform(c.position - ref)[:c.size]
            rows.append(block)
            x0.append(np.concatenate((c.position, np.zeros(c.size - 3))))
        self.dof_names = tuple(getattr(db, "dof_names", ()))
        self.gain = np.vstack(rows)          # G (m, n)
        self.x0 = np.concatenate(x0)         # (m,)
        self.n_dof = int(db.n_dof)

    def dof_force(self, motion: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """MoorDyn's forces on the coupled objects (m,) as forces and moments on the DOFs (n,)
        [N, N m]: each force with its moment about its body's displaced reference point, the
        lever arm r turned with the body, r + theta x r (so the lines' pretension gives its
        geometric stiffness; a coupled body's own moment added as it is)."""
        x = np.asarray(motion, dtype=float)
        out = np.zeros(self.n_dof)
        k = 0
        for c, (start, r0) in zip(self.couplings, self._levers, strict=True):
            fc = forces[k:k + 3]
            lever = r0 + _cross(x[start + 3:start + 6], r0)
            out[start:start + 3] += fc
            out[start + 3:start + 6] += _cross(lever, fc)
            if c.size == 6:
                out[start + 3:start + 6] += forces[k + 3:k + 6]
            k += c.size
        return out

    def create(self) -> Any:
        """A fresh MoorDyn instance of the file (its output silenced)."""
        import moordyn
        if self.text is not None and not self.path.is_file():     # e.g. on a remote worker
            self.path = Path(tempfile.mkdtemp(prefix="simcat-moordyn-")) / self.path.name
            self.path.write_text(self.text)
        with _quiet():
            system = moordyn.Create(str(self.path))
            moordyn.SetVerbosity(system, moordyn.LEVEL_ERR)
        n = moordyn.NCoupledDOF(system)
        if n != len(self.x0):
            moordyn.Close(system)
            raise ValueError(f"{self.path}: MoorDyn couples {n} DOFs, simcat maps {len(self.x0)}")
        return system

    def init(self, system: Any, motion: np.ndarray, velocity: np.ndarray | None = None) -> None:
        """MoorDyn's initial conditions (its static solve) with the bodies at ``motion``."""
        import moordyn
        x = self.x0 + self.gain @ np.asarray(motion, dtype=float)
        v = np.zeros_like(x) if velocity is None else self.gain @ np.asarray(velocity, dtype=float)
        with _quiet():
            err = moordyn.Init(system, x.tolist(), v.tolist())
        if err != 0:
            raise RuntimeError(f"{self.path}: MoorDyn's initialisation failed (error {err})")

    def static_force(self, motion: np.ndarray) -> np.ndarray:
        """The lines' force at rest on the DOFs [N, N m] with the bodies held at ``motion``:
        simcat's lines and hawsers by the elastic catenary (:mod:`simcat.timedomain.catenary`,
        which MoorDyn matches to 1 %, tests/test_moorings.py), a user's file by MoorDyn's own
        static solve."""
        if self.specs:
            return self._catenary_force(np.asarray(motion, dtype=float))
        return self.moordyn_static_force(motion)

    def moordyn_static_force(self, motion: np.ndarray) -> np.ndarray:
        """The lines' force at rest on the DOFs [N, N m] by MoorDyn's initial static solve,
        the bodies held at ``motion`` (a fresh instance: about 0.2 s)."""
        import moordyn
        system = self.create()
        try:
            self.init(system, motion)
            x = self.x0 + self.gain @ np.asarray(motion, dtype=float)
            f = np.asarray(moordyn.Step(system, x.tolist(), np.zeros_like(x).tolist(), 0.0, 0.0))
        finally:
            moordyn.Close(system)
        return self.dof_force(motion, f)

    def _catenary_force(self, motion: np.ndarray) -> np.ndarray:
        from .catenary import end_forces
        x = self.x0 + self.gain @ motion
        f = np.zeros_like(x)
        k = 0
        for s in self.specs:
            lt = s.line_type
            if lt is None or s.point is None or s.point_b is None:
                raise ValueError(f"mooring {s.name!r}: a line or hawser needs its line type and both points")
            ka = kb = -1
            pa, pb = s.point, s.point_b
            if s.body != EARTH:
                ka, k = k, k + 3
                pa = x[ka:ka + 3]
            kb, k = k, k + 3
            pb = x[kb:kb + 3]
            on_a, on_b = end_forces(pa, pb, length=s.length, weight=lt.wet_weight(self.rho, self.g),
                                    ea=lt.ea, seabed=s.body == EARTH)
            if ka >= 0:
                f[ka:ka + 3] += on_a
            f[kb:kb + 3] += on_b
        return self.dof_force(motion, f)

    def fairlead_tensions(self, md: Any, forces: np.ndarray) -> list[float]:
        """Each line's tension at its fairlead (second) end [N]: for simcat's lines and hawsers
        the magnitude of the force on that end's coupled point (the end node's tension; each
        point holds one line), for a user's file MoorDyn's ``GetLineFairTen`` (the tension of
        the line's last segment, half a segment's weight below the end's)."""
        import moordyn
        if not self.specs:
            return [float(moordyn.GetLineFairTen(moordyn.GetLine(md, i + 1)))
                    for i in range(moordyn.GetNumberLines(md))]
        out, k = [], 0
        for s in self.specs:
            k += 3 if s.body != EARTH else 0
            out.append(float(np.linalg.norm(forces[k:k + 3])))
            k += 3
        return out

    def coupled_columns(self) -> np.ndarray:
        """Indices of the DOFs the lines act on."""
        return np.flatnonzero(np.any(self.gain != 0, axis=0))


def build_systems(specs: tuple[MooringSpec, ...], db: Any, *, water_depth: float, rho: float,
                  g: float, folder: Path | None = None) -> list[MooringSystem]:
    """The MoorDyn systems of a case's ``[[moorings]]``: one per line or hawser, each with its
    own file (written to ``folder``, default a temporary folder) and time step dtM, so that a
    short stiff hawser does not set the chains' step nor slow their initial static solve; and
    one per ``file`` entry."""
    out = []
    where = None
    for s in specs:
        if s.kind == "file":
            if s.file is None:
                raise ValueError(f"mooring {s.name!r}: a file entry needs its file")
            for b in s.bodies:
                _check_body(b, db, s)
            couplings = [Coupling(b, p, 6) for b, p in zip(s.bodies, coupled_bodies(s.file), strict=True)]
            out.append(MooringSystem(s.file, couplings, db, name=s.name))
            continue
        if where is None:
            where = Path(folder) if folder is not None else Path(tempfile.mkdtemp(prefix="simcat-moordyn-"))
        path = where / f"{s.name}.txt"
        text = moordyn_text((s,), water_depth=water_depth, rho=rho, g=g)
        path.write_text(text)
        couplings = []
        for body, p in ((s.body, s.point), (s.body_b, s.point_b)):
            if body != EARTH:
                _check_body(body, db, s)
                couplings.append(Coupling(body, np.asarray(p, dtype=float), 3))
        out.append(MooringSystem(path, couplings, db, name=s.name, line_names=(s.name,),
                                 specs=(s,), rho=rho, g=g, text=text))
    return out


def _check_body(body: str, db: Any, spec: MooringSpec) -> None:
    from ..errors import CaseError
    if body not in tuple(db.body_names):
        raise CaseError(spec.source or "case", spec.key or f"moorings.{spec.name}",
                        f"body {body!r} is not a body of this configuration {tuple(db.body_names)}")


def mooring_force(systems: list[MooringSystem], motion: np.ndarray) -> np.ndarray:
    """Sum of the systems' static forces on the DOFs at ``motion`` [N, N m]."""
    return sum((s.static_force(motion) for s in systems), np.zeros(len(motion)))


def linearised_stiffness(systems: list[MooringSystem], motion: np.ndarray, *,
                         step: float = 0.05, rotation_step: float = 5e-4) -> np.ndarray:
    """K_lin = -dF/dX of the lines about ``motion`` by central differences (n, n)
    [N/m, N, N m/rad]; ``step`` [m] and ``rotation_step`` [rad] the perturbations (MoorDyn's
    static solve converges to ~1e-5 of the tension: smaller steps amplify that noise)."""
    motion = np.asarray(motion, dtype=float)
    n = len(motion)
    k = np.zeros((n, n))
    cols = sorted(set().union(*(set(s.coupled_columns().tolist()) for s in systems)))
    for j in cols:
        h = step if j % 6 < 3 else rotation_step
        dx = np.zeros(n)
        dx[j] = h
        k[:, j] = -(mooring_force(systems, motion + dx) - mooring_force(systems, motion - dx)) / (2 * h)
    return k


MAX_STEP = (1.0, 0.01)
"""The largest Newton step of :func:`static_equilibrium`: [m] in translation, [rad] in
rotation."""


def static_equilibrium(systems: list[MooringSystem], stiffness: np.ndarray,
                       mean_force: np.ndarray | None = None, *, tolerance: float = 1e-4,
                       max_iterations: int = 50) -> tuple[np.ndarray, np.ndarray]:
    """The bodies' mean offset under the lines (and a mean force, e.g. the mean drift).

    Solves C X = F_lines(X) + F_mean by a damped Newton's method,
    X <- X + a (C + K_lin)^-1 (F_lines(X) + F_mean - C X), until the step is below
    ``tolerance`` [m, rad]: a step is cut (a < 1) to at most :data:`MAX_STEP` (1 m, 0.01 rad),
    and K_lin is taken afresh after a cut step (a hawser pulled taut, a chain lifted: the
    stiffness at rest no longer holds), else kept.

    Parameters
    ----------
    systems : list of MooringSystem
    stiffness : ndarray (n, n)
        C: hydrostatic and connector stiffness [N/m, N, N m/rad].
    mean_force : ndarray (n,), optional
        [N, N m].

    Returns
    -------
    offset : ndarray (n,)
        X at equilibrium [m, rad].
    k_lin : ndarray (n, n)
        The lines' linearised stiffness there.
    """
    c = np.asarray(stiffness, dtype=float)
    n = c.shape[0]
    f_mean = np.zeros(n) if mean_force is None else np.asarray(mean_force, dtype=float)
    x = np.zeros(n)
    k = linearised_stiffness(systems, x)
    limit = np.array([MAX_STEP[0] if j % 6 < 3 else MAX_STEP[1] for j in range(n)])
    for it in range(max_iterations):
        residual = mooring_force(systems, x) + f_mean - c @ x
        dx = _solve(c + k, residual)
        cut = float(np.max(np.abs(dx) / limit))
        if cut > 1.0:
            dx = dx / cut
        x = x + dx
        if cut > 1.0:
            k = linearised_stiffness(systems, x)
        log.debug("mooring equilibrium iteration %d: |dX| = %.3g", it, float(np.max(np.abs(dx))))
        if np.max(np.abs(dx)) < tolerance:
            break
    else:
        log.warning("moorings: static equilibrium not converged in %d iterations (last step %.3g); "
                    "check the lines' pretension against the bodies' stiffness", max_iterations,
                    float(np.max(np.abs(dx))))
    return x, linearised_stiffness(systems, x)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x of a x = b by LU (a least-squares solution only where a is singular, a DOF nothing
    restores). Not lstsq's truncated SVD: rigid connectors (1e16-1e19 against the lines'
    1e4-1e5 N/m) put the soft modes below its cut-off, and it dropped them (a zero offset)."""
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(a, b, rcond=None)[0]


class MooringElement:
    """The moorings as a :class:`~simcat.timedomain.integrate.NonlinearForce` (see the module).

    Parameters
    ----------
    systems : list of MooringSystem
    stiffness : ndarray (n, n), optional
        K_lin for the within-step correction (default: none, the step-start force held).
    offset : ndarray (n,), optional
        The static equilibrium under the lines [m, rad], where a run starts
        (:meth:`settle`).
    restoring : ndarray (n, n), optional
        C of the hydrostatics and connectors [N/m, N, N m/rad], to solve the equilibrium
        under a run's mean drift.
    """

    n_states = 0

    def __init__(self, systems: list[MooringSystem], stiffness: np.ndarray | None = None, *,
                 offset: np.ndarray | None = None, restoring: np.ndarray | None = None) -> None:
        self.systems = systems
        n = systems[0].n_dof
        self.stiffness = np.zeros((n, n)) if stiffness is None else np.asarray(stiffness, dtype=float)
        self.offset = None if offset is None else np.asarray(offset, dtype=float)
        self._calm = (self.offset, self.stiffness)       # the statics under the lines alone
        self.restoring = None if restoring is None else np.asarray(restoring, dtype=float)
        self.names = tuple(nm for s in systems for nm in self._line_names(s))
        self._md: list[Any] = []
        self._t = -np.inf
        self._x = np.zeros(n)
        self._f = np.zeros(n)
        self._hold = np.zeros(n)
        self._ramp = 0.0
        self.tension_times: list[float] = []
        self.tensions: list[np.ndarray] = []
        self.cache: dict = {}      # an integrator's operators of the model with K_lin
        self._map = StackedMap(systems)     # all systems' coupled objects at once

    def settle(self, mean_force: np.ndarray | None = None, ramp_duration: float = 0.0
               ) -> np.ndarray | None:
        """The motion a run starts from: the static equilibrium under the lines and
        ``mean_force`` (the run's mean drift [N, N m], None or zero: the lines' pretension
        alone, :attr:`offset`), solved against :attr:`restoring` (C of the hydrostatics and
        connectors) when there is a mean force; K_lin is taken there. While the run's ramp
        (``ramp_duration`` [s], the drift's r(t)^2) lets the drift in, the element holds the
        rest of the mean force, F_mean (1 - r(t)^2), so the bodies start at rest at that
        equilibrium with no transient from the lines or the mean drift (the records of the
        drift force keep their ramp). Returns None without a known offset."""
        self.offset, self.stiffness = self._calm          # a run before may have moved them
        self._hold, self._ramp = np.zeros_like(self._hold), 0.0
        if mean_force is not None and np.any(np.asarray(mean_force) != 0):
            if self.restoring is None:
                raise ValueError("moorings: a mean force needs the bodies' restoring C to solve "
                                 "the equilibrium under it")
            self.offset, self.stiffness = static_equilibrium(self.systems, self.restoring,
                                                             np.asarray(mean_force, dtype=float))
            self._hold = np.array(mean_force, dtype=float)
            self._ramp = float(ramp_duration)
            log.info("moorings: equilibrium under the mean drift %s",
                     ", ".join(f"{self.systems[0].dof_names[i]} {self.offset[i]:+.4g}"
                               for i in np.flatnonzero(np.abs(self.offset) > 1e-6)))
        return None if self.offset is None else self.offset.copy()

    @staticmethod
    def _line_names(s: MooringSystem) -> tuple[str, ...]:
        if s.line_names:
            return s.line_names
        import moordyn
        system = s.create()
        try:
            return tuple(f"{s.name}.line{i}" for i in range(1, moordyn.GetNumberLines(system) + 1))
        finally:
            moordyn.Close(system)

    def _start(self, t: float, motion: np.ndarray, velocity: np.ndarray) -> None:
        self._md = []
        self.tension_times, self.tensions = [], []
        for s in self.systems:
            md = s.create()
            s.init(md, motion, velocity)
            self._md.append(md)
        self._t = t
        self._x = np.array(motion, dtype=float)
        self._advance(t, self._x, 0.0)

    def _advance(self, t: float, motion: np.ndarray, dt: float) -> None:
        """MoorDyn from the previous accepted step to ``t``: its coupled objects move on the
        straight path from the previous motion to ``motion`` (MoorDyn extrapolates the state
        it is given at a step's start by its velocity); ``dt = 0`` only reads the forces."""
        import moordyn
        rate = (motion - self._x) / dt if dt > 0 else np.zeros_like(motion)
        stack = self._map
        x, v = stack.positions(self._x).tolist(), (stack.gain @ rate).tolist()
        out = np.concatenate([moordyn.Step(md, x[sl], v[sl], self._t, dt)
                              for md, sl in zip(self._md, stack.slices, strict=True)])
        tn = stack.tensions(out)
        tens: list[float] = []
        for s, md, sl, group in zip(self.systems, self._md, stack.slices, stack.tension_groups,
                                    strict=True):
            tens.extend(tn[group] if s.specs else s.fairlead_tensions(md, out[sl]))
        self._t, self._x = t, np.array(motion, dtype=float)
        self._f = stack.dof_force(motion, out)
        self.tension_times.append(t)
        self.tensions.append(np.array(tens))

    def __call__(self, t: float, motion: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """F on the DOFs [N, N m] at a stage of the current step."""
        if not self._md:
            self._start(t, np.asarray(motion, dtype=float), np.asarray(velocity, dtype=float))
        f = self._f - self.stiffness @ (np.asarray(motion) - self._x)
        if self._ramp > 0 and t < self._ramp:
            from ..waves import ramp
            f = f + self._hold * (1.0 - float(ramp(np.array([t]), self._ramp)[0]) ** 2)
        return f

    def affine(self, t: float) -> np.ndarray:
        """c(t) of the force within the current step, F(t, X) = c(t) - K_lin X [N, N m]:
        F_k + K_lin X_k and the mean force held during the ramp (for the events path, which
        puts K_lin into the model and c into the input). MoorDyn must have started (a call)."""
        c = self._f + self.stiffness @ self._x
        if self._ramp > 0 and t < self._ramp:
            from ..waves import ramp
            c = c + self._hold * (1.0 - float(ramp(np.array([t]), self._ramp)[0]) ** 2)
        return c

    def accept(self, t: float, motion: np.ndarray, velocity: np.ndarray) -> None:
        """Advance MoorDyn to ``t`` [s] with the step's accepted motion and velocity."""
        if not self._md:
            self._start(t, np.asarray(motion, dtype=float), np.asarray(velocity, dtype=float))
            return
        if t <= self._t:
            raise ValueError(f"moorings: MoorDyn steps forward only (at {self._t} s, asked {t} s)")
        self._advance(t, np.asarray(motion, dtype=float), t - self._t)

    def element_force(self, motion: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """The record of the run's fairlead tensions [N], (nt, lines), in the elements' records
        (``element_force``, named by :attr:`names`): the record MoorDyn made at the accepted
        steps, so ``motion`` must be the run's whole record (its length is checked)."""
        _, tensions = self.tension_record()
        if len(tensions) != len(motion):
            raise ValueError(f"moorings: {len(tensions)} tension samples recorded for a record of "
                             f"{len(motion)} samples")
        return tensions

    def tension_record(self) -> tuple[np.ndarray, np.ndarray]:
        """(times (nt,) [s], fairlead tensions (nt, lines) [N]) of every accepted step."""
        return np.array(self.tension_times), np.array(self.tensions)

    def close(self) -> None:
        """Release the MoorDyn instances (and the integrator's operators kept for the run)."""
        import moordyn
        for md in self._md:
            moordyn.Close(md)
        self._md = []
        self.cache.clear()


class CombinedForce:
    """The sum of stateless nonlinear forces (contacts and lines beside the moorings): called
    as one, ``accept`` passed on, ``names`` and ``element_force`` of the parts that have them."""

    n_states = 0

    def __init__(self, parts: list[Any]) -> None:
        self.parts = parts
        self.names = tuple(nm for p in parts if hasattr(p, "element_force")
                           for nm in getattr(p, "names", ()))

    def __call__(self, t: float, motion: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """F on the DOFs [N, N m]."""
        return sum((np.asarray(p(t, motion, velocity)) for p in self.parts), np.zeros(np.shape(motion)))

    def events_parts(self) -> tuple[Any, Any] | None:
        """(the contacts and lines, the moorings) when the parts are one
        :class:`~simcat.timedomain.nonlinear.UnilateralElements` and one
        :class:`MooringElement` (the events path takes them: :mod:`simcat.timedomain.
        events_moored`), else None."""
        from .nonlinear import UnilateralElements
        contacts = [p for p in self.parts if isinstance(p, UnilateralElements)]
        moorings = [p for p in self.parts if isinstance(p, MooringElement)]
        if len(contacts) == 1 and len(moorings) == 1 and len(self.parts) == 2:
            return contacts[0], moorings[0]
        return None

    def settle(self, mean_force: np.ndarray | None = None, ramp_duration: float = 0.0
               ) -> np.ndarray | None:
        """The start motion of the part that has one (the moorings,
        :meth:`MooringElement.settle`), None if none has."""
        out = None
        for p in self.parts:
            if hasattr(p, "settle"):
                out = p.settle(mean_force, ramp_duration)
        return out

    def accept(self, t: float, motion: np.ndarray, velocity: np.ndarray) -> None:
        """Pass the accepted step on to the parts that step their own model."""
        for p in self.parts:
            if hasattr(p, "accept"):
                p.accept(t, motion, velocity)

    def close(self) -> None:
        """Release the parts' own models (MoorDyn's instances)."""
        for p in self.parts:
            if hasattr(p, "close"):
                p.close()

    def element_force(self, motion: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """The parts' records [N], (nt, e): the contacts' and slack lines' forces along their
        axes, then the moorings' fairlead tensions."""
        parts = [p.element_force(motion, velocity) for p in self.parts if hasattr(p, "element_force")]
        return np.concatenate(parts, axis=-1) if parts else np.zeros((len(motion), 0))


def moored_elements(case: Any, system: Any, specs: tuple[MooringSpec, ...], elements: Any = None,
                    *, statics: tuple[np.ndarray, np.ndarray] | None = None) -> Any:
    """The case's moorings as a time-domain element (with ``elements`` beside them, if any):
    the MoorDyn systems and the lines' linearised stiffness at their static equilibrium for
    the within-step correction (``statics`` = (offset, stiffness) when known, else solved here
    against the system's stiffness C_bb + K_c); a run starts at that offset, or at the
    equilibrium under its mean drift (:meth:`MooringElement.settle`)."""
    env = case.environment
    systems = build_systems(specs, system.db, water_depth=env.water_depth, rho=env.rho, g=env.g)
    c = np.asarray(system.model.stiffness, dtype=float)
    if statics is None:
        statics = static_equilibrium(systems, c)
    mooring = MooringElement(systems, statics[1], offset=statics[0], restoring=c)
    return mooring if elements is None else CombinedForce([elements, mooring])
