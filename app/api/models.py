"""Response models that exist only for the OpenAPI document."""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from schemas.report import Report


class ValidationReport(Report):
    """The CLI's JSON report (``md5lint check --format json``) plus the request's verdict."""

    verdict: Literal["valid", "invalid"] = Field(
        description="invalid when any diagnostic is at or above fail_on (never with fail_on=none)")


class RuleSummary(BaseModel):
    code: str
    name: str
    severity: str
    targets: list[str]
    summary: str
    url: str
    docs_url: str


class RuleOption(BaseModel):
    name: str
    type: str
    default: object = None
    description: str


class RuleDetail(RuleSummary):
    kind_severity: dict[str, str]
    explanation: str = Field(description="The rule's documentation (Markdown)")
    options: list[RuleOption]


class Health(BaseModel):
    status: str


class Ready(BaseModel):
    status: str
    executor: str
    running_and_queued: int
    capacity: int


class VersionInfo(BaseModel):
    name: str
    version: str
    rules: int
    python: str
