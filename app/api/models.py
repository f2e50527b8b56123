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
    running: int = Field(description="validations running in the pool")
    queued: int = Field(description="validations waiting for a worker")
    receiving: int = Field(description="requests whose body is being received")
    in_flight: int = Field(description="admission slots taken (receiving, queued, running, or "
                                       "between those steps)")
    capacity: int = Field(description="admission slots (MAX_CONCURRENT_VALIDATIONS + QUEUE_SIZE)")
    running_and_queued: int = Field(description="running + queued")


class VersionInfo(BaseModel):
    name: str
    version: str
    rules: int
    python: str


_BINARY = {"type": "string", "format": "binary"}
VALIDATE_BODY = {
    "requestBody": {
        "required": True,
        "description": (
            "Either a multipart form with one or more `file` parts (a mesh with its anims; the "
            "response has one entry per file) and an optional `mesh` field naming the mesh, or "
            "the raw bytes of one file (name it with `?filename=` or force its kind with "
            "`?kind=`)."),
        "content": {
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "required": ["file"],
                    "properties": {
                        "file": {"type": "array", "items": _BINARY,
                                 "description": "One or more .md5mesh / .md5anim / .md5camera files"},
                        "mesh": {"type": "string",
                                 "description": "File name of the uploaded md5mesh every anim is "
                                                "checked against (default: automatic pairing)"},
                    },
                },
                "encoding": {"file": {"contentType": "application/octet-stream"}},
            },
            "application/octet-stream": {"schema": _BINARY},
            "text/plain": {"schema": {"type": "string"}},
        },
    }
}
