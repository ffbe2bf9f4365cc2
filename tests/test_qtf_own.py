"""The difference-frequency QTF from simcat's own BEM (quadratic part, :mod:`simcat.hydro.qtf`).

- a fixed bottom-mounted cylinder against the two-frequency form of MacCamy & Fuchs' field (the
  off-diagonal terms of an analytic first-order field, each factor at its own frequency);
- the diagonal is the mean drift's own operator (1e-6) and T is Hermitian;
- two floating cylinders through the BEM stage (``[hydrodynamics] qtf = {strip}``), the results
  file, ``drift_force = "qtf"``: a Newman-shaped QTF built from the own diagonal gives the
  ``newman`` record (1e-9), and the own QTF's mean is the mean drift's.
"""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest
from test_drift import _bottom_mounted_cylinder, _cylinders_case

from simcat.conventions import wavenumber
from simcat.hydro.drift import drift_operator, mean_drift
from simcat.hydro.drift_reference import cylinder_surface_psi
from simcat.hydro.qtf import qtf_matrix, qtf_operator, strip_pairs

RHO, G = 1025.0, 9.81


def _depth_integrals(k1: float, k2: float, h: float) -> tuple[float, float]:
    """int f1 f2 dz and int f1' f2' dz over [-h, 0], f = cosh k(z+h) / cosh kh."""
    def sinc_h(a: float) -> float:                       # int_0^h cosh(a s) ds = sinh(a h) / a
        return h if abs(a) < 1e-12 else np.sinh(a * h) / a
    c = np.cosh(k1 * h) * np.cosh(k2 * h)
    plus, minus = sinc_h(k1 + k2), sinc_h(k1 - k2)
    return 0.5 * (plus + minus) / c, k1 * k2 * 0.5 * (plus - minus) / c


def _closed_form_qtf(omega: np.ndarray, *, radius: float, depth: float) -> np.ndarray:
    """Surge T(omega_i, omega_j) of the fixed cylinder, waterline and velocity terms:
    T_ij = -(rho g / 4) R int psi_i conj(psi_j) cos + (rho / 4) g^2 / (w_i w_j) R int
    [I1 dpsi_i conj(dpsi_j) / R^2 + I2 psi_i conj(psi_j)] cos (each factor at its frequency;
    at i = j the mean drift of :func:`simcat.hydro.drift_reference.fixed_cylinder_mean_drift`)."""
    theta = np.linspace(0.0, 2 * np.pi, 721)[:-1]
    dth = theta[1] - theta[0]
    k = [float(wavenumber(w, depth, g=G)) for w in omega]
    m_max = int(max(k) * radius + 20)
    fields = [cylinder_surface_psi(kk * radius, theta, terms=m_max) for kk in k]
    T = np.zeros((len(omega), len(omega)), dtype=complex)
    for i in range(len(omega)):
        for j in range(len(omega)):
            (pi, di), (pj, dj) = fields[i], fields[j]
            i1, i2 = _depth_integrals(k[i], k[j], depth)
            wl = -(RHO * G / 4) * radius * np.sum(pi * pj.conj() * np.cos(theta)) * dth
            vel = (RHO / 4) * G ** 2 / (omega[i] * omega[j]) * radius * np.sum(
                (i1 * di * dj.conj() / radius ** 2 + i2 * pi * pj.conj()) * np.cos(theta)) * dth
            T[i, j] = wl + vel
    return T


@pytest.fixture(scope="module")
def bottom_cylinder_qtf():
    omega = np.array([0.6, 1.0, 1.4])
    solver, results, _ = _bottom_mounted_cylinder(1.0, omega)
    common = dict(omega=omega, heading=np.array([0.0]), reference_points=np.zeros((1, 3)), rho=RHO, g=G)
    op = qtf_operator(solver, results, strip=1.0, **common)
    drift = drift_operator(solver, results, control_surface=False, **common)
    return omega, op, drift, solver, results


def test_fixed_cylinder_off_diagonal_matches_maccamy_fuchs(bottom_cylinder_qtf):
    """Every pair of 0.6, 1.0, 1.4 rad/s (kh 0.6-2.0 in 10 m): the surge QTF of the fixed
    cylinder against the closed form, 5 % of the largest |T| (the diagonal's panel error is
    3.7 % on these 1 m panels, test_drift.py). Taking both factors' omega from one frequency
    moves the velocity term by w_i / w_j (up to 2.3 here) and fails."""
    omega, op, *_ = bottom_cylinder_qtf
    T = qtf_matrix(op, np.zeros((1, omega.size, 6)))[0, :, :, 0]
    reference = _closed_form_qtf(omega, radius=5.0, depth=10.0)
    scale = np.abs(reference).max()
    assert np.abs(T - reference).max() <= 0.05 * scale
    off = ~np.eye(omega.size, dtype=bool)
    assert np.abs(reference[off]).min() > 0.05 * scale       # the off-diagonal is not negligible


