"""The service under attack (issue #9), against a REAL ``uvicorn app.main:app`` on a loopback port.

Budgets per validation (CPU, wall clock, memory), cancellation when the client goes away, worker
deaths that hurt only their own job, admission that counts bodies being received, the body idle
timeout, bounded memory for held-open uploads (spooled to disk, files always deleted), and bounded
event-loop work for huge selector lists. Nothing is mocked: the servers run with small limits
set through ``MD5LINT_*`` and are measured from outside (HTTP, raw sockets and /proc).
"""
from __future__ import annotations

import json
import os
import signal
import socket
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx
import pytest

from tests.generate import make_anim, make_mesh
from tests.seeds import VALID_MESH
from tests.service.test_api_support import Server

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")

MIB = 1024 * 1024
PROBLEM = "application/problem+json"
IDLE = 2.0                    # MD5LINT_BODY_IDLE_TIMEOUT_SECONDS of the main server
CLK = os.sysconf("SC_CLK_TCK")


# --- /proc helpers -----------------------------------------------------------------------------

def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def alive(pid: int) -> bool:
    s = _stat(pid)
    return s is not None and s[0] != "Z"


def cpu_seconds(pid: int) -> float:
    s = _stat(pid)
    return (int(s[11]) + int(s[12])) / CLK if s else 0.0


