"""The md5camera reader (docs/engine.md §4.1).

::

    MD5Version 10
    commandline <token>
    numFrames <int>
    frameRate <int>
    numCuts <int>
    cuts { numCuts x <int> }
    camera { numFrames x ( ( x y z ) ( qx qy qz ) fov ) }

The camera lexer has no string concatenation (LEXFL_NOSTRINGCONCAT, docs/engine.md §1).
Tolerant like the other readers: counts are never trusted (cuts and camera lines are read up to
their ``}``, and the count rules compare); a broken record is reported once and kept with NaN;
reading resumes at the next record or block; never raises.
"""
from __future__ import annotations

import numpy as np

from schemas.blocks import CameraBlock, Scalar
from schemas.document import CameraDocument
from schemas.lexer import NAME, NUM, PUNCT, STR
from schemas.reader.base import Reader
from schemas.reader.header import end_of_file, read_header
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numFrames", "frameRate", "numCuts", "cuts", "camera"}


def read_camera(data: bytes, source: SourceMap, mode: str = "auto") -> CameraDocument:
    r = Reader(data, source, concat_strings=False, mode=mode)
    body, f = read_header(r, KNOWN)
    if body:
        f["num_frames"] = r.keyword_int("numFrames", "numFrames", KNOWN)
        f["frame_rate"] = r.keyword_int("frameRate", "frameRate", KNOWN)
        f["num_cuts"] = r.keyword_int("numCuts", "numCuts", KNOWN)
        closed_cuts = _cuts(r, f)
        f["camera"], closed_camera = _camera(r)
        f["complete"] = closed_cuts and closed_camera
    f.update(end_of_file(r, True))
    return CameraDocument(source=source, **f)


def _cuts(r: Reader, f: dict) -> bool:
    """``cuts { <int> ... }``: every integer up to the ``}`` (whatever numCuts says)."""
    f["cuts_offset"] = at = r.tok.start
    if not r.open_block("cuts", KNOWN, "cuts"):
        return False
    cuts: list[Scalar] = []
    f["cuts"] = cuts
    while not r.at_eof():
        t = r.tok
        if t.kind == PUNCT and t.text == "}":
            r.advance()
            f["cuts_end"] = t.end
            return True
        if t.kind in (NAME, STR) and t.text == "camera":
            r.unexpected("'}'", "cuts")
            return False
        path = f"cuts[{len(cuts)}]"
        if t.kind == NUM or (t.kind == PUNCT and t.text in ("-", "+")) or t.kind == NAME:
            got = r.read_number(path, want_int=True)
            if got is not None:
                v, s, e, is_float = got
                cuts.append(Scalar(value=v, offset=s, end=e, keyword_offset=at, is_float=is_float))
                continue
            r.advance()
            continue
        r.unexpected("a cut frame number or '}'", path)
        r.advance()
    r.unexpected("'}'", "cuts")
    return False


def _camera(r: Reader) -> tuple[CameraBlock, bool]:
    start = r.tok.start
    closed = False
    if r.open_block("camera", KNOWN, "camera"):
        vals, offs = r.read_rows(CameraBlock.LAYOUT, (b"}",), "camera")
        if r.tok.kind == PUNCT and r.tok.text == "}":
            end = r.tok.end
            r.advance()
            closed = True
        else:
            end = r.close_block("camera", KNOWN)
    else:
        vals, offs, end = np.zeros((0, len(CameraBlock.FIELDS))), np.zeros(0, np.int64), start
    return CameraBlock(path="camera", values=vals, offsets=offs, start=start, end=end), closed