def test_diagonal_is_the_mean_drift_operator(bottom_cylinder_qtf):
    """B(omega_i, omega_i) is the mean drift's Q, to 1e-6 of its largest entry, and B_ji = B_ij^H
    gives a Hermitian T."""
    omega, op, drift, *_ = bottom_cylinder_qtf
    diag = op.bilinear[:, :, 0]
    scale = np.abs(drift.quadratic).max()
    assert np.abs(diag - drift.quadratic).max() <= 1e-6 * scale
    rng = np.random.default_rng(3)
    motion = rng.normal(size=(1, omega.size, 6)) + 1j * rng.normal(size=(1, omega.size, 6))
    T = qtf_matrix(op, motion)
    np.testing.assert_allclose(T, np.conj(np.swapaxes(T, 1, 2)), rtol=0, atol=1e-12 * np.abs(T).max())
    np.testing.assert_allclose(np.diagonal(T, axis1=1, axis2=2).real.transpose(0, 2, 1),
                               mean_drift(drift, motion), rtol=0, atol=1e-6 * np.abs(T).max())


def _time_domain_qtf(solver, results, omega, motion, i, j, *, samples: int = 256) -> np.ndarray:
    """T(omega_i, omega_j) (6,) by the instantaneous quadratic force of a bichromatic wave of unit
    amplitudes: real fields q(t) = Re(q_i e^(-i w_i t) + q_j e^(-i w_j t)), Pinkster's terms as
    products of them, then the coefficient of e^(-i (w_i - w_j) t) over a common period (the
    frequencies are multiples of 0.4 rad/s, so 2 pi / 0.4 s holds whole periods of all)."""
    from simcat.hydro.drift import _static_quadratic
    from simcat.hydro.qtf import _geometry, _wave_fields

    geo, (owner, arm, centres, normals, areas, wl_mid, n) = _geometry(results[0].body, np.zeros((1, 3)))
    static = _static_quadratic(owner, arm, centres[:, 2], normals, areas, n, rho=RHO, g=G)
    fields = _wave_fields(solver, results, omega, np.array([0.0]), wl_mid, centres)
    t = np.arange(samples) * (2 * np.pi / 0.4) / samples

    def signal(amplitudes):                       # {m: complex array (...)} -> real (t, ...)
        out = 0.0
        for m, a in amplitudes.items():
            out = out + np.real(np.multiply.outer(np.exp(-1j * omega[m] * t), a))
        return out

    amp = {}
    for m in (i, j):
        P, V, W, w = fields[m][0]
        y = np.concatenate([[1.0], motion[m]])
        phi, vel, phi_wl = P @ y, V @ y, W @ y
        xi, xi_wl = geo.xi @ y, geo.xi_wl @ y
        p1 = 1j * w * RHO * phi - RHO * G * xi[:, 2]
        amp[m] = dict(zeta=(1j * w / G) * phi_wl - xi_wl[:, 2], vel=vel, grad_dt=-1j * w * vel, xi=xi,
                      force=-np.einsum("p,pk,p->k", areas, normals, p1),
                      moment=-np.einsum("p,pk,p->k", areas, geo.gen_normal[:, 3:], p1),
                      trans=motion[m][:3], alpha=motion[m][3:6], y=y)
    s = {key: signal({m: amp[m][key] for m in (i, j)}) for key in amp[i]}
    F = -(RHO * G / 2) * np.einsum("w,wi,tw->ti", geo.wl_len, geo.wl_normal, s["zeta"] ** 2)
    F += (RHO / 2) * np.einsum("p,pi,tp->ti", areas, geo.gen_normal, np.sum(s["vel"] ** 2, axis=2))
    F += RHO * np.einsum("p,pi,tp->ti", areas, geo.gen_normal, np.sum(s["xi"] * s["grad_dt"], axis=2))
    F[:, :3] += np.cross(s["alpha"], s["force"])
    F[:, 3:] += np.cross(s["alpha"], s["moment"]) + np.cross(s["trans"], s["force"])
    F += 2 * np.einsum("ta,iac,tc->ti", s["y"], static.real, s["y"])     # V: x^H S x is its mean
    return np.mean(F * np.exp(1j * (omega[i] - omega[j]) * t)[:, None], axis=0)


