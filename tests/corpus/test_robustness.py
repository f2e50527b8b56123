"""Robustness: arbitrary bytes and mutated valid files never make read + lint raise, every
diagnostic is located inside the file, and huge declared counts cost nothing.

Hypothesis example counts are kept modest (two shared cores); the whole module runs in seconds.
"""
from __future__ import annotations

import re
import tracemalloc
from functools import lru_cache

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rules.engine import lint, resolve
from schemas.reader import read

MESH = b"""MD5Version 10
commandline "robustness seed"

numJoints 2
numMeshes 2

joints {
\t"origin" -1 ( 0 0 0 ) ( 0 0 0 )\t\t// the root
\t"body" 0 ( 0 0 1 ) ( 0.5 0 0 )
}

mesh {
\t// meshes: box
\tshader "models/box"
\tnumverts 4
\tvert 0 ( 0 0 ) 0 1
\tvert 1 ( 1 0 ) 1 2
\tvert 2 ( 0 1 ) 3 1
\tvert 3 ( 1 1 ) 4 1
\tnumtris 2
\ttri 0 0 1 2
\ttri 1 2 1 3
\tnumweights 5
\tweight 0 0 1 ( 0 0 0 )
\tweight 1 0 0.5 ( 1 0 0 )
\tweight 2 1 0.5 ( 1 0 -1 )
\tweight 3 1 1 ( 0 1 -1 )
\tweight 4 0 1 ( 1 1 0 )
}

mesh {
\tshader "models/lid"
\tnumverts 3
\tvert 0 ( 0 0 ) 0 1
\tvert 1 ( 1 0 ) 1 1
\tvert 2 ( 0 1 ) 2 1
\tnumtris 1
\ttri 0 0 1 2
\tnumweights 3
\tweight 0 1 1 ( 0 0 0 )
\tweight 1 1 1 ( 1 0 0 )
\tweight 2 1 1 ( 0 1 0 )
}
"""

ANIM = b"""MD5Version 10
commandline "robustness seed"

numFrames 3
numJoints 3
frameRate 24
numAnimatedComponents 7

hierarchy {
\t"origin" -1 0 0
\t"body" 0 7 0\t// ( Tx Ty Tz )
\t"head" 1 56 3
\t"hand" 1 1 6
}

bounds {
\t( -1 -1 -1 ) ( 1 1 2 )
\t( -1 -1 -1 ) ( 1 1 2 )
\t( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
\t( 0 0 0 ) ( 0 0 0 )
\t( 0 0 1 ) ( 0 0 0 )
\t( 0 0 1 ) ( 0 0 0 )
\t( 1 0 0 ) ( 0 0 0 )
}

frame 0 {
\t0 0 1
\t0 0 0
\t1
}

frame 1 {
\t0 0 1.5
\t0.1 0 0
\t1.25
}

frame 2 {
\t0 0 2
\t0.2 0 -0.1
\t1.5
}
"""
ANIM = ANIM.replace(b"numJoints 3", b"numJoints 4")

TOKENS = [b"(", b")", b"{", b"}", b"nan", b"-", b'"', b"//", b"/*", b"*/", b"1e999", b"1.#QNAN",
          b"0x", b"-1", b"99999999999", b"\x00", b"\r", b"\n", b"\xff", b"+1", b"1E5", b"1,5",
          b"frame", b"mesh", b"vert", b"tri", b"weight", b"joints", b"hierarchy", b"numverts",
          b"@", b" ", b"0", b"2147483648", b"-0", b".", b"1.", b"..."]

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@lru_cache(maxsize=1)
def _rc():
    return resolve()


def check_bytes(data: bytes, kind: str | None):
    """read + lint; assert every diagnostic lies inside the file."""
    doc = read(data, kind)
    diags = lint(doc, _rc())
    n_lines = len(re.split(rb"\r\n|\r|\n", data))
    for d in diags:
        assert d.line >= 1 and d.column >= 1, d
        assert d.end_line >= d.line, d
        assert d.line <= n_lines + 1, (d, n_lines)
    return doc, diags


def test_seeds_are_clean():
    for data, kind in ((MESH, "md5mesh"), (ANIM, "md5anim")):
        doc, diags = check_bytes(data, kind)
        assert doc.issues == []
        assert [d for d in diags if d.severity != "info"] == [], diags


@SETTINGS
@given(data=st.binary(max_size=600), kind=st.sampled_from(["md5mesh", "md5anim", "md5camera", None]))
def test_random_bytes(data, kind):
    check_bytes(data, kind)


