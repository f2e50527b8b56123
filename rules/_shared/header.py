"""Header values and declared counts: which Scalars are integer fields, and their paths.

Every header value except ``commandline`` (and a mesh's ``name``/``shader``) is read by the engine
with ParseInt. ``int_scalars`` lists them with their structural path (the file keyword, e.g.
``numJoints`` or ``meshes[1].numverts``), so that rules name them the way the file does.
"""
from __future__ import annotations

import math
from typing import Iterator

from schemas.blocks import Scalar

_HEADER = (
    ("version", "MD5Version"),
    ("num_frames", "numFrames"),
    ("num_joints", "numJoints"),
    ("num_meshes", "numMeshes"),
    ("frame_rate", "frameRate"),
    ("num_animated_components", "numAnimatedComponents"),
    ("num_cuts", "numCuts"),
)
_MESH = (("num_verts", "numverts"), ("num_tris", "numtris"), ("num_weights", "numweights"))


def is_number(s: Scalar | None) -> bool:
    return (s is not None and isinstance(s.value, (int, float)) and not isinstance(s.value, bool)
            and math.isfinite(s.value))


def int_scalars(doc) -> Iterator[tuple[str, Scalar]]:
    """(path, Scalar) of every integer header value present in the document, in file order."""
    for attr, path in _HEADER:
        s = getattr(doc, attr, None)
        if s is not None:
            yield path, s
    for mesh in getattr(doc, "meshes", None) or []:
        for attr, key in _MESH:
            s = getattr(mesh, attr)
            if s is not None:
                yield f"meshes[{mesh.index}].{key}", s
    for i, s in enumerate(getattr(doc, "cuts", None) or []):
        yield f"cuts[{i}]", s


def declared(s: Scalar | None) -> int | None:
    """The value the engine uses for a declared count, or None when it could not be read."""
    return s.int_value if is_number(s) else None


def shown(s: Scalar) -> str:
    """How a header value reads in a message: ``4``, or ``3.9 (read as 3)`` for a float."""
    n = declared(s)
    return f"{s.value:g} (read as {n})" if s.is_float and n != s.value else str(n)


def body_readable(ctx) -> bool:
    """False for a known non-v10 layout, whose body the count and range rules must not judge."""
    return ctx.doc.variant is None


def engine_frames(doc) -> int:
    """How many frame blocks the engine reads: numFrames when readable, never more than present."""
    n = len(doc.frames)
    nf = declared(doc.num_frames)
    return min(n, nf) if nf is not None and nf >= 0 else n
