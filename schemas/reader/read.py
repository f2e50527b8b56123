"""Entry point: ``read(data, kind, path=...)`` dispatches to the format readers."""
from __future__ import annotations

import re

from schemas.document import Document, UnknownDocument
from schemas.issues import R
from schemas.reader.anim import read_anim
from schemas.reader.base import Reader
from schemas.reader.header import read_header
from schemas.reader.mesh import read_mesh
from schemas.reader.paths import with_paths
from schemas.reader.sniff import sniff_kind
from schemas.source import SourceMap


def read(data: bytes, kind: str | None = None, *, path: str = "auto") -> Document:
    """Read one file. ``kind`` is md5mesh / md5anim / md5camera / def, or None to sniff the content.

    ``path`` chooses how record sections are read: ``auto`` (the numpy fast path for large sections,
    the token parser for the rest and for every piece the fast path cannot prove), ``fast`` (the
    fast path wherever it applies, whatever the size) or ``token`` (the token parser only). The
    result is the same either way (tests check it); ``doc.read_path`` says how many bytes each read.
    """
    if kind == "def":
        from schemas.defs import read_def
        return read_def(bytes(data))
    return with_paths(_read(bytes(data), kind, path))


_CONTROL = bytes(c for c in range(32) if c not in (9, 10, 11, 12, 13))


def _binary(data: bytes) -> int | None:
    """Offset of the first NUL/control byte when the file's start is binary data rather than MD5
    text (MD5 files are text: the engine's lexer would stop at the first NUL), else None."""
    head = data[:8192]
    if not head or b"MD5Version" in head:
        return None
    controls = len(head) - len(head.translate(None, _CONTROL))
    if b"\x00" in head or controls * 20 > len(head):
        return min(i for i in (head.find(bytes([c])) for c in _CONTROL) if i >= 0)
    return None


def empty_document(data: bytes, kind: str | None, issues=()) -> Document:
    """A document of ``kind`` with nothing read from ``data`` but ``issues`` (a file the reader
    does not parse: an LFS pointer, binary data, or one the reader failed on)."""
    from schemas.defs import DefDocument
    from schemas.document import AnimDocument, CameraDocument, MeshDocument
    cls = {"md5mesh": MeshDocument, "md5anim": AnimDocument, "md5camera": CameraDocument,
           "def": DefDocument}.get(kind or "", UnknownDocument)
    return cls(source=SourceMap(data), issues=list(issues))


LFS_SIGNATURE = b"version https://git-lfs.github.com/spec/"


def _lfs_pointer(data: bytes, kind: str | None) -> Document:
    """A Git LFS pointer checked out instead of the model: one diagnostic, nothing else."""
    from schemas.document import ReaderIssue
    size = re.search(rb"^size (\d+)", data, re.M)
    real = f" (the real file has {int(size.group(1)):,} bytes)" if size and len(size.group(1)) < 16 else ""
    end = data.find(b"\n")
    return empty_document(data, kind, [ReaderIssue(
        rule=R.LFS_POINTER, start=0, end=end if end > 0 else len(data), path="",
        message=f"This is a Git LFS pointer, not the model{real}: the checkout does not have the file; "
                "fetch it with 'git lfs pull' (the engine cannot read a pointer)")])


def _read(data: bytes, kind: str | None, mode: str) -> Document:
    if data.startswith(LFS_SIGNATURE):
        return _lfs_pointer(data, kind)
    at = _binary(data)
    if at is not None:   # one diagnostic instead of lexing megabytes of noise
        from schemas.document import ReaderIssue
        return empty_document(data, kind, [ReaderIssue(rule=R.INVALID_CHARACTER, start=at, end=at + 1, message=(
            f"The file is binary data (control byte 0x{data[at]:02x} near the start, no 'MD5Version'), "
            "not an MD5 text file; the engine cannot read it"))])
    source = SourceMap(data)
    kind = kind or sniff_kind(data)
    if kind == "md5mesh":
        return read_mesh(data, source, mode)
    if kind == "md5anim":
        return read_anim(data, source, mode)
    if kind == "md5camera":
        from schemas.reader.camera import read_camera
        return read_camera(data, source, mode)
    return _unknown(data, source)


def _unknown(data: bytes, source: SourceMap) -> Document:
    """Not recognisably an md5mesh, md5anim or md5camera: say so once, with what was found."""
    r = Reader(data, source)
    body, f = read_header(r, set())
    if body and not r.at_eof():
        r.issue(R.UNEXPECTED_TOKEN, f"cannot tell the MD5 format: expected 'numJoints' (md5mesh/md5anim) or "
                f"'numFrames' (md5anim/md5camera), found {r.describe(r.tok)}", r.tok.start, r.tok.end, "")
    return UnknownDocument(source=source, **f, issues=r.issues + list(_lexer_issues(r)))


def _lexer_issues(r: Reader):
    from schemas.document import ReaderIssue
    for rule, msg, s, e in r.lx.issues:
        yield ReaderIssue(rule=rule, message=msg, start=s, end=e)
