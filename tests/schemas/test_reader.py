"""Reader: engine-faithful lexing, tolerant recovery, and fast path == token path."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from schemas.lexer import NAME, NUM, PUNCT, STR, Lexer
from schemas.reader import read
from tests.conftest import corpus_files
from tests.paths import GEN_MD5

MESH = b"""MD5Version 10
commandline "test"

numJoints 2
numMeshes 1

joints {
\t"origin" -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )\t\t//
\t"Body" 0 ( 0 0 56.5 ) ( -0.5 -0.5 -0.5 )\t\t// origin
}

mesh {
\t// meshes: body
\tshader "models/x"
\tnumverts 3
\tvert 0 ( 0.1 0.2 ) 0 1
\tvert 1 ( 0.1 0.2 ) 1 1
\tvert 2 ( 0.1 0.2 ) 2 1
\tnumtris 1
\ttri 0 0 1 2
\tnumweights 3
\tweight 0 0 1 ( 1 2 3 )
\tweight 1 1 1 ( 1 2 3 )
\tweight 2 1 1 ( 1 -2 3 )
}
"""


def lex(data: bytes):
    lx = Lexer(data)
    out = []
    while True:
        t = lx.next()
        if t.kind == "eof":
            return out, lx
        out.append((t.kind, t.text))


def test_comments_and_strings():
    toks, lx = lex(b'a // c\n"x // not a comment" /* b\n c */ d')
    assert toks == [(NAME, "a"), (STR, "x // not a comment"), (NAME, "d")]
    assert lx.issues == []


def test_minus_is_separate_and_numbers_as_engine():
    toks, lx = lex(b"-5 - 5 .5 5. 1e-05 0x1F 010")
    kinds = [k for k, _ in toks]
    assert kinds == [PUNCT, NUM, PUNCT, NUM, NUM, NUM, NUM, NUM, NUM]
    lx2 = Lexer(b"0x1F 010")
    assert lx2.next().value == 31 and lx2.next().value == 8
    assert [i[0] for i in lx2.issues] == ["leading-zero-number"]


@pytest.mark.parametrize("text,rule", [
    (b"1.5E-05", "invalid-number"), (b"1,5", "invalid-number"), (b"1.#QNAN", "invalid-number"),
    (b"1.2.3", "invalid-number"), (b"@", "invalid-character"), (b"`", "invalid-character"),
    (b'"abc\n', "unterminated-string"), (b'"abc', "unterminated-string"), (b"/* x", "unterminated-comment"),
    (b"/* /* */", "nested-comment"), (b"\xef\xbb\xbf", "non-ascii-character"),
])
def test_lexical_issues(text, rule):
    _, lx = lex(text)
    assert [i[0] for i in lx.issues] == [rule]


def test_nul_is_recorded():
    _, lx = lex(b"a\x00b")
    assert lx.nuls == [1]


@pytest.mark.parametrize("eol", [b"\n", b"\r\n", b"\r"])
def test_line_endings(eol):
    data = MESH
    if eol == b"\r":
        # the engine's // comment runs to a LF: with CR-only line endings it eats the file
        data = b"\n".join(ln.split(b"//")[0] for ln in MESH.split(b"\n"))
    data = data.replace(b"\n", eol)
    doc = read(data, "md5mesh")
    assert doc.issues == []
    assert len(doc.meshes[0].weights) == 3
    # the third weight is on line 24 whatever the line ending
    assert doc.source.span(int(doc.meshes[0].weights.offsets[2])).line == 24


def test_reads_values():
    doc = read(MESH, "md5mesh")
    assert doc.joints.names == ["origin", "Body"]
    assert doc.joints.ints("parent").tolist() == [-1, 0]
    assert doc.meshes[0].weights.col("y").tolist() == [2, 2, -2]
    assert doc.num_joints.value == 2 and doc.meshes[0].shader.value == "models/x"


def issues(data: bytes, kind="md5mesh"):
    doc = read(data, kind)
    return [(i.rule, doc.source.span(i.start, i.end).line) for i in doc.issues]


@pytest.mark.parametrize("old,new,expected", [
    (b"numJoints", b"numjoints", [("unexpected-token", 4)]),
    (b'commandline "test"\n', b"", [("missing-commandline", 3)]),
    (b"vert 1 ( 0.1 0.2 ) 1 1", b"vert 1 ( 0.1 0.2 1 1", [("unexpected-token", 17)]),
    (b"weight 1 1 1 (", b"weight 1 1 nan (", [("invalid-number", 23)]),
    (b"weight 1 1 1 (", b"weight 1 1 +1 (", [("invalid-number", 23)]),
    (b"MD5Version 10", b"MD5Version 11", [("unsupported-version", 1)]),
    (b"MD5Version 10", b"MD5Version 6", [("unsupported-version", 1)]),
    (b"\tshader \"models/x\"\n", b"", [("unexpected-token", 14)]),
    (b"/ meshes: body", b"* meshes: body", [("unterminated-comment", 13)]),
    (b"tri 0 0 1 2", b"tri 0 0 -1.5 2", [("invalid-number", 20)]),
    (b"numtris", b"\x00numtris", [("invalid-character", 19)]),
    (b"numverts 3", b"numverts 1000000000000", [("integer-overflow", 15)]),   # wrapped as the engine does
])
def test_recovery_reports_one_issue(old, new, expected):
    data = MESH.replace(old, new, 1)
    assert data != MESH
    assert issues(data) == expected
    for i in read(data, "md5mesh").issues:   # every issue is placed in the structure, in sentence case
        assert i.path and not i.message[0].islower()


def test_paths_of_lexical_issues():
    doc = read(MESH.replace(b"weight 2 1 1 ( 1 -2 3 )", b"weight 2 1 1 ( 1 -2 3 ) @"), "md5mesh")
    assert [(i.rule, i.path) for i in doc.issues] == [("invalid-character", "meshes[0].weights[2]")]


def test_nul_inside_string():
    assert issues(MESH.replace(b'"models/x"', b'"models/\x00x"')) == [("invalid-character", 14)]


def test_v6_body_under_v10_header():
    data = b'MD5Version 10\ncommandline ""\nnumbones 2\nbone 0 {\n name "a"\n}\n'
    assert issues(data) == [("unsupported-version", 3)]


def test_empty_file():
    assert issues(b"") == [("unexpected-eof", 1)]


def test_trailing_nul_after_last_block_is_harmless():
    assert issues(MESH + b"\x00") == [("trailing-content", 26)]


def _gen(tmp_path, *args):
    out = tmp_path / ("f." + args[0] if args[0] != "mesh" else "f.md5mesh")
    out = tmp_path / ("g.md5mesh" if args[0] == "mesh" else "g.md5anim")
    subprocess.run([sys.executable, str(GEN_MD5), *args, "-o", str(out)], check=True, capture_output=True)
    return out.read_bytes()


def _equal_docs(a, b):
    assert [i.rule for i in a.issues] == [i.rule for i in b.issues]
    assert [(i.start, i.message) for i in a.issues] == [(i.start, i.message) for i in b.issues]
    if a.kind == "md5camera":
        return _equal_pairs([(a.camera, b.camera)])
    if a.kind == "md5mesh":
        pairs = [(a.joints, b.joints)]
        for ma, mb in zip(a.meshes, b.meshes, strict=True):
            pairs += [(ma.verts, mb.verts), (ma.tris, mb.tris), (ma.weights, mb.weights)]
    else:
        pairs = [(a.hierarchy, b.hierarchy), (a.bounds, b.bounds), (a.baseframe, b.baseframe)]
        if a.frames is None or b.frames is None:
            assert a.frames is None and b.frames is None
            return _equal_pairs(pairs)
        np.testing.assert_array_equal(a.frames.values, b.frames.values)
        np.testing.assert_array_equal(a.frames.starts, b.frames.starts)
        np.testing.assert_array_equal(a.frames.offsets, b.frames.offsets)
        np.testing.assert_array_equal(a.frames.numbers_float, b.frames.numbers_float)
    _equal_pairs(pairs)


def _equal_pairs(pairs):
    for x, y in pairs:
        assert (x is None) == (y is None)
        if x is None:
            continue
        np.testing.assert_array_equal(x.values, y.values)
        np.testing.assert_array_equal(x.offsets, y.offsets)


def _slow(data, kind, monkeypatch=None):
    """The document the token parser alone reads (and check that it was read that way)."""
    doc = read(data, kind, path="token")
    assert doc.read_path.get("fast", 0) == 0
    return doc


def _records(doc) -> int:
    blocks = [getattr(doc, n, None) for n in ("joints", "hierarchy", "bounds", "baseframe", "frames", "camera")]
    blocks += [b for m in getattr(doc, "meshes", []) for b in (m.verts, m.tris, m.weights)]
    return sum(len(b) for b in blocks if b is not None)


def _fast(data, kind):
    """The document read with the fast path wherever it applies (and check that it ran)."""
    doc = read(data, kind, path="fast")
    assert doc.read_path["fast"] > 0 or not _records(doc)
    return doc


@pytest.mark.skipif(not GEN_MD5.is_file(), reason="gen_md5.py not found")
def test_fast_path_equals_token_path_on_generated(tmp_path, monkeypatch):
    mesh = _gen(tmp_path, "mesh", "--joints", "20", "--meshes", "2", "--verts", "3000", "--weights-per-vert", "3",
                "--vary-weights", "--seed", "3")
    anim = _gen(tmp_path, "anim", "--joints", "20", "--frames", "60", "--seed", "3")
    for data, kind in ((mesh, "md5mesh"), (anim, "md5anim")):
        _equal_docs(_fast(data, kind), _slow(data, kind))


@pytest.mark.parametrize("path", corpus_files()[:200], ids=lambda p: p.name)
def test_fast_path_equals_token_path_on_corpus(path, monkeypatch):
    kind = path.suffix[1:]
    data = path.read_bytes()
    _equal_docs(_fast(data, kind), _slow(data, kind))


@pytest.mark.skipif(not GEN_MD5.is_file(), reason="gen_md5.py not found")
def test_fast_path_falls_back_on_defects(tmp_path, monkeypatch):
    """Defects planted in a large section are found exactly as the token parser finds them."""
    mesh = _gen(tmp_path, "mesh", "--joints", "10", "--meshes", "1", "--verts", "4000", "--weights-per-vert", "2",
                "--seed", "5")
    lines = mesh.split(b"\n")
    targets = [i for i, ln in enumerate(lines) if ln.strip().startswith(b"weight ")]
    lines[targets[10]] = lines[targets[10]].replace(b" ( ", b" (", 1)          # glued paren: valid
    lines[targets[20]] = lines[targets[20]].replace(b" ( ", b" ", 1)           # missing paren
    lines[targets[30]] = lines[targets[30]].replace(b"weight", b"weight5", 1)  # glued keyword
    lines[targets[40]] = lines[targets[40]] + b" 1.5E-05"                     # stray token
    lines[targets[50]] = lines[targets[50]].replace(b"weight 50 ", b"weight 050 ", 1)  # octal
    lines[targets[60]] = lines[targets[60]].replace(b"weight 60 ", b"weight 60 -", 1)  # '- 5' style sign
    data = b"\n".join(lines)
    fast_doc, slow_doc = _fast(data, "md5mesh"), _slow(data, "md5mesh")
    _equal_docs(fast_doc, slow_doc)
    assert [i.rule for i in fast_doc.issues].count("unexpected-token") >= 2
    assert fast_doc.read_path["token"] > 0       # the pieces with defects fell back to the token parser


@pytest.mark.parametrize("data", [b"a\nbb\r\nccc\n\nd", b"a\rbb\r\nc\nd", b"", b"\n\n\n"])
def test_source_map_counting_and_index_agree(data):
    from schemas.source import SourceMap
    counted = SourceMap(data)
    indexed = SourceMap(data)
    indexed.line_starts  # build the index first
    for off in range(len(data) + 1):
        assert counted.line_col(off) == indexed.line_col(off)


@pytest.mark.parametrize("joint_line", [
    b'\t"origin" -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )\t\t// } brace in a comment',
    b'\t"ori}gin" -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )',
    b'\torigin -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )',
    b'\t"origin" -1 (0 0 0) (-0.5 -0.5 -0.5) /* block */',
    b'\t"origin" -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 ) "extra"',
    b'\t"origin" -01 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )',
])
def test_named_fast_path_equals_token_path(joint_line, monkeypatch):
    data = MESH.replace(b'\t"origin" -1 ( 0 0 0 ) ( -0.5 -0.5 -0.5 )\t\t//', joint_line, 1)
    assert data != MESH
    fast_doc, slow_doc = read(data, "md5mesh", path="fast"), _slow(data, "md5mesh")
    _equal_docs(fast_doc, slow_doc)
    assert fast_doc.joints.names == slow_doc.joints.names
    assert [(i.rule, i.start) for i in fast_doc.issues] == [(i.rule, i.start) for i in slow_doc.issues]


@pytest.mark.parametrize("junk", [b"{{{{ {{", b"( ) [ ] , ;", b"{ ( {\t} x", b"{{ 5 {{", b"{{{ // c\n{{"])
@pytest.mark.parametrize("where", [b"\tnumtris 1\n", b"\tvert 1 ( 0.1 0.2 ) 1 1\n", b"\tweight 1 1 1 ( 1 2 3 )\n"])
def test_junk_runs_are_skipped_as_the_token_path_would(monkeypatch, junk, where):
    """Runs of one-character punctuation in a record are skipped at once (a hostile file of
    ``{{{{`` costs no lexing per brace), with the same diagnostics as skipping token by token."""
    from schemas.reader import base
    data = MESH.replace(where, where.rstrip(b"\n") + b" " + junk + b"\n" + junk * 3 + b"\n")

    def dump(doc):
        return [(i.rule, i.start, i.end, i.message) for i in doc.issues], [len(m.verts) for m in doc.meshes]
    fast = dump(read(data, "md5mesh"))
    monkeypatch.setattr(base, "_JUNK_CHARS", frozenset())
    slow = dump(read(data, "md5mesh"))
    assert fast == slow and fast[0]
