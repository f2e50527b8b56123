"""MD5Version 6: one unsupported-version diagnostic by default; its structure checked on request."""
from __future__ import annotations

import pytest

from rules.config import LintConfig
from rules.engine import lint
from schemas.reader import read
from tests.seeds import V6_ANIM, V6_MESH

STRUCT = LintConfig(select=("unsupported-version",), options={"unsupported-version": {"check_structure": True}})


def found(data, config=None):
    doc = read(data)
    return [(d.rule, d.line, d.path) for d in lint(doc, config or LintConfig(select=("ALL",)))]


def test_one_diagnostic_by_default():
    assert found(V6_MESH) == [("unsupported-version", 4, "MD5Version")]
    assert found(V6_ANIM) == [("unsupported-version", 1, "MD5Version")]


def test_valid_v6_structure_adds_nothing():
    assert len(found(V6_MESH, STRUCT)) == 1
    assert len(found(V6_ANIM, STRUCT)) == 1


@pytest.mark.parametrize("old,new,path", [
    (b'parent "origin"', b'parent "nosuch"', "bones[1].parent"),
    (b"numverts 3", b"numverts 4", "meshes[0].numverts"),
    (b"weight 2 1 1.000000", b"weight 2 7 1.000000", "meshes[0].weights[2]"),
    (b"tri 0 0 1 2", b"tri 0 0 1 9", "meshes[0].tris[0]"),
    (b"vert 2 0 1 2 1", b"vert 2 0 1 2 5", "meshes[0].verts[2]"),
    (b"bindmat 1 0 0 0 1 0 0 0 1\n\tparent", b"bindmat 1 0 0 0 1 0 0 1\n\tparent", "bones[1]"),
])
def test_mesh_structure_defects(old, new, path):
    data = V6_MESH.replace(old, new, 1)
    assert data != V6_MESH
    got = found(data, STRUCT)
    assert len(got) == 2 and got[1][2] == path, got
    assert found(data) == found(V6_MESH)   # still one diagnostic without the option


@pytest.mark.parametrize("old,new,path", [
    (b'"yaw"', b'"twist"', "channels[0].attribute"),
    (b"keys 3", b"keys 4", "channels[0].keys"),
    (b"numchannels 1", b"numchannels 2", "numchannels"),
])
def test_anim_structure_defects(old, new, path):
    got = found(V6_ANIM.replace(old, new, 1), STRUCT)
    assert path in [p for _, _, p in got[1:]], got
