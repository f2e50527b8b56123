"""End to end: a real ``uvicorn app.main:app`` process on a free loopback port, driven by httpx
and by raw sockets. Reports must equal ``md5lint check --isolated --format json`` for the same
files; limits, the token and hostile bodies are checked on the wire.
"""
from __future__ import annotations

import json
import random
import socket
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest

from tests.helpers import md5lint
from tests.paths import CORPUS, EXAMPLES
from tests.seeds import BROKEN_MESH, VALID_MESH
from tests.service.test_api_support import Server, corpus_file, corpus_files

LIMIT = 1024 * 1024
TOKEN = "e2e-token"
HAVE_CORPUS = bool(corpus_files())
needs_corpus = pytest.mark.skipif(not HAVE_CORPUS, reason=f"corpus not found at {CORPUS}")


@pytest.fixture(scope="module")
def server():
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "2"}) as s:
        yield s


@pytest.fixture(scope="module")
def guarded():
    """A second server with a 1 MiB upload limit and an API token."""
    with Server({"MD5LINT_MAX_UPLOAD_BYTES": str(LIMIT), "MD5LINT_API_TOKEN": TOKEN,
                 "MD5LINT_EXECUTOR": "thread"}, ready_path="/healthz") as s:
        yield s


def cli_json(paths: list[Path], cwd: Path, *extra: str) -> dict:
    """``md5lint check --isolated --no-disk-pairing --format json`` run in ``cwd`` with bare file
    names: what the REST service checks (it never reads the disk)."""
    names = [str(p.relative_to(cwd)) for p in paths]
    r = md5lint("check", "--isolated", "--no-disk-pairing", "--format", "json", "--jobs", "1", *extra, *names,
                cwd=cwd, timeout=120)
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout)


def without_verdict(body: dict) -> dict:
    body = dict(body)
    assert body.pop("verdict") in ("valid", "invalid")
    return body


def post_raw(client: httpx.Client, name: str, data: bytes) -> dict:
    r = client.post("/validate", params={"filename": name}, content=data,
                    headers={"content-type": "application/octet-stream"})
    assert r.status_code == 200, r.text
    return r.json()


# --- reports equal the CLI's --------------------------------------------------------------------

@needs_corpus
def test_every_corpus_file_raw_equals_the_cli(server, tmp_path):
    """Each corpus file alone, as a raw body, against one CLI run over all of them.

    Every file is copied (outside the repository) into a folder of its own, so the CLI checks each
    one alone, exactly as a single-file request is checked. A few files are also compared with a
    CLI run on that file only, report for report.
    """
    files = corpus_files()
    copies = []
    for i, p in enumerate(files):
        d = tmp_path / f"{i:03d}"
        d.mkdir()
        copies.append(d / p.name)
        copies[-1].write_bytes(p.read_bytes())
    cli_entries = cli_json(copies, tmp_path)["files"]
    assert len(cli_entries) == len(files)
    with httpx.Client(base_url=server.url, timeout=120) as client:
        for path, copy, entry in zip(files, copies, cli_entries):
            assert entry.pop("path") == str(copy.relative_to(tmp_path))
            got = post_raw(client, path.name, path.read_bytes())
            assert got["files"] == [{"path": path.name, **entry}], path
            counts = {s: sum(d["severity"] == s for d in entry["diagnostics"]) for s in ("error", "warning", "info")}
            assert got["summary"] == {"files": 1, "errors": counts["error"], "warnings": counts["warning"],
                                      "infos": counts["info"]}
            assert got["verdict"] == ("invalid" if counts["error"] else "valid")
        for path in [p for p in files if "invalid" in p.name][:3] + files[:2]:
            got = post_raw(client, path.name, path.read_bytes())
            assert without_verdict(got) == cli_json([path], path.parent), path


