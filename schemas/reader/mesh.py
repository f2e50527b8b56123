"""The md5mesh reader (docs/engine.md §2.1)."""
from __future__ import annotations

import numpy as np

from schemas.blocks import JointBlock, TriBlock, VertBlock, WeightBlock
from schemas.document import Mesh, MeshDocument
from schemas.lexer import PUNCT
from schemas.reader.base import Reader
from schemas.reader.header import check_int_fields, end_of_file, read_header
from schemas.source import SourceMap

KNOWN = {"MD5Version", "commandline", "numJoints", "numMeshes", "joints", "mesh"}
MESH_KNOWN = {"name", "shader", "numverts", "numtris", "numweights", "vert", "tri", "weight", "mesh"}


def read_mesh(data: bytes, source: SourceMap, mode: str = "auto") -> MeshDocument:
    r = Reader(data, source, concat_strings=True, mode=mode)
    body, f = read_header(r, KNOWN)
    if body:
        f["num_joints"] = r.keyword_int("numJoints", "numJoints", KNOWN)
        f["num_meshes"] = r.keyword_int("numMeshes", "numMeshes", KNOWN)
        f["joints"] = _joints(r, f["num_joints"])
        meshes: list[Mesh] = []
        while r.is_kw("mesh") or (not meshes and not r.at_eof()):
            if not r.is_kw("mesh"):
                r.unexpected("'mesh'", f"meshes[{len(meshes)}]")
                if not _skip_to(r, "mesh"):
                    break
            meshes.append(_mesh(r, len(meshes)))
        f["meshes"] = meshes
        f["complete"] = True
    if not body and f.get("variant") in ("v6", "v6-body") and b"numbones" in data:
        from schemas.reader.v6 import read_v6_mesh
        f["variant_issues"] = read_v6_mesh(r)
    f.update(end_of_file(r, body))
    return MeshDocument(source=source, **f)


def _skip_to(r: Reader, kw: str) -> bool:
    while not r.at_eof():
        if r.is_kw(kw):
            return True
        r.advance()
    return False


def _ends(r: Reader, expected: str, path: str, what: str, present: int, declared) -> bool:
    """True when the block was read to its end; else (the file ended in it) say where, once."""
    if not r.at_eof():
        return True
    n = declared.int_value if declared is not None else None
    r.unexpected(expected, path, inside=f"{what} ({present} of {n} read)" if n is not None else what)
    return False


def _joints(r: Reader, num_joints) -> JointBlock:
    start = r.tok.start
    names: list[str] = []
    complete = False
    if r.open_block("joints", KNOWN, "joints"):
        r.within = ("the joints block", "joint", num_joints.int_value if num_joints is not None else None)
        vals, offs = r.read_rows(JointBlock.LAYOUT, (b"}",), "joints", names=names)
        complete = _ends(r, "'}'", "joints", "the joints block", len(offs), num_joints)
        r.within = None
        end = r.close_block("joints", KNOWN)
    else:
        vals, offs, end = np.zeros((0, len(JointBlock.FIELDS))), np.zeros(0, np.int64), start
    block = JointBlock(path="joints", values=vals, offsets=offs, complete=complete,
                       names=(names + [""] * len(offs))[: len(offs)], start=start, end=end)
    check_int_fields(r, block)
    return block


def _rows(r: Reader, cls, terminators: tuple[bytes, ...], path: str, index: int, declared, expected: str):
    noun = cls.LAYOUT.keyword
    r.within = (f"mesh {index}", noun, declared.int_value if declared is not None else None)
    vals, offs = r.read_rows(cls.LAYOUT, terminators, path)
    complete = _ends(r, expected, path, f"mesh {index}'s {noun}s", len(offs), declared)
    r.within = None
    return cls(path=path, values=vals, offsets=offs, complete=complete)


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
    verts = _rows(r, VertBlock, (b"numtris", b"}"), f"{path}.verts", index, num_verts, "'numtris'")
    num_tris = r.keyword_int("numtris", f"{path}.numtris", MESH_KNOWN)
    tris = _rows(r, TriBlock, (b"numweights", b"}"), f"{path}.tris", index, num_tris, "'numweights'")
    num_weights = r.keyword_int("numweights", f"{path}.numweights", MESH_KNOWN)
    weights = _rows(r, WeightBlock, (b"}",), f"{path}.weights", index, num_weights, "'}'")
    end = r.close_block(path, {"mesh"})
    for b in (verts, tris, weights):
        check_int_fields(r, b)
    return Mesh(index=index, offset=start, end=end, name=name, shader=shader, num_verts=num_verts,
                num_tris=num_tris, num_weights=num_weights, verts=verts, tris=tris, weights=weights)
