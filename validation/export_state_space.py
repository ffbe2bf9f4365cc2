"""The radiation state space out to OpenFAST HydroDyn (.ss) and WEC-Sim BEMIO, on a real fit.

Fits the single barge of tests/data/radiation_barges.h5 (6 DOFs, 40 frequencies) with the
default spec, writes the .ss and the BEMIO state space, reads both back and prints: the shared
model's states, the per-pair orders BEMIO gets (exact pairs, and cut by balanced truncation to
order <= 10 at R^2 >= 0.95 as the export does: orders, states, R^2, time), the states WEC-Sim's
block-diagonal assembly has, the file sizes, max |K_back(iw) - K(iw)| / max |K(iw)| on a dense
grid, and the fit's A(0) = A_inf - C A^-2 B beside the database's A at its lowest frequency;
the same figures (not the CPU time) go to validation/out/export_state_space.json
(validation/figures_out.py).

    python validation/export_state_space.py
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from figures_out import write_figures  # noqa: E402

from simcat.app.results.hydro import read_hydrodb  # noqa: E402
from simcat.io.bemio import write_bemio  # noqa: E402
from simcat.io.state_space import (  # noqa: E402
    bemio_state_space,
    pair_realisations,
    read_bemio_state_space,
    read_openfast_ss,
    state_space_response,
    write_bemio_state_space,
    write_openfast_ss,
    zero_frequency_added_mass,
)
from simcat.radiation import RadiationSpec, fit_radiation  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "radiation_barges.h5"


def main() -> None:
    db = read_hydrodb(DATA, group="single")
    fit = fit_radiation(db, RadiationSpec())
    omega = np.linspace(0.01, 4.0, 800)
    exact = fit.kernel.frequency_response(1j * omega) + fit.D[None]
    pairs = pair_realisations(fit.A, fit.B, fit.C)
    orders = sorted({len(p[0]) for p in pairs.values()})
    print(f"fit: {len(fit.A)} shared states, {len(fit.poles)} poles, max |D| = {np.abs(fit.D).max():.3g} kg/s")
    print(f"BEMIO pairs: {len(pairs)} of {db.n_dof ** 2}, orders {orders}")
    figures: dict = {"shared_states": len(fit.A), "exact_pairs": len(pairs),
                     "exact_orders": {"min": min(orders), "max": max(orders)}}
    with tempfile.TemporaryDirectory() as tmp:
        files = write_openfast_ss(Path(tmp) / "barge.ss", fit.state_space)
        a, b, c, d = read_openfast_ss(files[0])
        err = np.abs(state_space_response(a, b, c, d, omega) - exact).max() / np.abs(exact).max()
        print(f"OpenFAST .ss: {files[0].stat().st_size / 1e3:.1f} kB, {len(a)} states, "
              f"K round trip {err:.2e}")
        figures["openfast"] = {"kB": files[0].stat().st_size / 1e3, "states": len(a), "round_trip_error": float(err)}
        path = write_bemio(db, Path(tmp) / "barge.h5", irf_time=fit.irf_time, irf=fit.irf)
        size0 = path.stat().st_size
        write_bemio_state_space(path, fit.state_space, irf_time=fit.irf_time, irf=fit.irf)
        a, b, c, d = read_bemio_state_space(path)
        err = np.abs(state_space_response(a, b, c, d, omega) - exact).max() / np.abs(exact).max()
        print(f"BEMIO state space: +{(path.stat().st_size - size0) / 1e3:.1f} kB, WEC-Sim assembles "
              f"{len(a)} states ({len(a) / len(fit.A):.1f}x the shared model), K round trip {err:.2e}")
        figures["bemio"] = {"kB": (path.stat().st_size - size0) / 1e3, "states": len(a),
                            "round_trip_error": float(err)}

    start = time.process_time()
    ss = bemio_state_space(fit.state_space, rho=db.rho, irf_time=fit.irf_time, irf=fit.irf,
                           max_order=10, r2_target=0.95)
    cpu = time.process_time() - start
    kept = ss["it"] > 0
    print(f"BEMIO pairs cut (order <= 10, R^2 >= 0.95): {int(kept.sum())} pairs, orders "
          f"{int(ss['it'][kept].min())}-{int(ss['it'][kept].max())}, {int(ss['it'].sum())} states, R^2 against "
          f"the fit min {ss['r2t'][kept].min():.4f}, against the BEM min {ss['r2_bem'][kept].min():.4f}, "
          f"{int((ss['conv'] == 2).sum())} below 0.95, {cpu:.2f} s CPU")
    figures["cut"] = {"pairs": int(kept.sum()), "order_min": int(ss["it"][kept].min()),
                      "order_max": int(ss["it"][kept].max()), "states": int(ss["it"].sum()),
                      "r2_fit_min": float(ss["r2t"][kept].min()), "r2_bem_min": float(ss["r2_bem"][kept].min()),
                      "below_target": int((ss["conv"] == 2).sum())}
    a0 = zero_frequency_added_mass(fit.state_space)
    low = db.added_mass[np.argmin(db.omega)]
    print(f"A(0) of the fit vs A at the lowest frequency {db.omega.min():.3g} rad/s: max difference "
          f"{np.abs(a0 - low).max() / np.abs(low).max():.3g} of max |A|")
    figures["zero_frequency_added_mass_error"] = float(np.abs(a0 - low).max() / np.abs(low).max())
    print(f"wrote {write_figures(__file__, figures)}")


if __name__ == "__main__":
    main()
