"""The REST service through Starlette's TestClient: every endpoint and every error status."""
from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient

from app.api import uploads, work
from app.main import create_app
from tests.helpers import InputFile, check_files, make_report
from app.settings import MIB, Settings, get_settings

from tests.seeds import BROKEN_MESH, VALID_MESH
from tests.service.test_api_support import corpus_file

PROBLEM = "application/problem+json"
OCTET = {"content-type": "application/octet-stream"}


def make_client(**settings) -> TestClient:
    settings.setdefault("executor", "thread")
    settings.setdefault("report_cache_bytes", 0)
    return TestClient(create_app(Settings(**settings)), raise_server_exceptions=False)


@pytest.fixture(scope="module")
def client():
    with make_client() as c:
        yield c


def assert_problem(r, status: int) -> dict:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith(PROBLEM)
    body = r.json()
    assert body["status"] == status and body["title"] and body["type"]
    assert "Traceback" not in r.text
    return body


def service_report(name: str, data: bytes, **config) -> dict:
    from rules.config import LintConfig
    return make_report(check_files([InputFile(path=name, data=data)], LintConfig(**config))).model_dump(mode="json")


# --- settings --------------------------------------------------------------------------------

def test_settings_defaults_and_env(monkeypatch):
    s = Settings(_env_file=None)
    assert s.max_upload_bytes == 64 * MIB and s.port == 8000 and s.workers == 1
    assert s.api_token is None and s.cors_origins == [] and s.max_concurrent_validations >= 1
    monkeypatch.setenv("MD5LINT_MAX_UPLOAD_BYTES", "1234")
    monkeypatch.setenv("MD5LINT_CORS_ORIGINS", "http://a.test, http://b.test")
    monkeypatch.setenv("MD5LINT_API_TOKEN", "sekrit")
    monkeypatch.setenv("MD5LINT_QUEUE_SIZE", "3")
    s = Settings(_env_file=None)
    assert s.max_upload_bytes == 1234 and s.queue_size == 3
    assert s.cors_origins == ["http://a.test", "http://b.test"]
    assert s.api_token.get_secret_value() == "sekrit" and "sekrit" not in repr(s)
    monkeypatch.setenv("MD5LINT_CORS_ORIGINS", '["http://c.test"]')
    assert Settings(_env_file=None).cors_origins == ["http://c.test"]
    get_settings.cache_clear()
    assert get_settings() is get_settings()
    get_settings.cache_clear()


def test_sanitise_name():
    s = uploads.sanitise_name
    assert s("../../etc/passwd") == "passwd"
    assert s("C:\\models\\imp.md5mesh") == "imp.md5mesh"
    assert s("a\x00b\n.md5anim") == "ab.md5anim"
    assert s("..") == "upload" and s("") == "upload" and s(None, default="-") == "-"
    long = s("x" * 5000 + ".md5mesh")
    assert len(long) <= uploads.MAX_NAME and long.endswith(".md5mesh")


# --- probes, version, page, docs -------------------------------------------------------------

def test_healthz_readyz_version(client):
    assert client.get("/healthz").json() == {"status": "ok"}
    r = client.get("/readyz")
    assert r.status_code == 200 and r.json()["status"] == "ready"
    v = client.get("/version").json()
    assert v["name"] == "md5lint" and v["version"] and v["rules"] >= 0


def test_readyz_503_before_the_pool_starts():
    c = make_client()          # no `with`: the lifespan (pool start) has not run
    body = assert_problem(c.get("/readyz"), 503)
    assert "starting" in body["detail"]


def test_page_and_assets_are_self_hosted(client):
    r = client.get("/")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    page = r.text
    assert "not stored" in page and 'id="file-input"' in page and "/static/app.js" in page
    assert "default-src 'self'" in r.headers["content-security-policy"]
    for asset in ("/static/app.js", "/static/app.css", "/static/favicon.svg",
                  "/static/swagger-ui-bundle.js", "/static/swagger-ui.css"):
        assert client.get(asset).status_code == 200, asset
    for text in (page, client.get("/static/app.js").text, client.get("/docs").text):
        assert "cdn." not in text and "https://" not in text.replace("https://swagger.io", "")


