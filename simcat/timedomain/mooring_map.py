"""The coupled objects of all of a run's MoorDyn systems mapped to simcat's DOFs at once.

:class:`StackedMap` holds the systems' maps x_md = x_0 + G X (stacked, one matrix product a
step for every system's coupled objects) and maps their forces back onto the DOFs in one
vectorised pass (:meth:`StackedMap.dof_force`: each force with its moment about its body's
displaced reference point, the lever arm turned with the body, as
:meth:`simcat.timedomain.mooring_system.MooringSystem.dof_force` does one system at a time;
that per-system loop of 3-vector cross products cost as much as MoorDyn's own steps on the
mating case's twelve systems).
"""

from __future__ import annotations

from typing import Any

import numpy as np


def _cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b row by row, (c, 3) each."""
    a0, a1, a2 = a.T
    b0, b1, b2 = b.T
    out = np.empty_like(a)
    out[:, 0] = a1 * b2 - a2 * b1
    out[:, 1] = a2 * b0 - a0 * b2
    out[:, 2] = a0 * b1 - a1 * b0
    return out


class StackedMap:
    """The maps of ``systems`` (:class:`~simcat.timedomain.mooring_system.MooringSystem`
    each: ``x0``, ``gain``, ``couplings``, ``_levers``, ``specs``) stacked.

    Attributes
    ----------
    slices : list of slice
        Each system's rows in the stacked coupled DOFs.
    tension_groups : list of ndarray of int
        Each system's lines in :meth:`tensions` (empty for a user's file).
    """

    def __init__(self, systems: list[Any]) -> None:
        self.x0 = np.concatenate([s.x0 for s in systems])
        self.gain = np.vstack([s.gain for s in systems])
        self.n_dof = int(systems[0].n_dof)
        self.slices: list[slice] = []
        self.tension_groups: list[np.ndarray] = []
        force_rows, dof_start, levers, body_rows, body_dofs = [], [], [], [], []
        tension_rows: list[int] = []
        k = 0
        for s in systems:
            self.slices.append(slice(k, k + len(s.x0)))
            j = k
            for c, (start, r0) in zip(s.couplings, s._levers, strict=True):
                force_rows.append(j)
                dof_start.append(start)
                levers.append(r0)
                if c.size == 6:                 # a coupled body's own moment
                    body_rows.append(j + 3)
                    body_dofs.append(start + 3)
                j += c.size
            group = []
            m = k
            for spec in getattr(s, "specs", ()):   # simcat's lines: the fairlead end's force
                m += 3 if spec.body != "earth" else 0       # after the first end's, on a body
                group.append(len(tension_rows))
                tension_rows.append(m)
                m += 3
            self.tension_groups.append(np.asarray(group, dtype=int))
            k = self.slices[-1].stop
        three = np.arange(3)
        self._f_idx = np.asarray(force_rows, dtype=int)[:, None] + three       # (c, 3)
        self._t_idx = np.asarray(dof_start, dtype=int)[:, None] + three        # (c, 3)
        self._r_idx = self._t_idx + 3
        self._levers = np.asarray(levers, dtype=float).reshape(-1, 3)
        self._b_idx = np.asarray(body_rows, dtype=int)[:, None] + three
        self._bd_idx = np.asarray(body_dofs, dtype=int)[:, None] + three
        self._tension_idx = np.asarray(tension_rows, dtype=int)[:, None] + three
        # the scatter of the couplings' forces, moments and bodies' moments onto the DOFs
        self._to_force = self._scatter(self._t_idx)
        self._to_moment = self._scatter(self._r_idx)
        self._to_body = self._scatter(self._bd_idx)

    def _scatter(self, idx: np.ndarray) -> np.ndarray:
        """(n, 3 c): row i sums the (c, 3) entries whose DOF in ``idx`` is i."""
        out = np.zeros((self.n_dof, idx.size))
        out[idx.ravel(), np.arange(idx.size)] = 1.0
        return out

    def positions(self, motion: np.ndarray) -> np.ndarray:
        """The coupled objects' positions x_0 + G X, stacked (m,) [m, rad]."""
        return self.x0 + self.gain @ motion

    def dof_force(self, motion: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """The stacked forces on the coupled objects (m,) on the DOFs (n,) [N, N m]."""
        fc = forces[self._f_idx]                                   # (c, 3)
        theta = np.asarray(motion, dtype=float)[self._r_idx]
        lever = self._levers + _cross_rows(theta, self._levers)
        out = self._to_force @ fc.ravel() + self._to_moment @ _cross_rows(lever, fc).ravel()
        if len(self._b_idx):
            out += self._to_body @ forces[self._b_idx].ravel()
        return out

    def tensions(self, forces: np.ndarray) -> np.ndarray:
        """The magnitudes of the forces on simcat's lines' fairlead ends [N], in the systems'
        order (a user's file's lines are not among them)."""
        return np.sqrt(np.einsum("ij,ij->i", forces[self._tension_idx], forces[self._tension_idx]))
