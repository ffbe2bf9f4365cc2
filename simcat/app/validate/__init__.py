"""``simcat validate``: the registered validation cases and their report (docs/validation.md)."""

from __future__ import annotations

from . import closed_forms, codes, drift_lid, modes, seed, timedomain, twin_beams  # noqa: F401  (they register their cases)
from .core import REGISTRY, Case, CaseResult, Check, Outcome, SkippedError, register, run_validation

__all__ = ["REGISTRY", "Case", "CaseResult", "Check", "Outcome", "SkippedError", "register", "run_validation"]