def test_openapi_documents_both_request_forms_and_the_report(client):
    spec = client.get("/openapi.json").json()
    op = spec["paths"]["/validate"]["post"]
    content = op["requestBody"]["content"]
    assert {"multipart/form-data", "application/octet-stream", "text/plain"} <= set(content)
    assert content["multipart/form-data"]["schema"]["properties"]["file"]["type"] == "array"
    ok = op["responses"]["200"]["content"]["application/json"]["schema"]
    assert ok["$ref"].endswith("/ValidationReport")
    report = spec["components"]["schemas"]["ValidationReport"]
    assert {"tool", "files", "summary", "verdict"} <= set(report["properties"])
    assert "Diagnostic" in spec["components"]["schemas"]
    for status in ("400", "401", "413", "415", "422", "503"):
        assert PROBLEM in op["responses"][status]["content"], status
    names = {p["name"] for p in op["parameters"]}
    assert {"select", "ignore", "fail_on", "filename", "kind"} <= names
    docs = client.get("/docs")
    assert docs.status_code == 200 and "/static/swagger-ui-bundle.js" in docs.text


# --- rules -----------------------------------------------------------------------------------

def test_rules_catalogue_and_one_rule(client):
    from rules import registry
    rules = client.get("/rules").json()
    assert [r["code"] for r in rules] == [r.code for r in registry.all_rules()]
    html = client.get("/rules?format=html")
    assert html.headers["content-type"].startswith("text/html")
    if not rules:
        pytest.skip("no rules registered yet")
    first = registry.all_rules()[0]
    by_code = client.get(f"/rules/{first.code}").json()
    by_name = client.get(f"/rules/{first.name}").json()
    assert by_code == by_name and by_code["name"] == first.name and by_code["doc"] == first.doc
    from app import docs
    assert by_code == {**docs.rule_json(first), "docs_url": by_code["docs_url"]}   # = `md5lint rule --format json`
    assert by_code["docs_url"] == f"/rules/{first.code}?format=html"
    assert client.get(f"/rules/{first.code.lower()}").status_code == 200
    page = client.get(by_code["docs_url"])
    assert page.status_code == 200 and first.name in page.text and "<script" not in page.text
    negotiated = client.get(f"/rules/{first.code}", headers={"accept": "text/html,*/*"})
    assert negotiated.headers["content-type"].startswith("text/html")


def test_unknown_rule_and_unknown_path_are_404(client):
    assert "no-such-rule" in assert_problem(client.get("/rules/no-such-rule"), 404)["detail"]
    assert_problem(client.get("/no/such/path"), 404)
    assert_problem(client.get("/rules/MD403?format=xml"), 422)
    assert_problem(client.get("/validate"), 405)


def test_markdown_rendering_escapes_html():
    from app.api.ruledocs import markdown_to_html
    out = markdown_to_html("What it does\n------------\nA <b>bold</b> `x<y` ``a`b`` **strong** claim.\n\n"
                           "```md5mesh\n<script>\n```\n- one\n- two\n\n| a | b |\n|---|---|\n| `c` | d \\| e |\n")
    assert "<b>" not in out and "&lt;script&gt;" in out and "<code>x&lt;y</code>" in out
    assert "<code>a`b</code>" in out and "<strong>strong</strong>" in out and "---" not in out
    assert "<h2>What it does</h2>" in out and "<li>one</li>" in out
    assert "<th>a</th>" in out and "<td><code>c</code></td><td>d | e</td>" in out


# --- POST /validate --------------------------------------------------------------------------

def test_multipart_one_file_equals_the_service_report(client):
    r = client.post("/validate", files=[("file", ("broken.md5mesh", BROKEN_MESH))])
    assert r.status_code == 200 and r.headers["content-type"] == "application/json"
    body = r.json()
    assert body.pop("verdict") == "invalid"
    assert body == service_report("broken.md5mesh", BROKEN_MESH)
    assert any(d["code"] == "MD403" for d in body["files"][0]["diagnostics"])


def test_valid_file_gives_valid_verdict(client):
    r = client.post("/validate?filename=ok.md5mesh", content=VALID_MESH, headers=OCTET)
    body = r.json()
    assert r.status_code == 200 and body["summary"]["errors"] == 0, body
    assert body["verdict"] == "valid"


