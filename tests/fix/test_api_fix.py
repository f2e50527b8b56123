"""``POST /fix``: the raw-body answer (the fixed file, counts in headers), the multipart answer (JSON:
per file the diff and the fixed bytes, and the report of what remains), the same parameters, errors
and admission as ``POST /validate``, the OpenAPI document; and once against a real uvicorn with its
process pool."""
from __future__ import annotations

import base64

import httpx
import pytest
from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings
from tests.fix.conftest import MUTANTS, small_mesh, small_pair
from tests.helpers import InputFile, Plan, check, resolve
from tests.service.test_api_support import Server

BY = {m.name: m for m in MUTANTS}
OCTET = {"content-type": "application/octet-stream"}
PROBLEM = "application/problem+json"


def make_client(**settings) -> TestClient:
    settings.setdefault("executor", "thread")
    settings.setdefault("report_cache_bytes", 0)
    return TestClient(create_app(Settings(**settings)), raise_server_exceptions=False)


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


def test_raw_body_answers_the_fixed_file_with_its_counts(client):
    mesh = small_mesh(1)
    r = client.post("/fix?filename=box.md5mesh", content=BY["numverts-high"].plant(mesh.data), headers=OCTET)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/octet-stream"
    assert r.headers["content-disposition"].startswith('attachment; filename="box.md5mesh"')
    assert r.content == mesh.data
    assert (r.headers["x-md5lint-fixed"], r.headers["x-md5lint-remaining"], r.headers["x-md5lint-verdict"],
            r.headers["x-md5lint-changed"]) == ("1", "0", "valid", "true")
    assert "x-md5lint-refused" not in r.headers


def test_raw_body_without_fixes_answers_the_file_as_it_was(client):
    mesh = small_mesh(1)
    import re
    bad = re.sub(rb"(\tweight 0 )\d+", rb"\g<1>99", mesh.data, count=1)      # MD403: no fix
    r = client.post("/fix?filename=box.md5mesh", content=bad, headers=OCTET)
    assert r.status_code == 200 and r.content == bad
    assert r.headers["x-md5lint-changed"] == "false" and r.headers["x-md5lint-fixed"] == "0"
    assert int(r.headers["x-md5lint-remaining"]) >= 1 and r.headers["x-md5lint-verdict"] == "invalid"
    r = client.post("/fix?filename=box.md5mesh&fail_on=none", content=bad, headers=OCTET)
    assert r.headers["x-md5lint-verdict"] == "valid"


def test_unsafe_fixes_only_when_asked(client):
    _, anim = small_pair(2)
    planted = BY["numframes-low"].plant(anim.data)
    r = client.post("/fix?filename=a.md5anim", content=planted, headers=OCTET)
    assert r.content == planted and r.headers["x-md5lint-unsafe-fixable"] == "1"
    r = client.post("/fix?filename=a.md5anim&unsafe_fixes=true", content=planted, headers=OCTET)
    assert r.content == anim.data and r.headers["x-md5lint-unsafe-fixed"] == "1"


def test_a_file_that_cannot_be_fixed_says_why(client):
    broken = BY["numverts-high"].plant(small_mesh(3).data).replace(b"\ttri 3 ", b"\ttri 3 } ", 1)
    r = client.post("/fix?filename=x.md5mesh", content=broken, headers=OCTET)
    assert r.status_code == 200 and r.content == broken
    assert "cannot be read far enough" in r.headers["x-md5lint-refused"]
    r = client.post("/fix", files=[("file", ("x.md5mesh", broken))])
    f = r.json()["files"][0]
    assert f["changed"] is False and f["content"] is None and "cannot be read far enough" in f["refused"]


def test_multipart_answers_json_with_diffs_contents_and_the_report_of_what_remains(client):
    mesh, anim = small_pair(4, verts=120)
    m = BY["numverts-high"].plant(mesh.data)
    a = BY["shrunk-bounds"].plant(anim.data)
    other = anim.data
    r = client.post("/fix", files=[("file", ("m.md5mesh", m)), ("file", ("m_idle.md5anim", a)),
                                   ("file", ("m_walk.md5anim", other))], data={"mesh": "m.md5mesh"})
    assert r.status_code == 200, r.text
    body = r.json()
    files = {f["path"]: f for f in body["files"]}
    assert list(files) == ["m.md5mesh", "m_idle.md5anim", "m_walk.md5anim"]
    assert files["m.md5mesh"]["fixed"] == {"MD203": 1} and files["m_idle.md5anim"]["fixed"] == {"MD604": 1}
    assert base64.b64decode(files["m.md5mesh"]["content"]) == mesh.data
    fixed_anim = base64.b64decode(files["m_idle.md5anim"]["content"])
    assert files["m_walk.md5anim"] == {"path": "m_walk.md5anim", "changed": False, "fixed": {}, "unsafe": 0,
                                       "diff": "", "diff_truncated": False, "content": None, "refused": None,
                                       "errors": []}
    assert files["m.md5mesh"]["diff"].startswith("--- a/m.md5mesh\n+++ b/m.md5mesh\n@@ ")
    assert "-\tnumverts 123\n+\tnumverts 120\n" in files["m.md5mesh"]["diff"]
    report = body["report"]
    assert report["verdict"] == "valid" and report["summary"] == {"files": 3, "errors": 0, "warnings": 0, "infos": 0}
    expected = check(Plan(rc=resolve(None)), [InputFile("m.md5mesh", mesh.data), InputFile("m_idle.md5anim", fixed_anim),
                                              InputFile("m_walk.md5anim", other)], "m.md5mesh")
    assert report["files"] == [fr.model_dump(mode="json") for fr in expected]
    assert r.headers["cache-control"] == "no-store"


