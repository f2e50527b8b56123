"""Reading uploads: the request body (multipart or raw) into (name, data, forced kind) files.

The data of each file is written into a spool of the request's :class:`~app.api.bodies.RequestBodies`
as it arrives: small files stay ``bytes`` in memory, larger ones become temporary files the worker
reads (:class:`~app.api.work.OnDisk`); see app/api/bodies.py for the bounds.

Client file names are display labels only, never paths.
"""
from __future__ import annotations

import re
import unicodedata

from starlette.formparsers import MultiPartException
from starlette.requests import ClientDisconnect, Request

from app.api.bodies import RequestBodies, SpoolingMultiPartParser, _SpoolUpload
from app.api.problems import Problem
from app.api.work import OnDisk

RAW_TYPES = ("application/octet-stream", "text/plain")
MAX_FORM_FIELD = 4 * 1024        # a text field (only `mesh` is used: a file name)
MAX_FIELDS = 16
MAX_FILES = 256

File = tuple[str, "bytes | OnDisk", "str | None"]

MAX_NAME = 200
_BAD = re.compile(r"[\x00-\x1f\x7f]")

KIND_ALIASES = {"md5mesh": "md5mesh", "mesh": "md5mesh", "md5anim": "md5anim", "anim": "md5anim",
                "md5camera": "md5camera", "camera": "md5camera", "def": "def"}


def sanitise_name(name: str | None, default: str = "upload") -> str:
    """A safe display label from a client-supplied file name.

    Keeps only the last path component (``/`` and ``\\`` both separate), drops control
    characters, refuses ``.``/``..``, and limits the length while keeping the extension. The
    result is put in the report; it is never used to open, create or look up anything.
    """
    if not name:
        return default
    name = unicodedata.normalize("NFC", str(name))
    name = name.replace("\\", "/").rsplit("/", 1)[-1]
    name = _BAD.sub("", name).strip()
    if name in ("", ".", ".."):
        return default
    if len(name) > MAX_NAME:
        stem, dot, ext = name.rpartition(".")
        if dot and 0 < len(ext) <= 16:
            name = stem[: MAX_NAME - len(ext) - 1] + "." + ext
        else:
            name = name[:MAX_NAME]
    return name


def _media_type(request: Request) -> str:
    return request.headers.get("content-type", "").split(";", 1)[0].strip().lower()


def _has_body(request: Request) -> bool:
    length = request.headers.get("content-length")
    if length is not None:
        return length.strip() not in ("", "0")
    return "transfer-encoding" in request.headers


def check_media_type(request: Request) -> str:
    """The request's media type, or a 400/415 problem (before any of the body is read)."""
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
    return media


async def _read_raw(request: Request, bodies: RequestBodies) -> "bytes | OnDisk":
    spool = bodies.spool()
    async for chunk in request.stream():
        await spool.write(chunk)
    await spool.complete()
    return spool.content()


async def _read_multipart(request: Request, bodies: RequestBodies) -> tuple[list[File], str | None]:
    files: list[File] = []
    mesh: str | None = None
    parser = SpoolingMultiPartParser(request.headers, request.stream(), bodies, max_files=MAX_FILES,
                                     max_fields=MAX_FIELDS, max_part_size=MAX_FORM_FIELD)
    try:
        form = await parser.parse()
    except MultiPartException as e:
        raise Problem(400, e.message) from None
    for key, value in form.multi_items():
        if key == "file":
            if not isinstance(value, _SpoolUpload):
                raise Problem(400, "A `file` part must be a file upload (a part with a filename).")
            await value.spool.complete()
            files.append((sanitise_name(value.filename), value.spool.content(), None))
        elif key == "mesh" and isinstance(value, str) and value.strip():
            mesh = value
    return files, mesh


async def read_files(request: Request, media: str, bodies: RequestBodies, *, filename: str | None,
                     kind: str | None, mesh: str | None) -> tuple[list[File], str | None]:
    """(files, mesh) of the request: multipart ``file`` parts (and a ``mesh`` field), or the raw
    body. Their data lives in ``bodies`` (the caller closes it when the request ends)."""
    try:
        if media == "multipart/form-data":
            files, form_mesh = await _read_multipart(request, bodies)
            mesh = form_mesh or mesh
            if not files:
                raise Problem(400, "No file: the form has no `file` part.")
        else:
            data = await _read_raw(request, bodies)
            if not len(data) and filename is None and kind is None:
                raise Problem(400, "No file: the request body is empty.")
            files = [(sanitise_name(filename, default="-"), data, KIND_ALIASES[kind] if kind else None)]
    except ClientDisconnect:
        raise Problem(400, "The client closed the connection before the body was complete.") from None
    if mesh is not None:
        mesh = sanitise_name(mesh)
        if mesh not in {name for name, _, _ in files}:
            raise Problem(422, f"mesh {mesh!r} is not one of the uploaded files.",
                          errors=[{"location": "mesh", "message": "not an uploaded file name"}])
    return files, mesh