def test_raw_body_forms(client):
    expected = service_report("broken.md5mesh", BROKEN_MESH)
    r = client.post("/validate?filename=dir/../broken.md5mesh", content=BROKEN_MESH, headers=OCTET)
    assert {k: v for k, v in r.json().items() if k != "verdict"} == expected
    r = client.post("/validate?kind=md5mesh", content=BROKEN_MESH,
                    headers={"content-type": "text/plain; charset=utf-8"})
    body = r.json()
    assert body["files"][0]["path"] == "-" and body["files"][0]["kind"] == "md5mesh"
    assert body["files"][0]["diagnostics"] == expected["files"][0]["diagnostics"]
    # no name and no kind: sniffed from the content
    assert client.post("/validate", content=BROKEN_MESH, headers=OCTET).json()["files"][0]["kind"] == "md5mesh"
    # alias kinds as in the CLI
    assert client.post("/validate?kind=mesh", content=BROKEN_MESH, headers=OCTET).json()["files"][0]["kind"] == "md5mesh"


def test_empty_named_file_is_a_report_not_an_error(client):
    r = client.post("/validate?filename=empty.md5mesh", content=b"", headers=OCTET)
    assert r.status_code == 200 and r.json()["files"][0]["path"] == "empty.md5mesh"


def test_unparseable_model_is_a_200_report(client):
    r = client.post("/validate?filename=junk.md5mesh", content=bytes(range(256)) * 50, headers=OCTET)
    assert r.status_code == 200
    assert r.json()["verdict"] in ("valid", "invalid") and r.json()["files"][0]["kind"] == "md5mesh"


def test_several_files_one_entry_each_with_explicit_mesh(client):
    anim = corpus_file("assimp/Bob.md5anim")
    mesh = corpus_file("assimp/Bob.md5mesh")
    files = [("file", ("a.md5mesh", VALID_MESH)), ("file", ("b.md5mesh", BROKEN_MESH))]
    if anim and mesh:
        files += [("file", ("Bob.md5mesh", mesh.read_bytes())), ("file", ("Bob.md5anim", anim.read_bytes()))]
    r = client.post("/validate", files=files, data={"mesh": "Bob.md5mesh" if anim else "a.md5mesh"})
    assert r.status_code == 200, r.text
    assert [f["path"] for f in r.json()["files"]] == [name for _, (name, _) in files]
    if anim:
        from rules.config import LintConfig
        inputs = [InputFile(path=n, data=d) for _, (n, d) in files]
        expected = make_report(check_files(inputs, LintConfig(), mesh="Bob.md5mesh")).model_dump(mode="json")
        assert {k: v for k, v in r.json().items() if k != "verdict"} == expected


def test_mesh_must_name_an_uploaded_file(client):
    r = client.post("/validate", files=[("file", ("a.md5mesh", VALID_MESH))], data={"mesh": "other.md5mesh"})
    assert "other.md5mesh" in assert_problem(r, 422)["detail"]


@pytest.mark.parametrize("fail_on, verdict", [("error", "valid"), ("info", "invalid"), ("none", "valid")])
def test_fail_on_sets_the_verdict(client, fail_on, verdict):
    # the valid mesh has no errors; an info-level finding exists if any rule reports one
    r = client.post(f"/validate?filename=ok.md5mesh&fail_on={fail_on}", content=VALID_MESH, headers=OCTET)
    body = r.json()
    if fail_on == "info" and not body["summary"]["warnings"] + body["summary"]["infos"]:
        verdict = "valid"
    assert body["verdict"] == verdict
    from app.pipeline import verdict
    from schemas.report import FileReport
    warned = FileReport(path="w", kind="md5mesh", diagnostics=[d for d in body["files"][0]["diagnostics"]
                                                               if d["severity"] == "warning"][:1])
    if warned.diagnostics:
        assert verdict([(warned, "warning")]) == "invalid" and verdict([(warned, "error")]) == "valid"


