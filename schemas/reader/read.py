"""Entry point: ``read(data, kind)`` dispatches to the format readers."""
from __future__ import annotations

from schemas.document import Document, UnknownDocument
from schemas.reader.anim import read_anim
from schemas.reader.base import Reader
from schemas.reader.header import finish, read_header
from schemas.reader.mesh import read_mesh
from schemas.reader.paths import fill_paths
from schemas.reader.sniff import sniff_kind
from schemas.source import SourceMap


def read(data: bytes, kind: str | None = None) -> Document:
    """Read one file. ``kind`` is md5mesh / md5anim / md5camera, or None to sniff the content."""
    doc = _read(bytes(data), kind)
    fill_paths(doc)
    return doc


def _read(data: bytes, kind: str | None) -> Document:
    source = SourceMap(data)
    kind = kind or sniff_kind(data)
    if kind == "md5mesh":
        return read_mesh(data, source)
    if kind == "md5anim":
        return read_anim(data, source)
    if kind == "md5camera":
        try:
            from schemas.reader.camera import read_camera
        except ImportError:
            read_camera = None
        if read_camera is not None:
            return read_camera(data, source)
    return _unknown(data, source)


def _unknown(data: bytes, source: SourceMap) -> Document:
    """Not recognisably an md5mesh, md5anim or md5camera: say so once, with what was found."""
    r = Reader(data, source)
    doc = UnknownDocument(source=source)
    if read_header(r, set(), doc) and not r.at_eof():
        r.issue("unexpected-token", f"cannot tell the MD5 format: expected 'numJoints' (md5mesh/md5anim) or "
                f"'numFrames' (md5anim/md5camera), found {r.describe(r.tok)}", r.tok.start, r.tok.end, "")
    doc.issues = r.issues + [i for i in _lexer_issues(r)]
    return doc


def _lexer_issues(r: Reader):
    from schemas.document import ReaderIssue
    for rule, msg, s, e in r.lx.issues:
        yield ReaderIssue(rule=rule, message=msg, start=s, end=e)
