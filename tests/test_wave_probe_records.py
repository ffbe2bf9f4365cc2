"""Relative wave elevation against a hull point (air gap) in the RAOs, and the probe records of
the time domain (``[[simulations]] wave_probes = true``), on small boxes."""

from __future__ import annotations

import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

from simcat.app.loader import load_case
from simcat.conventions import point_transform
from simcat.errors import CaseError

PAIR = """
name = "tiny_pair"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 0.5
[hydrodynamics]
omega = [0.4, 2.0, 2.9]
headings = [90.0, 150.0]
infinite_frequency = false
[[bodies]]
name = "b1"
hull = {type = "box", length = 4.0, beam = 2.0, draft = 1.0}
position = [0.0, -1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
[[bodies]]
name = "b2"
hull = {type = "box", length = 4.0, beam = 2.0, draft = 1.0}
position = [0.0, 1.3, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
[[configurations]]
name = "pair"
members = ["b1", "b2"]
[[configurations]]
name = "one"
members = ["b1"]
[[wave_probes]]
name = "far"
position = [40.0, 25.0]
relative_to = {body = "b1", point = [1.9, -2.2, 0.6]}
[[wave_probes]]
name = "outside_b1"
position = [0.0, -2.45]
relative_to = {body = "b1", point = [0.0, -2.3, 0.5]}
[[wave_probes]]
name = "on_b2"
position = [1.0, 2.45]
relative_to = {body = "b2", point = [1.0, 2.3, 0.5]}
[[wave_probes]]
name = "plain"
position = [0.0, 0.0]
"""


def _write(tmp: Path, text: str, name: str = "case.toml") -> Path:
    path = tmp / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize(("old", "new", "key"), [
    ('body = "b1", point', 'body = "b9", point', "wave_probes[0].relative_to.body"),
    ("point = [1.9, -2.2, 0.6]", "point = [1.9, -2.2]", "wave_probes[0].relative_to.point"),
    ("point = [1.9, -2.2, 0.6]}", "point = [1.9, -2.2, 0.6], z = 1}", "wave_probes[0].relative_to.z"),
    ('relative_to = {body = "b1", point = [1.9, -2.2, 0.6]}', 'relative_to = "b1"',
     "wave_probes[0].relative_to"),
])
def test_bad_relative_to_is_named(tmp_path, old, new, key):
    with pytest.raises(CaseError) as err:
        load_case(_write(tmp_path, PAIR.replace(old, new)))
    assert key in str(err.value)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    from simcat.app.pipeline import Pipeline
    from simcat.freqdomain.case import FrequencyDomainSpec

    tmp = tmp_path_factory.mktemp("pair")
    case = load_case(_write(tmp, PAIR))
    path = tmp / "results.h5"
    p = Pipeline(case, path)
    run = p.raos(FrequencyDomainSpec(configurations=("pair", "one")))
    return dict(case=case, path=path, run=run, tmp=tmp)


def test_relative_elevation_is_eta_minus_the_point_motion(pair):
    """r = eta - u_z of the body point, u_z computed here independently from the coupled RAOs
    with the 6x6 rigid-body map (u_p = u_b + theta x r); stored with its names and shape; the
    probe without relative_to is not in it; b2's probe is dropped where b2 is not a body."""
    with h5py.File(pair["path"], "r") as f:
        g = f["rao"]
        rel = g["relative_elevation"][()]
        eta = g["wave_elevation"][()]
        motion = g["motion"][()]
        names = [n.decode() for n in g["relative_probe_names"][()]]
        bodies = [n.decode() for n in g["relative_body_names"][()]]
        probes = [n.decode() for n in g["probe_names"][()]]
        points = g["relative_points"][()]
        one = f["configurations/one/rao"]
        names_one = [n.decode() for n in one["relative_probe_names"][()]]
    assert names == ["far", "outside_b1", "on_b2"] and bodies == ["b1", "b1", "b2"]
    assert rel.shape == (2, 3, 3) and np.iscomplexobj(rel)
    assert names_one == ["far", "outside_b1"]
    refs = {"b1": (slice(0, 6), np.array([0.0, -1.3, 0.0])), "b2": (slice(6, 12), np.array([0.0, 1.3, 0.0]))}
    for k, (name, body) in enumerate(zip(names, bodies, strict=True)):
        sl, ref = refs[body]
        u = motion[..., sl] @ point_transform(points[k] - ref).T       # (nb, nw, 6) at the point
        np.testing.assert_allclose(rel[..., k], eta[..., probes.index(name)] - u[..., 2],
                                   rtol=1e-12, atol=1e-12)
    # far from both boxes (47 m) the elevation is the incident wave's to within the scattered
    # and radiated waves, decayed as 1/sqrt(r): < 5% at 0.4 and 2.0 rad/s (at 2.9 rad/s, near
    # the boxes' heave resonance, their radiated wave still makes ~20%)
    k = np.array([0.4, 2.0]) ** 2 / 9.81
    beta = np.deg2rad([90.0, 150.0])[:, None]
    incident = np.exp(1j * k[None, :] * (40.0 * np.cos(beta) + 25.0 * np.sin(beta)))
    assert np.abs(eta[:, :2, probes.index("far")] - incident).max() < 0.05