@st.composite
def mutated(draw):
    seed, kind = draw(st.sampled_from([(MESH, "md5mesh"), (ANIM, "md5anim")]))
    buf = bytearray(seed)
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "delete", "insert", "insert", "truncate", "duplicate"]))
        pos = draw(st.integers(0, len(buf)))
        if op == "flip" and buf:
            i = min(pos, len(buf) - 1)
            buf[i] ^= 1 << draw(st.integers(0, 7))
        elif op == "delete":
            del buf[pos:pos + draw(st.integers(1, 40))]
        elif op == "insert":
            buf[pos:pos] = b" " + draw(st.sampled_from(TOKENS)) + b" "
        elif op == "truncate":
            del buf[pos:]
        elif op == "duplicate":
            buf[pos:pos] = buf[pos:pos + draw(st.integers(1, 80))]
    return bytes(buf), draw(st.sampled_from([kind, None]))


@SETTINGS
@given(case=mutated())
def test_mutated_valid_files(case):
    check_bytes(*case)


@SETTINGS
@given(kind=st.sampled_from(["md5mesh", "md5anim"]), cut=st.integers(0, 2000))
def test_every_truncation(kind, cut):
    seed = MESH if kind == "md5mesh" else ANIM
    check_bytes(seed[:cut % (len(seed) + 1)], kind)


HUGE = [
    (MESH, "md5mesh", b"numverts 4", b"numverts 1000000000000"),
    (MESH, "md5mesh", b"numtris 2", b"numtris 1000000000000"),
    (MESH, "md5mesh", b"numweights 5", b"numweights 99999999999"),
    (MESH, "md5mesh", b"numJoints 2", b"numJoints 1000000000000"),
    (MESH, "md5mesh", b"numMeshes 2", b"numMeshes 1000000000000"),
    (MESH, "md5mesh", b"vert 1 ( 1 0 ) 1 2", b"vert 1 ( 1 0 ) 1 1000000000000"),
    (MESH, "md5mesh", b"tri 1 2 1 3", b"tri 1 2 1 1000000000000"),
    (ANIM, "md5anim", b"numFrames 3", b"numFrames 99999999999"),
    (ANIM, "md5anim", b"numJoints 4", b"numJoints 99999999999"),
    (ANIM, "md5anim", b"numAnimatedComponents 7", b"numAnimatedComponents 99999999999"),
    (ANIM, "md5anim", b'"head" 1 56 3', b'"head" 1 56 99999999999'),
    # the largest counts the engine reads as written (beyond 32 bits they wrap)
    (MESH, "md5mesh", b"numverts 4", b"numverts 2147483647"),
    (MESH, "md5mesh", b"numJoints 2", b"numJoints 2147483647"),
    (ANIM, "md5anim", b"numFrames 3", b"numFrames 2147483647"),
    (ANIM, "md5anim", b"numAnimatedComponents 7", b"numAnimatedComponents 2147483647"),
]


@pytest.mark.parametrize("seed,kind,old,new", HUGE, ids=[h[3].decode() for h in HUGE])
def test_huge_declared_count_does_not_allocate(seed, kind, old, new):
    assert old in seed
    data = seed.replace(old, new, 1)
    check_bytes(data, kind)     # warm caches (registry, imports) outside the measurement
    tracemalloc.start()
    try:
        doc, diags = check_bytes(data, kind)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 8 * 1024 * 1024, f"peak {peak} bytes for a {len(data)}-byte file"
    assert diags, "a huge declared count must be reported"


# ---- reader defects found by these tests (fixed; kept as regressions) -------------------------
_FRAME_HEAD = (b'MD5Version 10\ncommandline ""\nnumFrames 1\nnumJoints 1\nframeRate 24\n'
               b'numAnimatedComponents 0\nhierarchy {\n"a" -1 0 0\n}\nbounds {\n( 0 0 0 ) ( 0 0 0 )\n}\n'
               b'baseframe {\n( 0 0 0 ) ( 0 0 0 )\n}\n')


def test_reader_wraps_a_huge_frame_number_as_the_engine_does():
    from schemas.lexer import engine_int
    doc = read(_FRAME_HEAD + b"frame 99999999999999999999999 {\n}\n", "md5anim")
    assert int(doc.frames.numbers[0]) == engine_int(99999999999999999999999) == -159383553
    assert [i.rule for i in doc.issues if i.rule == "integer-overflow"] == ["integer-overflow"]


def test_reader_frame_without_number_does_not_warn():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read(_FRAME_HEAD + b"frame", "md5anim")
