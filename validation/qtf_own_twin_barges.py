"""The own difference-frequency QTF (quadratic part) of the twin barges beside Newman's.

The twin barges of cases/catamaran_tow.toml (configuration "twin", free floating, 41 m gap),
beam sea (90 deg), coarse 6 m panels, 0.450-0.850 rad/s in 0.025 rad/s steps (around the gap's
piston mode, 0.63 rad/s on 3 m panels, docs/freqdomain.md), ``[hydrodynamics] qtf = {strip =
0.15}`` (the time domain sums 0.1 rad/s of it).

Prints, in one run:
1. per pair distance (1-4 frequency steps), the worst off-diagonal error of Newman's
   approximation (T_ii + T_jj) / 2 against the own T_ij over the band and near the piston mode
   (0.575-0.700 rad/s) and below 0.75 rad/s (away from barge1's roll resonance at the band's
   top), for barge1 sway, heave and roll, relative to the largest |T_ii| of the DOF over the
   band (printed, kN/m^2 and kN m/m^2);
2. the slowly varying force of a JONSWAP sea (Hs 2 m, Tp 10 s, 3 h, dt 0.5 s, components
   outside the grid zeroed): its standard deviation by the own QTF and by Newman's over the same
   strip, and their ratio, per DOF of barge1 (the mean is the same diagonal).

The RAOs are the model's, as the time domain and ``simcat export`` take them: the bodies free
floating with the case's extra damping (5 % of critical in roll, ``bodies[i].extra_damping``).
Until 2026-12-22 the script took the RAOs without it (roll 9.1 deg/m at the band's top).
Its figures moved once on a rerun (2026-12-22): the cause was the static second-order term's
heave, roll and pitch rows (commit fe2fce0, ``simcat.hydro.drift._static_quadratic``), traced
in validation/qtf_record.md.

The second-order potential is not in the own QTF (docs/drift.md). Slow-drift force, not motion:
the barges are free floating here.

Run: PYTHONPATH=. python validation/qtf_own_twin_barges.py   (output in
validation/out/qtf_own_twin_barges.txt; the figures also in validation/out/qtf_own_twin_barges.json,
validation/figures_out.py)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from conftest import shipped_case  # noqa: E402
from figures_out import write_figures  # noqa: E402

from simcat.freqdomain.solve import extra_damping, solve_rao  # noqa: E402
from simcat.hydro.bem import solve_case  # noqa: E402
from simcat.hydro.qtf import qtf_matrix  # noqa: E402
from simcat.timedomain.drift import qtf_drift_force  # noqa: E402
from simcat.waves import irregular_wave, jonswap  # noqa: E402

OMEGA = np.round(np.arange(0.45, 0.8501, 0.025), 6)
STRIP = 0.15
NAMES = {1: "sway", 2: "heave", 3: "roll"}       # surge, pitch, yaw: 0 in a beam sea by symmetry
NEAR = (0.575, 0.700)
BELOW_ROLL = 0.75        # pairs below the flank of barge1's roll resonance (at or above 0.85 rad/s)


def main() -> None:
    case = shipped_case("catamaran_tow", {}, mesh={"panel_size": 6.0, "symmetry": True},
                        hydrodynamics={"omega": OMEGA.tolist(), "headings": [90.0], "mean_drift": True,
                                       "qtf": {"strip": STRIP}, "infinite_frequency": False})
    start = time.perf_counter()
    db = solve_case(case, "twin")
    print(f"twin barges, 6 m panels, {len(OMEGA)} frequencies {OMEGA[0]}-{OMEGA[-1]} rad/s, beam sea, "
          f"strip {STRIP} rad/s: BEM with mean drift and QTF {time.perf_counter() - start:.0f} s")
    bare = solve_rao(db)
    rao = solve_rao(db, extra_damping=extra_damping(case, db))      # the model's RAOs (5 % roll)
    T = qtf_matrix(db.qtf_operator, rao.motion)[0]                     # (nw, nw, n)
    diag = np.diagonal(T, axis1=0, axis2=1).real.T                     # (nw, n)
    newman = 0.5 * (diag[:, None, :] + diag[None, :, :])
    near = (OMEGA >= NEAR[0]) & (OMEGA <= NEAR[1])
    roll, roll_bare = np.abs(rao.motion[0, :, 3]), np.abs(bare.motion[0, :, 3])
    figures: dict = {"roll_rao_peak_deg_per_m": float(np.rad2deg(roll.max())),
                     "roll_rao_peak_omega": float(OMEGA[np.argmax(roll)]),
                     "roll_rao_peak_undamped_deg_per_m": float(np.rad2deg(roll_bare.max())),
                     "newman_error": {}, "slow_force": {}}
    print(f"barge1 roll RAO with the case's extra damping (5 % of critical in roll): largest "
          f"{np.rad2deg(roll.max()):.2f} deg/m at {OMEGA[np.argmax(roll)]} rad/s (without it "
          f"{np.rad2deg(roll_bare.max()):.2f} deg/m at {OMEGA[np.argmax(roll_bare)]} rad/s); "
          f"|sway RAO| {np.abs(rao.motion[0, 0, 1]):.2f}-{np.abs(rao.motion[0, -1, 1]):.2f} m/m")
    print("\n1. Newman's off-diagonal against the own T_ij: max |T_N - T| / max|T_ii| of the DOF "
          "(worst pair's frequencies)")
    print(f"   {'DOF':>12} {'max|Tii|':>9} {'steps':>5} {'dw':>6} {'band':>7} {'at':>13} {'near gap':>9} "
          f"{'w<=0.75':>8}")
    for k, name in NAMES.items():
        scale = np.abs(diag[:, k]).max()
        for s in range(1, 5):
            i = np.arange(s, len(OMEGA))
            j = i - s
            err = np.abs(newman[i, j, k] - T[i, j, k]) / scale
            mid = near[i] | near[j]
            w = np.argmax(err)
            low = OMEGA[i] <= BELOW_ROLL + 1e-9
            figures["newman_error"].setdefault(name, {})[f"steps{s}"] = {
                "band": float(err.max()), "near_gap": float(err[mid].max()) if mid.any() else float("nan"),
                "below_roll": float(err[low].max())}
            print(f"   barge1.{name:<5} {scale / 1e3:9.1f} {s:5d} {s * 0.025:6.3f} {err.max():7.1%} "
                  f"{OMEGA[i[w]]:6.3f}/{OMEGA[j[w]]:.3f} {err[mid].max() if mid.any() else np.nan:9.1%} "
                  f"{err[low].max():8.1%}")
    t = np.arange(0.0, 10800.0, 0.5)
    waves = irregular_wave(lambda w: jonswap(w, hs=2.0, tp=10.0), duration=10800.0, dt=0.5,
                           heading=np.pi / 2, seed=7)
    keep = (waves.omega >= OMEGA[0]) & (waves.omega <= OMEGA[-1])
    import dataclasses

    waves = dataclasses.replace(waves, amplitude=np.where(keep, waves.amplitude, 0.0))
    heading = db.heading
    own = qtf_drift_force(T[None], OMEGA, heading, waves, t)
    nm = np.where(np.isfinite(T), newman, np.nan)
    new = qtf_drift_force(nm[None], OMEGA, heading, waves, t)
    print("\n2. slowly varying force, JONSWAP Hs 2 m Tp 10 s, 3 h, beam sea, same strip: std [kN, kN m]")
    print(f"   {'DOF':>12} {'mean':>10} {'std own':>10} {'std Newman':>11} {'own/Newman':>10}")
    for k, name in NAMES.items():
        so, sn = own[:, k].std(), new[:, k].std()
        print(f"   barge1.{name:<5} {own[:, k].mean() / 1e3:10.1f} {so / 1e3:10.2f} {sn / 1e3:11.2f} "
              f"{so / sn if sn else np.nan:10.2f}")
        figures["slow_force"][name] = {"mean_kN": float(own[:, k].mean() / 1e3), "std_own_kN": float(so / 1e3),
                                       "std_newman_kN": float(sn / 1e3),
                                       "own_over_newman": float(so / sn) if sn else float("nan")}
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()
