"""Case-file inheritance (``extends``): replace, append, not-inherited keys, chains, errors, record."""

from __future__ import annotations

import tomllib
from pathlib import Path

import h5py
import pytest
from conftest import CASES

from simcat.app.loader import case_from_dict, load_case
from simcat.app.results.file import update
from simcat.case import resolve_extends
from simcat.errors import CaseError

BASE = '''name = "base_case"
description = "one box, one mooring"

[mesh]
panel_size = 4.0
lid = true

[hydrodynamics]
omega = [0.5, 1.0]
headings = [90.0]

[[bodies]]
name = "box"
hull = {type = "box", length = 20.0, beam = 10.0, draft = 2.0}
position = [0.0, 0.0, 0.0]
center_of_gravity = [0.0, 0.0, -0.5]
radii_of_gyration = [3.0, 6.0, 6.0]

[[connectors]]
name = "spring_a"
type = "spring"
body = "box"
point = [0.0, 0.0, -0.5]
stiffness = [1.0e4, 1.0e4, 0.0, 0.0, 0.0, 1.0e6]
'''

SPRING_B = '''
[[connectors]]
name = "spring_b"
type = "spring"
body = "box"
point = [5.0, 0.0, -0.5]
stiffness = [2.0e4, 2.0e4, 0.0, 0.0, 0.0, 0.0]
'''


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_tables_replaced_arrays_appended_name_not_inherited(tmp_path) -> None:
    _write(tmp_path, "base.toml", BASE)
    child = _write(tmp_path, "child.toml", 'extends = "base.toml"\n\n[mesh]\npanel_size = 5.0\n'
                   + SPRING_B)
    case = load_case(child)
    # [mesh] replaced whole, not merged: the parent's lid = true is gone (default: off)
    assert case.mesh.panel_size == 5.0 and case.mesh.lid is False
    assert case.raw["mesh"] == {"panel_size": 5.0}
    # [hydrodynamics] and [[bodies]] inherited as they are
    assert case.hydrodynamics.omega.tolist() == [0.5, 1.0] and case.body("box").hull.length == 20.0
    # [[connectors]] appended after the parent's
    assert [c.name for c in case.stages.connectors] == ["spring_a", "spring_b"]
    # name and description never inherited
    assert case.name == "child"
    assert "description" not in case.raw and "extends" not in case.raw


def test_chain_and_text_recorded(tmp_path) -> None:
    (tmp_path / "sub").mkdir()
    _write(tmp_path / "sub", "base.toml", BASE)
    middle = _write(tmp_path / "sub", "middle.toml", 'extends = "base.toml"\nname = "middle"\n'
                    + SPRING_B)
    child = _write(tmp_path, "child.toml", 'extends = "sub/middle.toml"   # relative to here\n'
                   'name = "leaf"\n\n[hydrodynamics]\nomega = [0.8]\n')
    case = load_case(child)
    assert case.name == "leaf"
    assert case.hydrodynamics.omega.tolist() == [0.8]
    assert [c.name for c in case.stages.connectors] == ["spring_a", "spring_b"]
    # the child's text, then each parent's (nearest first) under a comment line naming it
    text = case.text
    assert text.startswith(child.read_text())
    i_mid, i_base = text.index(middle.read_text()), text.index(BASE)
    assert len(child.read_text()) < i_mid < i_base
    heads = [ln for ln in text.splitlines() if ln.startswith("# ====")]
    assert len(heads) == 2
    assert "middle.toml" in heads[0] and 'extends = "sub/middle.toml"' in heads[0]
    assert "base.toml" in heads[1] and 'extends = "base.toml"' in heads[1]
    # ... and that is what the results file records
    with update(tmp_path / "results.h5", case_text=case.text):
        pass
    with h5py.File(tmp_path / "results.h5", "r") as f:
        assert f.attrs["case_toml"] == text


def test_case_from_dict_resolves_relative_to_path_and_leaves_raw_alone(tmp_path) -> None:
    _write(tmp_path, "base.toml", BASE)
    raw = tomllib.loads('extends = "base.toml"\n' + SPRING_B)
    case = case_from_dict(raw, path=tmp_path / "not_written.toml")
    assert [c.name for c in case.stages.connectors] == ["spring_a", "spring_b"]
    assert case.name == "not_written"
    assert raw["extends"] == "base.toml" and len(raw["connectors"]) == 1      # input unchanged
    resolved = resolve_extends(raw, tmp_path, file="x.toml")
    resolved["connectors"][0]["name"] = "changed"
    assert raw["connectors"][0]["name"] == "spring_b"                       # nothing shared
    assert resolve_extends({"name": "plain"}, tmp_path, file="x.toml") == {"name": "plain"}


def test_cycle_is_an_error_naming_the_files(tmp_path) -> None:
    a = _write(tmp_path, "a.toml", 'extends = "b.toml"\n')
    _write(tmp_path, "b.toml", 'extends = "a.toml"\n' + BASE)
    with pytest.raises(CaseError, match="cycle") as info:
        load_case(a)
    message = str(info.value)
    assert info.value.key == "extends" and info.value.value == "a.toml"
    assert "a.toml" in message and "b.toml" in message
    itself = _write(tmp_path, "self.toml", 'extends = "./self.toml"\n' + BASE)
    with pytest.raises(CaseError, match="cycle") as info:
        load_case(itself)
    assert "self.toml" in info.value.file


