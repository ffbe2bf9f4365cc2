"""Calibration of the gap lid's eps on the shipped twin barges: damping ratio of the first gap
mode (the piston mode) against eps, and what the lid changes elsewhere.

Reads the results file of ``simcat rao cases/catamaran_tow_gap_lid.toml`` (databases of the
twin barges at eps = 0, 0.02, 0.05 and of the single barge, with the elevation at 11 probes
along the gap's centreline) and prints:

1. per eps: the piston mode's natural frequency and damping ratio, fitted
   (:func:`simcat.freqdomain.gap.mode_damping`) to the elevation at the gap's centre in beam
   seas, with the barges held fixed (``hydro/diffraction_elevation``) and free floating
   (``rao/wave_elevation``); the peak elevations; the peaks of barge 1's damping at the gap
   modes;
2. the line zeta = zeta_0 + s eps through them, beside the estimate s = 1/2 of a mode whose
   free-surface restoring all lies on the lid (omega^2 (1 + i eps) = omega_0^2 gives
   zeta = eps/2), and the eps that give a target zeta;
3. how much the lid moves the responses away from the gap modes (omega <= 0.5 rad/s, below
   the piston mode): the largest relative change of barge 1's |RAO| and of diag A, B.

Usage::

    simcat rao cases/catamaran_tow_gap_lid.toml      # the BEM, once
    python validation/gap_lid_calibration.py [results/catamaran_tow_gap_lid/results.h5]
"""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from simcat.freqdomain.gap import epsilon_for_damping, mode_damping  # noqa: E402
from simcat.freqdomain.io import read_rao  # noqa: E402
from simcat.hydro.database import read_hydrodb  # noqa: E402

CONFIGS = (("twin", "/"), ("twin_eps0p02", "/configurations/twin_eps0p02"),
           ("twin_eps0p05", "/configurations/twin_eps0p05"))
PISTON_NEAR = 0.62          # [rad/s]: Molin's 2D estimate 0.619, the B34 peak 0.629
MODES = {"piston (B33, B34)": (0.629, ("heave", "heave")), "1st sloshing (B22)": (0.973, ("sway", "sway")),
         "1st sloshing (B66)": (1.038, ("yaw", "yaw"))}
TARGETS = (0.05, 0.08, 0.10)
AWAY = 0.5                  # [rad/s]: "away from the gap modes" = below this


def main() -> None:
    path = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "results" / "catamaran_tow_gap_lid" / "results.h5"
    if not path.is_file():
        sys.exit(f"{path}: no results file; run `simcat rao cases/catamaran_tow_gap_lid.toml` first")
    dbs, raos = {}, {}
    with h5py.File(path, "r") as f:
        for name, group in CONFIGS:
            dbs[name] = read_hydrodb(f, group=group)
            raos[name] = read_rao(f[group])
    db0 = dbs["twin"]
    ib = int(np.argmin(np.abs(np.rad2deg(db0.heading) - 90.0)))
    pos = db0.probe_positions
    centre = int(np.argmin(np.linalg.norm(pos[:, :2], axis=1)))
    w = db0.omega
    print(f"{path}: twin barges, {len(w)} frequencies {w.min():.2f}-{w.max():.2f} rad/s; beam sea; "
          f"probe {db0.probe_names[centre]} at ({pos[centre, 0]:.2f}, {pos[centre, 1]:.2f}) m, the gap's centre")
    print()
    print("1. piston mode from the gap-centre elevation (single-mode fit within +-15% of 0.62 rad/s)")
    print(f"{'eps':>6} | {'fixed: omega_n':>14} {'zeta':>7} {'misfit':>7} {'peak':>6} | "
          f"{'floating: omega_n':>17} {'zeta':>7} {'misfit':>7} {'peak':>6} | max |eta| all omega")
    eps, zeta_fixed, zeta_free = [], [], []
    for name, _ in CONFIGS:
        db = dbs[name]
        e = float(db.gap_lid_epsilon)
        fixed = mode_damping(w, db.diffraction_elevation[ib, :, centre], near=PISTON_NEAR)
        free = mode_damping(w, raos[name].wave_elevation[ib, :, centre], near=PISTON_NEAR)
        eps.append(e)
        zeta_fixed.append(fixed.zeta)
        zeta_free.append(free.zeta)
        top = np.abs(raos[name].wave_elevation[ib]).max()
        print(f"{e:>6.3f} | {fixed.omega_n:>14.4f} {fixed.zeta:>7.4f} {fixed.rms_misfit:>7.1e} {fixed.peak:>6.2f} | "
              f"{free.omega_n:>17.4f} {free.zeta:>7.4f} {free.rms_misfit:>7.1e} {free.peak:>6.2f} | {top:.2f}")
    print()
    print("   barge 1's damping at the gap modes (largest |B_ii| within +-0.03 rad/s), by eps")
    s = db0.body_slice("barge1").start
    from simcat.conventions import RIGID_DOFS
    for label, (w0, (a, b)) in MODES.items():
        i, j = s + RIGID_DOFS.index(a), s + RIGID_DOFS.index(b)
        inside = np.abs(w - w0) <= 0.03
        vals = [np.abs(dbs[n].radiation_damping[inside, i, j]).max() for n, _ in CONFIGS]
        print(f"   {label:<20} near {w0:.3f} rad/s: " + ", ".join(f"{v:.4g}" for v in vals)
              + f"   (eps 0.05 / eps 0: {vals[-1] / vals[0]:.3f})")
    print()
    print("2. zeta = zeta_0 + s eps (least squares through the three)")
    for label, z in (("fixed barges", zeta_fixed), ("free floating", zeta_free)):
        slope, z0 = np.polyfit(eps, z, 1)
        targets = []
        for t in TARGETS:
            try:
                targets.append(f"zeta {t:.2f} -> eps {epsilon_for_damping(eps, z, t):.3f}")
            except ValueError:
                targets.append(f"zeta {t:.2f} -> below zeta_0")
        print(f"   {label:<14}: zeta_0 = {z0:.4f}, s = {slope:.3f} (estimate for a lid carrying all the "
              f"mode's restoring: 0.5); " + "; ".join(targets))
    print()
    print(f"3. away from the gap modes (omega <= {AWAY} rad/s): largest change eps 0 -> 0.05")
    low = w <= AWAY
    r0, r1 = raos["twin"], raos["twin_eps0p05"]
    sl = db0.body_slice("barge1")
    for kb, beta in enumerate(np.rad2deg(db0.heading)):
        m0, m1 = np.abs(r0.motion[kb, low, sl]), np.abs(r1.motion[kb, low, sl])
        scale = m0.max(axis=0)
        rel = np.abs(m1 - m0).max(axis=0) / np.where(scale > 0, scale, 1.0)
        print(f"   |RAO| barge1, heading {beta:5.1f} deg: " + ", ".join(
            f"{RIGID_DOFS[k]} {100 * rel[k]:.2f}%" for k in range(6)))
    for quantity in ("added_mass", "radiation_damping"):
        d0 = np.abs(getattr(db0, quantity)[low][:, sl, sl].diagonal(axis1=1, axis2=2))
        d1 = np.abs(getattr(dbs["twin_eps0p05"], quantity)[low][:, sl, sl].diagonal(axis1=1, axis2=2))
        rel = np.abs(d1 - d0).max(axis=0) / d0.max(axis=0)
        print(f"   diag {quantity} barge1: " + ", ".join(f"{RIGID_DOFS[k]} {100 * rel[k]:.2f}%" for k in range(6)))


if __name__ == "__main__":
    main()
