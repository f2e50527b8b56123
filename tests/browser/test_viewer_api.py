"""POST /preview and POST /report/sarif through FastAPI's TestClient (no browser needed).

The preview's numbers are checked against the project's own skinning: the skinned frames the
browser draws must be exactly what MD604 tests (rules/_shared/skinning.py, the engine's frame)."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from app import preview
from app.api import viewer
from rules._shared import skinning
from schemas.reader import read
from tests.browser.conftest import base_pair, one_error_250_warnings, shrink_bounds
from tests.generate import make_anim, make_mesh
from tests.service.test_api import assert_problem, make_client

SCHEMA = Path(__file__).resolve().parents[1] / "data" / "sarif-schema-2.1.0.json"


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


def post_preview(client, files: dict[str, bytes], **data):
    return client.post("/preview", files=[("file", (n, d)) for n, d in files.items()], data=data)


def payload_of(r) -> dict:
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == viewer.PREVIEW_TYPE
    body = r.content
    header = preview.parse(body)
    # every array is 8-byte aligned and inside the payload
    def refs(o):
        if isinstance(o, dict):
            if {"offset", "count", "dtype"} <= set(o):
                yield o
            else:
                for v in o.values():
                    yield from refs(v)
        elif isinstance(o, list):
            for v in o:
                yield from refs(v)
    size = {"f4": 4, "i4": 4, "u1": 1}
    for ref in refs(header):
        assert ref["offset"] % 8 == 0 and ref["offset"] + ref["count"] * size[ref["dtype"]] <= len(body)
        assert int(np.prod(ref["shape"])) == ref["count"]
    header["_body"] = body
    return header


def array_bytes(h) -> int:
    size = {"f4": 4, "i4": 4, "u1": 1}
    def walk(o):
        if isinstance(o, dict):
            if {"offset", "count", "dtype"} <= set(o):
                return o["count"] * size[o["dtype"]]
            return sum(walk(v) for k, v in o.items() if k != "_body")
        if isinstance(o, list):
            return sum(walk(v) for v in o)
        return 0
    return walk(h)


def arr(h, ref):
    return preview.array(h["_body"], ref)


def project_frames(mesh_data: bytes, anim_data: bytes):
    """Skinned vertices (F, V, 3) and joints (F, J, 3) of every frame by the project's skinning,
    exactly as MD604 poses them."""
    mesh, anim = read(mesh_data, "md5mesh"), read(anim_data, "md5anim")
    skin = skinning.mesh_skin(mesh)
    parents = mesh.joints.ints("parent")
    pose = skinning.pose_arrays(anim, parents)
    r, t = skinning.model_poses(skinning.engine_local_poses(*pose), parents)
    nf, nv = r.shape[0], skin.nverts
    v = skinning.skin_vertices(skin, r, t, np.repeat(np.arange(nf), nv), np.tile(np.arange(nv), nf))
    return skin, v.reshape(nf, nv, 3), t


# ---- /preview ------------------------------------------------------------------------------------
def test_preview_payload_shapes(client):
    m, a = base_pair(joints=12, verts=300, frames=24)
    h = payload_of(post_preview(client, {"imp.md5mesh": m.data, "imp_walk.md5anim": a.data}))
    assert h["format"] == "md5lint-preview" and h["version"] == preview.VERSION
    mesh, anim = h["files"]
    assert [mesh["path"], anim["path"]] == ["imp.md5mesh", "imp_walk.md5anim"]
    assert mesh["preview"] == "mesh" and mesh["notes"] == []
    assert mesh["joints"]["count"] == 12 and mesh["joints"]["names"][0] == "origin"
    assert arr(h, mesh["joints"]["parents"]).tolist() == m.parents.tolist()
    np.testing.assert_allclose(arr(h, mesh["joints"]["positions"]), m.joint_pos, atol=1e-4)
    g = mesh["geometry"]
    sm = m.meshes[0]
    assert (g["vertex_count"], g["tri_count"], g["weight_count"]) == (300, len(sm.tris), len(sm.bias))
    assert g["positions"]["shape"] == [300, 3] and g["tris"]["shape"] == [len(sm.tris), 3]
    assert arr(h, g["tris"]).tolist() == sm.tris.tolist()
    assert arr(h, g["flags"]).tolist() == [1] * 300
    assert arr(h, g["vert_weight_start"]).tolist() == sm.start.tolist()
    assert arr(h, g["vert_weight_count"]).tolist() == sm.count.tolist()
    assert arr(h, g["weight_joint"]).tolist() == sm.weight_joint.tolist()
    np.testing.assert_allclose(arr(h, g["positions"]), sm.bind, atol=1e-4)
    assert g["submeshes"] == [{"index": 0, "shader": "models/gen/part0", "first_vertex": 0, "vertex_count": 300,
                               "first_tri": 0, "tri_count": len(sm.tris), "first_weight": 0,
                               "weight_count": len(sm.bias)}]
    assert anim["preview"] == "anim" and anim["mesh_file"] == 0 and anim["paired_mesh"] == "imp.md5mesh"
    assert anim["pairing"] == "folder" and anim["frame_count"] == 24 and anim["frame_rate"] == 24
    assert arr(h, anim["bounds"]).shape == (24, 6)
    p = anim["poses"]
    assert arr(h, p["frames"]).tolist() == list(range(24)) and p["subsampled"] is False
    assert p["skeleton"] == "mesh"
    assert arr(h, p["joints"]).shape == (24, 12, 3) and arr(h, p["vertices"]).shape == (24, 300, 3)
    assert p["offending"] == [] and p["offending_count"] == 0      # generated bounds are exact


def test_preview_frames_equal_the_projects_skinning(client):
    """In the engine's frame: the root's baseframe translation is taken off (a non-zero one here)."""
    m = make_mesh(joints=10, verts=200, seed=3)
    a = make_anim(m, frames=16, seed=3, root_offset=(4.0, -2.5, 30.0))
    h = payload_of(post_preview(client, {"ogre.md5mesh": m.data, "ogre_run.md5anim": a.data}))
    skin, verts, joints = project_frames(m.data, a.data)
    mesh, anim = h["files"]
    assert np.array_equal(arr(h, mesh["geometry"]["positions"]), skin.bind.astype(np.float32))
    assert np.array_equal(arr(h, anim["poses"]["vertices"]), verts.astype(np.float32))
    assert np.array_equal(arr(h, anim["poses"]["joints"]), joints.astype(np.float32))
    # and those are the generator's engine-frame poses: its exact bounds contain them
    assert anim["poses"]["offending_count"] == 0
    ex = arr(h, anim["poses"]["excess"])
    assert ex.shape == (16,) and (ex <= preview.TOLERANCE).all()


def test_preview_marks_the_md604_frame_like_the_rule(client):
    m, a = base_pair(frames=24)
    bad = shrink_bounds(a.data, 7, "maxz", 10.0)
    files = {"imp.md5mesh": m.data, "imp_walk.md5anim": bad}
    report = client.post("/validate", files=[("file", (n, d)) for n, d in files.items()]).json()
    md604 = [d for f in report["files"] for d in f["diagnostics"] if d["code"] == "MD604"]
    assert [d["path"] for d in md604] == ["bounds[7].maxz"]
    p = payload_of(post_preview(client, files))["files"][1]["poses"]
    assert p["offending_count"] == 1
    assert p["offending"][0]["frame"] == 7 and p["offending"][0]["side"] == "+z"
    assert p["offending"][0]["excess"] == pytest.approx(10.0, abs=1e-3)


def test_preview_subsamples_within_the_budget_and_keeps_the_bad_frames(client, monkeypatch):
    m, a = base_pair(frames=60)
    bad = shrink_bounds(shrink_bounds(a.data, 41, "minx", 6.0), 13, "maxz", 9.0)
    monkeypatch.setattr(preview, "BYTE_BUDGET", 80_000)       # the mesh, and about 16 of the 60 frames
    r = post_preview(client, {"imp.md5mesh": m.data, "imp_walk.md5anim": bad})
    h = payload_of(r)
    p = h["files"][1]["poses"]
    frames = arr(h, p["frames"])
    assert p["subsampled"] is True and 4 <= frames.size < 30
    assert array_bytes(h) <= preview.BYTE_BUDGET
    assert {0, 13, 41, 59} <= set(frames.tolist()) and (np.diff(frames) > 0).all()
    assert [o["frame"] for o in p["offending"]] == [13, 41]          # worst first
    assert any("frames included" in n for n in h["files"][1]["notes"])
    # the included frames are still exact
    _, verts, _ = project_frames(m.data, bad)
    assert np.array_equal(arr(h, p["vertices"]), verts[frames].astype(np.float32))


def test_broken_files_give_a_partial_preview_and_200(client):
    m, a = base_pair()
    files = {
        "garbage.md5mesh": b"\x00\xff not a model { { (",
        "imp.md5mesh": m.data.replace(b"weight 2 ", b"weight 2 99 ", 1).replace(b"tri 3 ", b"tri 3 999 ", 1),
        "imp_walk.md5anim": a.data,
        "cut.md5anim": a.data[: len(a.data) // 3],
        "cam.md5camera": b"MD5Version 10\n",
        "empty.md5mesh": b"",
        "models.def": b'model imp { mesh models/imp.md5mesh anim walk models/imp_walk.md5anim }',
    }
    h = payload_of(post_preview(client, files, mesh="imp.md5mesh"))
    by = {f["path"]: f for f in h["files"]}
    assert list(by) == list(files)
    assert by["garbage.md5mesh"]["notes"] and by["empty.md5mesh"]["notes"]
    assert by["cam.md5camera"]["preview"] == "none" and by["cam.md5camera"]["notes"]
    mesh = by["imp.md5mesh"]
    assert mesh["preview"] == "mesh" and mesh["geometry"] is not None
    flags = arr(h, mesh["geometry"]["flags"])
    assert (flags != 1).sum() >= 1                       # the vertex with the bad weight is flagged
    assert arr(h, mesh["geometry"]["tris"])[3].tolist()[0] == 999   # kept as written, for the highlight
    walk = by["imp_walk.md5anim"]
    assert walk["pairing"] == "explicit" and walk["poses"] is not None
    assert by["cut.md5anim"]["preview"] == "anim"        # whatever could be read of it, never an error


def test_an_anim_alone_is_posed_on_its_own_skeleton(client):
    _, a = base_pair()
    h = payload_of(client.post("/preview?filename=walk.md5anim", content=a.data,
                               headers={"Content-Type": "application/octet-stream"}))
    (anim,) = h["files"]
    assert anim["mesh_file"] is None and anim["paired_mesh"] is None
    p = anim["poses"]
    assert p["skeleton"] == "anim" and p["vertices"] is None and p["excess"] is None
    assert arr(h, p["joints"]).shape == (24, 12, 3)


def test_a_mesh_too_large_keeps_its_skeleton(client, monkeypatch):
    monkeypatch.setattr(preview, "MAX_VERTICES", 100)
    m, a = base_pair()
    h = payload_of(post_preview(client, {"imp.md5mesh": m.data, "imp_walk.md5anim": a.data}))
    mesh, anim = h["files"]
    assert mesh["geometry"] is None and mesh["joints"] is not None
    assert any("too large" in n for n in mesh["notes"])
    assert anim["poses"]["vertices"] is None and anim["poses"]["skeleton"] == "mesh"


def test_preview_request_errors_are_problems(client):
    assert_problem(client.post("/preview"), 400)
    assert_problem(client.post("/preview", content=b"{}", headers={"Content-Type": "application/json"}), 415)
    m, _ = base_pair()
    body = assert_problem(post_preview(client, {"a.md5mesh": m.data}, mesh="b.md5mesh"), 422)
    assert "not one of the uploaded files" in body["detail"]


# ---- /report/sarif -------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sarif_validator():
    jsonschema = pytest.importorskip("jsonschema")
    return jsonschema.Draft4Validator(json.loads(SCHEMA.read_text()), format_checker=jsonschema.FormatChecker())


def test_report_sarif_converts_the_report_it_is_given(client, sarif_validator):
    files = one_error_250_warnings()
    r = client.post("/validate", files=[("file", (n, d)) for n, d in files.items()])
    report = r.json()
    s = client.post("/report/sarif", content=r.content, headers={"Content-Type": "application/json"})
    assert s.status_code == 200, s.text
    assert s.headers["content-type"].startswith("application/sarif+json")
    doc = s.json()
    sarif_validator.validate(doc)
    (run,) = doc["runs"]
    assert "originalUriBaseIds" not in run                # nothing about the server's folders
    total = sum(len(f["diagnostics"]) for f in report["files"])
    assert len(run["results"]) == total == 252
    assert {x["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] for x in run["results"]} == \
        {"imp.md5mesh", "imp_walk.md5anim"}
    assert sum(x["level"] == "error" for x in run["results"]) == 1


def test_report_sarif_errors_are_problems(client, monkeypatch):
    json_type = {"Content-Type": "application/json"}
    assert_problem(client.post("/report/sarif", content=b"", headers=json_type), 400)
    assert_problem(client.post("/report/sarif", content=b"{not json", headers=json_type), 400)
    assert_problem(client.post("/report/sarif", content=b"{}", headers={"Content-Type": "text/plain"}), 415)
    body = assert_problem(client.post("/report/sarif", content=b'{"files": 3}', headers=json_type), 422)
    assert body["errors"] and all(e["location"].startswith("body") for e in body["errors"])
    bad = {"tool": {"name": "md5lint", "version": "1"},
           "files": [{"path": "x", "kind": "md5mesh", "diagnostics": [{"code": "MD1"}]}]}
    assert_problem(client.post("/report/sarif", json=bad), 422)
    monkeypatch.setattr(viewer, "MAX_REPORT_BYTES", 100)
    ok = {"tool": {"name": "md5lint", "version": "1"}, "files": [], "summary": {}, "pad": "x" * 200}
    assert_problem(client.post("/report/sarif", json=ok), 413)


def test_an_unexpected_failure_still_answers_200_with_a_note(client, monkeypatch):
    def boom(files, mesh):
        raise RuntimeError("a bug")
    monkeypatch.setattr(preview, "_build", boom)
    m, _ = base_pair()
    h = payload_of(post_preview(client, {"imp.md5mesh": m.data}))
    assert h["notes"] == ["the preview failed (RuntimeError)"]
    assert h["files"] == [{"path": "imp.md5mesh", "kind": "unknown", "preview": "none", "notes": []}]


def test_the_viewer_routes_need_the_api_token_when_one_is_set():
    with make_client(api_token="s3cret") as c:
        m, _ = base_pair()
        assert_problem(post_preview(c, {"imp.md5mesh": m.data}), 401)
        assert_problem(c.post("/report/sarif", json={}), 401)
        r = c.post("/preview", files=[("file", ("imp.md5mesh", m.data))], headers={"Authorization": "Bearer s3cret"})
        assert r.status_code == 200