@pytest.mark.parametrize(("value", "match"), [
    ('"missing.toml"', "no readable case file"),
    ("3", "must be the path"),
    ('["base.toml"]', "must be the path"),
])
def test_bad_extends_names_file_key_and_value(tmp_path, value: str, match: str) -> None:
    _write(tmp_path, "base.toml", BASE)
    child = _write(tmp_path, "child.toml", f"extends = {value}\n")
    with pytest.raises(CaseError, match=match) as info:
        load_case(child)
    assert info.value.file == str(child) and info.value.key == "extends"
    assert info.value.value == tomllib.loads(f"v = {value}")["v"]
    assert "child.toml: extends:" in str(info.value)


def test_parent_not_toml_names_the_parent(tmp_path) -> None:
    _write(tmp_path, "base.toml", "this is = = not toml\n")
    child = _write(tmp_path, "child.toml", 'extends = "base.toml"\n')
    with pytest.raises(CaseError, match="not valid TOML") as info:
        load_case(child)
    assert info.value.file == str(tmp_path / "base.toml") and "child.toml" in str(info.value)


def test_inherited_variants_keep_naming_the_beams() -> None:
    """twin_barges_beams_timedomain inherits the parent's [[variants]]: the moorings are
    appended, so each variant's dotted keys still name the beams, and its case has the moorings."""
    case = load_case(CASES / "twin_barges_beams_timedomain.toml")
    variants = {v.name: v for v in case.stages.variants}
    assert set(variants) == {"rigid", "hinged_EI_1e18", "hinged_EI_1e16"}
    for v in variants.values():
        assert [c.name for c in v.case.stages.connectors] == ["beam_aft", "beam_fore",
                                                                 "mooring1", "mooring2"]
    rigid = variants["rigid"].case.raw["connectors"]
    assert [c["joints"][0]["rotational_stiffness"][0] for c in rigid[:2]] == [1.0e12, 1.0e12]
    assert variants["hinged_EI_1e16"].case.raw["connectors"][1]["bending_stiffness"] == 1.0e16


def test_set_changes_inherited_entries_after_the_merge(tmp_path) -> None:
    """A child's top-level ``set`` changes one key of an inherited array entry (which its own
    ``[[connectors]]`` could only append to) and of its own appended entry, nothing else."""
    _write(tmp_path, "base.toml", BASE)
    child = _write(tmp_path, "child.toml", 'extends = "base.toml"\n'
                   'set = {"connectors[0].stiffness" = [3.0e4, 3.0e4, 0.0, 0.0, 0.0, 2.0e6], '
                   '"connectors[1].point" = [6.0, 0.0, -0.5], "mesh.panel_size" = 2.5}\n'
                   + SPRING_B)
    case = load_case(child)
    a, b = case.raw["connectors"]
    assert a["stiffness"] == [3.0e4, 3.0e4, 0.0, 0.0, 0.0, 2.0e6] and a["name"] == "spring_a"
    assert b["point"] == [6.0, 0.0, -0.5] and b["stiffness"][0] == 2.0e4
    assert case.mesh.panel_size == 2.5 and case.mesh.lid is True      # [mesh] itself inherited
    assert "set" not in case.raw
    parent = load_case(tmp_path / "base.toml")
    assert parent.raw["connectors"][0]["stiffness"][0] == 1.0e4        # the parent unchanged


@pytest.mark.parametrize(("head", "key", "match"), [
    ('extends = "base.toml"\nset = {"connectors[4].stiffness" = 1.0}\n',
     "set.connectors[4].stiffness", "names no entry"),
    ('extends = "base.toml"\nset = {"mesh.panel_sise" = 1.0}\n', "set.mesh.panel_sise",
     "names no entry"),
    ('extends = "base.toml"\nset = 3\n', "set", "must be a table"),
    ('set = {"mesh.panel_size" = 1.0}\n', "set", "not a known table"),   # no extends: no set
])
def test_bad_set_names_file_key_and_value(tmp_path, head: str, key: str, match: str) -> None:
    _write(tmp_path, "base.toml", BASE)
    child = _write(tmp_path, "child.toml", head + ("" if "extends" in head else BASE))
    with pytest.raises(CaseError, match=match) as info:
        load_case(child)
    assert info.value.file == str(child) and info.value.key == key
    assert f"child.toml: {key}:" in str(info.value)
    given = tomllib.loads(head)["set"]
    if "extends" in head:      # the unknown top-level key (no extends) is named without its value
        assert info.value.value == (given[key[4:]] if key.startswith("set.") else given)


def test_beams_timedomain_case_sets_its_beams_softer() -> None:
    """The shipped time-domain case changes only the beams' section stiffness of its parent."""
    case = load_case(CASES / "twin_barges_beams_timedomain.toml")
    parent = load_case(CASES / "twin_barges_beams.toml")
    for child_beam, parent_beam in zip(case.raw["connectors"][:2], parent.raw["connectors"],
                                       strict=True):
        assert child_beam["axial_stiffness"] == parent_beam["axial_stiffness"] / 100
        for key in ("bending_stiffness", "torsional_stiffness"):
            assert child_beam[key] == parent_beam[key] / 100
        rest = {k: v for k, v in child_beam.items() if not k.endswith("_stiffness")}
        assert rest == {k: v for k, v in parent_beam.items() if not k.endswith("_stiffness")}
