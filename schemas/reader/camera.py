"""The md5camera reader (engine-behaviour.md §4.1).

::

    MD5Version 10
    commandline <token>
    numFrames <int>
    frameRate <int>
    numCuts <int>
    cuts { numCuts x <int> }
    camera { numFrames x ( ( x y z ) ( qx qy qz ) fov ) }

The camera lexer has no string concatenation (LEXFL_NOSTRINGCONCAT, engine-behaviour.md §1).
Tolerant like the other readers: counts are never trusted (cuts and camera lines are read up to
their ``}``, and the count rules compare); a broken record is reported once and kept with NaN;
reading resumes at the next record or block; never raises.
"""
from __future__ import annotations

import numpy as np

from schemas.blocks import CameraBlock, Scalar
from schemas.document import CameraDocument
from schemas.lexer import NAME, NUM, PUNCT, STR
from schemas.reader.base import L_CLOSE, L_NUM, L_OPEN, Reader
from schemas.reader.header import finish, read_header
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numFrames", "frameRate", "numCuts", "cuts", "camera"}

CAMERA_ROW = (L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE, L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE, L_NUM)


def read_camera(data: bytes, source: SourceMap) -> CameraDocument:
    r = Reader(data, source, concat_strings=False)
    doc = CameraDocument(source=source)
    try:
        if read_header(r, KNOWN, doc):
            doc.num_frames = r.keyword_int("numFrames", "numFrames", KNOWN)
            doc.frame_rate = r.keyword_int("frameRate", "frameRate", KNOWN)
            doc.num_cuts = r.keyword_int("numCuts", "numCuts", KNOWN)
            closed_cuts = _cuts(r, doc)
            doc.camera, closed_camera = _camera(r)
            doc.complete = closed_cuts and closed_camera
        finish(r, doc)
    except Exception as e:  # pragma: no cover - the reader must never raise
        r.issue("unexpected-token", f"internal reader failure ({type(e).__name__}); the rest of the file "
                "was not read", r.tok.start, r.tok.end, "")
        doc.complete = False
    doc.issues = r.issues
    return doc


def _cuts(r: Reader, doc: CameraDocument) -> bool:
    """``cuts { <int> ... }``: every integer up to the ``}`` (whatever numCuts says)."""
    doc.cuts_offset = r.tok.start
    if not r.open_block("cuts", KNOWN, "cuts"):
        return False
    cuts: list[Scalar] = []
    while not r.at_eof():
        t = r.tok
        if t.kind == PUNCT and t.text == "}":
            r.advance()
            doc.cuts = cuts
            doc.cuts_end = t.end
            return True
        if t.kind in (NAME, STR) and t.text == "camera":
            r.unexpected("'}'", "cuts")
            doc.cuts = cuts
            return False
        path = f"cuts[{len(cuts)}]"
        if t.kind == NUM or (t.kind == PUNCT and t.text in ("-", "+")) or t.kind == NAME:
            got = r.read_number(path, want_int=True)
            if got is not None:
                v, s, e, is_float = got
                cuts.append(Scalar(value=v, offset=s, end=e, keyword_offset=doc.cuts_offset or 0,
                                   is_float=is_float))
                continue
            r.advance()
            continue
        r.unexpected("a cut frame number or '}'", path)
        r.advance()
    r.unexpected("'}'", "cuts")
    doc.cuts = cuts
    return False


def _camera(r: Reader) -> tuple[CameraBlock, bool]:
    start = r.tok.start
    closed = False
    if r.open_block("camera", KNOWN, "camera"):
        vals, offs = r.read_rows(CAMERA_ROW, None, (b"}",), "camera")
        if r.tok.kind == PUNCT and r.tok.text == "}":
            end = r.tok.end
            r.advance()
            closed = True
        else:
            end = r.close_block("camera", KNOWN)
    else:
        vals, offs, end = np.zeros((0, len(CameraBlock.FIELDS))), np.zeros(0, np.int64), start
    return CameraBlock(path="camera", values=vals, offsets=offs, start=start, end=end), closed
