"""The service's routes: /validate, /rules, /healthz, /readyz, /version."""
from __future__ import annotations

import logging
import platform
from typing import Annotated, Literal

import anyio.to_thread
from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response

from app import __version__
from app.api import ruledocs, uploads, work
from app.api.cache import cache_key
from app.api.deps import get_pool, require_token
from app.api.models import VALIDATE_BODY, Health, Ready, RuleDetail, ValidationReport, VersionInfo
from app.api.pool import QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import Problem, responses
from app.settings import Settings, get_settings
from rules import registry
from rules.engine import ConfigError

log = logging.getLogger("md5lint.api")

probes = APIRouter(tags=["service"])
api = APIRouter(dependencies=[Depends(require_token)])

HASH_INLINE_BYTES = 1024 * 1024

Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "mesh", "anim", "camera"]
FailOn = Literal["error", "warning", "info", "never", "none"]    # none: an alias of never


def _selectors(values: list[str] | None) -> tuple[str, ...]:
    out: list[str] = []
    for v in values or ():
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return tuple(out)


@api.post(
    "/validate",
    summary="Validate one file, or a mesh with its anims",
    response_model=None,
    openapi_extra=VALIDATE_BODY,
    responses={200: {"model": ValidationReport,
                     "description": "The report (also for invalid or unparseable models)"},
               **responses(400, 401, 413, 415, 422, 503)},
)
async def validate(
    request: Request,
    select: Annotated[list[str] | None, Query(
        description="Rules to run: codes, code prefixes, names or ALL (comma separated or repeated)")] = None,
    ignore: Annotated[list[str] | None, Query(description="Rules to skip (same forms as select)")] = None,
    fail_on: Annotated[FailOn, Query(description="Lowest severity that makes the verdict invalid (never/none: always valid)")] = "error",
    filename: Annotated[str | None, Query(max_length=1024,
                                          description="Raw body: the file's name (sets its kind by extension)")] = None,
    kind: Annotated[Kind | None, Query(description="Raw body: force the file kind")] = None,
    mesh: Annotated[str | None, Query(max_length=1024,
                                      description="File name of the uploaded mesh the anims pair with")] = None,
    pool: ValidationPool = Depends(get_pool),
) -> Response:
    query: dict = {}
    if select is not None:
        query["select"] = _selectors(select)
    if ignore is not None:
        query["ignore"] = _selectors(ignore)
    fail_on = "never" if fail_on == "none" else fail_on
    try:
        plan = work.plan_for(query, fail_on)
    except ConfigError as e:
        raise Problem(422, str(e), errors=[{"location": "query", "message": str(e)}]) from None
    media = uploads.check_media_type(request)
    if pool.full:
        _busy(request)
    files, mesh = await uploads.read_files(request, media, filename=filename, kind=kind, mesh=mesh)
    cache = request.app.state.cache
    key = None
    if cache.enabled:
        if sum(len(d) for _, d, _ in files) > HASH_INLINE_BYTES:   # hashlib releases the GIL
            key = await anyio.to_thread.run_sync(cache_key, files, query, mesh, fail_on)
        else:
            key = cache_key(files, query, mesh, fail_on)
        hit = cache.get(key)
        if hit is not None:
            return Response(content=hit, media_type="application/json")
    try:
        body = await pool.run(work.validate, files, plan, mesh)
    except QueueFull:
        _busy(request)
    except WorkerCrashed:
        raise Problem(503, "The validation worker stopped unexpectedly; try again.",
                      headers={"Retry-After": str(request.app.state.settings.retry_after_seconds)}) from None
    if key is not None:
        cache.put(key, body)
    return Response(content=body, media_type="application/json")


def _busy(request: Request) -> None:
    settings: Settings = request.app.state.settings
    raise Problem(503, "The validation queue is full; retry later.",
                  headers={"Retry-After": str(settings.retry_after_seconds)},
                  retry_after=settings.retry_after_seconds)


def _wants_html(request: Request, fmt: str | None) -> bool:
    if fmt is not None:
        return fmt == "html"
    accept = request.headers.get("accept", "")
    first = accept.split(",", 1)[0].split(";", 1)[0].strip().lower()
    return first in ("text/html", "application/xhtml+xml")


Format = Literal["json", "html"]


@api.get("/rules", summary="The rule catalogue", response_model=list[RuleDetail],
         responses={200: {"content": {"text/html": {}}}, **responses(401, 422)})
async def list_rules(request: Request,
                     format: Annotated[Format | None, Query(description="json (default) or html")] = None):
    if _wants_html(request, format):
        return HTMLResponse(ruledocs.catalogue_html())
    return JSONResponse(ruledocs.catalogue())


@api.get("/rules/{code_or_name}", summary="One rule's documentation", response_model=RuleDetail,
         responses={200: {"content": {"text/html": {}}}, **responses(401, 404, 422)})
async def get_rule(request: Request, code_or_name: str,
                   format: Annotated[Format | None, Query(description="json (default) or html")] = None):
    r = registry.get(code_or_name.strip())
    if r is None:
        raise Problem(404, f"No rule with code or name {code_or_name!r}.")
    if _wants_html(request, format):
        return HTMLResponse(ruledocs.rule_html(r))
    return JSONResponse(ruledocs.rule_detail(r))


@api.get("/version", summary="Tool and ruleset version", response_model=VersionInfo,
         responses=responses(401))
async def version() -> VersionInfo:
    return VersionInfo(name="md5lint", version=__version__, rules=len(registry.all_rules()),
                       python=platform.python_version())


@probes.get("/healthz", summary="Liveness: the process answers", response_model=Health)
async def healthz() -> Health:
    return Health(status="ok")


@probes.get("/readyz", summary="Readiness: the validation pool can take work", response_model=Ready,
            responses=responses(503))
async def readyz(request: Request, pool: ValidationPool = Depends(get_pool),
                 settings: Settings = Depends(get_settings)):
    if not pool.ready:
        raise Problem(503, "The validation pool is starting.",
                      headers={"Retry-After": str(settings.retry_after_seconds)})
    if pool.full:
        raise Problem(503, "The validation queue is full.",
                      headers={"Retry-After": str(settings.retry_after_seconds)})
    return Ready(status="ready", executor=pool.mode, running_and_queued=pool.in_flight,
                 capacity=pool.capacity)
