"""RFC 9457 ``application/problem+json`` for every request-level error.

Routes raise :class:`Problem`; the handlers below also turn Starlette's HTTP errors, FastAPI's
validation errors and any unexpected exception into problem documents, so no response ever
carries a traceback.
"""
from __future__ import annotations

import logging
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

log = logging.getLogger("md5lint.api")

PROBLEM_TYPE = "application/problem+json"

# Stable problem type URIs (relative references, resolved against the service's own URL).
TYPES: dict[int, str] = {
    400: "/problems/bad-request",
    401: "/problems/unauthorized",
    404: "/problems/not-found",
    405: "/problems/method-not-allowed",
    408: "/problems/request-timeout",
    413: "/problems/payload-too-large",
    414: "/problems/uri-too-long",
    415: "/problems/unsupported-media-type",
    422: "/problems/invalid-parameters",
    500: "/problems/internal-error",
    503: "/problems/unavailable",
}
BUDGET_EXCEEDED = "/problems/budget-exceeded"     # 422: a validation went over a budget


class BodyAborted(Exception):
    """Raised by the body-limit middleware's ``receive()`` inside the app (app/api/limits.py);
    the middleware answers (413 or 408), not the app."""


class ProblemDoc(BaseModel):
    """An RFC 9457 problem details object (OpenAPI schema for error responses)."""

    model_config = ConfigDict(extra="allow")

    type: str = Field("about:blank", description="URI reference identifying the problem type")
    title: str = Field(description="Short summary of the problem type")
    status: int = Field(description="HTTP status code")
    detail: str | None = Field(None, description="Explanation specific to this occurrence")
    instance: str | None = Field(None, description="The request path")


class Problem(Exception):
    """Raise from a route to answer with a problem document."""

    def __init__(self, status: int, detail: str | None = None, *, title: str | None = None,
                 headers: dict[str, str] | None = None, **extra: Any):
        super().__init__(detail or "")
        self.status = status
        self.detail = detail
        self.title = title
        self.headers = headers or {}
        self.extra = extra


def problem_body(status: int, detail: str | None = None, *, title: str | None = None,
                 instance: str | None = None, **extra: Any) -> dict[str, Any]:
    try:
        default_title = HTTPStatus(status).phrase
    except ValueError:
        default_title = "Error"
    body: dict[str, Any] = {"type": TYPES.get(status, "about:blank"),
                            "title": title or default_title, "status": status}
    if detail:
        body["detail"] = detail
    if instance:
        body["instance"] = instance
    body.update(extra)
    return body


def problem_response(status: int, detail: str | None = None, *, title: str | None = None,
                     instance: str | None = None, headers: dict[str, str] | None = None,
                     **extra: Any) -> JSONResponse:
    return JSONResponse(problem_body(status, detail, title=title, instance=instance, **extra),
                        status_code=status, headers=headers, media_type=PROBLEM_TYPE)


def _loc(loc: tuple | list) -> str:
    parts = [str(p) for p in loc]
    if parts and parts[0] in ("query", "path", "body", "header"):
        return f"{parts[0]} parameter {'.'.join(parts[1:])}" if len(parts) > 1 else parts[0]
    return ".".join(parts)


async def _problem_handler(request: Request, exc: Problem) -> JSONResponse:
    return problem_response(exc.status, exc.detail, title=exc.title, instance=request.url.path,
                            headers=exc.headers, **exc.extra)


async def _http_handler(request: Request, exc: StarletteHTTPException) -> JSONResponse:
    detail = exc.detail if isinstance(exc.detail, str) else None
    if exc.status_code == 404 and detail == "Not Found":
        detail = f"no such resource: {request.url.path}"
    headers = dict(exc.headers or {})
    return problem_response(exc.status_code, detail, instance=request.url.path, headers=headers)


async def _validation_handler(request: Request, exc: RequestValidationError) -> JSONResponse:
    errors = []
    for e in exc.errors():
        errors.append({"location": _loc(e.get("loc", ())), "message": e.get("msg", "invalid")})
    detail = "; ".join(f"{e['location']}: {e['message']}" for e in errors) or "invalid request"
    return problem_response(422, detail, instance=request.url.path, errors=errors)


async def _unexpected_handler(request: Request, exc: Exception) -> JSONResponse:
    if isinstance(exc, BodyAborted):      # not an error of ours; the middleware answers it
        return problem_response(400, instance=request.url.path)
    log.exception("unhandled error on %s %s", request.method, request.url.path)
    return problem_response(500, "The server could not process this request.",
                            instance=request.url.path)


def install(app: FastAPI) -> None:
    app.add_exception_handler(Problem, _problem_handler)
    app.add_exception_handler(StarletteHTTPException, _http_handler)
    app.add_exception_handler(RequestValidationError, _validation_handler)
    app.add_exception_handler(Exception, _unexpected_handler)


_PROBLEM_SCHEMA = ProblemDoc.model_json_schema()


def responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses=`` entries for problem statuses."""
    out: dict[int | str, dict[str, Any]] = {}
    for s in statuses:
        out[s] = {"description": HTTPStatus(s).phrase,
                  "content": {PROBLEM_TYPE: {"schema": _PROBLEM_SCHEMA}}}
    return out
