"""The service's routes: /validate, /rules, /healthz, /readyz, /version.

``POST /validate``, in order: its parameters (app/api/options.py: bounded, the plan cached), its
media type, then an admission slot (app/api/admission.py; none free: 503 + Retry-After, the body
unread), its body (app/api/uploads.py: spooled within the memory budget), the report cache, and
the job in the pool (app/api/dispatch.py, app/api/work.py) -- cancelled as soon as the client
disconnects. Whatever happens, the request's temporary files are deleted and its slot is freed
before it ends.
"""
from __future__ import annotations

import logging
import platform
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response

from app import __version__
from app.api import dispatch, options, ruledocs, uploads, work
from app.api.admission import Admission
from app.api.bodies import RequestBodies
from app.api.deps import get_pool, require_token
from app.api.models import VALIDATE_BODY, Health, Ready, RuleDetail, ValidationReport, VersionInfo
from app.api.options import FailOn, Kind
from app.api.pool import BudgetExceeded, QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import Problem, responses
from app.settings import Settings, get_settings
from rules import registry

log = logging.getLogger("md5lint.api")

probes = APIRouter(tags=["service"])
api = APIRouter(dependencies=[Depends(require_token)])


@api.post(
    "/validate",
    summary="Validate one file, or a mesh with its anims",
    response_model=None,
    openapi_extra=VALIDATE_BODY,
    responses={200: {"model": ValidationReport,
                     "description": "The report (also for invalid or unparseable models)"},
               **responses(400, 401, 408, 413, 414, 415, 422, 503)},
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
    opts = options.resolve(select, ignore, fail_on)
    media = uploads.check_media_type(request)
    state = request.app.state
    slot = state.admission.enter()
    if slot is None:
        dispatch.busy(request)
    with slot, RequestBodies(state.body_memory, state.settings.spool_threshold_bytes,
                             state.spool_folder) as bodies:
        files, mesh = await uploads.read_files(request, media, bodies, filename=filename, kind=kind,
                                               mesh=mesh)
        slot.received()
        key, hit = await state.cache.lookup(files, opts.query, mesh, opts.fail_on)
        if hit is not None:
            return Response(content=hit, media_type="application/json")
        try:
            body = await dispatch.run_job(request, pool, work.validate, files, opts.plan, mesh)
        except QueueFull:
            dispatch.busy(request)
        except WorkerCrashed:
            raise dispatch.crashed(request, "validation") from None
        except BudgetExceeded as e:
            raise dispatch.over_budget(e, files, mesh, opts.query) from None
        except dispatch.ClientGone:
            # nobody reads this: the job was cancelled because the client went away
            raise Problem(400, "The client closed the connection before the report was ready.") from None
    if key is not None:
        state.cache.put(key, body)
    return Response(content=body, media_type="application/json")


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
    admission: Admission = request.app.state.admission
    counts = {"running": pool.running, "queued": pool.queued, "receiving": admission.receiving,
              "in_flight": admission.in_flight, "capacity": admission.capacity}
    retry = {"Retry-After": str(settings.retry_after_seconds)}
    if not pool.ready:
        raise Problem(503, "The validation pool is starting.", headers=retry, **counts)
    if admission.full:
        raise Problem(503, "Every admission slot is taken (receiving, queued or running).",
                      headers=retry, **counts)
    return Ready(status="ready", executor=pool.mode, running_and_queued=pool.in_flight, **counts)
