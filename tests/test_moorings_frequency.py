"""The lines' dynamic stiffness and damping in the frequency domain
(:mod:`simcat.timedomain.mooring_dynamics`): the low-frequency limit, passivity, the map to the
DOFs, and ``simcat check`` with catenary chains within its tolerance."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
from test_moorings import _db
from test_moorings_statics import _bar, _moored_synthetic
from timedomain_synthetic import OMEGA

from simcat.post.check import regular_checks
from simcat.timedomain.case import CheckSpec
from simcat.timedomain.mooring_dynamics import LineImpedance, line_impedance, passive
from simcat.timedomain.mooring_system import build_systems, linearised_stiffness, moored_elements
from simcat.timedomain.system import coupled_system

pytest.importorskip("moordyn")

RHO, G = 1025.0, 9.81


def test_taut_bars_low_frequency_limit_is_k_lin_and_passive() -> None:
    """Two taut weightless bars (elastic, EA/L each) along x on a fairlead 5 m below the
    reference point, driven at 0.05 and 0.1 rad/s: K_dyn equals K_lin of the closed form
    (2 EA/L in surge, and the lever arm's and the pretension's terms in pitch) to 1 % of
    its largest entry of each kind, the bars being massless there (their inertia is
    m L omega^2 ~ 1e-5 of EA/L); B_dyn >= 0 (the internal damping, positive)."""
    ea, length, span = 1e8, 99.0, 100.0
    lines = (_bar("fwd", [span, 0, -5.0], [0, 0, -5.0], length, ea),
             _bar("aft", [-span, 0, -5.0], [0, 0, -5.0], length, ea))
    systems = build_systems(lines, _db(), water_depth=100.0, rho=RHO, g=G)
    offset = np.zeros(6)
    imp = line_impedance(systems, offset, np.array([0.05, 0.1]))
    k_lin = linearised_stiffness(systems, offset)
    assert k_lin[0, 0] == pytest.approx(2 * ea / length, rel=1e-6)
    for k in imp.stiffness:
        np.testing.assert_allclose(k[:3, :3], k_lin[:3, :3], atol=1e-2 * k_lin[0, 0])
        np.testing.assert_allclose(k[3:, :], k_lin[3:, :], atol=1e-2 * np.abs(k_lin[3:, :]).max())
    sym = 0.5 * (imp.damping + np.swapaxes(imp.damping, 1, 2))
    assert np.linalg.eigvalsh(sym).min() >= -1e-9 * np.abs(sym).max()
    assert imp.damping[0, 0, 0] > 0


def test_passive_projection_and_interpolation() -> None:
    """:func:`passive` keeps a positive semi-definite B as it is, zeroes a negative eigenvalue
    of the symmetric part and keeps the antisymmetric part; :meth:`LineImpedance.at` is linear
    between the grid's frequencies and held outside."""
    b = np.array([[[2.0, 0.5], [0.5, 1.0]], [[1.0, 0.0], [0.0, -0.2]]])
    b[1] += np.array([[0.0, 0.3], [-0.3, 0.0]])
    out = passive(b)
    np.testing.assert_allclose(out[0], b[0], atol=1e-14)
    np.testing.assert_allclose(out[1], [[1.0, 0.3], [-0.3, 0.0]], atol=1e-14)
    k = np.array([np.eye(2), 3 * np.eye(2)])
    imp = LineImpedance(omega=np.array([1.0, 2.0]), stiffness=k, damping=out)
    kk, bb = imp.at(np.array([0.5, 1.5, 3.0]))
    np.testing.assert_allclose(kk[:, 0, 0], [1.0, 2.0, 3.0])
    np.testing.assert_allclose(bb[1], 0.5 * (out[0] + out[1]))
    z = imp.impedance(np.array([1.5]), without=np.eye(2))
    np.testing.assert_allclose(z[0], np.eye(2) - 1j * 1.5 * 0.5 * (out[0] + out[1]))