def test_select_and_ignore_choose_what_is_checked_and_so_fixed(client):
    mesh = small_mesh(5)
    planted = BY["vert-misnumbered"].plant(BY["numverts-high"].plant(mesh.data))
    r = client.post("/fix?filename=m.md5mesh&ignore=MD206", content=planted, headers=OCTET)
    assert r.headers["x-md5lint-fixed"] == "1" and b"\tvert 17 " in r.content
    r = client.post("/fix?filename=m.md5mesh&select=MD206", content=planted, headers=OCTET)
    assert r.headers["x-md5lint-fixed"] == "1" and b"numverts 43" in r.content


def test_errors_are_the_same_problems_as_validates(client):
    def problem(r, status):
        assert r.status_code == status, r.text
        assert r.headers["content-type"].startswith(PROBLEM)
        return r.json()
    problem(client.post("/fix?filename=a.md5mesh&select=MD999", content=b"x", headers=OCTET), 422)
    many = "&".join(f"select=MD{k:03d}" for k in range(300))
    assert "at most 256" in problem(client.post(f"/fix?filename=a.md5mesh&{many}", content=b"x", headers=OCTET), 422)["detail"]
    problem(client.post("/fix", content=b"x", headers={"content-type": "image/png"}), 415)
    problem(client.post("/fix"), 400)
    problem(client.post("/fix", files=[("file", ("a.md5mesh", b"x"))], data={"mesh": "b.md5mesh"}), 422)
    problem(client.post("/fix?unsafe_fixes=perhaps", content=b"x", headers=OCTET), 422)


def test_503_when_no_admission_slot_is_free():
    with make_client(max_concurrent_validations=1, queue_size=0, retry_after_seconds=5) as c:
        slot = c.app.state.admission.enter()
        r = c.post("/fix?filename=a.md5mesh", content=small_mesh(1).data, headers=OCTET)
        assert r.status_code == 503 and r.headers["retry-after"] == "5"
        slot.release()
        assert c.post("/fix?filename=a.md5mesh", content=small_mesh(1).data, headers=OCTET).status_code == 200


def test_over_budget_names_the_fix_command():
    from app.api.fixes import _over_budget
    from app.api.pool import BudgetExceeded
    p = _over_budget(BudgetExceeded("wall", 60.0, 61.0), [("m.md5mesh", b"", None)], None,
                     {"select": ("MD2",)}, True)
    assert p.status == 422 and p.extra["command"] == "md5lint check --fix --unsafe-fixes --select MD2 m.md5mesh"
    assert "`md5lint check --fix --unsafe-fixes --select MD2 m.md5mesh`" in p.detail and "each fix" in p.detail
    assert p.title.startswith("The fix exceeded")


def test_openapi_documents_fix(client):
    doc = client.get("/openapi.json").json()
    op = doc["paths"]["/fix"]["post"]
    assert set(op["requestBody"]["content"]) == {"multipart/form-data", "application/octet-stream", "text/plain"}
    ok = op["responses"]["200"]
    assert ok["content"]["application/json"]["schema"]["$ref"].endswith("/FixResult")
    assert ok["content"]["application/octet-stream"]["schema"]["format"] == "binary"
    assert {"X-Md5lint-Fixed", "X-Md5lint-Remaining", "X-Md5lint-Verdict"} <= set(ok["headers"])
    assert {p["name"] for p in op["parameters"]} >= {"select", "ignore", "fail_on", "unsafe_fixes", "filename", "mesh"}
    for status in ("400", "413", "415", "422", "503"):
        assert status in op["responses"]
    props = doc["components"]["schemas"]["FixedFileInfo"]["properties"]
    assert {"path", "changed", "fixed", "diff", "content", "refused"} <= set(props)


def test_fix_on_a_real_server_with_its_process_pool():
    """uvicorn on loopback, the deployed executor (spawned workers): the job pickles and imports."""
    mesh, anim = small_pair(6, verts=120)
    m = BY["octal-tri-corner"].plant(mesh.data)
    a = BY["shrunk-bounds"].plant(BY["frame-misnumbered"].plant(anim.data))
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "1", "MD5LINT_REPORT_CACHE_BYTES": "0"}) as s:
        r = httpx.post(s.url + "/fix", files=[("file", ("m.md5mesh", m)), ("file", ("m_idle.md5anim", a))],
                       timeout=60)
        assert r.status_code == 200, r.text
        body = r.json()
        assert [f["fixed"] for f in body["files"]] == [{"MD010": 1}, {"MD211": 1, "MD604": 1}]
        assert base64.b64decode(body["files"][0]["content"]) == mesh.data
        assert body["report"]["verdict"] == "valid"
        r = httpx.post(s.url + "/fix?filename=m.md5mesh", content=m, headers=OCTET, timeout=60)
        assert r.status_code == 200 and r.content == mesh.data and r.headers["x-md5lint-fixed"] == "1"