def test_off_diagonal_with_motions_is_the_instantaneous_quadratic_force(bottom_cylinder_qtf):
    """With arbitrary six-DOF motions at each frequency (all of Pinkster's terms and the
    hydrostatic ones): T_ij of the forms equals the difference-frequency part of the
    instantaneous quadratic force built in the time domain from the same panel fields, for every
    pair, to 1e-9 of the largest |T| (two ways of the same algebra: this checks which factor
    carries which frequency and conjugate, not the panels)."""
    omega, op, _, solver, results = bottom_cylinder_qtf
    rng = np.random.default_rng(11)
    motion = 0.3 * (rng.normal(size=(omega.size, 6)) + 1j * rng.normal(size=(omega.size, 6)))
    T = qtf_matrix(op, motion[None])[0]
    scale = np.abs(T).max()
    for i in range(omega.size):
        for j in range(i):
            reference = _time_domain_qtf(solver, results, omega, motion, i, j)
            np.testing.assert_allclose(T[i, j], reference, rtol=0, atol=1e-9 * scale)


def test_strip_pairs_keep_the_differences_up_to_the_strip():
    omega = np.array([0.3, 0.4, 0.5, 0.7, 1.0])
    ok = strip_pairs(omega, 0.25)
    i, d = np.nonzero(ok)
    diff = omega[i] - omega[i - d]
    assert np.all(diff <= 0.25 + 1e-12) and np.all(i - d >= 0)
    every = {(a, b) for a in range(5) for b in range(a + 1) if omega[a] - omega[b] <= 0.25 + 1e-12}
    assert set(zip(i.tolist(), (i - d).tolist(), strict=True)) == every


# -- through the BEM stage, the results file and the time domain ----------------------------
@pytest.fixture(scope="module")
def two_cylinders_qtf(tmp_path_factory):
    """Two floating cylinders 12 m apart, beam and quartering seas, 4 frequencies, the strip the
    whole square (0.3 rad/s), through the results file."""
    from simcat.app.results.hydro import read_hydrodb, write_hydrodb
    from simcat.hydro.bem import solve_case

    case = _cylinders_case(2.0, [0.8, 0.9, 1.0, 1.1], [-6.0, 6.0], [90.0, 135.0])
    case = dataclasses.replace(case, hydrodynamics=dataclasses.replace(case.hydrodynamics, qtf_strip=0.3))
    db = solve_case(case)

    path = tmp_path_factory.mktemp("qtf") / "db.h5"
    with h5py.File(path, "w") as f:
        write_hydrodb(f, db)
    with h5py.File(path, "r") as f:
        back = read_hydrodb(f)
    return db, back


def test_bem_stage_stores_the_operator_and_its_diagonal_is_the_mean_drift(two_cylinders_qtf):
    from simcat.freqdomain.solve import solve_rao

    db, back = two_cylinders_qtf
    assert back.qtf_operator is not None and back.qtf_operator.strip == 0.3
    np.testing.assert_array_equal(back.qtf_operator.bilinear, db.qtf_operator.bilinear)
    np.testing.assert_allclose(back.qtf_operator.heading, db.heading, rtol=0, atol=1e-12)
    scale = np.abs(db.drift.quadratic).max()
    assert np.abs(db.qtf_operator.bilinear[:, :, 0] - db.drift.quadratic).max() <= 1e-6 * scale
    rao = solve_rao(db)
    T = qtf_matrix(db.qtf_operator, rao.motion)
    assert np.all(np.isfinite(T))                                    # 0.3 rad/s: every pair
    diag = np.diagonal(T, axis1=1, axis2=2).transpose(0, 2, 1)
    # the own QTF's forms are the pressure integration's: without a diagonal its diagonal is
    # rao/mean_drift_pressure (rao/mean_drift takes the control surface where a body has one)
    np.testing.assert_allclose(diag.real, rao.mean_drift_pressure, rtol=0,
                               atol=1e-6 * np.abs(rao.mean_drift_pressure).max())


