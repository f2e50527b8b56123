"""The service's routes: /validate, /rules, /healthz, /readyz, /version."""
from __future__ import annotations

import logging
import platform
from typing import Annotated, Literal

import anyio.to_thread
from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import HTMLResponse, JSONResponse, Response
from starlette.datastructures import UploadFile
from starlette.requests import ClientDisconnect

from app import __version__
from app.api import ruledocs, work
from app.api.cache import cache_key
from app.api.deps import get_pool, require_token
from app.api.models import Health, Ready, RuleDetail, ValidationReport, VersionInfo
from app.api.pool import QueueFull, ValidationPool, WorkerCrashed
from app.api.problems import Problem, responses
from app.api.uploads import KIND_ALIASES, sanitise_name
from app.settings import Settings, get_settings
from rules import registry
from rules.engine import ConfigError

log = logging.getLogger("md5lint.api")

probes = APIRouter(tags=["service"])
api = APIRouter(dependencies=[Depends(require_token)])

RAW_TYPES = ("application/octet-stream", "text/plain")
MAX_FORM_FIELD = 64 * 1024
MAX_FILES = 256
HASH_INLINE_BYTES = 1024 * 1024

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

Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "mesh", "anim", "camera"]
FailOn = Literal["error", "warning", "info", "never", "none"]


def _selectors(values: list[str] | None) -> tuple[str, ...]:
    out: list[str] = []
    for v in values or ():
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return tuple(out)


def _media_type(request: Request) -> str:
    return request.headers.get("content-type", "").split(";", 1)[0].strip().lower()


def _has_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    if length is not None:
        return length.strip() not in ("", "0")
    return "transfer-encoding" in request.headers


async def _read_raw(request: Request) -> bytes:
    buf = bytearray()
    async for chunk in request.stream():
        buf += chunk
    return bytes(buf)


async def _read_multipart(request: Request) -> tuple[list[tuple[str, bytes, str | None]], str | None]:
    files: list[tuple[str, bytes, str | None]] = []
    mesh: str | None = None
    async with request.form(max_files=MAX_FILES, max_fields=64, max_part_size=MAX_FORM_FIELD) as form:
        for key, value in form.multi_items():
            if key == "file":
                if not isinstance(value, UploadFile):
                    raise Problem(400, "A `file` part must be a file upload (a part with a filename).")
                data = await value.read()
                files.append((sanitise_name(value.filename), data, None))
            elif key == "mesh" and isinstance(value, str) and value.strip():
                mesh = value
    return files, mesh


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
    config: dict = {}
    if select is not None:
        config["select"] = _selectors(select)
    if ignore is not None:
        config["ignore"] = _selectors(ignore)
    try:
        work.check_config(config)
    except ConfigError as e:
        raise Problem(422, str(e), errors=[{"location": "query", "message": str(e)}]) from None

    media = _media_type(request)
    if not media:
        if not _has_body(request):
            raise Problem(400, "No file: send multipart/form-data with a `file` part, or the raw "
                               "file as application/octet-stream or text/plain.")
        raise Problem(415, "A Content-Type is required: multipart/form-data, "
                           "application/octet-stream or text/plain.")
    if media != "multipart/form-data" and media not in RAW_TYPES:
        raise Problem(415, f"Unsupported Content-Type {media!r}: use multipart/form-data, "
                           "application/octet-stream or text/plain.")
    if pool.full:
        _busy(request)

    try:
        if media == "multipart/form-data":
            files, form_mesh = await _read_multipart(request)
            mesh = form_mesh or mesh
            if not files:
                raise Problem(400, "No file: the form has no `file` part.")
        else:
            data = await _read_raw(request)
            if not data and filename is None and kind is None:
                raise Problem(400, "No file: the request body is empty.")
            forced = KIND_ALIASES[kind] if kind else None
            files = [(sanitise_name(filename, default="-"), data, forced)]
    except ClientDisconnect:
        raise Problem(400, "The client closed the connection before the body was complete.") from None

    if mesh is not None:
        mesh = sanitise_name(mesh)
        if mesh not in {name for name, _, _ in files}:
            raise Problem(422, f"mesh {mesh!r} is not one of the uploaded files.",
                          errors=[{"location": "mesh", "message": "not an uploaded file name"}])

    cache = request.app.state.cache
    key = None
    if cache.enabled:
        if sum(len(d) for _, d, _ in files) > HASH_INLINE_BYTES:   # hashlib releases the GIL
            key = await anyio.to_thread.run_sync(cache_key, files, config, mesh, fail_on)
        else:
            key = cache_key(files, config, mesh, fail_on)
        hit = cache.get(key)
        if hit is not None:
            return Response(content=hit, media_type="application/json")
    try:
        body = await pool.run(work.validate, files, config, mesh, fail_on)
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