def workers(server_pid: int) -> list[int]:
    """The pool's worker processes (spawned children; not the resource tracker)."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        s = _stat(int(d.name))
        if s is None or int(s[1]) != server_pid or s[0] == "Z":
            continue
        try:
            if b"spawn_main" in (d / "cmdline").read_bytes():
                out.append(int(d.name))
        except OSError:
            pass
    return sorted(out)


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


def wait_for(pred, timeout: float, what: str, step: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(step)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


def busy_workers(srv: Server, n: int, timeout: float = 30) -> list[int]:
    """Wait until ``n`` jobs run (per /readyz) and ``n`` workers use CPU; return those pids."""
    wait_for(lambda: httpx.get(srv.url + "/readyz").json()["running"] >= n, timeout,
             f"{n} running jobs")

    def check():
        pids = workers(srv.proc.pid)
        before = {p: cpu_seconds(p) for p in pids}
        time.sleep(0.5)
        hot = sorted((p for p in pids if cpu_seconds(p) - before[p] >= 0.02),
                     key=lambda p: before[p] - cpu_seconds(p))
        return hot[:n] if len(hot) >= n else None
    return wait_for(check, timeout, f"{n} busy workers", step=0)


def spooled(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if p.is_file()]


# --- HTTP helpers ------------------------------------------------------------------------------

def multipart(files: list[tuple[str, bytes]]) -> tuple[str, bytes]:
    boundary = uuid.uuid4().hex
    parts = []
    for name, data in files:
        parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="file"; '
                     f'filename="{name}"\r\nContent-Type: application/octet-stream\r\n\r\n'.encode()
                     + data + b"\r\n")
    return f"multipart/form-data; boundary={boundary}", b"".join(parts) + f"--{boundary}--\r\n".encode()


def connect(srv: Server) -> socket.socket:
    s = socket.create_connection(("127.0.0.1", srv.port), timeout=60)
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return s


def head(path: str, ctype: str, length: int) -> bytes:
    return (f"POST {path} HTTP/1.1\r\nHost: x\r\nContent-Type: {ctype}\r\n"
            f"Content-Length: {length}\r\n\r\n").encode()


def read_response(s: socket.socket, timeout: float = 60) -> tuple[int, dict, bytes]:
    """(status, headers, body) of one response; status 0 when the server closed without one."""
    s.settimeout(timeout)
    buf = b""
    try:
        while b"\r\n\r\n" not in buf:
            chunk = s.recv(65536)
            if not chunk:
                return 0, {}, buf
            buf += chunk
    except (ConnectionResetError, BrokenPipeError):
        return 0, {}, buf
    top, _, rest = buf.partition(b"\r\n\r\n")
    lines = top.decode("latin-1").split("\r\n")
    headers = {k.strip().lower(): v.strip() for k, _, v in (ln.partition(":") for ln in lines[1:])}
    n = int(headers.get("content-length", "0"))
    try:
        while len(rest) < n:
            chunk = s.recv(65536)
            if not chunk:
                break
            rest += chunk
    except (ConnectionResetError, BrokenPipeError):
        pass
    return int(lines[0].split()[1]), headers, rest


def assert_problem(status: int, headers: dict, body: bytes, want: int) -> dict:
    assert status == want, (status, body[:500])
    assert headers["content-type"].startswith(PROBLEM)
    doc = json.loads(body)
    assert doc["status"] == want and doc["title"] and doc["type"]
    return doc


def post_small(srv: Server, timeout: float = 60) -> httpx.Response:
    return httpx.post(srv.url + "/validate?filename=ok.md5mesh", content=VALID_MESH,
                      headers={"content-type": "application/octet-stream"}, timeout=timeout)


# --- inputs ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def bomb() -> list[tuple[str, bytes]]:
    """A 24 MB mesh and an anim whose bounds are all too small: ~2-4 CPU-s and ~250 MB to check
    (an honest job, only larger than the budgets these tests set)."""
    m = make_mesh(verts=100000)
    return [("bomb.md5mesh", m.data),
            ("bomb.md5anim", make_anim(m, frames=300, bounds="joints", pad=-50).data)]


@pytest.fixture(scope="module")
def big_bomb() -> list[tuple[str, bytes]]:
    """The same with 6,000 frames: ~20 CPU-s, longer than the tests wait for it."""
    m = make_mesh(verts=100000)
    return [("big.md5mesh", m.data),
            ("big.md5anim", make_anim(m, frames=6000, bounds="joints", pad=-50).data)]


@pytest.fixture(scope="module")
def job() -> list[tuple[str, bytes]]:
    """A pair that validates within the default budgets in a few seconds (both files spooled): long
    enough to be running on both workers when a test kills one."""
    m = make_mesh(verts=100000)
    return [("job.md5mesh", m.data), ("job.md5anim", make_anim(m, frames=300, bounds="joints", pad=-50).data)]


# --- servers -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def spool_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("spool")


@pytest.fixture(scope="module")
def server(spool_root):
    """2 workers, 8 admission slots, a 2 s body idle timeout, the default budgets."""
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "2", "MD5LINT_QUEUE_SIZE": "6",
                 "MD5LINT_BODY_IDLE_TIMEOUT_SECONDS": str(IDLE), "MD5LINT_REPORT_CACHE_BYTES": "0",
                 "MD5LINT_SPOOL_DIR": str(spool_root / "main"), "MD5LINT_RETRY_AFTER_SECONDS": "3"}) as s:
        s.spool = spool_root / "main"
        yield s


@pytest.fixture(autouse=True)
def no_spooled_files_left(request, spool_root):
    yield
    wait_for(lambda: not spooled(spool_root), 10, f"temporary files to go: {spooled(spool_root)}")


BUDGETS = {
    "cpu": ({"MD5LINT_JOB_CPU_SECONDS": "1"}, "CPU time"),
    "wall": ({"MD5LINT_JOB_TIMEOUT_SECONDS": "1"}, "wall-clock time"),
    "memory": ({"MD5LINT_WORKER_MEMORY_MB": "320"}, "memory"),
}


@pytest.mark.parametrize("kind", sorted(BUDGETS))
def test_a_job_over_budget_is_422_naming_it_and_nothing_else_suffers(kind, bomb, spool_root):
    env, what = BUDGETS[kind]
    folder = spool_root / kind
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "2", "MD5LINT_SPOOL_DIR": str(folder),
                 "MD5LINT_REPORT_CACHE_BYTES": "0", **env}) as srv:
        before = workers(srv.proc.pid)
        assert len(before) == 2
        ctype, body = multipart(bomb)
        with ThreadPoolExecutor(1) as ex:
            t0 = time.monotonic()
            fut = ex.submit(httpx.post, srv.url + "/validate", content=body,
                            headers={"content-type": ctype}, timeout=120)
            wait_for(lambda: httpx.get(srv.url + "/readyz").json()["running"] == 1, 30, "the bomb to run")
            # a bystander on the other worker, while the bomb runs
            small = post_small(srv, timeout=30)
            assert small.status_code == 200 and small.json()["verdict"] == "valid"
            assert small.elapsed.total_seconds() < 2      # it did not wait for the bomb
            r = fut.result()
            elapsed = time.monotonic() - t0
        doc = assert_problem(r.status_code, dict(r.headers), r.content, 422)
        assert doc["type"] == "/problems/budget-exceeded" and doc["budget"] == kind
        assert what in doc["title"] and "budget" in doc["title"]
        assert "md5lint check bomb.md5mesh bomb.md5anim" in doc["detail"]
        assert "without limits" in doc["detail"] and doc["limit"]
        assert "Traceback" not in r.text
        assert elapsed < 30
        # its worker was replaced; the next requests are served
        wait_for(lambda: len(workers(srv.proc.pid)) == 2 and workers(srv.proc.pid) != before, 30,
                 "the worker to be replaced")
        assert post_small(srv).status_code == 200
        assert not spooled(folder)
        ready = httpx.get(srv.url + "/readyz").json()
        assert ready["in_flight"] == ready["running"] == ready["queued"] == 0


def test_client_gone_cancels_its_job_running_or_queued(server, big_bomb):
    """Three abandoned bombs on two workers: both running ones are killed, the queued one never runs."""
    ctype, body = multipart(big_bomb)
    socks = [connect(server) for _ in range(3)]
    try:
        for s in socks:
            s.sendall(head("/validate", ctype, len(body)) + body)
        hot = busy_workers(server, 2)
        wait_for(lambda: httpx.get(server.url + "/readyz").json()["queued"] == 1, 10, "one job queued")
    finally:
        for s in socks:
            s.close()
    wait_for(lambda: not any(alive(p) for p in hot), 5, "the abandoned jobs' workers to be killed")
    fresh = wait_for(lambda: w if len(w := workers(server.proc.pid)) == 2 and not set(w) & set(hot)
                     else None, 30, "two fresh workers")
    wait_for(lambda: httpx.get(server.url + "/readyz").json()["in_flight"] == 0, 10, "no request held")
    # once the fresh workers have warmed up no CPU is spent any more (the queued bomb never ran)
    def quiet():
        cpu0 = {p: cpu_seconds(p) for p in fresh}
        time.sleep(1.0)
        return sum(cpu_seconds(p) - cpu0[p] for p in fresh) < 0.1
    wait_for(quiet, 20, "the workers to go quiet", step=0)
    assert workers(server.proc.pid) == fresh
    assert post_small(server).status_code == 200


def test_a_killed_worker_fails_only_its_own_job(server, job):
    ctype, body = multipart(job)
    with ThreadPoolExecutor(2) as ex:
        futs = [ex.submit(httpx.post, server.url + "/validate", content=body,
                          headers={"content-type": ctype}, timeout=120) for _ in range(2)]
        victim, bystander = busy_workers(server, 2)
        os.kill(victim, signal.SIGKILL)
        # at once, while the victim's replacement starts: a new request is served, not refused
        after = post_small(server)
        results = [f.result() for f in futs]
    assert after.status_code == 200
    statuses = sorted(r.status_code for r in results)
    assert statuses == [200, 503], [r.text[:300] for r in results]
    crashed = next(r for r in results if r.status_code == 503)
    assert crashed.headers["content-type"].startswith(PROBLEM) and crashed.headers["retry-after"] == "3"
    ok = next(r for r in results if r.status_code == 200)
    assert [f["path"] for f in ok.json()["files"]] == ["job.md5mesh", "job.md5anim"]
    assert alive(bystander) and not alive(victim)
    wait_for(lambda: len(workers(server.proc.pid)) == 2, 30, "the replacement worker")
    assert post_small(server).status_code == 200


@pytest.mark.parametrize("chunked", [False, True])
def test_a_stalled_body_gets_408_and_frees_its_slot(server, chunked):
    s = connect(server)
    try:
        if chunked:
            s.sendall(b"POST /validate?filename=slow.md5mesh HTTP/1.1\r\nHost: x\r\n"
                      b"Content-Type: application/octet-stream\r\nTransfer-Encoding: chunked\r\n\r\n"
                      b"64\r\n" + b"x" * 100 + b"\r\n")
        else:
            s.sendall(head("/validate?filename=slow.md5mesh", "application/octet-stream", 10_000)
                      + b"x" * 100)
        t0 = time.monotonic()
        ready = wait_for(lambda: (r := httpx.get(server.url + "/readyz").json())["receiving"] == 1 and r,
                         IDLE, "the body to count as receiving")
        assert ready["in_flight"] == 1 and ready["running"] == ready["queued"] == 0
        status, headers, body = read_response(s, timeout=IDLE + 10)
        waited = time.monotonic() - t0
        if status:
            doc = assert_problem(status, headers, body, 408)
            assert doc["idle_timeout"] == IDLE
            assert headers.get("connection") == "close"
        assert IDLE - 0.5 < waited < IDLE + 3
        assert s.recv(1) == b""                       # and the connection is closed
    finally:
        s.close()
    assert httpx.get(server.url + "/readyz").json()["receiving"] == 0


def test_held_open_uploads_are_spooled_counted_and_bounded(server):
    """As many 60 MiB uploads as there are admission slots, held open: the server's memory stays
    flat (their bytes are in temporary files), /readyz counts them and refuses more, a further
    request is refused at once without its body being read, and every file goes with its request."""
    capacity = httpx.get(server.url + "/readyz").json()["capacity"]
    assert post_small(server).status_code == 200
    base = rss_mb(server.proc.pid)
    declared, sent_each = 60 * MIB, 16 * MIB
    socks = [connect(server) for _ in range(capacity)]
    try:
        for s in socks:
            s.sendall(head("/validate?filename=held.md5mesh", "application/octet-stream", declared))
        chunk = os.urandom(MIB)
        for _ in range(sent_each // MIB):
            for s in socks:
                s.sendall(chunk)
        wait_for(lambda: len(spooled(server.spool)) == capacity and
                 all(p.stat().st_size >= sent_each - 2 * MIB for p in spooled(server.spool)),
                 IDLE, "every upload to be on disk")
        grew = rss_mb(server.proc.pid) - base
        # without spooling the server would hold capacity x 16 MiB = 128 MiB more
        assert grew < capacity * 1 + 24, f"RSS grew by {grew:.0f} MiB"
        r = httpx.get(server.url + "/readyz")
        assert r.status_code == 503 and r.headers["retry-after"] == "3"
        assert r.json()["receiving"] == capacity and r.json()["in_flight"] == capacity
        # one more: refused at once, with nothing of its body sent yet
        extra = connect(server)
        try:
            t0 = time.monotonic()
            extra.sendall(head("/validate?filename=more.md5mesh", "application/octet-stream", declared))
            status, headers, body = read_response(extra, timeout=10)
            assert time.monotonic() - t0 < 2
            doc = assert_problem(status, headers, body, 503)
            assert headers["retry-after"] == "3" and doc["retry_after"] == 3
        finally:
            extra.close()
        assert httpx.get(server.url + "/healthz", timeout=5).status_code == 200
    finally:
        for s in socks:
            s.close()
    wait_for(lambda: not spooled(server.spool), 10, "the temporary files to be deleted")
    wait_for(lambda: httpx.get(server.url + "/readyz").json()["in_flight"] == 0, 10, "the slots")
    assert post_small(server).status_code == 200


def test_huge_selector_lists_are_refused_quickly_and_healthz_stays_fast(server):
    # ~62 KB (the attack's 60 KB list): past the service's 32 KiB query limit (uvicorn itself
    # refuses 64 KiB and more, as plain text); ~24 KB: within it, but too many selectors
    many = ",".join(f"MD{i}" for i in range(9_000))
    fits = ",".join(f"MD{i}" for i in range(4_000))
    assert 64 * 1024 > len(many) > 32 * 1024 > len(fits) + 100
    stop = threading.Event()
    lat: list[float] = []

    def probe():
        with httpx.Client(base_url=server.url, timeout=10) as c:
            while not stop.is_set():
                t0 = time.perf_counter()
                assert c.get("/healthz").status_code == 200
                lat.append(time.perf_counter() - t0)
                time.sleep(0.02)

    def attack(i: int) -> list[tuple[int, float, dict]]:
        out = []
        for j in range(12):
            sel = many if (i + j) % 2 else fits
            t0 = time.perf_counter()
            with connect(server) as sock:             # raw: httpx refuses URLs this long
                sock.sendall(head(f"/validate?select={sel}&ignore=MD4", "application/octet-stream",
                                  len(VALID_MESH)) + VALID_MESH)
                status, headers, body = read_response(sock, timeout=30)
            out.append((status, time.perf_counter() - t0, json.loads(body)))
        return out

    prober = threading.Thread(target=probe)
    prober.start()
    wait_for(lambda: lat, 10, "the first /healthz probe")
    try:
        with ThreadPoolExecutor(8) as ex:
            results = [x for chunk in ex.map(attack, range(8)) for x in chunk]
    finally:
        stop.set()
        prober.join()
    assert {s for s, _, _ in results} == {414, 422}
    for status, seconds, doc in results:
        assert doc["status"] == status and seconds < 1.0
        if status == 422:
            assert "at most 256" in doc["detail"] and doc["limit"] == 256
    assert len(lat) >= 5 and max(lat) < 0.5, f"/healthz max {max(lat):.3f} s over {len(lat)} probes"
    # a long but acceptable list still works
    ok = httpx.post(server.url + "/validate", params={"select": ",".join(["MD4"] * 500 + ["MD403"])},
                    content=VALID_MESH, headers={"content-type": "application/octet-stream"})
    assert ok.status_code == 200
