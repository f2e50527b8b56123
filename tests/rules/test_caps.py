"""Hostile inputs stay bounded: binary files get one diagnostic, floods of one rule are capped with
exact counts (reader: 1,000 listed per rule; a file lists at most ``listed_cap(size)`` diagnostics,
errors first, and a rule builds no more than that)."""
from __future__ import annotations

import os

from app.pipeline import listed_cap
from tests.helpers import InputFile, check_files, make_report
from schemas.lexer import ISSUE_CAP
from schemas.reader import read
from tests.seeds import MESH_HEAD


def test_binary_data_is_one_diagnostic():
    data = os.urandom(200_000) + b"\x00"
    doc = read(b"\x01" + data, "md5mesh")
    assert doc.kind == "md5mesh" and [i.rule for i in doc.issues] == ["invalid-character"]


def test_reader_floods_are_listed_up_to_the_cap_with_an_exact_count():
    junk = b" @" * (ISSUE_CAP + 250)
    doc = read(MESH_HEAD + b"mesh {\n" + junk + b"\n}\n", "md5mesh")
    bad = [i for i in doc.issues if i.rule == "invalid-character"]
    assert len(bad) == ISSUE_CAP + 1
    assert bad[-1].message.startswith("250 more invalid-character issues")


def test_rule_floods_are_capped_with_exact_counts():
    n = 10_005
    verts = b"".join(b"\tvert %d ( 0 0 ) %d 1\n" % (i, i) for i in range(n))
    tris = b"".join(b"\ttri %d %d %d %d\n" % (i, i, (i + 1) % n, (i + 2) % n) for i in range(n))
    weights = b"".join(b"\tweight %d 7 1 ( 0 0 0 )\n" % (i,) for i in range(n))
    mesh = (MESH_HEAD + b"mesh {\n\tshader \"s\"\n\tnumverts %d\n" % n + verts + b"\tnumtris %d\n" % n + tris
            + b"\tnumweights %d\n" % n + weights + b"}\n")
    [fr] = check_files([InputFile("big.md5mesh", mesh)])
    cap = listed_cap(len(mesh))
    assert 1_000 < cap < n
    listed = [d for d in fr.diagnostics if d.rule == "weight-joint-out-of-range"]
    assert len(fr.diagnostics) == len(listed) == cap and fr.truncated      # the errors win the cap
    assert fr.omitted["error"] == n - cap
    assert make_report([fr]).summary.errors == n
