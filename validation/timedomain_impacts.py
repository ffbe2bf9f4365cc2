"""Convergence of the events path's impact records on the time step.

Two cases, each run at dt, dt/2, dt/4 and a reference at dt/32; for the first impact the peak
force and the impulse, their errors against the reference and the observed order
log2(e(dt) / e(dt/2)):

- ``stiff LMU``: a topside of 5e5 kg on a soft heave spring (T = 8 s), driven by a wave-period
  force (T = 9 s) sampled at dt, lands on a leg-mating unit of 5e8 N/m with 20% damping: the
  contact period 2 pi sqrt(m/k) = 0.20 s is well below dt = 0.5 s;
- ``mating``: two bodies (a barge 2 DOFs, a topside 2 DOFs) with 8 radiation states, joined by
  a compression-only unit (4e8 N/m, 10% damping) and moved by a two-component sea force.

The events path integrates the linear part and each contact law exactly; what is left is the
first-order hold of the sampled excitation (second order in dt) and the events' location (to
h / 2**20). The figures in docs/timedomain.md are this script's output; they also go to
validation/out/timedomain_impacts.json (``figures.<case>.<quantity>.<index of the step>``;
validation/figures_out.py).

    python validation/timedomain_impacts.py
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import write_figures  # noqa: E402

from simcat.timedomain.events import simulate_events  # noqa: E402
from simcat.timedomain.model import CumminsModel  # noqa: E402
from simcat.timedomain.nonlinear import UnilateralElements  # noqa: E402


def _unit(relative, k: float, zeta_mass: float, offset: float) -> UnilateralElements:
    """One contact of stiffness k and damping 2 zeta sqrt(k m) given zeta * m as ``zeta_mass``."""
    r = np.atleast_2d(np.asarray(relative, dtype=float))
    return UnilateralElements(names=("lmu",), kinds=("contact",), relative=r,
                              offset=np.array([offset]), stiffness=np.array([k]),
                              damping=np.array([zeta_mass]))


def stiff_lmu():
    """(model, element, force(t), duration)."""
    m, k = 5.0e5, 5.0e8
    k1 = m * (2 * np.pi / 8.0) ** 2
    model = CumminsModel(("heave",), np.array([[m]]), np.array([[2 * 0.02 * np.sqrt(k1 * m)]]),
                         np.array([[k1]]), np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)))
    el = _unit([[1.0]], k, 2 * 0.2 * np.sqrt(k * m), 0.15)     # s = 0.15 m + heave

    def force(t):
        return (-0.25 * k1 * np.sin(2 * np.pi * t / 9.0))[:, None]
    return model, el, force, 30.0


def mating():
    rng = np.random.default_rng(3)
    masses = np.array([2.0e7, 2.0e7, 1.0e6, 1.0e6])
    k_lin = np.array([masses[0] * (2 * np.pi / 10) ** 2, 0.0, 0.0, 0.0])
    k_lin[1] = masses[1] * (2 * np.pi / 60) ** 2
    k_lin[2] = masses[2] * (2 * np.pi / 6) ** 2               # topside on its hoist
    k_lin[3] = masses[3] * (2 * np.pi / 40) ** 2
    q = rng.normal(size=(8, 8)) / np.sqrt(8)
    a = -(q @ q.T + 0.3 * np.eye(8))
    b = np.zeros((8, 4))
    b[:, :2] = rng.normal(size=(8, 2)) * 0.05 * np.sqrt(masses[0])
    model = CumminsModel(("barge_heave", "barge_sway", "top_heave", "top_sway"), np.diag(masses),
                         np.diag(2 * 0.05 * np.sqrt(np.maximum(k_lin, 1.0) * masses)),
                         np.diag(k_lin), a, b, b.T.copy())
    # the unit on the barge deck under the topside: s = 0.2 m + top_heave - barge_heave
    el = _unit([[-1.0, 0.0, 1.0, 0.0]], 4.0e8, 2 * 0.1 * np.sqrt(4.0e8 * 1.0e6), 0.2)

    def force(t):
        f = np.zeros((len(t), 4))
        f[:, 0] = 0.8e6 * np.sin(2 * np.pi * t / 9.0)
        f[:, 1] = 2.0e5 * np.sin(2 * np.pi * t / 11.0 + 0.4)
        f[:, 2] = -0.1e6 * np.sin(2 * np.pi * t / 7.0)
        return f
    return model, el, force, 40.0


def first_impact(case, dt: float) -> tuple[float, float, float]:
    model, el, force, duration = case()
    t = np.arange(0.0, duration + dt / 2, dt)
    r = simulate_events(model, t, force(t), elements=el)
    imp = r.impacts
    if not len(imp):
        raise RuntimeError(f"{case.__name__}: no impact at dt = {dt}")
    return float(imp.time[0]), float(imp.peak_force[0]), float(imp.impulse[0])


def convergence(case, dt: float) -> dict:
    """Peak force and impulse of the first impact on dt, dt/2, dt/4; errors against dt/32."""
    steps = [dt, dt / 2, dt / 4]
    runs = [first_impact(case, h) for h in steps]
    ref = first_impact(case, dt / 32)
    out = {"dt": steps, "reference": ref}
    for j, key in ((1, "peak_force"), (2, "impulse")):
        err = [abs(r[j] - ref[j]) for r in runs]
        out[key] = [r[j] for r in runs]
        out[key + "_error"] = err
        out[key + "_order"] = [float(np.log2(err[i] / err[i + 1])) for i in range(2)]
    return out


def main() -> int:
    figures: dict = {}
    for case, dt in ((stiff_lmu, 0.5), (mating, 0.4)):
        c = convergence(case, dt)
        figures[case.__name__] = {key: {str(i): float(v) for i, v in enumerate(c[key])} for key in c}
        print(f"{case.__name__}: first impact at t = {c['reference'][0]:.4f} s "
              f"(reference dt/32 = {dt / 32:.4g} s)")
        print(f"  {'dt [s]':>8} {'peak force [N]':>16} {'error':>10} {'impulse [N s]':>15} "
              f"{'error':>10}")
        for i, h in enumerate(c["dt"]):
            print(f"  {h:>8.4g} {c['peak_force'][i]:>16.6e} {c['peak_force_error'][i]:>10.2e} "
                  f"{c['impulse'][i]:>15.6e} {c['impulse_error'][i]:>10.2e}")
        print("  observed order: peak force " + ", ".join(f"{p:.2f}" for p in c["peak_force_order"])
              + "; impulse " + ", ".join(f"{p:.2f}" for p in c["impulse_order"]))
    print(f"wrote {write_figures(__file__, figures)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