@pytest.mark.slow
def test_check_with_catenary_chains_passes_with_their_dynamics() -> None:
    """The synthetic pair on four catenary chains (150 kg/m, 330-340 m in 100 m of water),
    beam sea of 0.5 m at 9.24 s: the time domain (MoorDyn's lines) against the RAO with the
    lines' dynamic stiffness and damping, every line within the check's tolerances (1 %,
    2 deg; measured +0.10 % on b2.surge, the largest); against the RAO with the static K_lin
    alone, b2.surge misses by more than 1 % (measured -1.30 %). The chains' surge stiffness
    at 9.24 s is below half their static one (their inertia); their damping positive at
    every frequency."""
    system, lines, case = _moored_synthetic()
    element = moored_elements(case, system, lines)
    imp = line_impedance(element.systems, element.offset, OMEGA)
    sym = 0.5 * (imp.damping + np.swapaxes(imp.damping, 1, 2))
    assert np.linalg.eigvalsh(sym).min() >= -1e-9 * np.abs(sym).max()
    w = float(OMEGA[np.argmin(np.abs(OMEGA - 2 * np.pi / 9.0))])
    k_w = imp.at(np.array([w]))[0][0]
    assert k_w[0, 0] < 0.5 * element.stiffness[0, 0]
    conn = copy.copy(system.connectors)
    conn.stiffness = conn.stiffness + element.stiffness
    static = coupled_system(system.db, conn, system.extra_damping, system.radiation)
    fd = dataclasses.replace(static, line_impedance=imp, line_static=element.stiffness)
    spec = CheckSpec(heading=np.pi / 2, periods=np.array([9.0]), dt=0.1, regular_duration=450.0,
                     wave_height=0.5)
    rows = regular_checks(system, spec, elements=element, fd_system=fd)
    assert len(rows) > 20 and all(r.passed for r in rows), [r for r in rows if not r.passed]
    j = system.dof_names.index("b2.surge")
    td = next(r.time_domain for r in rows if r.quantity == "b2.surge:amplitude")
    quasi = abs(static.frequency_response(np.array([w]), np.array([np.pi / 2]),
                                          reciprocal=True).motion[0, 0, j])
    assert abs(td / quasi - 1) > 0.01


@pytest.mark.slow
def test_moored_pair_raos_take_the_stored_line_dynamics(tmp_path, monkeypatch) -> None:
    """The moored pair of tests/test_moorings_pipeline.py through the frequency-domain stage:
    ``mooring_dynamics/`` holds K_dyn, B_dyn on the database's frequencies (B_dyn >= 0); the
    stored RAOs are the solve with K_lin in the connectors and K_dyn - K_lin - i omega B_dyn
    beside it (to 1e-10), not those of K_lin alone (they differ by more than 1e-4 in the
    boxes' sway); a second pipeline reuses the stored dynamics (MoorDyn not driven again)."""
    import h5py
    from test_moorings_pipeline import _case

    import simcat.app.moorings as app_moorings
    from simcat.app.loader import load_case
    from simcat.app.pipeline import Pipeline
    from simcat.freqdomain import extra_damping, solve_rao

    path = _case(tmp_path)
    out = tmp_path / "out" / "results.h5"
    p = Pipeline(load_case(path), out)
    run = p.raos()
    db = p.database(p.main)
    with h5py.File(out, "r") as f:
        omega = np.asarray(f["mooring_dynamics/omega"])
        k_dyn = np.asarray(f["mooring_dynamics/stiffness"])
        b_dyn = np.asarray(f["mooring_dynamics/damping"])
        k_lin = np.asarray(f["moorings/stiffness"])
    np.testing.assert_array_equal(omega, db.omega)
    assert np.linalg.eigvalsh(0.5 * (b_dyn + np.swapaxes(b_dyn, 1, 2))).min() >= -1e-9 * np.abs(b_dyn).max()
    conn = app_moorings.with_mooring_stiffness(p.connectors(p.main), k_lin, tuple(db.dof_names))
    excess = k_dyn - k_lin - 1j * omega[:, None, None] * b_dyn
    b_v = extra_damping(p.case, db, conn)
    ref = solve_rao(db, conn, extra_damping=b_v, extra_impedance=excess).motion
    quasi = solve_rao(db, conn, extra_damping=b_v).motion
    got = run.raos[p.main].motion
    np.testing.assert_allclose(got, ref, rtol=1e-10, atol=1e-12 * np.abs(ref).max())
    sway = [db.dof_names.index(d) for d in ("a.sway", "b.sway")]
    assert np.abs(got[..., sway] - quasi[..., sway]).max() > 1e-4 * np.abs(quasi[..., sway]).max()

    def refuse(*args, **kwargs):
        raise AssertionError("the stored dynamics should be reused")

    monkeypatch.setattr(app_moorings, "line_impedance", refuse)
    again = app_moorings.mooring_impedance(Pipeline(load_case(path), out))
    assert again is not None
    np.testing.assert_array_equal(again.stiffness, k_dyn)


