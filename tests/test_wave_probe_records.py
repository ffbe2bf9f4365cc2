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
    for k, (name, body) in enumerate(zip(names, bodies)):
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