def test_relative_elevation_vanishes_in_long_waves(pair):
    """Sign check: in waves 10x longer than the boxes (0.4 rad/s, lambda = 385 m) a floating
    box rides the surface like a raft, so the water beside it and the point on its side move
    together and r = eta - u_z -> 0 while |eta| ~ 1 (the opposite sign would give ~2)."""
    with h5py.File(pair["path"], "r") as f:
        rel = f["rao/relative_elevation"][:, 0]          # omega = 0.4 rad/s
        eta = f["rao/wave_elevation"][:, 0]
    assert np.all(np.abs(np.abs(eta[:, 1]) - 1.0) < 0.05)
    assert np.all(np.abs(rel[:, 1:]) < 0.06)


def test_relative_elevation_figure(pair):
    from simcat.freqdomain.figures import plot_relative_elevation

    out = plot_relative_elevation(pair["run"].raos, 0, pair["tmp"] / "rel.png")
    assert out.stat().st_size > 10_000


SINGLE = """
name = "tiny_td"
[environment]
water_depth = "infinite"
[mesh]
panel_size = 0.5
[hydrodynamics]
omega = {start = 0.3, stop = 4.0, num = 38}
headings = [90.0]
[radiation]
accept_below_target = true   # heave 4.97 %, pitch 3.07 % against 2 %: the records follow the RAOs
[[bodies]]
name = "box"
hull = {type = "box", length = 4.0, beam = 2.0, draft = 1.0}
position = [0.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.3]
radii_of_gyration = [0.7, 1.2, 1.2]
extra_damping = {fraction_of_critical = [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]}
[[connectors]]
name = "mooring"
type = "spring"
body = "box"
point = [0.0, 0.0, 0.0]
stiffness = [2.0e3, 2.0e3, 0.0, 0.0, 0.0, 5.0e3]
[[wave_probes]]
name = "beside"
position = [0.5, 1.2]
relative_to = {body = "box", point = [1.5, 1.0, 0.4]}
[[wave_probes]]
name = "away"
position = [6.0, -4.0]
[[simulations]]
name = "regular"
waves = "regular"
height = 2.0
period = 3.141592653589793
heading = 90.0
duration = 300.0
dt = 0.05
ramp = 40.0
wave_probes = true
[[simulations]]
name = "irregular"
waves = "jonswap"
hs = 1.0
tp = 5.0
heading = 90.0
seed = 3
duration = 1800.0
dt = 0.1
ramp = 40.0
wave_probes = true
[[simulations]]
name = "without"
waves = "regular"
height = 2.0
period = 3.141592653589793
heading = 90.0
duration = 20.0
dt = 0.1
ramp = 5.0
"""


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    """A moored 4 m box (roll damped to 5% of critical: potential flow alone leaves its roll
    resonance at 1.6 rad/s nearly undamped) with two probes, RAOs and the three runs."""
    from simcat.app.pipeline import Pipeline

    tmp = tmp_path_factory.mktemp("single")
    case = load_case(_write(tmp, SINGLE))
    path = tmp / "results.h5"
    p = Pipeline(case, path)
    p.raos()
    p.simulate()
    return dict(case=case, path=path, pipeline=p)


def _harmonic(t: np.ndarray, x: np.ndarray, omega: float) -> np.ndarray:
    """Complex amplitude c of x(t) = Re{c exp(-i omega t)} by least squares, per column."""
    a = np.column_stack([np.cos(omega * t), np.sin(omega * t)])
    co = np.linalg.lstsq(a, x, rcond=None)[0]
    return co[0] + 1j * co[1]


