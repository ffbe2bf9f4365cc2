"""Probe records of the time domain against the frequency domain, on a moored 4 m box.

The case is the one of tests/test_wave_probe_records.py (a 4 x 2 x 1 m box, roll damped to 5%
of critical, a probe beside it with ``relative_to`` a point on its side, a probe 7 m away,
a regular beam wave of 2 m at 2.0 rad/s and a JONSWAP sea Hs = 1 m, Tp = 5 s of 1800 s,
both with ``wave_probes = true``). Prints:

1. regular wave: amplitude ratio and phase of each probe record (after t = 150 s) against the
   rao stage's eta/a; the relative record against the FD relative RAO of the same system
   (reciprocal coefficients, those the fit follows) and against the rao stage's (the BEM's
   raw coefficients), as |difference| / |point motion|;
2. irregular sea: variance of each probe record after the ramp against int S |eta/a|^2 dw
   (trapezoid on the BEM grid), and the rms of (relative record - FD synthesis of eta - u_z)
   against the point motion's std.

The figures also go to validation/out/wave_probe_records.json (validation/figures_out.py).

Usage::

    python validation/wave_probe_records.py [folder]      # default: a temporary folder
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "validation"))

from figures_out import write_figures  # noqa: E402

from simcat.app.loader import load_case  # noqa: E402
from simcat.app.pipeline import Pipeline  # noqa: E402
from simcat.conventions import point_transform  # noqa: E402
from simcat.waves.spectra import jonswap  # noqa: E402

# the case of tests/test_wave_probe_records.py (a moored 4 m box with two probes), the same text
sys.path.insert(0, str(ROOT / "tests"))
from test_wave_probe_records import SINGLE as CASE  # noqa: E402
from test_wave_probe_records import _harmonic as harmonic  # noqa: E402

POINT = np.array([1.5, 1.0, 0.4])


def main(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "case.toml"
    path.write_text(CASE)
    case = load_case(path)
    p = Pipeline(case, folder / "results.h5")
    p.raos()
    p.simulate(force=True)
    system = p.system()
    with h5py.File(folder / "results.h5", "r") as f:
        r = f["rao"]
        omega = r["omega"][()]
        i = int(np.argmin(np.abs(omega - 2.0)))
        h_all, rr_all = r["wave_elevation"][0], r["relative_elevation"][0]
        g = f["simulations/regular"]
        t, eta, rel = g["time"][()], g["probe_elevation"][()], g["relative_elevation"][()]
        g = f["simulations/irregular"]
        ti, etai, reli = g["time"][()], g["probe_elevation"][()], g["relative_elevation"][()]
    h, rr = h_all[i], rr_all[i]
    tail = t >= 150.0
    c = harmonic(t[tail], eta[tail], 2.0)
    print("1. regular beam wave, a = 1 m, omega = 2.0 rad/s")
    regular: dict = {}
    for k, name in enumerate(("beside", "away")):
        print(f"   probe {name}: |record| / |a eta/a| = {abs(c[k] / h[k]):.6f}, "
              f"phase {np.angle(c[k] / h[k], deg=True):+.4f} deg")
        regular[name] = {"amplitude_error": float(abs(c[k] / h[k]) - 1),
                         "phase_deg": float(np.angle(c[k] / h[k], deg=True))}
    regular["amplitude_error"] = max(abs(regular[n]["amplitude_error"]) for n in ("beside", "away"))
    regular["phase_deg"] = max(abs(regular[n]["phase_deg"]) for n in ("beside", "away"))
    cr = harmonic(t[tail], rel[tail], 2.0)[0]
    w, beta = np.array([2.0]), np.array([np.pi / 2])
    x = system.frequency_response(w, beta, reciprocal=True).motion[0, 0]
    u_twin = (x @ point_transform(POINT).T)[2]
    r_twin = system.probe_transfer(w, beta)[0, 0, 0] - u_twin
    print(f"   relative (beside): |r_TD - r_FD,twin| / |u_z| = {abs(cr - r_twin) / abs(u_twin):.4f}, "
          f"|r_TD - r_rao| / |u_z| = {abs(cr - rr[0]) / abs(h[0] - rr[0]):.4f}")
    regular["relative_twin_error"] = float(abs(cr - r_twin) / abs(u_twin))
    regular["relative_rao_error"] = float(abs(cr - rr[0]) / abs(h[0] - rr[0]))
    irregular: dict = {}
    print("2. JONSWAP Hs = 1 m, Tp = 5 s, 1800 s")
    after = ti >= 40.0
    s = jonswap(omega, hs=1.0, tp=5.0)
    expected = np.trapezoid(s[:, None] * np.abs(h_all) ** 2, omega, axis=0)
    for k, name in enumerate(("beside", "away")):
        print(f"   probe {name}: var(record) / int S |eta/a|^2 = {etai[after, k].var() / expected[k]:.4f}")
        irregular[name] = {"variance_error": float(etai[after, k].var() / expected[k] - 1)}
    spread = [abs(irregular[n]["variance_error"]) for n in ("beside", "away")]
    irregular["variance_error"] = {"min": min(spread), "max": max(spread),
                                   "min_percent": 100 * min(spread), "max_percent": 100 * max(spread)}
    spec = next(s for s in case.stages.simulations if s.name == "irregular")
    waves = spec.sea.components(duration=spec.duration, dt=spec.dt)
    m = system.synthesise(waves, ti, reciprocal=True)["motion"]
    u_fd = m[:, 2] + m[:, 3] * POINT[1] - m[:, 4] * POINT[0]
    settled = ti >= 200.0
    err = reli[settled, 0] - (etai[settled, 0] - u_fd[settled])
    rms = float(np.sqrt(np.mean(err**2)) / u_fd[settled].std())
    ratio = float(reli[after, 0].var() / np.trapezoid(s * np.abs(rr_all[:, 0]) ** 2, omega))
    print(f"   relative (beside): rms(r_TD - r_FD synthesis) / std(u_z) = {rms:.4f}; "
          f"var(r_TD) / int S |r/a|^2 = {ratio:.4f}")
    irregular["relative_synthesis_error"], irregular["relative_variance_ratio"] = rms, ratio
    print(f"wrote {write_figures(__file__, {'regular': regular, 'irregular': irregular})}")


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