def test_qtf_diagonal_is_the_mean_drift_the_model_uses(two_cylinders_qtf):
    """Given the design mean drift (rao/mean_drift, here the control surface: the cylinders
    have one), the QTF's diagonal is that mean drift to 1e-6 of its largest value, T stays
    Hermitian, and Newman's error T_ij - (T_ii + T_jj) / 2 is the pressure integration's own to
    1e-9: the shift is Newman's form (d_i + d_j) / 2 of d = rao/mean_drift - rao/mean_drift_pressure."""
    from simcat.freqdomain.solve import solve_rao

    db, _ = two_cylinders_qtf
    rao = solve_rao(db)
    scale = np.abs(rao.mean_drift).max()
    # the two methods differ on these panels (else the check below would not see the shift)
    assert np.abs(rao.mean_drift - rao.mean_drift_pressure).max() > 1e-2 * scale
    plain = qtf_matrix(db.qtf_operator, rao.motion)
    T = qtf_matrix(db.qtf_operator, rao.motion, diagonal=rao.mean_drift)
    diag = np.diagonal(T, axis1=1, axis2=2).transpose(0, 2, 1)
    np.testing.assert_allclose(diag.real, rao.mean_drift, rtol=0, atol=1e-6 * scale)
    assert np.abs(diag.imag).max() <= 1e-9 * scale
    np.testing.assert_allclose(T, np.conj(np.swapaxes(T, 1, 2)), rtol=0, atol=1e-9 * scale)

    def newman_error(q):
        d = np.diagonal(q, axis1=1, axis2=2).real.transpose(0, 2, 1)
        return q - 0.5 * (d[:, :, None, :] + d[:, None, :, :])

    np.testing.assert_allclose(newman_error(T), newman_error(plain), rtol=0, atol=1e-9 * scale)
    with pytest.raises(ValueError, match="shape"):
        qtf_matrix(db.qtf_operator, rao.motion, diagonal=rao.mean_drift[:, :2])


def _system(db):
    from simcat.timedomain.system import CoupledSystem

    n = db.n_dof
    return CoupledSystem(db=db, connectors=None, extra_damping=np.zeros((n, n)), model=None)


def test_newman_shaped_own_qtf_gives_the_newman_record(two_cylinders_qtf):
    """The own QTF's diagonal as Newman's T_ij = (T_ii + T_jj) / 2 over the strip (the whole
    square here): the "qtf" record equals the "newman" record of the same T_ii to 1e-9 of its
    largest value, and the own QTF's record is not Newman's."""
    from simcat.timedomain.drift import drift_at_components, qtf_drift_force, slow_drift_force
    from simcat.waves import irregular_wave, jonswap

    _, db = two_cylinders_qtf
    system = _system(db)
    qtf, omega, heading = system.qtf()
    diag = np.diagonal(qtf, axis1=1, axis2=2).real.transpose(0, 2, 1)       # (nb, nw, n)
    newman_qtf = 0.5 * (diag[:, :, None, :] + diag[:, None, :, :]) + 0j
    t = np.arange(0.0, 1800.0, 0.5)
    waves = irregular_wave(lambda w: jonswap(w, hs=2.0, tp=7.0), duration=1800.0, dt=0.5,
                           heading=np.deg2rad(90.0), seed=4)
    keep = (waves.omega >= 0.8) & (waves.omega <= 1.1)

    waves = dataclasses.replace(waves, amplitude=np.where(keep, waves.amplitude, 0.0))
    newman = slow_drift_force(drift_at_components(diag, omega, heading, waves), waves, t)
    from_qtf = qtf_drift_force(newman_qtf, omega, heading, waves, t)
    np.testing.assert_allclose(from_qtf, newman, rtol=0, atol=1e-9 * np.abs(newman).max())
    own = system.drift_force(waves, t, model="qtf")
    assert np.abs(own - from_qtf).max() > 1e-3 * np.abs(from_qtf).max()      # not Newman's
    # a regular wave on a grid frequency: the own QTF's force is A^2 T_ii, the mean drift the
    # model uses (rao/mean_drift: the control surface here, not rao/mean_drift_pressure),
    # constant in time and equal to the "newman" run's
    from simcat.freqdomain.solve import solve_rao
    from simcat.waves import regular_wave

    regular = regular_wave(height=2.0, period=2 * np.pi / 0.9, heading=np.pi / 2)
    force = system.drift_force(regular, t[:200], model="qtf")
    rao = solve_rao(db)
    expected = rao.mean_drift[0, 1]
    assert np.abs(expected - rao.mean_drift_pressure[0, 1]).max() > 1e-2 * np.abs(expected).max()
    np.testing.assert_allclose(force, np.broadcast_to(expected, force.shape), rtol=0,
                               atol=1e-9 * np.abs(expected).max())
    np.testing.assert_allclose(force, system.drift_force(regular, t[:200], model="newman"), rtol=0,
                               atol=1e-9 * np.abs(expected).max())