def test_probe_records_in_a_regular_wave_are_the_raos(single):
    """Regular beam wave, H = 2 m, omega = 2.0 rad/s (a BEM frequency), after the ramp and
    transient (t >= 150 s): the probe records' amplitude and phase are the rao stage's
    eta/a x a to 1% and 0.6 deg (measured: 7e-5, 0.007 deg; the radiated part uses the
    reciprocal coefficients the fit follows, a 1e-4 change here); the relative record is eta
    minus the simulated point motion, equal to the FD relative RAO of the same system (its
    reciprocal coefficients, those the radiation fit follows) to 1% of the point's motion (the
    time-domain model follows its FD twin to that, as simcat check measures; measured 0.24%),
    and to the rao stage's (the BEM's raw coefficients, whose asymmetric B moves roll ~1% here)
    to 2% (measured 1.07%; validation/wave_probe_records.py prints these)."""
    with h5py.File(single["path"], "r") as f:
        g = f["simulations/regular"]
        t = g["time"][()]
        eta, rel = g["probe_elevation"][()], g["relative_elevation"][()]
        assert [n.decode() for n in g["probe_names"][()]] == ["beside", "away"]
        assert [n.decode() for n in g["relative_probe_names"][()]] == ["beside"]
        r = f["rao"]
        i = int(np.argmin(np.abs(r["omega"][()] - 2.0)))
        h, rr = r["wave_elevation"][0, i], r["relative_elevation"][0, i]
        assert "probe_elevation" not in f["simulations/without"]
    a = 1.0
    tail = t >= 150.0
    c = _harmonic(t[tail], eta[tail], 2.0)
    np.testing.assert_allclose(np.abs(c / (a * h)), 1.0, atol=0.01)
    np.testing.assert_allclose(np.angle(c / h, deg=True), 0.0, atol=0.6)
    cr = _harmonic(t[tail], rel[tail], 2.0)[0]
    u_z = h[0] - rr[0]
    assert abs(cr - a * rr[0]) <= 0.02 * abs(a * u_z)
    system = single["pipeline"].system()
    w, beta = np.array([2.0]), np.array([np.pi / 2])
    x = system.frequency_response(w, beta, reciprocal=True).motion[0, 0]
    u_twin = (x @ point_transform(np.array([1.5, 1.0, 0.4])).T)[2]
    r_twin = system.probe_transfer(w, beta)[0, 0, 0] - u_twin
    assert abs(cr - a * r_twin) <= 0.01 * abs(a * u_twin)
    # during the ramp the records are ramped like the excitation (half cosine over 40 s)
    from simcat.waves import ramp

    early = t < 5.0
    assert np.all(np.abs(eta[early]) <= ramp(t[early], 40.0)[:, None] * np.abs(a * h) * (1 + 1e-9))


def test_probe_record_variance_is_the_spectral_integral(single):
    """JONSWAP Hs = 1 m, Tp = 5 s, 1800 s: the variance of each probe record after the ramp is
    int S |eta/a|^2 d omega (trapezoid on the BEM grid) to 3% (measured 0.03-0.1%: the record is
    one period of the sea's FFT grid, its variance sum a_j^2/2 |H_j|^2 up to the 40 s ramp,
    against a trapezoid of |H|^2 at 0.1 rad/s steps). The relative record's difference from
    the FD synthesis of eta - u_z (the same system's reciprocal RAOs) has an rms <= 3% of the
    point motion's (measured 1.6%; validation/wave_probe_records.py)."""
    from simcat.waves.spectra import jonswap

    with h5py.File(single["path"], "r") as f:
        g = f["simulations/irregular"]
        t = g["time"][()]
        eta, rel = g["probe_elevation"][()], g["relative_elevation"][()]
        omega = f["rao/omega"][()]
        h = f["rao/wave_elevation"][0]
    tail = t >= 40.0
    s = jonswap(omega, hs=1.0, tp=5.0)
    expected = np.trapezoid(s[:, None] * np.abs(h) ** 2, omega, axis=0)
    np.testing.assert_allclose(eta[tail].var(axis=0), expected, rtol=0.03)
    system = single["pipeline"].system()
    spec = next(s for s in single["case"].stages.simulations if s.name == "irregular")
    waves = spec.sea.components(duration=spec.duration, dt=spec.dt)
    motion = system.synthesise(waves, t, reciprocal=True)["motion"]
    u_fd = motion[:, 2] + motion[:, 3] * 1.0 - motion[:, 4] * 1.5        # point (1.5, 1.0)
    settled = t >= 200.0
    err = rel[settled, 0] - (eta[settled, 0] - u_fd[settled])
    assert np.sqrt(np.mean(err**2)) <= 0.03 * u_fd[settled].std()


def test_wave_probes_true_needs_probes(tmp_path):
    text = SINGLE.replace("[[wave_probes]]\nname = \"beside\"", "[[nope]]\nname = \"beside\"")
    text = text.split("[[nope]]")[0] + text.split("position = [6.0, -4.0]\n")[1]
    with pytest.raises(CaseError) as err:
        load_case(_write(tmp_path, text))
    assert "simulations[0].wave_probes" in str(err.value)


def test_wave_probes_refused_with_nonlinear_forces(tmp_path):
    """The records follow the linear system: a run with [[nonlinear_forces]] is refused when
    the case is read (before any solve), naming the file, the simulation's key and value and
    the nonlinear force. Every simulation is on the general path, which such a case needs."""
    text = SINGLE + """
[[nonlinear_forces]]
name = "line"
type = "slack_line"
body = "box"
point = [2.0, 0.0, 0.0]
point_b = [30.0, 0.0, -20.0]
stiffness = 1.0e3
length = 40.0
"""
    text = text.replace("[[simulations]]\n", '[[simulations]]\nintegrator = "general"\n')
    path = _write(tmp_path, text)
    with pytest.raises(CaseError) as err:
        load_case(path)
    message = str(err.value)
    assert message.startswith(f"{path}: simulations[0].wave_probes: simulation 'regular': "), message
    assert "nonlinear_forces[0] 'line'" in message and message.endswith("(got True)"), message
