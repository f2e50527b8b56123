"""LintConfig: which rules run, at which severity, with which options.

Selectors are full codes (MD403), code prefixes (MD4, MD), rule names
(weight-joint-out-of-range) or ALL.
"""
from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from schemas.report import Severity


class LintConfig(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    select: tuple[str, ...] = ("ALL",)
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    severity: dict[str, Severity] = Field(default_factory=dict)   # selector -> level
    options: dict[str, dict[str, Any]] = Field(default_factory=dict)  # rule name or code -> options
