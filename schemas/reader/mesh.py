"""The md5mesh reader (engine-behaviour.md §2.1)."""
from __future__ import annotations

import numpy as np

from schemas.blocks import JointBlock, TriBlock, VertBlock, WeightBlock
from schemas.document import Mesh, MeshDocument
from schemas.lexer import PUNCT
from schemas.reader.base import L_CLOSE, L_KW, L_NAME, L_NUM, L_OPEN, Reader
from schemas.reader.header import check_int_fields, finish, read_header
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numJoints", "numMeshes", "joints", "mesh"}
MESH_KNOWN = {"name", "shader", "numverts", "numtris", "numweights", "vert", "tri", "weight", "mesh"}

JOINT = (L_NAME, L_NUM, L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE, L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE)
VERT = (L_KW, L_NUM, L_OPEN, L_NUM, L_NUM, L_CLOSE, L_NUM, L_NUM)
TRI = (L_KW, L_NUM, L_NUM, L_NUM, L_NUM)
WEIGHT = (L_KW, L_NUM, L_NUM, L_NUM, L_OPEN, L_NUM, L_NUM, L_NUM, L_CLOSE)


def read_mesh(data: bytes, source: SourceMap) -> MeshDocument:
    r = Reader(data, source, concat_strings=True)
    doc = MeshDocument(source=source)
    body = read_header(r, KNOWN, doc)
    if body:
        doc.num_joints = r.keyword_int("numJoints", "numJoints", KNOWN)
        doc.num_meshes = r.keyword_int("numMeshes", "numMeshes", KNOWN)
        doc.joints = _joints(r)
        index = 0
        while r.is_kw("mesh") or (index == 0 and not r.at_eof()):
            if not r.is_kw("mesh"):
                r.unexpected("'mesh'", f"meshes[{index}]")
                if not _skip_to(r, "mesh"):
                    break
            doc.meshes.append(_mesh(r, index))
            index += 1
        doc.complete = True
    if not body and doc.variant in ("v6", "v6-body") and b"numbones" in data:
        from schemas.reader.v6 import read_v6_mesh
        doc.variant_issues = read_v6_mesh(r)
    finish(r, doc, body)
    return doc


def _skip_to(r: Reader, kw: str) -> bool:
    while not r.at_eof():
        if r.is_kw(kw):
            return True
        r.advance()
    return False


def _joints(r: Reader) -> JointBlock:
    start = r.tok.start
    names: list[str] = []
    if r.open_block("joints", KNOWN, "joints"):
        vals, offs = r.read_rows(JOINT, None, (b"}",), "joints", names=names)
        end = r.close_block("joints", KNOWN)
    else:
        vals, offs, end = np.zeros((0, 7)), np.zeros(0, np.int64), start
    block = JointBlock(path="joints", values=vals, offsets=offs, names=(names + [""] * len(offs))[: len(offs)], start=start, end=end)
    check_int_fields(r, block)
    return block


def _mesh(r: Reader, index: int) -> Mesh:
    path = f"meshes[{index}]"
    start = r.tok.start
    if r.is_kw("mesh"):
        r.advance()
    r.expect_punct("{", path)
    name = shader = None
    if r.is_kw("name"):
        kw = r.advance()
        name = r.any_token_scalar(kw.start)
    if r.sync_to("shader", MESH_KNOWN, f"{path}.shader"):
        kw = r.advance()
        if r.tok.kind == PUNCT and r.tok.text == "}":
            r.unexpected("a shader name", f"{path}.shader")
        else:
            shader = r.any_token_scalar(kw.start)
    num_verts = r.keyword_int("numverts", f"{path}.numverts", MESH_KNOWN)
    vals, offs = r.read_rows(VERT, "vert", (b"numtris", b"}"), f"{path}.verts")
    verts = VertBlock(path=f"{path}.verts", values=vals, offsets=offs)
    num_tris = r.keyword_int("numtris", f"{path}.numtris", MESH_KNOWN)
    vals, offs = r.read_rows(TRI, "tri", (b"numweights", b"}"), f"{path}.tris")
    tris = TriBlock(path=f"{path}.tris", values=vals, offsets=offs)
    num_weights = r.keyword_int("numweights", f"{path}.numweights", MESH_KNOWN)
    vals, offs = r.read_rows(WEIGHT, "weight", (b"}",), f"{path}.weights")
    weights = WeightBlock(path=f"{path}.weights", values=vals, offsets=offs)
    end = r.close_block(path, {"mesh"})
    for b in (verts, tris, weights):
        check_int_fields(r, b)
    return Mesh(index=index, offset=start, end=end, name=name, shader=shader, num_verts=num_verts,
                num_tris=num_tris, num_weights=num_weights, verts=verts, tris=tris, weights=weights)