def test_select_and_ignore_like_the_cli(client):
    body = client.post("/validate?filename=b.md5mesh&select=MD403", content=BROKEN_MESH, headers=OCTET).json()
    assert {d["code"] for d in body["files"][0]["diagnostics"]} == {"MD403"}
    body = client.post("/validate?filename=b.md5mesh&ignore=MD4,MD410", content=BROKEN_MESH,
                       headers=OCTET).json()
    assert not any(d["code"].startswith("MD4") for d in body["files"][0]["diagnostics"])
    # repeated parameters add up; MD5xx rules do not apply to a mesh
    body = client.post("/validate?filename=b.md5mesh&select=MD5&select=MD403", content=BROKEN_MESH,
                       headers=OCTET).json()
    assert {d["code"] for d in body["files"][0]["diagnostics"]} == {"MD403"}


@pytest.mark.parametrize("query", ["select=NOT-A-RULE", "ignore=MDX", "fail_on=fatal", "kind=obj",
                                   "select=MD9999"])
def test_bad_parameters_are_422(client, query):
    r = client.post(f"/validate?{query}", content=VALID_MESH, headers=OCTET)
    body = assert_problem(r, 422)
    assert body["detail"] and body["errors"]


def test_no_file_is_400(client):
    assert "No file" in assert_problem(client.post("/validate"), 400)["detail"]
    assert_problem(client.post("/validate", content=b"", headers=OCTET), 400)
    r = client.post("/validate", data={"mesh": "x"}, files=[("other", ("x.md5mesh", b"x"))])
    assert "no `file` part" in assert_problem(r, 400)["detail"]
    r = client.post("/validate", files={"file": (None, "not a file")})
    assert_problem(r, 400)


@pytest.mark.parametrize("ctype", ["application/json", "application/x-www-form-urlencoded",
                                   "image/png", "multipart/mixed; boundary=x"])
def test_unsupported_media_type_is_415(client, ctype):
    assert_problem(client.post("/validate", content=b"abc", headers={"content-type": ctype}), 415)


def test_body_without_content_type_is_415(client):
    r = client.post("/validate", content=b"abc", headers={"content-type": ""})
    assert r.status_code in (400, 415) and r.headers["content-type"].startswith(PROBLEM)


def test_malformed_multipart_is_400_not_500(client):
    h = {"content-type": "multipart/form-data; boundary=XYZ"}
    truncated = b'--XYZ\r\nContent-Disposition: form-data; name="file"; filename="a.md5mesh"\r\n\r\nMD5Ver'
    for body in (b"garbage", truncated, b"--XYZ\r\n\r\n\r\n--XYZ--", bytes(range(256))):
        r = client.post("/validate", content=body, headers=h)
        assert r.status_code < 500 and r.headers["content-type"].startswith(("application/json", PROBLEM))
    assert_problem(client.post("/validate", content=b"x", headers={"content-type": "multipart/form-data"}), 400)


def test_413_on_declared_and_streamed_size():
    with make_client(max_upload_bytes=1000) as c:
        body = assert_problem(c.post("/validate?filename=x.md5mesh", content=b"x" * 1001, headers=OCTET), 413)
        assert body["limit"] == 1000

        def chunks():          # a generator body is sent chunked, without Content-Length
            for _ in range(20):
                yield b"y" * 100

        assert_problem(c.post("/validate?filename=x.md5mesh", content=chunks(), headers=OCTET), 413)
        assert_problem(c.post("/validate", files=[("file", ("x.md5mesh", b"z" * 2000))]), 413)
        assert c.post("/validate?filename=x.md5mesh", content=b"x" * 1000, headers=OCTET).status_code == 200


def test_token_required_when_configured():
    with make_client(api_token="s3cret") as c:
        assert c.get("/healthz").status_code == 200
        assert c.get("/").status_code == 200
        for path in ("/version", "/rules"):
            body = assert_problem(c.get(path), 401)
            assert body["detail"]
        r = c.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=OCTET)
        assert_problem(r, 401)
        assert r.headers["www-authenticate"].startswith("Bearer")
        bad = {**OCTET, "authorization": "Bearer wrong"}
        assert_problem(c.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=bad), 401)
        assert_problem(c.get("/version", headers={"authorization": "Basic czNjcmV0"}), 401)
        good = {**OCTET, "authorization": "Bearer s3cret"}
        assert c.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=good).status_code == 200
        assert c.get("/version", headers=good).status_code == 200


