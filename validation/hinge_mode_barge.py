"""Newman's hinged barge: one body with a hinge mode (simcat's BEM) against two hinged bodies.

Solves cases/newman_hinged_barge_mode.toml (the 80 m barge as one group of two 40 m halves with
the generalised hinge mode, 7 DOFs) and cases/newman_hinged_barges.toml (the halves as two bodies,
12 DOFs, tied by the hinge connector) at their own mesh (2 m panels) and 37 frequencies, and
prints the hinge mode's mass and restoring against the closed form, the hinge angle's and the
heave RAOs' largest difference as a fraction of their peak, and where the hinge RAO peaks; the
same figures (not the BEM times) go to validation/out/hinge_mode_barge.json (validation/figures_out.py).

    python validation/hinge_mode_barge.py          (about 3 minutes on one core)
"""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from figures_out import write_figures  # noqa: E402

from simcat.app.loader import load_case  # noqa: E402
from simcat.connectors import build_connectors  # noqa: E402
from simcat.freqdomain import extra_damping, solve_rao  # noqa: E402
from simcat.hydro.bem import solve_case  # noqa: E402
from simcat.hydro.bodies import configuration_bodies  # noqa: E402
from simcat.hydro.modes import hull_shapes, mode_matrices  # noqa: E402

CASES = Path(__file__).resolve().parents[1] / "cases"


def main() -> None:
    one = load_case(CASES / "newman_hinged_barge_mode.toml")
    two = load_case(CASES / "newman_hinged_barges.toml")
    rho, g = one.environment.rho, one.environment.g
    (body,) = configuration_bodies(one)
    mass, stiffness = mode_matrices(body, rho=rho, g=g)
    half, beam, draft, kyy = 40.0, 10.0, 5.0, 11.637
    m_half = rho * half * beam * draft
    print("hinge mode structure (simcat.hydro.modes vs closed form, uniform halves):")
    figures: dict = {"structure": {}, "difference": {}, "hinge_peak": {}}
    for label, got, ref in (
            ("M77 [kg m^2]", mass[6, 6], 2 * m_half * (1.25**2 + 10.0**2 + kyy**2 / 4)),
            ("M37 [kg m]", mass[2, 6], -2 * m_half * 10.0),
            ("C77 [N m]", stiffness[6, 6], rho * g * beam * half**3 / 6),
            ("C37 [N]", stiffness[2, 6], -rho * g * beam * half**2 / 2)):
        print(f"  {label:14s} {got: .6e}  closed form {ref: .6e}  rel. diff {abs(got / ref - 1):.1e}")
        figures["structure"][label.split()[0]] = {"error": float(abs(got / ref - 1))}

    t0 = time.perf_counter()
    db1 = solve_case(one)
    t1 = time.perf_counter()
    db2 = solve_case(two)
    t2 = time.perf_counter()
    print(f"BEM: one body with the hinge mode {t1 - t0:.0f} s ({db1.n_dof} DOFs), "
          f"two bodies {t2 - t1:.0f} s ({db2.n_dof} DOFs)")
    rao1 = solve_rao(db1, extra_damping=extra_damping(one, db1)).motion
    rao2 = solve_rao(db2, build_connectors(two.stages.connectors, db2)).motion
    fore, aft = rao2[..., db2.body_slice("fore")], rao2[..., db2.body_slice("aft")]
    hinge1, hinge2 = rao1[..., 6], fore[..., 4] - aft[..., 4]
    rows = [("hinge angle", hinge1, hinge2),
            ("barge heave (at G)", rao1[..., 2], 0.5 * (fore[..., 2] + aft[..., 2]) + 10.0 * hinge2)]
    for spec, phi in zip(body.hulls, hull_shapes(body), strict=True):
        mine = rao1 @ phi.T
        pair = rao2[..., db2.body_slice(spec.name)]
        rows += [(f"{spec.name} heave", mine[..., 2], pair[..., 2]),
                 (f"{spec.name} pitch", mine[..., 4], pair[..., 4])]
    print("max |one body - two bodies| / peak, all frequencies and headings:")
    for label, a, b in rows:
        diff = float(np.abs(a - b).max() / np.abs(a).max())
        print(f"  {label:20s} {diff:.1e}   (peak {np.abs(a).max():.4g})")
        figures["difference"][re.sub(r"\W+", "_", label).strip("_")] = {"error": diff}
    figures["difference"]["largest"] = {"error": max(d["error"] for d in figures["difference"].values())}
    figures["structure"]["largest"] = {"error": max(d["error"] for d in figures["structure"].values())}
    for m, heading in enumerate(np.rad2deg(db1.heading)):
        k = int(np.argmax(np.abs(hinge1[m])))
        print(f"  heading {heading:5.1f} deg: hinge RAO peak {np.rad2deg(np.abs(hinge1[m, k])):.3f} deg/m "
              f"at omega = {db1.omega[k]:.2f} rad/s")
        figures["hinge_peak"][f"heading_{heading:.0f}"] = {"deg_per_m": float(np.rad2deg(np.abs(hinge1[m, k]))),
                                                           "omega": float(db1.omega[k])}
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()
