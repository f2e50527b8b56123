"""A number with a fraction where the engine expects an integer

What it does
------------
Reports a float where the engine reads an integer: a header value written as a float (every
header value except `commandline` is an integer field, `numverts 3.0` included), a non-integral
value in an integer field of a record (a parent, anim flags, a start index, a vert's weight start
or count, a triangle corner, a weight's joint, an element index), a non-integral frame number, and
an md5camera cut written as a float.

Why it matters
--------------
idLexer's ParseInt does not reject float tokens, so the engine silently truncates the value
toward zero: `numverts 3.9` reads as 3 and a triangle corner `2.5` as vertex 2
(docs/engine.md §1.5, checklist L07). The file then means something other than what it says.
A negative non-integer is a load error instead, reported as invalid-number.

Example
-------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2.5 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```

Use instead
-----------
```md5mesh
MD5Version 10
commandline ""

numJoints 1
numMeshes 1

joints {
	"origin" -1 ( 0 0 0 ) ( 0 0 0 )
}

mesh {
	shader "models/box"
	numverts 3
	vert 0 ( 0 0 ) 0 1
	vert 1 ( 1 0 ) 1 1
	vert 2 ( 0 1 ) 2 1
	numtris 1
	tri 0 0 2 1
	numweights 3
	weight 0 0 1 ( 0 0 0 )
	weight 1 0 1 ( 1 0 0 )
	weight 2 0 1 ( 0 1 0 )
}
```
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from rules._shared.header import int_scalars, is_number
from rules._shared.skeleton import joint_label, sentence
from rules.base import Finding, NoOptions, rule
from rules.context import LintContext


def _invalid_number_starts(ctx) -> np.ndarray:
    return np.sort(np.array([i.start for i in ctx.doc.issues if i.rule == "invalid-number"], dtype=np.int64))


def _row_blocks(doc):
    """(block, label(i)) of every row block with integer fields."""
    for attr in ("joints", "hierarchy"):
        b = getattr(doc, attr, None)
        if b is not None:
            yield b, lambda i, b=b: sentence(joint_label(b.names, i))
    for mesh in getattr(doc, "meshes", None) or []:
        for b in (mesh.verts, mesh.tris, mesh.weights):
            yield b, lambda i, b=b, m=mesh.index: f"{b.LAYOUT.keyword.capitalize()} {i} of mesh {m}"


def _fmt(v: float) -> str:
    return repr(float(v))


@rule(code="MD006", name="non-integer-value", severity="warning", targets=("md5mesh", "md5anim", "md5camera"),
      help="Write the integer the engine will use (it truncates the fraction)")
def check(ctx: LintContext, options: NoOptions) -> Iterator[Finding]:
    doc = ctx.doc
    bad_numbers = _invalid_number_starts(ctx)   # negative non-integers: already load errors

    def reported(start: int, end: int) -> bool:
        k = np.searchsorted(bad_numbers, start)
        return bool(k < bad_numbers.size and bad_numbers[k] < end)

    for path, s in int_scalars(doc):
        if s.is_float and is_number(s) and not reported(s.offset, s.end):
            text = doc.source.data[s.offset:s.end].decode("latin-1")
            yield Finding(f"{path.rsplit('.', 1)[-1]} is written as the float {text} but the engine reads an "
                          f"integer (it uses {int(s.value)})", start=s.offset, end=s.end, path=path)
    for block, label in _row_blocks(doc):
        if not len(block) or not block.INT_FIELDS:
            continue
        found = []
        for c, field in enumerate(block.INT_FIELDS):
            col = block.col(field)                 # a view: no copy of the block
            with np.errstate(invalid="ignore"):
                rows = np.flatnonzero(col != np.trunc(col))   # NaN (unreadable) != NaN: filtered below
            found.extend((int(i), c) for i in rows if np.isfinite(col[i]))
        if not found:
            continue
        found.sort()
        vals = block.cols(*block.INT_FIELDS)
        ends = np.append(block.offsets[1:], block.end)
        for i, c in found:
            v = float(vals[i, c])
            if v < 0 and reported(int(block.offsets[i]), int(ends[i])):
                continue
            field = block.INT_FIELDS[c]
            yield Finding(f"{label(i)} has {field} {_fmt(v)}, but the engine reads an integer (it uses {int(v)})",
                          start=int(block.offsets[i]), token=block.TOKENS[field], path=block.row_path(i, field))
    frames = getattr(doc, "frames", None)
    if frames is not None and len(frames):
        nf = frames.numbers_float
        with np.errstate(invalid="ignore"):
            idx = np.flatnonzero(np.isfinite(nf) & (nf != np.trunc(nf)))
        for f in idx.tolist():
            v = float(nf[f])
            yield Finding(f"Frame {f} is numbered {_fmt(v)}, but the engine reads an integer (it uses {int(v)})",
                          start=int(frames.offsets[f]), token=1, path=f"frames[{f}]")