def test_503_with_retry_after_when_the_queue_is_full():
    with make_client(max_concurrent_validations=1, queue_size=0, retry_after_seconds=7) as c:
        slot = c.app.state.admission.enter()     # one request admitted, no room for another
        r = c.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=OCTET)
        assert_problem(r, 503)
        assert r.headers["retry-after"] == "7"
        body = assert_problem(c.get("/readyz"), 503)
        assert body["receiving"] == 1 and body["capacity"] == 1
        slot.release()
        assert c.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=OCTET).status_code == 200
        ready = c.get("/readyz").json()
        assert ready["in_flight"] == ready["receiving"] == ready["running"] == ready["queued"] == 0


def test_unexpected_errors_are_problem_500_without_traceback(client, monkeypatch):
    def boom(*a, **k):
        raise RuntimeError("internal detail that must not leak")
    monkeypatch.setattr(work, "validate", boom)
    r = client.post("/validate?filename=a.md5mesh", content=VALID_MESH, headers=OCTET)
    body = assert_problem(r, 500)
    assert "internal detail" not in r.text


def test_cors_from_settings():
    with make_client(cors_origins=["http://tool.test"]) as c:
        pre = c.options("/validate", headers={"origin": "http://tool.test",
                                               "access-control-request-method": "POST",
                                               "access-control-request-headers": "authorization"})
        assert pre.status_code == 200
        assert pre.headers["access-control-allow-origin"] == "http://tool.test"
        r = c.get("/healthz", headers={"origin": "http://tool.test"})
        assert r.headers["access-control-allow-origin"] == "http://tool.test"
        r = c.get("/healthz", headers={"origin": "http://evil.test"})
        assert "access-control-allow-origin" not in r.headers
    with make_client() as c:
        assert "access-control-allow-origin" not in c.get("/healthz", headers={"origin": "http://tool.test"}).headers


def test_process_pool_gives_the_same_report():
    with make_client(executor="process", max_concurrent_validations=1) as c:
        assert c.get("/readyz").json()["executor"] == "process"
        r = c.post("/validate?filename=broken.md5mesh", content=BROKEN_MESH, headers=OCTET)
        assert r.status_code == 200
        body = r.json()
        assert body.pop("verdict") == "invalid"
        assert body == service_report("broken.md5mesh", BROKEN_MESH)


def test_repeated_requests_come_from_the_report_cache(monkeypatch):
    calls = []
    real = work.validate

    def counting(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(work, "validate", counting)
    with make_client(report_cache_bytes=1 << 20) as c:
        url = "/validate?filename=b.md5mesh"
        first = c.post(url, content=BROKEN_MESH, headers=OCTET)
        again = c.post(url, content=BROKEN_MESH, headers=OCTET)
        assert first.json() == again.json() and len(calls) == 1
        # anything that changes the report changes the key
        c.post(url + "&fail_on=never", content=BROKEN_MESH, headers=OCTET)
        c.post("/validate?filename=c.md5mesh", content=BROKEN_MESH, headers=OCTET)
        c.post(url, content=BROKEN_MESH + b"\n", headers=OCTET)
        c.post(url + "&select=MD403", content=BROKEN_MESH, headers=OCTET)
        assert len(calls) == 5
        assert c.app.state.cache.hits == 1


def test_report_cache_bounds():
    from app.api.cache import ReportCache
    cache = ReportCache(max_bytes=100, ttl=60)
    cache.put(b"a", b"x" * 20)
    cache.put(b"b", b"y" * 20)
    cache.put(b"big", b"z" * 26)            # more than a quarter of the budget: not kept
    assert cache.get(b"big") is None and cache.get(b"a") == b"x" * 20
    for i in range(10):
        cache.put(bytes([i]), b"w" * 20)
    assert cache.size <= 100 and cache.get(b"b") is None
    expired = ReportCache(max_bytes=100, ttl=-1)
    expired.put(b"a", b"x")
    assert expired.get(b"a") is None


def test_report_json_is_the_cli_schema(client):
    from app.api.models import ValidationReport
    body = client.post("/validate", files=[("file", ("b.md5mesh", BROKEN_MESH))]).json()
    ValidationReport.model_validate(body)
    assert json.loads(json.dumps(body)) == body
