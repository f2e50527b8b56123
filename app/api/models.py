"""Response models that exist only for the OpenAPI document."""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from schemas.report import Report


class ValidationReport(Report):
    """The CLI's JSON report (``md5lint check --format json``) plus the request's verdict."""

    verdict: Literal["valid", "invalid"] = Field(
        description="invalid when any diagnostic is at or above fail_on (never with fail_on=none)")


class RuleOption(BaseModel):
    name: str
    default: object = None
    description: str


class RuleDetail(BaseModel):
    """A rule as ``md5lint rule CODE --format json`` prints it, plus this service's docs page."""

    code: str
    name: str
    severity: str
    kind_severity: dict[str, str]
    targets: list[str]
    summary: str
    url: str = Field(description="The rule's entry in the project's RULES.md")
    options: list[RuleOption]
    doc: str = Field(description="The rule's documentation (Markdown)")
    docs_url: str = Field(description="The rule's HTML page on this server")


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
