"""Slow drift by the full difference-frequency QTF (drift_force = "qtf") against Newman's
approximation (drift_force = "newman"): cost and agreement for a 3-hour JONSWAP sea.

A 12-DOF QTF on 0.2-1.6 rad/s (0.04 rad/s steps, the grid of a typical WAMIT second-order run),
built as Newman's arithmetic mean (T_ii + T_jj) / 2 times a phase exp(0.3 i tanh(3 (w_i - w_j)))
so its off-diagonal is complex; the sea: JONSWAP Hs 2.5 m, Tp 9 s, 3 h, dt 0.5 s (one FFT grid,
d_omega = 2 pi / 3 h), the components outside 0.2-1.6 rad/s set to zero.

Prints, side by side in one run (median of 3 repeats, 1 for the whole square):
1. the time of Newman's record and of the QTF's record for strips of 0.05, 0.1, 0.2, 0.4
   rad/s and the whole square, and their ratio to Newman's;
2. with the Newman-shaped QTF (no phase) over the whole square, the largest difference to
   Newman's record relative to its largest value (the two are the same sum);
3. for the complex QTF, the standard deviation of the slow surge force by strip, relative to
   the whole square's (how wide a strip the slowly varying force needs).

Run: PYTHONPATH=. python validation/qtf_cost.py   (about a minute on two shared cores)

The printed figures also go to validation/out/qtf_cost.json (validation/figures_out.py):
``cost.<model>.{seconds, ratio, diagonals}`` (model ``newman``, ``strip_0_05`` ... ``strip_0_40``,
``whole``), ``newman_shaped_error`` and ``std_ratio.<strip_0_05 ... | newman>``.
``python validation/qtf_cost.py --from-text [FILE]`` writes it from a stored output
(default validation/out/qtf_cost.txt) without running anything.
"""

from __future__ import annotations

import re
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from figures_out import captured, from_text, write_figures  # noqa: E402

from simcat.timedomain.drift import drift_at_components, qtf_drift_force, slow_drift_force  # noqa: E402
from simcat.waves import irregular_wave, jonswap  # noqa: E402

OMEGA = np.arange(0.2, 1.6001, 0.04)
N_DOF = 12


def t_of_omega(omega: np.ndarray) -> np.ndarray:
    t = np.zeros((len(omega), N_DOF))
    for b in range(2):
        t[:, 6 * b + 0] = 4e4 * (omega - 0.7)
        t[:, 6 * b + 1] = 3e4 * omega**2 * (1 + b)
        t[:, 6 * b + 5] = -2e5 * omega
    return t


def timed(fn, repeats: int) -> tuple[float, np.ndarray]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), out


def figures_from_text(text: str) -> dict:
    """The figures of a printed output of this script (module docstring)."""
    cost: dict = {}
    std: dict = {}
    figures: dict = {"cost": cost, "std_ratio": std}
    for line in text.splitlines():
        if m := re.match(r"\s+(newman|qtf, strip ([0-9.]+) rad/s|qtf, whole square.*?)\s+([0-9.]+) s\s+([0-9.]+)"
                         r"(?:\s+\((\d+) diagonals\))?$", line):
            key = "newman" if m.group(1) == "newman" else (
                f"strip_{m.group(2).replace('.', '_')}" if m.group(2) else "whole")
            cost[key] = {"seconds": float(m.group(3)), "ratio": float(m.group(4))}
            if m.group(5):
                cost[key]["diagonals"] = int(m.group(5))
        elif m := re.search(r"max \|difference\| / max \|F\| = ([0-9.e+-]+)", line):
            figures["newman_shaped_error"] = float(m.group(1))
        elif m := re.match(r"\s+strip ([0-9.]+) rad/s:\s+([0-9.]+)", line):
            std[f"strip_{m.group(1).replace('.', '_')}"] = float(m.group(2))
        elif m := re.match(r"\s+newman \(real, no phase\):\s+([0-9.]+)", line):
            std["newman"] = float(m.group(1))
    return figures


def main() -> None:
    """Run and print (module docstring); write the JSON of what was printed."""
    if sys.argv[1:2] == ["--from-text"]:
        print(f"wrote {from_text(__file__, figures_from_text, (sys.argv[2:] or [None])[0])}")
        return
    with captured() as text:
        _measure()
    print(f"wrote {write_figures(__file__, figures_from_text(text.getvalue()))}")


def _measure() -> None:
    heading = np.array([np.pi / 2])
    diag = t_of_omega(OMEGA)
    newman_q = (0.5 * (diag[:, None] + diag[None, :]))[None].astype(complex)
    d = OMEGA[:, None] - OMEGA[None, :]
    q = newman_q * np.exp(0.3j * np.tanh(3 * d))[None, :, :, None]
    duration, dt = 3 * 3600.0, 0.5
    waves = irregular_wave(lambda w: jonswap(w, hs=2.5, tp=9.0), duration=duration, dt=dt,
                           heading=np.pi / 2, seed=3)
    inside = (waves.omega >= OMEGA[0]) & (waves.omega <= OMEGA[-1])
    waves = type(waves)(omega=waves.omega, heading=waves.heading,
                        amplitude=np.where(inside, waves.amplitude, 0.0), d_omega=waves.d_omega)
    t = np.arange(0.0, duration, dt)
    n_comp = int(np.count_nonzero(waves.amplitude[0]))
    print(f"sea: JONSWAP Hs 2.5 m Tp 9 s, {duration / 3600:.0f} h, dt {dt} s, {len(t)} steps, "
          f"{n_comp} components, d_omega {waves.d_omega:.3e} rad/s")

    def newman():
        tr = drift_at_components(diag[None], OMEGA, heading, waves)
        return slow_drift_force(tr, waves, t)

    t_newman, f_newman = timed(newman, 3)
    print(f"\n1. cost (median of repeats)\n   newman                      {t_newman:8.3f} s   1.0")
    records = {}
    for cut in (0.05, 0.1, 0.2, 0.4, None):
        reps = 3 if cut is not None else 1
        tq, f = timed(lambda c=cut: qtf_drift_force(q, OMEGA, heading, waves, t, max_difference=c), reps)
        records[cut] = f
        label = f"qtf, strip {cut:4.2f} rad/s" if cut is not None else "qtf, whole square (1.40)"
        m = int(round((cut if cut is not None else 1.4) / waves.d_omega))
        print(f"   {label:27s} {tq:8.3f} s {tq / t_newman:6.1f}   ({m} diagonals)")
    f_eq = qtf_drift_force(newman_q, OMEGA, heading, waves, t)
    err = np.abs(f_eq - f_newman).max() / np.abs(f_newman).max()
    print(f"\n2. Newman-shaped QTF, whole square, against newman: max |difference| / max |F| = {err:.1e}")
    ref = records[None][:, 0].std()
    print("\n3. std of the slow surge force by strip, relative to the whole square's (complex QTF)")
    for cut in (0.05, 0.1, 0.2, 0.4):
        print(f"   strip {cut:4.2f} rad/s: {records[cut][:, 0].std() / ref:6.3f}")
    print(f"   newman (real, no phase):  {f_newman[:, 0].std() / ref:6.3f}")


if __name__ == "__main__":
    main()