def test_line_amplitude_refused_by_key_and_value(tmp_path) -> None:
    """``[frequency_domain] line_amplitude`` must be positive: refused on load in one line
    naming the file, the dotted key and the value."""
    from test_moorings_pipeline import _case

    from simcat.app.loader import load_case
    from simcat.errors import CaseError

    path = _case(tmp_path)
    text = open(path).read().replace("figures = false\n", "figures = false\nline_amplitude = -0.1\n")
    open(path, "w").write(text)
    with pytest.raises(CaseError) as err:
        load_case(path)
    msg = str(err.value)
    assert "moored_pair.toml" in msg and "frequency_domain.line_amplitude" in msg and "-0.1" in msg


def test_line_dynamics_false_keeps_k_lin_alone(tmp_path, monkeypatch) -> None:
    """``line_dynamics = false``: no MoorDyn drive, no dynamics (the RAOs' moorings key is the
    statics' own); the default takes them, at ``line_amplitude`` (0.1 m)."""
    from test_moorings_pipeline import _case

    import simcat.app.moorings as app_moorings
    from simcat.app.loader import load_case

    path = _case(tmp_path)
    text = open(path).read().replace("figures = false\n", "figures = false\nline_dynamics = false\n")
    open(path, "w").write(text)
    case = load_case(path)
    assert case.stages.frequency_domain.line_dynamics is False
    p = type("P", (), {"case": case})()
    monkeypatch.setattr(app_moorings, "mooring_statics", lambda p, c=None: (np.zeros(12), np.eye(12)))
    monkeypatch.setattr(app_moorings, "moorings_key", lambda p: "statics-key")
    monkeypatch.setattr(app_moorings, "line_impedance", lambda *a, **k: pytest.fail("driven"))
    assert app_moorings.mooring_impedance(p) is None
    assert app_moorings.mooring_dynamics_key(p) == "statics-key"
    other = tmp_path / "default"
    other.mkdir()
    default = load_case(_case(other))
    assert app_moorings.line_dynamics(type("P", (), {"case": default})()) == (True, 0.1)


def test_coupled_body_and_coupled_point_give_the_same_dynamics(tmp_path) -> None:
    """The same chain (tests/test_moorings.py's user file: 450 m, 40 segments, fairlead 5 m
    under the reference point) as a user's file on a coupled body (six drives) and as simcat's
    line on a coupled point (three drives). The body's moments from its translations are
    r x its forces (r the fairlead's arm, 0, 0, -5 m), to 1 % of the block's largest entry
    (MoorDyn's body and the map to the DOFs); at 0.3 rad/s the two systems' K_dyn and B_dyn
    of the translations agree to 5 % of the block's largest entry (measured about 2 %; at
    0.6 rad/s they differ by up to 7 %, the two files' lines not the same discretisation in
    time: dtM 2 ms against 2.2 ms, and MoorDyn's default static solve in the user's)."""
    from test_moorings import USER_FILE, _line

    from simcat.conventions import point_transform
    from simcat.timedomain.moorings import MooringSpec

    path = tmp_path / "lines.txt"
    path.write_text(USER_FILE)
    user = build_systems((MooringSpec(name="u", kind="file", file=path, bodies=("b",)),), _db(),
                         water_depth=100.0, rho=RHO, g=G)
    ours = build_systems((_line("l1", [400.0, 0, -100.0], [0, 0, -5.0], 450.0),), _db(),
                         water_depth=100.0, rho=RHO, g=G)
    omega = np.array([0.3, 0.6])
    a = line_impedance(user, np.zeros(6), omega)
    arm = -point_transform(np.array([0.0, 0.0, -5.0]))[:3, 3:]        # [r]x: u = u_0 - r x theta
    for m in (a.stiffness, a.damping):
        np.testing.assert_allclose(m[:, 3:, :3], np.einsum("ij,wjk->wik", arm, m[:, :3, :3]),
                                   atol=0.01 * np.abs(m[:, 3:, :3]).max())
    b = line_impedance(ours, np.zeros(6), omega)
    for m_a, m_b in ((a.stiffness, b.stiffness), (a.damping, b.damping)):
        np.testing.assert_allclose(m_a[0, :3, :3], m_b[0, :3, :3], atol=0.05 * np.abs(m_b[0, :3, :3]).max())