@needs_corpus
def test_corpus_folders_multipart_equal_the_cli(server):
    folders = sorted({p.parent for p in corpus_files()})
    with httpx.Client(base_url=server.url, timeout=120) as client:
        for folder in folders:
            paths = sorted(p for p in corpus_files() if p.parent == folder)
            expected = cli_json(paths, folder)
            r = client.post("/validate", files=[("file", (p.name, p.read_bytes())) for p in paths])
            assert r.status_code == 200, r.text
            assert without_verdict(r.json()) == expected, folder


@needs_corpus
def test_explicit_mesh_equals_cli_mesh_option(server):
    mesh, anim = corpus_file("assimp/Bob.md5mesh"), corpus_file("assimp/Bob.md5anim")
    if not (mesh and anim):
        pytest.skip("Bob pair not in the corpus")
    expected = cli_json([anim], mesh.parent, "--mesh", mesh.name)
    with httpx.Client(base_url=server.url, timeout=60) as client:
        r = client.post("/validate", files=[("file", (mesh.name, mesh.read_bytes())),
                                            ("file", (anim.name, anim.read_bytes()))],
                        data={"mesh": mesh.name})
    got = without_verdict(r.json())
    by_path = {f["path"]: f for f in got["files"]}
    for f in expected["files"]:
        assert by_path[f["path"]] == f


def test_project_examples_equal_the_cli(server):
    files = sorted(p for p in EXAMPLES.rglob("*") if p.suffix in (".md5mesh", ".md5anim", ".md5camera")) \
        if EXAMPLES.is_dir() else []
    if not files:
        pytest.skip("no examples/ in the repository yet")
    with httpx.Client(base_url=server.url, timeout=60) as client:
        for p in files:
            assert without_verdict(post_raw(client, p.name, p.read_bytes())) == cli_json([p], p.parent), p
            r = client.post("/validate", files=[("file", (p.name, p.read_bytes()))])
            assert without_verdict(r.json()) == cli_json([p], p.parent), p


def test_inline_files_and_text_plain(server):
    with httpx.Client(base_url=server.url, timeout=60) as client:
        ok = client.post("/validate?kind=md5mesh", content=VALID_MESH, headers={"content-type": "text/plain"})
        assert ok.status_code == 200 and ok.json()["verdict"] == "valid"
        bad = client.post("/validate", files=[("file", ("b.md5mesh", BROKEN_MESH))])
        assert bad.status_code == 200 and bad.json()["verdict"] == "invalid"
        assert client.get("/healthz").json() == {"status": "ok"}
        assert client.get("/readyz").json()["executor"] == "process"
        assert client.get("/").status_code == 200


# --- limits and the token --------------------------------------------------------------------

def _status(sock: socket.socket) -> tuple[int, bytes]:
    buf = b""
    while b"\r\n\r\n" not in buf:
        chunk = sock.recv(65536)
        if not chunk:
            break
        buf += chunk
    head = buf.split(b"\r\n", 1)[0].split()
    return (int(head[1]) if len(head) > 1 else 0), buf


def _raw(url: str, request: bytes, *, close_write: bool = False) -> tuple[int, bytes]:
    host, port = url.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=30) as s:
        s.sendall(request)
        if close_write:
            s.shutdown(socket.SHUT_WR)
        return _status(s)


def test_413_on_declared_content_length_without_reading_the_body(guarded):
    # 100 MiB are declared but none is sent: only an early rejection can answer
    req = (b"POST /validate?filename=big.md5mesh HTTP/1.1\r\nHost: x\r\n"
           b"Content-Type: application/octet-stream\r\nContent-Length: 104857600\r\n"
           b"Authorization: Bearer " + TOKEN.encode() + b"\r\n\r\n")
    status, raw = _raw(guarded.url, req)
    assert status == 413
    body = json.loads(raw.split(b"\r\n\r\n", 1)[1] or b"{}") if raw.endswith(b"}") else {}
    assert not body or body["status"] == 413


