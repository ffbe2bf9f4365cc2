"""The case loader: every bad input is refused with the file, the key and the value."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from simcat.app.loader import load_case
from simcat.case import with_overrides
from simcat.errors import CaseError

GOOD = """
name = "t"
[environment]
water_depth = 100.0
[hydrodynamics]
omega = [0.5, 1.0]
headings = [180.0]
[[bodies]]
name = "b"
hull = {type = "box", length = 20.0, beam = 10.0, draft = 2.0}
center_of_gravity = [0.0, 0.0, -1.0]
radii_of_gyration = [3.0, 6.0, 6.0]
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent(text))
    return path


def test_good_case_reads(tmp_path):
    case = load_case(write(tmp_path, GOOD))
    assert case.environment.water_depth == 100.0
    assert case.bodies[0].hull.draft == 2.0
    assert [c.members for c in case.configurations] == [("b",)]
    np.testing.assert_allclose(case.bodies[0].reference_point, [0.0, 0.0, -1.0])


@pytest.mark.parametrize(
    ("old", "new", "key", "value"),
    [
        ("draft = 2.0", "draft = -2.0", "bodies[0].hull.draft", "-2.0"),
        ("headings = [180.0]", "headings = [400.0]", "hydrodynamics.headings", "400.0"),
        ("water_depth = 100.0", "water_depth = -5.0", "environment.water_depth", "-5.0"),
        ("water_depth = 100.0", 'water_depth = "deep"', "environment.water_depth", "'deep'"),
        ("[environment]", "[environment]\nwave_height = 2.0", "environment.wave_height", None),
        ('name = "b"', 'name = "b"\ncolour = "red"', "bodies[0].colour", None),
        ("length = 20.0", 'length = "20"', "bodies[0].hull.length", "'20'"),
        ("draft = 2.0", "draft = 200.0", "bodies[0].hull.draft", "200.0"),
        ('type = "box"', 'type = "sphere"', "bodies[0].hull.type", "'sphere'"),
        ("omega = [0.5, 1.0]", "omega = [0.5, -1.0]", "hydrodynamics.omega", None),
        ("radii_of_gyration = [3.0, 6.0, 6.0]", "radii_of_gyration = [3.0, 6.0]",
         "bodies[0].radii_of_gyration", None),
    ],
)
def test_bad_values_name_file_key_value(tmp_path, old, new, key, value):
    assert old in GOOD
    path = write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(CaseError) as err:
        load_case(path)
    message = str(err.value)
    assert str(path) in message
    assert key in message
    if value is not None:
        assert value in message


def test_unknown_top_level_table(tmp_path):
    with pytest.raises(CaseError, match="frobnicate.*not a known table"):
        load_case(write(tmp_path, GOOD + "\n[frobnicate]\nx = 1\n"))


def test_not_toml(tmp_path):
    with pytest.raises(CaseError, match="not valid TOML"):
        load_case(write(tmp_path, GOOD + "\n[[bodies]\n"))


def test_missing_mesh_file(tmp_path):
    text = GOOD.replace('{type = "box", length = 20.0, beam = 10.0, draft = 2.0}',
                        '{type = "mesh", file = "nowhere.gdf"}')
    with pytest.raises(CaseError, match="nowhere.gdf"):
        load_case(write(tmp_path, text))


def test_mass_far_from_displacement_is_refused_unless_said(tmp_path):
    from simcat.hydro.bodies import configuration_bodies

    displaced = 1025.0 * 20 * 10 * 2
    text = GOOD.replace('name = "b"', f'name = "b"\nmass = {1.2 * displaced}')
    with pytest.raises(CaseError, match=r"bodies\[0\]\.mass"):
        configuration_bodies(load_case(write(tmp_path, text)))
    text = text.replace('name = "b"', 'name = "b"\nallow_mass_mismatch = true')
    (body,) = configuration_bodies(load_case(write(tmp_path, text)))
    assert body.mass == pytest.approx(1.2 * displaced)


def test_periods_and_refinement(tmp_path):
    text = GOOD.replace("omega = [0.5, 1.0]", "periods = [10.0, 5.0]\nrefine = [{from = 5.0, to = 7.0, step = 1.0}]")
    case = load_case(write(tmp_path, text))
    # periods 10 and 5 s, refined by periods 5, 6 and 7 s (5 s once; a refinement stays within
    # the band, tests/test_model_sanity.py)
    np.testing.assert_allclose(np.sort(2 * np.pi / case.hydrodynamics.omega), [5.0, 6.0, 7.0, 10.0],
                               rtol=1e-3)


def test_groups_and_configurations(cases_dir):
    case = load_case(cases_dir / "catamaran_tow.toml")
    assert [c.name for c in case.configurations] == ["twin", "single", "catamaran"]
    assert case.configuration("catamaran").members == ("catamaran",)
    with pytest.raises(CaseError, match="no configuration 'quad'"):
        case.configuration("quad")


def test_with_overrides_changes_a_copy_only():
    raw = {"bodies": [{"name": "a", "mass": 1.0}]}
    new = with_overrides(raw, {"bodies[0].mass": 2.0})
    assert new["bodies"][0]["mass"] == 2.0 and raw["bodies"][0]["mass"] == 1.0
    with pytest.raises(KeyError):
        with_overrides(raw, {"bodies[0].colour": "red"})
