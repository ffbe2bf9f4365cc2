"""Case-file inheritance: the top-level ``extends`` key.

A case file may start from another: a top-level ``extends = "other.toml"`` (relative to the
extending file's folder; the parent may extend another in turn, a cycle is an error). It is
resolved when the case is read (:func:`resolve_extends`, called by :func:`simcat.case.read_foundation`):

- a top-level table the child gives (``[mesh]``, ``[check]``, ...) replaces the parent's whole;
- an array of tables the child gives (``[[connectors]]``, ``[[simulations]]``,
  ``[[variants]]``, ...) is appended to the parent's: the parent's entries keep their indices,
  so dotted overrides such as ``connectors[0].bending_stiffness`` still name the parent's;
- ``name`` and ``description`` are never inherited (the name defaults to the child's file stem);
- everything else the parent has comes along, ``[frequency_domain]`` and ``[[variants]]``
  included: they only matter to the frequency-domain stage (each variant then also has the
  child's tables, e.g. its moorings).
- ``set = {"connectors[0].axial_stiffness" = 1.0e13, ...}`` (top level, only in a case that
  ``extends``): dotted keys of the merged case changed after the merge, each naming an entry
  that exists (:func:`with_overrides`, as a variant's ``set``): the way to change one key of an
  inherited array entry, which the child's own ``[[...]]`` entries cannot (they are appended).

:attr:`simcat.case.Case.raw` is the resolved mapping (no ``extends`` key); :attr:`simcat.case.Case.text` (the results
file's ``case_toml``) is the child's text followed by each parent's text under a comment line
naming it. Errors in the resolved tables name the extending file and the key as resolved.
"""

from __future__ import annotations

import copy
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .errors import CaseError

NOT_INHERITED = ("name", "description")
"""Top-level keys a case never takes from the case it extends."""


def resolve_extends(raw: Mapping[str, Any], folder: Path, *, file: str) -> dict[str, Any]:
    """The case ``raw`` with the case files it ``extends`` merged in.

    The child's top-level tables replace the parent's; its arrays of tables (``[[connectors]]``,
    ``[[simulations]]``, ...) are appended to the parent's; ``name`` and ``description`` are
    never inherited; chains are followed. The result has no ``extends`` key; ``raw`` is not
    changed (the result shares nothing with it).

    Parameters
    ----------
    raw : Mapping
        A parsed case file; without ``extends`` a plain copy of it is returned.
    folder : Path
        The folder ``extends`` is relative to (the extending file's folder).
    file : str
        The extending file, named in errors.

    Returns
    -------
    dict

    Raises
    ------
    CaseError
        ``extends`` not a string, naming no readable TOML file, or making a cycle; naming the
        file, the key and the value.
    """
    merged, _ = resolve_extends_with_texts(raw, folder, file=file)
    return merged


def resolve_extends_with_texts(raw: Mapping[str, Any], folder: Path, *,
                               file: str) -> tuple[dict[str, Any], list[tuple[str, str]]]:
    """:func:`resolve_extends`, also returning ``(comment line, text)`` of every parent read,
    nearest first, for the record of :attr:`simcat.case.Case.text`."""
    texts: list[tuple[str, str]] = []
    merged = _resolve(raw, Path(folder), file, (_identity(Path(file)),), texts)
    return merged, texts


def _identity(path: Path) -> Path:
    return path.resolve(strict=False)


def _resolve(raw: Mapping[str, Any], folder: Path, file: str, chain: tuple[Path, ...],
             texts: list[tuple[str, str]]) -> dict[str, Any]:
    if "extends" not in raw:
        return copy.deepcopy(dict(raw))
    value = raw["extends"]
    if not isinstance(value, str) or not value:
        raise CaseError(file, "extends", "must be the path of a case file, relative to this "
                        "file's folder", value)
    parent_path = folder / value
    if _identity(parent_path) in chain:
        names = " -> ".join(str(p) for p in (*chain, _identity(parent_path)))
        raise CaseError(file, "extends", f"makes a cycle of case files: {names}", value)
    try:
        text = parent_path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(file, "extends", f"names no readable case file ({parent_path}: "
                        f"{exc.strerror})", value) from None
    try:
        parent_raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(str(parent_path), "", f"is not valid TOML: {exc} (extended by {file})") from None
    texts.append((f'# ==== {parent_path}: the case file extended by {Path(file).name} '
                  f'(extends = "{value}") ====', text))
    parent = _resolve(parent_raw, parent_path.parent, str(parent_path),
                      (*chain, _identity(parent_path)), texts)
    merged = {k: v for k, v in parent.items() if k not in NOT_INHERITED}
    for key, child_value in raw.items():
        if key in ("extends", "set"):
            continue
        child_value = copy.deepcopy(child_value)
        if isinstance(child_value, list) and isinstance(merged.get(key), list):
            merged[key] = merged[key] + child_value      # arrays of tables: appended
        else:
            merged[key] = child_value                    # tables (and scalars): replaced
    return _apply_set(merged, raw.get("set"), file)


def _apply_set(merged: dict[str, Any], overrides: Any, file: str) -> dict[str, Any]:
    """``merged`` with the child's top-level ``set`` (dotted keys) applied."""
    if overrides is None:
        return merged
    if not isinstance(overrides, Mapping) or not overrides:
        raise CaseError(file, "set", "must be a table of dotted keys of the case and their values",
                        overrides)
    try:
        return with_overrides(merged, overrides)
    except KeyError as exc:
        raise CaseError(file, f"set.{exc.args[0]}", "names no entry of the case it extends",
                        overrides[exc.args[0]]) from None


def with_overrides(raw: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of a parsed case with dotted-key ``overrides`` applied.

    Keys look like ``"connectors[0].joint_stiffness"`` or ``"bodies[1].mass"``; they must name
    an existing entry (else KeyError naming the dotted key). Used by variants, sweeps and a
    child case's ``set``.
    """
    out = copy.deepcopy(dict(raw))
    for dotted, value in overrides.items():
        node: Any = out
        parts = dotted.replace("]", "").replace("[", ".").split(".")
        for j, p in enumerate(parts):
            last = j == len(parts) - 1
            key: Any = int(p) if p.isdigit() else p
            try:
                if last:
                    node[key]  # noqa: B018 - the key must exist
                    node[key] = value
                else:
                    node = node[key]
            except (KeyError, IndexError, TypeError):
                raise KeyError(dotted) from None
    return out


def record_text(text: str, parents: list[tuple[str, str]]) -> str:
    """The child's ``text`` followed by each parent's text under its comment line."""
    out = text
    for line, parent_text in parents:
        if out and not out.endswith("\n"):
            out += "\n"
        out += f"\n{line}\n{parent_text}"
    return out
