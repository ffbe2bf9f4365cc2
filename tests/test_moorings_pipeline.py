"""``[[moorings]]`` through the pipeline: a small moored pair of boxes (BEM, RAOs with the
lines' linearised stiffness, a short general-path run with MoorDyn), and the fast path's
refusal."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from simcat.app.cli import main

pytest.importorskip("moordyn")

CASE = """
name = "moored_pair"
[environment]
water_depth = 60.0
[mesh]
panel_size = 2.5
[hydrodynamics]
omega = {start = 0.3, stop = 1.8, num = 10}
headings = [90.0]
[[bodies]]
name = "a"
hull = {type = "box", length = 20.0, beam = 8.0, draft = 2.0}
position = [0.0, -7.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [2.6, 6.0, 6.2]
[[bodies]]
name = "b"
hull = {type = "box", length = 20.0, beam = 8.0, draft = 2.0}
position = [0.0, 7.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [2.6, 6.0, 6.2]
[radiation]
accept_below_target = true
[frequency_domain]
figures = false
LINES
[[simulations]]
name = "regular"
waves = "regular"
height = 1.0
period = 8.0
heading = 90.0
duration = 60.0
dt = 0.2
ramp = 20.0
integrator = "INTEGRATOR"
"""

LINE = """
[[moorings]]
name = "{name}"
type = "line"
anchor = [{ax}, {y}, -60.0]
body = "{body}"
point = [{fx}, {y}, -1.0]
length = 190.0
segments = 15
line_type = {{diameter = 0.06, mass_per_length = 60.0, ea = 3.0e8}}
"""

HAWSER = """
[[moorings]]
name = "hawser"
type = "hawser"
body = "a"
point = [0.0, -3.0, 1.0]
body_b = "b"
point_b = [0.0, 3.0, 1.0]
length = 6.5
segments = 4
line_type = {diameter = 0.05, mass_per_length = 2.0, ea = 2.0e7}
"""


def _case(tmp_path, integrator: str = "general") -> str:
    lines = "".join(LINE.format(name=f"{body}_{end}", body=body, y=y, ax=s * 190.0, fx=s * 10.0)
                    for body, y in (("a", -7.0), ("b", 7.0)) for end, s in (("fwd", 1), ("aft", -1)))
    text = CASE.replace("LINES", lines + HAWSER).replace("INTEGRATOR", integrator)
    path = tmp_path / "moored_pair.toml"
    path.write_text(text)
    return str(path)


def test_fast_path_refuses_moorings_by_name(tmp_path, capsys) -> None:
    assert main(["--quiet", "simulate", _case(tmp_path, "linear"), "--out", str(tmp_path / "o")]) != 0
    err = capsys.readouterr().err
    assert "moored_pair.toml" in err and "simulations[0].integrator" in err
    assert "'linear'" in err and "[[moorings]]" in err


@pytest.mark.slow
def test_moored_pair_runs_through_the_pipeline(tmp_path) -> None:
    """The RAOs carry the lines' stiffness (the stored moorings/stiffness added to K); the run
    records five fairlead tensions, near the catenary's pretension after the start."""
    case, out = _case(tmp_path), tmp_path / "out"
    assert main(["--quiet", "run", case, "--out", str(out), "--no-figures"]) == 0
    with h5py.File(out / "results.h5", "r") as f:
        k = np.asarray(f["moorings/stiffness"])
        offset = np.asarray(f["moorings/offset"])
        assert k[0, 0] > 0 and k[6, 6] > 0           # surge of each box
        assert offset[2] < 0 and offset[8] < 0        # the chains pull them down
        tension = np.asarray(f["simulations/regular/element_force"])
        names = [n.decode() for n in f["simulations/regular/element_names"][()]]
    assert names == ["a_fwd", "a_aft", "b_fwd", "b_aft", "hawser"]
    assert tension.shape[1] == 5 and np.all(tension[1:] > 0)


@pytest.mark.slow
def test_check_runs_the_lines_against_the_rao_with_their_stiffness(tmp_path) -> None:
    """``simcat check`` on the moored pair: its frequency domain is the system with the stored
    moorings/stiffness added to K (and nothing else changed), its time domain MoorDyn's lines
    from the stored equilibrium (the element's start); the table holds the regular rows."""
    from simcat.app.loader import load_case
    from simcat.app.moorings import moored_check
    from simcat.app.pipeline import Pipeline

    path = _case(tmp_path)
    text = open(path).read() + ("\n[check]\nheading = 90.0\nperiods = [8.0]\nregular_duration = 200.0\n"
                                "ramp = 50.0\ndt = 0.2\nwave_height = 0.5\n")
    open(path, "w").write(text)
    p = Pipeline(load_case(path), tmp_path / "out" / "results.h5")
    fd, element = moored_check(p)
    system = p.system()
    with h5py.File(p.path, "r") as f:
        k = np.asarray(f["moorings/stiffness"])
        offset = np.asarray(f["moorings/offset"])
    np.testing.assert_allclose(fd.model.stiffness, system.model.stiffness + k, rtol=1e-12, atol=1e-6)
    np.testing.assert_array_equal(fd.model.mass, system.model.mass)
    np.testing.assert_allclose(element.settle(), offset, rtol=0, atol=0)
    element.close()
    passed, table = p.check()
    assert "regular T=" in table and "a.heave:amplitude" in table