def test_12d_writer_round_trips_through_the_reader(two_cylinders_qtf, tmp_path):
    """The own QTF (a strip narrower than the square: NaN outside) written as .12d and read back
    by the reader: same pairs, values to the file's 6 digits (1e-5 of the largest per mode)."""
    from simcat.freqdomain.solve import solve_rao
    from simcat.io.qtf import read_wamit_qtf, write_wamit_qtf

    db, _ = two_cylinders_qtf
    op = dataclasses.replace(db.qtf_operator, strip=0.15)
    T = qtf_matrix(op, solve_rao(db).motion)
    assert np.isnan(T[0, 3, 0, 0]) and np.isfinite(T[0, 2, 1, 0])
    path = write_wamit_qtf(tmp_path / "own.12d", T, omega=op.omega, heading=op.heading, rho=db.rho, g=db.g)
    back = read_wamit_qtf(path, rho=db.rho, g=db.g)
    np.testing.assert_allclose(back.omega, op.omega, rtol=1e-6)
    np.testing.assert_allclose(back.heading, op.heading, atol=1e-6)
    np.testing.assert_array_equal(np.isfinite(back.values), np.isfinite(T))
    ok = np.isfinite(T)
    scale = np.nanmax(np.abs(T), axis=(0, 1, 2))
    assert np.all(np.abs(np.where(ok, back.values - T, 0)) <= 1e-5 * scale + 1e-30)


def test_export_writes_the_own_qtf_with_the_rao_stage_motions(two_cylinders_qtf, tmp_path):
    """simcat export --format wamit of a results file with hydro/qtf_operator and rao/motion
    writes <stem>.12d, whose diagonal is rao/mean_drift (6 digits)."""
    from simcat.app.export import export_results
    from simcat.app.results.hydro import write_hydrodb
    from simcat.app.results.rao import write_rao
    from simcat.freqdomain.solve import solve_rao
    from simcat.io.qtf import read_wamit_qtf

    db, _ = two_cylinders_qtf
    rao = solve_rao(db)
    results = tmp_path / "case" / "results.h5"
    results.parent.mkdir()
    with h5py.File(results, "w") as f:
        write_hydrodb(f, db)
        write_rao(f, rao)
    files = export_results(results, "wamit", tmp_path / "out")
    assert tmp_path / "out" / "case.12d" in files
    back = read_wamit_qtf(tmp_path / "out" / "case.12d", rho=db.rho, g=db.g)
    diag = np.diagonal(back.values, axis1=1, axis2=2).real.transpose(0, 2, 1)
    np.testing.assert_allclose(diag, rao.mean_drift, rtol=0, atol=1e-5 * np.abs(rao.mean_drift).max())


def test_bemio_export_holds_the_qtf_as_wec_sim_reads_it(two_cylinders_qtf, tmp_path):
    """--format bemio: body K's QTFK/Diff<dof> read as WEC-Sim does (reshape(Re + i Im, n, n),
    column-major, omega = 2 pi / PER_i increasing) is T of the first heading; Sum<dof> is
    written (readBEMIOH5 needs it) and zero."""
    from simcat.app.export import export_results
    from simcat.app.results.hydro import write_hydrodb
    from simcat.app.results.rao import write_rao
    from simcat.freqdomain.solve import solve_rao

    db, _ = two_cylinders_qtf
    db = db.replace(added_mass_inf=db.added_mass[-1])   # BEMIO needs one; the case solves no omega = inf
    rao = solve_rao(db)
    results = tmp_path / "case" / "results.h5"
    results.parent.mkdir()
    with h5py.File(results, "w") as f:
        write_hydrodb(f, db)
        write_rao(f, rao)
    T = qtf_matrix(db.qtf_operator, rao.motion, diagonal=rao.mean_drift)[0]   # 90 deg
    (path,) = export_results(results, "bemio", tmp_path / "out")
    nq = len(db.omega)
    with h5py.File(path, "r") as f:
        for body in (1, 2):
            for dof in range(1, 7):
                g = f[f"body{body}/hydro_coeffs/excitation/QTF{body}/Diff{dof}"]
                np.testing.assert_allclose(2 * np.pi / g["PER_i"][()], db.omega, rtol=1e-12)
                np.testing.assert_allclose(g["BETA_i"][()], 90.0)
                F = np.reshape(g["Re_F_ij"][()] + 1j * g["Im_F_ij"][()], (nq, nq), order="F")
                np.testing.assert_allclose(F, T[:, :, 6 * (body - 1) + dof - 1], rtol=0,
                                           atol=1e-12 * np.abs(T).max())
                s = f[f"body{body}/hydro_coeffs/excitation/QTF{body}/Sum{dof}"]
                assert not np.any(s["Re_F_ij"][()]) and not np.any(s["Im_F_ij"][()])