def test_413_on_a_chunked_body_while_it_streams(guarded):
    host, port = guarded.url.removeprefix("http://").split(":")
    sent = 0
    status = 0
    with socket.create_connection((host, int(port)), timeout=30) as s:
        s.sendall(b"POST /validate?filename=big.md5mesh HTTP/1.1\r\nHost: x\r\n"
                  b"Content-Type: application/octet-stream\r\nTransfer-Encoding: chunked\r\n"
                  b"Authorization: Bearer " + TOKEN.encode() + b"\r\n\r\n")
        chunk = b"A" * 65536
        s.settimeout(0.05)
        try:
            while sent < 16 * LIMIT:            # bounded: at most 16x the limit
                s.sendall(b"%x\r\n%s\r\n" % (len(chunk), chunk))
                sent += len(chunk)
                try:
                    if s.recv(1, socket.MSG_PEEK):
                        break                   # the server answered before the body ended
                except (socket.timeout, BlockingIOError):
                    pass
        except (BrokenPipeError, ConnectionResetError):
            pass
        s.settimeout(30)
        status, _ = _status(s)
    assert status == 413
    assert sent < 16 * LIMIT                    # rejected while streaming, not at the end


def test_413_through_httpx_multipart(guarded):
    r = httpx.post(guarded.url + "/validate", files=[("file", ("big.md5mesh", b"x" * (LIMIT + 10)))],
                   headers={"authorization": f"Bearer {TOKEN}"}, timeout=30)
    assert r.status_code == 413 and r.headers["content-type"] == "application/problem+json"
    assert r.json()["limit"] == LIMIT


def test_401_without_the_token_and_healthz_open(guarded):
    assert httpx.get(guarded.url + "/healthz").status_code == 200
    r = httpx.post(guarded.url + "/validate?filename=a.md5mesh", content=VALID_MESH,
                   headers={"content-type": "application/octet-stream"})
    assert r.status_code == 401 and r.headers["content-type"] == "application/problem+json"
    assert r.headers["www-authenticate"].startswith("Bearer")
    r = httpx.post(guarded.url + "/validate?filename=a.md5mesh", content=VALID_MESH,
                   headers={"content-type": "application/octet-stream", "authorization": "Bearer nope"})
    assert r.status_code == 401
    r = httpx.post(guarded.url + "/validate?filename=a.md5mesh", content=VALID_MESH,
                   headers={"content-type": "application/octet-stream", "authorization": f"Bearer {TOKEN}"})
    assert r.status_code == 200 and r.json()["verdict"] == "valid"


# --- hostile input never gives a 5xx -----------------------------------------------------------

def _post(path: str, ctype: bytes, body: bytes, length: int | None = None, token: bool = True) -> bytes:
    n = len(body) if length is None else length
    head = (b"POST " + path.encode() + b" HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
            b"Content-Type: " + ctype + b"\r\nContent-Length: " + str(n).encode() + b"\r\n")
    if token:
        head += b"Authorization: Bearer " + TOKEN.encode() + b"\r\n"
    return head + b"\r\n" + body


HUGE_COUNTS = (b'MD5Version 10\ncommandline ""\nnumJoints 2147483647\nnumMeshes 999999999\n'
               b'joints {\n"a" -1 ( 0 0 0 ) ( 0 0 0 )\n}\nmesh {\nshader "x"\nnumverts 4000000000\n'
               b'vert 0 ( 0 0 ) 0 99999999999999999999\nnumtris 1e308\ntri 0 0 1 2\n'
               b'numweights -2147483649\nweight 0 0 1 ( 0 0 0 )\n}\n')
HUGE_ANIM = (b'MD5Version 10\ncommandline ""\nnumFrames 2147483647\nnumJoints 999999999\n'
             b'frameRate 0\nnumAnimatedComponents 1000000000000\nhierarchy {\n"a" -1 63 0\n}\n'
             b'bounds {\n( 0 0 0 ) ( 1 1 1 )\n}\nbaseframe {\n( 0 0 0 ) ( 0 0 0 )\n}\n'
             b'frame 0 {\n1 2 3 4 5 6\n}\n')


