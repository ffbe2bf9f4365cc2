"""A case's coupled system, built once: the time-domain model and its frequency-domain twin.

:func:`coupled_system` assembles it from the stages' objects (the application,
:mod:`simcat.app.pipeline`, finds them: stored or computed).

:class:`CoupledSystem` holds the parameters (database, connectors, extra damping, the Cummins
model); :meth:`CoupledSystem.simulate` takes a sea state (the input) and returns a
:class:`Simulation` (the outputs); :meth:`CoupledSystem.frequency_response` solves the same
bodies and connectors in the frequency domain at any frequencies, interpolating the
database's coefficients, for the FD/TD checks.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..waves import WaveComponents, interpolate_transfer
from .excitation import dof_points
from .integrate import discretise
from .model import CumminsModel, build_model
from .recipe import INTEGRATORS, RunSpec, Simulation

log = logging.getLogger(__name__)

__all__ = ["INTEGRATORS", "CoupledSystem", "ProbeRecords", "Simulation", "coupled_system"]


@dataclass(frozen=True)
class ProbeRecords:
    """Free-surface elevation records at the database's wave probes.

    Attributes
    ----------
    elevation : ndarray (nt, p)
        eta at each probe [m], ramp included.
    names : tuple of str (p,)
    positions : ndarray (p, 3)
        [m], global frame.
    relative : ndarray (nt, q) or None
        For the probes with ``relative_to``: eta minus the vertical motion of the body point
        from the simulated motions [m] (> 0: the water rises towards the point).
    relative_names, relative_bodies : tuple of str (q,)
    relative_points : ndarray (q, 3) or None
        [m], global frame at rest.
    """

    elevation: np.ndarray
    names: tuple[str, ...]
    positions: np.ndarray
    relative: np.ndarray | None = None
    relative_names: tuple[str, ...] = ()
    relative_bodies: tuple[str, ...] = ()
    relative_points: np.ndarray | None = None


@dataclass(frozen=True)
class CoupledSystem:
    """Bodies, connectors and radiation model of one configuration.

    Attributes
    ----------
    db : HydroDB
    connectors : Connectors or None
    extra_damping : ndarray (n, n)
        B_v [kg/s, ...].
    model : CumminsModel
    radiation : object or None
        The radiation fit the model was built from.
    drift_connectors : Connectors or None
        The connectors the drift's RAOs are solved with (:meth:`mean_drift`, :meth:`qtf`) when
        they are not ``connectors``: a moored run's add the lines' linearised stiffness at
        their equilibrium (the lines act in the run as elements, not through K_c, but the
        first-order motions the drift is quadratic in are the moored ones); None: ``connectors``.
    line_impedance : LineImpedance or None
        The lines' dynamic stiffness and damping (:mod:`simcat.timedomain.mooring_dynamics`):
        :meth:`frequency_response` adds it less ``line_static``, the stiffness already in the
        connectors (K_lin); the Cummins model keeps the connectors' (the lines act in a run as
        MoorDyn's elements).
    line_static : ndarray (n, n) or None
        See ``line_impedance`` [N/m, N, N m/rad].
    drift_impedance : ndarray (nw, n, n) complex or None
        The lines' K_dyn - i omega B_dyn less the K_lin of ``drift_connectors``, on the
        database's frequencies, added to the drift's RAOs (a moored run's: the first-order
        motions the drift is quadratic in are the frequency domain's moored ones).
    """

    db: Any
    connectors: Any
    extra_damping: np.ndarray
    model: CumminsModel
    radiation: Any = None
    drift_connectors: Any = None
    line_impedance: Any = None
    line_static: np.ndarray | None = None
    drift_impedance: np.ndarray | None = None

    def line_excess(self, omega: np.ndarray) -> np.ndarray | None:
        """The lines' K_dyn - i omega B_dyn less ``line_static`` (nw, n, n) complex at
        ``omega`` [rad/s]; None without ``line_impedance``."""
        if self.line_impedance is None:
            return None
        return self.line_impedance.impedance(omega, without=self.line_static)

    def _drift_rao(self) -> Any:
        """The RAOs the drift is built from (:attr:`drift_connectors`)."""
        from ..freqdomain import solve_rao

        conn = self.connectors if self.drift_connectors is None else self.drift_connectors
        return solve_rao(self.db, conn, extra_damping=self.extra_damping,
                         extra_impedance=self.drift_impedance)

    @property
    def dof_names(self) -> tuple[str, ...]:
        """(n,)."""
        return self.model.dof_names

    def simulate(self, waves: WaveComponents, timepts: np.ndarray, *, integrator: str = "linear",
                 ramp_duration: float = 0.0, nonlinear_force: Callable[..., Any] | None = None,
                 method: str = "dephased", hold_compensation: bool = True,
                 progress: Callable[[int, int], None] | None = None,
                 drift_force: str = "none") -> Simulation:
        """One run from rest under a sea state, on these sample times: the recipe
        (:func:`simcat.timedomain.recipe.simulate`) with a :class:`RunSpec` of these arguments.

        Parameters
        ----------
        waves : WaveComponents
        timepts : ndarray (nt,)
            Uniform times from 0 [s].
        integrator : str
            ``"linear"`` (fast path; refuses a nonlinear force) or ``"general"``.
        ramp_duration : float
            Ramp-in of the excitation [s].
        nonlinear_force : NonlinearForce, optional
        method : str
            Transfer interpolation (:func:`simcat.waves.interpolate_transfer`).
        hold_compensation : bool
            See :mod:`simcat.timedomain.excitation`.
        progress : callable, optional
            ``progress(done, total)`` (general path).
        drift_force : str
            ``"none"``, ``"newman"`` (Newman's slowly varying drift force from the mean drift of
            these bodies and connectors, :meth:`mean_drift`) or ``"qtf"`` (the database's
            imported difference-frequency QTF, :meth:`drift_force`).
        """
        from .recipe import simulate

        t = np.asarray(timepts, dtype=float)
        dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
        spec = RunSpec(sea=waves, duration=float(t[-1]), dt=dt, ramp=ramp_duration,
                       integrator=integrator, interpolation=method, drift_force=drift_force,
                       elements=nonlinear_force, hold_compensation=hold_compensation, timepts=t)
        return simulate(self, spec, progress=progress)

    def mean_drift(self) -> np.ndarray:
        """Mean drift T_ii (nb, nw, n) [N/m^2, N m/m^2] on the database's grid, from these
        bodies' RAOs with these connectors (:attr:`drift_connectors`) and extra damping (:func:`simcat.hydro.drift.
        mean_drift`): the RAO stage's ``rao/mean_drift`` (:func:`simcat.hydro.drift.
        design_drift`): surge, sway and yaw by control surface for the bodies that have one,
        the rest by hull pressure integration.

        An imported database without the operator gives its imported table
        (``hydro/imported_mean_drift``: the other code's motions, not these connectors'), or the
        diagonal of its QTF when that is on the database's grid.

        Raises
        ------
        ValueError
            When the database has no drift operator and no imported drift.
        """
        if self.db.drift is None and self.db.imported_mean_drift is not None:
            return self.db.imported_mean_drift
        if self.db.drift is None:
            raise ValueError("the database has no mean drift: simcat's BEM builds it with "
                             "[hydrodynamics] mean_drift = true; an imported WAMIT run needs its "
                             ".7, .8 or .9 file beside it (same stem)")
        drift = self._drift_rao().mean_drift
        if drift is None:
            raise ValueError("the RAOs of a database with mean drift hold none")
        return drift                  # the one answer per body and DOF (design_drift)

    def qtf(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The difference-frequency QTF (T (nh, nq, nq, n) [N/m^2, N m/m^2], NaN outside its
        strip; its omega [rad/s]; its headings [rad]): the imported one (``hydro/qtf``) as it
        stands, else the quadratic part of simcat's own (``hydro/qtf_operator``) with these
        bodies' RAOs, connectors (:attr:`drift_connectors`) and extra damping
        (:func:`simcat.hydro.qtf.qtf_matrix`), its diagonal made :meth:`mean_drift` (the control
        surface where a body has one) by Newman's form of the difference, so that ``"qtf"`` and
        ``"newman"`` have the same mean.

        Raises
        ------
        ValueError
            When the database has neither.
        """
        db = self.db
        if db.qtf is not None:
            return db.qtf, db.qtf_omega, db.qtf_heading
        if db.qtf_operator is None:
            raise ValueError("drift_force = 'qtf' needs a difference-frequency QTF in the database "
                             "(simcat's BEM builds it with [hydrodynamics] qtf = {strip = ...}; an "
                             "imported WAMIT run needs its .12d file)")
        from ..hydro.qtf import qtf_matrix

        op = db.qtf_operator
        rao = self._drift_rao()
        return qtf_matrix(op, rao.motion, diagonal=rao.mean_drift), op.omega, op.heading

    def drift_force(self, waves: WaveComponents, timepts: np.ndarray, *, model: str = "newman",
                    ramp_duration: float = 0.0, mean_drift: np.ndarray | None = None
                    ) -> np.ndarray | None:
        """The slowly varying drift force (nt, n) [N, N m], or None for ``model = "none"``:
        Newman's approximation (``"newman"``; from ``mean_drift``, T_ii (nb, nw, n) on the
        database's grid, when given, else :meth:`mean_drift`) or the database's full
        difference-frequency QTF over its strip (``"qtf"``,
        :func:`simcat.timedomain.drift.qtf_drift_force`)."""
        from .drift import DRIFT_MODELS, drift_at_components, qtf_drift_force, slow_drift_force

        if model not in DRIFT_MODELS:
            raise ValueError(f"drift_force must be one of {DRIFT_MODELS} (got {model!r})")
        if model == "none":
            return None
        if model == "qtf":
            qtf, omega, heading = self.qtf()
            return qtf_drift_force(qtf, omega, heading, waves, timepts, ramp_duration=ramp_duration)
        table = self.mean_drift() if mean_drift is None else mean_drift
        transfer = drift_at_components(table, self.db.omega, self.db.heading, waves)
        return slow_drift_force(transfer, waves, timepts, ramp_duration=ramp_duration)

    def discretisation(self, dt: float) -> Any:
        """The exact discretisation of the model at ``dt`` [s] (reusable across sea states)."""
        return discretise(self.model, dt)

    def interpolated_db(self, omega: np.ndarray, heading: np.ndarray, *,
                        method: str = "dephased", reciprocal: bool = False) -> Any:
        """The database at other frequencies and headings (linear in omega; excitation by
        :func:`simcat.waves.interpolate_transfer`, zero outside the database's range).

        With ``reciprocal`` the added mass and damping are first made what the radiation fit
        is fitted to: A symmetrised, B symmetrised and projected onto B >= 0
        (:func:`simcat.radiation.kernel.clean_damping`). Reciprocity and energy make the exact
        coefficients so; a BEM on constant panels breaks both slightly, and a causal, passive
        time-domain model cannot follow that part.
        """
        db = self.db
        if reciprocal:
            from ..radiation.kernel import clean_damping

            db = db.replace(added_mass=0.5 * (db.added_mass + np.swapaxes(db.added_mass, 1, 2)),
                            radiation_damping=clean_damping(db.radiation_damping)[0])
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        i = np.clip(np.searchsorted(db.omega, w) - 1, 0, len(db.omega) - 2)
        f = np.clip((w - db.omega[i]) / (db.omega[i + 1] - db.omega[i]), 0.0, 1.0)[:, None, None]
        a = db.added_mass[i] * (1 - f) + db.added_mass[i + 1] * f
        b = db.radiation_damping[i] * (1 - f) + db.radiation_damping[i + 1] * f
        exc = interpolate_transfer(db.omega, db.heading, db.excitation_force, w,
                                   np.atleast_1d(heading), points=dof_points(db),
                                   water_depth=db.water_depth, g=db.g, method=method)
        return db.replace(omega=w, heading=np.atleast_1d(np.asarray(heading, dtype=float)),
                          added_mass=a, radiation_damping=b, excitation_force=exc,
                          froude_krylov_force=None, diffraction_force=None, probe_positions=None,
                          probe_names=(), radiation_elevation=None, diffraction_elevation=None, drift=None,
                          imported_mean_drift=None)

    def frequency_response(self, omega: np.ndarray, heading: np.ndarray, *,
                           method: str = "dephased", reciprocal: bool = False) -> Any:
        """RAOs (:func:`simcat.freqdomain.solve_rao`) at any frequencies and headings, with the
        same connectors and extra damping as the time-domain model (``reciprocal``: see
        :meth:`interpolated_db`)."""
        from ..freqdomain import solve_rao

        db = self.interpolated_db(omega, heading, method=method, reciprocal=reciprocal)
        return solve_rao(db, self.connectors, extra_damping=self.extra_damping,
                         extra_impedance=self.line_excess(db.omega))

    def probe_transfer(self, omega: np.ndarray, heading: np.ndarray, *,
                       method: str = "dephased") -> np.ndarray:
        """eta/a at the database's probes (nb, nw, p) complex [m/m] at any frequencies and
        headings: the incident + diffracted part interpolated like the excitation (``method``,
        dephased at each probe), the radiated part per unit motion interpolated linearly in
        omega (both zero outside the database's range) times the motions of
        :meth:`frequency_response` with ``reciprocal=True``: those of the coefficients the
        radiation fit follows, hence the steady state of the time-domain model itself."""
        db = self.db
        if db.probe_positions is None or db.diffraction_elevation is None:
            raise ValueError("the database has no wave probes ([[wave_probes]] or [mesh] gap_lid)")
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        b = np.atleast_1d(np.asarray(heading, dtype=float))
        diff = interpolate_transfer(db.omega, db.heading, db.diffraction_elevation, w, b,
                                    points=np.asarray(db.probe_positions)[:, :2],
                                    water_depth=db.water_depth, g=db.g, method=method)
        i = np.clip(np.searchsorted(db.omega, w) - 1, 0, len(db.omega) - 2)
        f = np.clip((w - db.omega[i]) / (db.omega[i + 1] - db.omega[i]), 0.0, 1.0)[:, None, None]
        rad = db.radiation_elevation[i] * (1 - f) + db.radiation_elevation[i + 1] * f
        inside = (w >= db.omega[0] * (1 - 1e-12)) & (w <= db.omega[-1] * (1 + 1e-12))
        rad[~inside] = 0.0
        motion = self.frequency_response(w, b, method=method, reciprocal=True).motion  # (nb, nw, n)
        return diff + np.einsum("wdp,bwd->bwp", rad, motion)

    def probe_records(self, waves: WaveComponents, timepts: np.ndarray, motion: np.ndarray, *,
                      ramp_duration: float = 0.0, method: str = "dephased",
                      relative_to: Any = ()) -> ProbeRecords:
        """Elevation records at the probes for one run (exact for a linear model in steady state).

        eta(t) = r(t) Re sum_{b, j} H_eta(omega_j, beta_b) a_{bj} exp(-i omega_j t), with
        H_eta of :meth:`probe_transfer` (the FD probe RAO of the same linear system: the
        radiated wave of the steady-state motions the integration converges to) and r the
        excitation's ramp. The relative elevation subtracts the body point's vertical motion
        taken from the simulated ``motion`` (nt, n) [m, rad].
        """
        from ..freqdomain.solve import relative_elevation
        from ..waves import harmonic_sum, ramp

        t = np.asarray(timepts, dtype=float)
        h = self.probe_transfer(waves.omega, waves.heading, method=method)
        coeff = np.einsum("bwp,bw->wp", h, waves.amplitude)
        eta = harmonic_sum(waves.omega, coeff, t, d_omega=waves.d_omega) * ramp(t, ramp_duration)[:, None]
        rel, names, bodies, points = relative_elevation(self.db, eta, motion, relative_to)
        return ProbeRecords(elevation=eta, names=tuple(self.db.probe_names),
                            positions=np.asarray(self.db.probe_positions), relative=rel,
                            relative_names=names, relative_bodies=bodies, relative_points=points)

    def synthesise(self, waves: WaveComponents, timepts: np.ndarray, *,
                   method: str = "dephased", reciprocal: bool = False) -> dict[str, np.ndarray]:
        """The frequency-domain realisation of a sea: RAO x each component, summed by FFT
        (``reciprocal``: see :meth:`interpolated_db`).

        Returns ``{"motion": (nt, n), "connector_force": (nt, m)}`` (steady state, no ramp).
        """
        from ..waves import harmonic_sum

        w = waves.omega
        keep = w > 0
        rao = self.frequency_response(w[keep], waves.heading, method=method, reciprocal=reciprocal)
        amp = waves.amplitude[:, keep]
        out = {}
        for key, value in (("motion", rao.motion), ("connector_force", rao.connector_force)):
            coeff = np.einsum("bwn,bw->wn", value, amp)
            out[key] = harmonic_sum(w[keep], coeff, timepts, d_omega=waves.d_omega)
        return out


def coupled_system(db: Any, connectors: Any, extra_damping: np.ndarray, radiation: Any
                   ) -> CoupledSystem:
    """The :class:`CoupledSystem` of a configuration from the stages' objects.

    Parameters
    ----------
    db : HydroDB
    connectors : Connectors or None
        The condensed connectors (:func:`simcat.connectors.build_connectors`); None for none.
    extra_damping : ndarray (n, n)
        B_v [kg/s, ...] (:func:`simcat.freqdomain.extra_damping`).
    radiation : RadiationStateSpace
        The radiation state space on all of ``db``'s DOFs
        (:func:`simcat.radiation.inert.embed_fit`).
    """
    zero = _ZeroConnectors(db.dof_names) if connectors is None else connectors
    model = build_model(db, zero, radiation, extra_damping=extra_damping)
    return CoupledSystem(db=db, connectors=connectors, extra_damping=np.asarray(extra_damping),
                         model=model, radiation=radiation)


class _ZeroConnectors:
    def __init__(self, dof_names: tuple[str, ...]) -> None:
        n = len(dof_names)
        self.dof_names = tuple(dof_names)
        self.mass = self.stiffness = self.damping = np.zeros((n, n))
