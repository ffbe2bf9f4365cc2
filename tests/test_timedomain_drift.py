"""Slow drift in the time domain (Newman's approximation built by FFT).

On the synthetic two-body system (exact radiation fit, soft springs to the earth in surge, sway
and yaw) with a synthetic mean drift whose surge part changes sign inside the sea's band, so a
wrong sign treatment (T assumed positive, sqrt(|T|)) fails.
"""

from __future__ import annotations

import numpy as np
import pytest
from timedomain_synthetic import synthetic_system

from simcat.hydro.drift import DriftOperator, kochin_theta
from simcat.timedomain.drift import drift_at_components, mean_drift_force, slow_drift_force
from simcat.waves import WaveComponents, irregular_wave, jonswap, regular_wave


def _t_of_omega(omega: np.ndarray, n: int) -> np.ndarray:
    """Synthetic T_ii(omega) (nw, n): surge changes sign at 0.7 rad/s."""
    t = np.zeros((len(omega), n))
    for b in range(n // 6):
        t[:, 6 * b + 0] = 4e4 * (omega - 0.7)
        t[:, 6 * b + 1] = 3e4 * omega**2 * (1 + b)
        t[:, 6 * b + 5] = -2e5 * omega
    return t


@pytest.fixture(scope="module")
def system():
    sys = synthetic_system(headings_deg=(90.0,))
    db = sys.db
    n, nw, nb = db.n_dof, len(db.omega), len(db.heading)
    q = np.zeros((nb, nw, n, n + 1, n + 1), dtype=complex)
    q[:, :, :, 0, 0] = _t_of_omega(db.omega, n)[None]       # F = x^H Q x with x_0 = 1: motion-free
    theta = kochin_theta()
    op = DriftOperator(quadratic=q, theta=theta, kochin_diffraction=np.zeros((nb, nw, theta.size), complex),
                       kochin_radiation=np.zeros((nw, n, theta.size), complex), wavenumber=db.omega**2 / db.g)
    import dataclasses
    return dataclasses.replace(sys, db=db.replace(drift=op))


def test_system_mean_drift_is_the_operator_at_the_rao(system):
    np.testing.assert_allclose(system.mean_drift()[0], _t_of_omega(system.db.omega, system.db.n_dof))


def test_bichromatic_force_is_the_closed_form(system):
    """Two components: F = a1^2 T1 + a2^2 T2 + a1 a2 (T1 + T2) cos((w1 - w2) t - (p1 - p2))."""
    w = np.array([0.6, 0.84])
    amp = np.array([[0.7 * np.exp(0.4j), 1.1 * np.exp(-1.2j)]])
    waves = WaveComponents(omega=w, heading=np.array([np.pi / 2]), amplitude=amp, d_omega=None)
    t = np.arange(0.0, 200.0, 0.5)
    transfer = drift_at_components(system.mean_drift(), system.db.omega, system.db.heading, waves)
    f = slow_drift_force(transfer, waves, t)
    t1, t2 = transfer[0, 0], transfer[0, 1]
    a1, a2 = np.abs(amp[0])
    p1, p2 = np.angle(amp[0])
    expected = (a1**2 * t1 + a2**2 * t2)[None] + (a1 * a2 * (t1 + t2))[None] * \
        np.cos((w[0] - w[1]) * t - (p1 - p2))[:, None]
    np.testing.assert_allclose(f, expected, atol=1e-9 * np.abs(expected).max())
    # the surge QTF diagonal has opposite signs at the two frequencies (0.6 < 0.7 < 0.84)
    assert t1[0] * t2[0] < 0


def test_regular_wave_mean_force_and_offset(system):
    """Regular wave: the mean drift force equals A^2 T (1 %); the springs' mean offset F / k."""
    waves = regular_wave(height=3.0, period=2 * np.pi / 0.96, heading=np.pi / 2)
    t = np.arange(0.0, 2400.0, 0.2)
    sim = system.simulate(waves, t, ramp_duration=200.0, drift_force="newman")
    after = t > 1400.0
    expected = 1.5**2 * _t_of_omega(np.array([0.96]), system.db.n_dof)[0]
    np.testing.assert_allclose(sim.drift_force[after].mean(axis=0), expected, rtol=0.01,
                               atol=1e-9 * np.abs(expected).max())
    # the first-order excitation is stored apart from the drift force
    plain = system.simulate(waves, t, ramp_duration=200.0)
    np.testing.assert_array_equal(plain.excitation_force, sim.excitation_force)
    offset = sim.response.motion[after].mean(axis=0) - plain.response.motion[after].mean(axis=0)
    static = np.linalg.solve(system.connectors.stiffness + system.db.hydrostatic_stiffness, expected)
    for i in (0, 1, 6, 7):          # surge and sway of both bodies: on the springs (T = 100 s)
        assert offset[i] == pytest.approx(static[i], rel=0.02), (i, offset[i], static[i])


def test_irregular_mean_equals_twice_the_spectral_integral(system):
    """Irregular sea: mean of the record = 2 int S(omega) T(omega) d omega (3 %)."""
    duration, dt = 3 * 3600.0, 0.5
    waves = irregular_wave(lambda w: jonswap(w, hs=2.5, tp=9.0), duration=duration, dt=dt,
                           heading=np.pi / 2, seed=3)
    t = np.arange(0.0, 2 * np.pi / waves.d_omega - dt / 2, dt)     # one period of the FFT grid
    transfer = drift_at_components(system.mean_drift(), system.db.omega, system.db.heading, waves)
    f = slow_drift_force(transfer, waves, t)
    w = np.linspace(0.05, 3.0, 6000)
    s = jonswap(w, hs=2.5, tp=9.0)
    grid = drift_at_components(system.mean_drift(), system.db.omega, system.db.heading,
                               WaveComponents(omega=w, heading=np.array([np.pi / 2]),
                                              amplitude=np.zeros((1, w.size)), d_omega=None))[0]
    expected = 2 * np.trapezoid(s[:, None] * grid, w, axis=0)
    for i in (0, 1, 5):
        assert f[:, i].mean() == pytest.approx(expected[i], rel=0.03), i
    np.testing.assert_allclose(mean_drift_force(transfer, waves), f.mean(axis=0),
                               rtol=1e-6, atol=1e-9 * np.abs(expected).max())


def test_fft_record_is_the_double_sum(system):
    """The FFT-built record equals Re sum_ij A_i conj(A_j) (T_i + T_j) / 2 e^(-i(w_i - w_j) t)."""
    waves = irregular_wave(lambda w: jonswap(w, hs=2.5, tp=9.0), duration=600.0, dt=0.5,
                           heading=np.pi / 2, seed=5)
    t = np.arange(0.0, 600.0, 0.5)
    transfer = drift_at_components(system.mean_drift(), system.db.omega, system.db.heading, waves)
    f = slow_drift_force(transfer, waves, t)
    keep = waves.omega > 0
    a, w, tr = waves.amplitude[0, keep], waves.omega[keep], transfer[0, keep][:, [0, 1, 5]]
    pair = a[:, None] * np.conj(a)[None, :]
    qtf = 0.5 * (tr[:, None] + tr[None, :])
    for k in range(0, len(t), 97):
        direct = np.real(np.einsum("ij,ijn->n", pair * np.exp(-1j * (w[:, None] - w[None, :]) * t[k]), qtf))
        np.testing.assert_allclose(f[k, [0, 1, 5]], direct, rtol=1e-9, atol=1e-9 * np.abs(direct).max())


def test_simulation_records_hold_the_drift_force_and_the_offsets(system, tmp_path):
    """The app's run: drift_force and mean_drift_force records, the offset in statistics/mean,
    the excitation record first order only."""
    import h5py

    from simcat.app.simulations import run_simulation
    from simcat.timedomain.case import SeaSpec, SimulationSpec

    sea = SeaSpec(kind="regular", heading=np.pi / 2, height=3.0, period=2 * np.pi / 0.96)
    runs = {}
    for model in ("none", "newman"):
        spec = SimulationSpec(name=f"reg_{model}", sea=sea, duration=2400.0, dt=0.2, ramp=200.0,
                              integrator="linear", drift_force=model)
        run_simulation(system, spec, tmp_path / "results.h5", chunk_steps=5000)
        runs[model] = spec.name
    with h5py.File(tmp_path / "results.h5", "r") as f:
        g, plain = f[f"simulations/{runs['newman']}"], f[f"simulations/{runs['none']}"]
        assert "drift_force" not in plain and g.attrs["drift_force"] == "newman"
        expected = 1.5**2 * _t_of_omega(np.array([0.96]), system.db.n_dof)[0]
        np.testing.assert_allclose(g["mean_drift_force"][()], expected, rtol=0.01,
                                   atol=1e-9 * np.abs(expected).max())
        np.testing.assert_array_equal(g["excitation_force"][()], plain["excitation_force"][()])
        static = np.linalg.solve(system.connectors.stiffness + system.db.hydrostatic_stiffness, expected)
        offset = g["statistics/mean"][:12] - plain["statistics/mean"][:12]
        # the mean over the record after the ramp includes the springs' slow settling (T = 100 s,
        # 20 % critical): within 5 % of the static offset
        for i in (0, 1, 6, 7):
            assert offset[i] == pytest.approx(static[i], rel=0.05), (i, offset[i], static[i])