def test_hostile_bodies_never_5xx(server, guarded):
    rng = random.Random(1234)
    mp = b"multipart/form-data; boundary=BOUND"
    part = (b'--BOUND\r\nContent-Disposition: form-data; name="file"; filename="a.md5mesh"\r\n\r\n'
            + VALID_MESH + b"\r\n--BOUND--\r\n")
    cases = [
        _post("/validate?filename=r.md5mesh", b"application/octet-stream", rng.randbytes(200_000)),
        _post("/validate", b"application/octet-stream", rng.randbytes(5000)),
        _post("/validate?kind=md5anim", b"text/plain", rng.randbytes(5000)),
        _post("/validate", mp, rng.randbytes(50_000)),
        _post("/validate", mp, part[: len(part) // 2]),                          # truncated multipart
        _post("/validate", b"multipart/form-data; boundary=", part),
        _post("/validate", b"multipart/form-data; boundary=" + b"B" * 5000, part),
        _post("/validate", mp, part.replace(b'filename="a.md5mesh"', b'filename="../../../etc/passwd"')),
        _post("/validate", mp, part.replace(b'name="file"; ', b"")),
        _post("/validate", mp, b"--BOUND\r\n" + b"X-Header: " + b"h" * 100_000 + b"\r\n\r\nx\r\n--BOUND--\r\n"),
        _post("/validate", mp, (b'--BOUND\r\nContent-Disposition: form-data; name="f"\r\n\r\nv\r\n') * 2000
              + b"--BOUND--\r\n"),
        _post("/validate?filename=huge.md5mesh", b"application/octet-stream", HUGE_COUNTS),
        _post("/validate?filename=huge.md5anim", b"application/octet-stream", HUGE_ANIM),
        _post("/validate?filename=nul.md5mesh", b"application/octet-stream", VALID_MESH + b"\x00" * 1000),
        _post("/validate?filename=%00%ff.md5mesh&select=%00", b"application/octet-stream", VALID_MESH),
        _post("/validate?filename=x.md5mesh", b"application/octet-stream", VALID_MESH, length=10),   # too short
        _post("/validate?filename=x.md5mesh", b"application/octet-stream", VALID_MESH, length=-5),
        _post("/validate?filename=x.md5mesh", b"\xff\xfe", VALID_MESH),
        _post("/rules/" + "A" * 5000, b"text/plain", b""),
        b"POST /validate HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\nConnection: close\r\n\r\n",
        b"POST /validate HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nContent-Length: 7\r\n\r\nhello",
    ]
    # requests that never complete: the client stops writing, the server must not answer 5xx
    incomplete = [
        b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + rng.randbytes(100),     # a TLS hello
        rng.randbytes(3000),
        _post("/validate", mp, part, length=len(part) + 1000),        # body shorter than declared
        _post("/validate?filename=x.md5mesh", b"application/octet-stream", b"x" * 100, length=10**6),
    ]
    for srv in (server, guarded):
        for i, req in enumerate(cases + incomplete):
            try:
                status, raw = _raw(srv.url, req, close_write=i >= len(cases))
            except (ConnectionResetError, BrokenPipeError):
                continue                                     # the server hung up: not a 5xx
            assert status < 500, (srv.url, i, raw[:500])
            assert b"Traceback" not in raw
        assert httpx.get(srv.url + "/healthz").status_code == 200      # and the server is still up


def test_huge_declared_counts_are_reports(server):
    with httpx.Client(base_url=server.url, timeout=60) as client:
        for name, data in (("huge.md5mesh", HUGE_COUNTS), ("huge.md5anim", HUGE_ANIM)):
            body = post_raw(client, name, data)
            assert body["verdict"] == "invalid" and body["summary"]["errors"] >= 1


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_pool_workers_do_not_outlive_a_killed_server():
    import signal
    import time
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "2"}) as srv:
        workers = _children(srv.proc.pid)
        assert workers, "the process pool has no workers"
        srv.proc.send_signal(signal.SIGKILL)         # no graceful shutdown at all
        srv.proc.wait(timeout=20)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.2)
        alive = [w for w in workers if _alive(w)]
        assert not alive, f"workers left behind: {alive}"


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"
