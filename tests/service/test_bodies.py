"""Fast, in-process checks of the request-bounding pieces (app/api/bodies.py, admission.py,
limits.py and the route's budget problem), complementing the real-server tests in
test_hardening.py."""
from __future__ import annotations

import asyncio
import os
import subprocess
import sys

import pytest
from fastapi.testclient import TestClient

from app.api import work
from app.api.admission import Admission
from app.api.bodies import FOLDER_PREFIX, WRITE_BATCH, BodyMemory, RequestBodies, SpoolFolder
from app.api.pool import BudgetExceeded
from app.api.work import OnDisk
from app.main import create_app
from app.settings import Settings
from tests.seeds import BROKEN_MESH, VALID_MESH

OCTET = {"content-type": "application/octet-stream"}
PROBLEM = "application/problem+json"


def client(tmp_path, **settings) -> TestClient:
    settings.setdefault("executor", "thread")
    settings.setdefault("report_cache_bytes", 0)
    return TestClient(create_app(Settings(spool_dir=str(tmp_path), **settings)),
                      raise_server_exceptions=False)


def files_in(folder) -> list:
    return [p for p in folder.rglob("*") if p.is_file()]


# --- spools and the memory budget ----------------------------------------------------------------

def test_a_spool_stays_in_memory_within_its_share_then_moves_to_disk(tmp_path):
    async def scenario():
        memory = BodyMemory(10_000)
        folder = SpoolFolder(str(tmp_path))
        with RequestBodies(memory, 100, folder) as bodies:
            small, big = bodies.spool(), bodies.spool()
            await small.write(b"a" * 60)
            assert small.content() == b"a" * 60 and memory.held == 60
            await big.write(b"b" * 30)
            await big.write(b"c" * 30)           # the request's share (100) is used up: to disk
            await big.complete()
            content = big.content()
            assert isinstance(content, OnDisk) and content.size == 60 == len(content)
            assert work.load(content) == b"b" * 30 + b"c" * 30
            assert memory.held == 60 and bodies.in_memory == 60   # big's 30 bytes were given back
            await big.write(b"d" * 5)                # once on disk, always on disk
            with pytest.raises(RuntimeError):
                big.content()                        # not written yet: complete() first
            await big.complete()
            assert work.load(big.content()).endswith(b"ddddd")
            # content() closed the file: a form's many parts hold no descriptors
            fds = len(os.listdir("/proc/self/fd"))
            others = [bodies.spool() for _ in range(50)]
            for o in others:
                await o.write(b"e" * 200)
                await o.complete()
            assert all(isinstance(o.content(), OnDisk) for o in others)
            assert len(os.listdir("/proc/self/fd")) <= fds + 2
            path = content.path
            assert os.path.exists(path)
        assert not os.path.exists(path) and memory.held == 0 and bodies.in_memory == 0
        folder.close()
        assert not tmp_path.joinpath(folder.parent.name).exists() or not files_in(tmp_path)

    asyncio.run(scenario())


def test_the_server_wide_budget_sends_bytes_to_disk_at_once(tmp_path):
    async def scenario():
        memory = BodyMemory(50)
        folder = SpoolFolder(str(tmp_path))
        a = RequestBodies(memory, 1000, folder)
        b = RequestBodies(memory, 1000, folder)
        sa, sb = a.spool(), b.spool()
        await sa.write(b"x" * 40)
        await sb.write(b"y" * 40)                   # only 10 bytes of the budget left
        await sb.complete()
        assert sa.content() == b"x" * 40 and isinstance(sb.content(), OnDisk)
        assert memory.held == 40 and memory.peak == 40
        a.close()
        b.close()
        assert memory.held == 0 and not files_in(tmp_path)
        folder.close()

    asyncio.run(scenario())


def test_a_finely_sliced_body_costs_few_disk_writes(tmp_path):
    async def scenario():
        with RequestBodies(BodyMemory(1 << 20), 0, SpoolFolder(str(tmp_path))) as bodies:
            spool = bodies.spool()
            writes = []
            real = spool._write_to_disk
            spool._write_to_disk = lambda data: (writes.append(len(data)), real(data))
            for i in range(20_000):
                await spool.write(b"%09d\n" % i)
            await spool.complete()
            assert work.load(spool.content()) == b"".join(b"%09d\n" % i for i in range(20_000))
            assert len(writes) <= 200_000 // WRITE_BATCH + 2

    asyncio.run(scenario())


def test_stale_spool_folders_of_dead_servers_are_removed(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = tmp_path / f"{FOLDER_PREFIX}{dead}-abc123"
    live = tmp_path / f"{FOLDER_PREFIX}{os.getppid()}-def456"
    other = tmp_path / "unrelated"
    for d in (stale, live, other):
        d.mkdir()
        (d / "f.upload").write_bytes(b"x")
    folder = SpoolFolder(str(tmp_path))
    mine = folder.open()
    assert not stale.exists() and live.exists() and other.exists() and mine.is_dir()
    folder.close()
    assert not mine.exists()


def test_admission_counts_and_refuses_when_full():
    adm = Admission(2)
    a, b = adm.enter(), adm.enter()
    assert adm.receiving == 2 and adm.full and adm.enter() is None and adm.refused == 1
    a.received()
    assert adm.receiving == 1 and adm.validating == 1 and adm.in_flight == 2
    a.release()
    a.release()                                     # idempotent
    with b:
        pass
    assert adm.in_flight == 0 and not adm.full


# --- through the app (thread executor) -----------------------------------------------------------

def test_spooled_uploads_give_the_same_reports_and_leave_no_file(tmp_path):
    with client(tmp_path / "mem") as mem, client(tmp_path / "disk", spool_threshold_bytes=0) as disk:
        for c in (mem, disk):
            r = c.post("/validate?filename=b.md5mesh", content=BROKEN_MESH, headers=OCTET)
            assert r.status_code == 200
        raw = [c.post("/validate?filename=b.md5mesh", content=BROKEN_MESH, headers=OCTET).json()
               for c in (mem, disk)]
        assert raw[0] == raw[1] and raw[0]["verdict"] == "invalid"
        form = [c.post("/validate", files=[("file", ("a.md5mesh", VALID_MESH)),
                                           ("file", ("b.md5mesh", BROKEN_MESH))]).json()
                for c in (mem, disk)]
        assert form[0] == form[1] and [f["path"] for f in form[0]["files"]] == ["a.md5mesh", "b.md5mesh"]
        # errors after part of the body was spooled: still no file left
        h = {"content-type": "multipart/form-data; boundary=XYZ"}
        truncated = (b'--XYZ\r\nContent-Disposition: form-data; name="file"; filename="a.md5mesh"\r\n\r\n'
                     + VALID_MESH)
        r = disk.post("/validate", content=truncated, headers=h)
        assert r.status_code == 400 and r.headers["content-type"].startswith(PROBLEM)
        r = disk.post("/validate", files=[("file", ("a.md5mesh", VALID_MESH))], data={"mesh": "zz"})
        assert r.status_code == 422
        assert disk.app.state.body_memory.held == 0 == mem.app.state.body_memory.held
        assert not files_in(tmp_path)


def test_413_while_streaming_deletes_what_was_spooled(tmp_path):
    with client(tmp_path, max_upload_bytes=5000, spool_threshold_bytes=100) as c:
        def chunks():
            for _ in range(20):
                yield b"y" * 1000
        r = c.post("/validate?filename=x.md5mesh", content=chunks(), headers=OCTET)
        assert r.status_code == 413 and r.headers["content-type"].startswith(PROBLEM)
        assert not files_in(tmp_path)


def test_multipart_part_headers_are_bounded(tmp_path):
    """python-multipart bounds part headers (size and count), so the parser never accumulates an
    unbounded header in the event loop; this guards that against an upgrade."""
    h = {"content-type": "multipart/form-data; boundary=B"}
    start = b'--B\r\nContent-Disposition: form-data; name="file"; filename="a.md5mesh"\r\n'
    long_header = start + b"X-Pad: " + b"p" * 100_000 + b"\r\n\r\nx\r\n--B--\r\n"
    many_headers = start + b"X-A: b\r\n" * 1000 + b"\r\nx\r\n--B--\r\n"
    with client(tmp_path) as c:
        for body in (long_header, many_headers):
            r = c.post("/validate", content=body, headers=h)
            assert r.status_code == 400 and r.headers["content-type"].startswith(PROBLEM), r.text
        ok = start + b"X-Pad: " + b"p" * 1000 + b"\r\n\r\n" + VALID_MESH + b"\r\n--B--\r\n"
        assert c.post("/validate", content=ok, headers=h).status_code == 200
        assert not files_in(tmp_path)


def test_selector_count_and_query_length_are_bounded(tmp_path):
    with client(tmp_path) as c:
        many = ",".join(f"MD{i}" for i in range(300))
        r = c.post(f"/validate?select={many}", content=VALID_MESH, headers=OCTET)
        assert r.status_code == 422 and r.json()["limit"] == 256 and r.json()["errors"]
        r = c.post(f"/validate?select={'MD4,' * 10_000}", content=VALID_MESH, headers=OCTET)
        assert r.status_code == 414 and r.headers["content-type"].startswith(PROBLEM)
        # repeats and long-but-few lists are fine
        r = c.post(f"/validate?filename=b.md5mesh&select={'MD403,' * 1000}", content=BROKEN_MESH,
                   headers=OCTET)
        assert r.status_code == 200
        assert {d["code"] for d in r.json()["files"][0]["diagnostics"]} == {"MD403"}


@pytest.mark.parametrize("kind, limit, what", [("cpu", 60, "CPU time"), ("wall", 60, "wall-clock time"),
                                               ("memory", 2048, "memory")])
def test_budget_exceeded_is_a_422_problem_with_the_cli_hint(tmp_path, monkeypatch, kind, limit, what):
    def over(*args):
        raise BudgetExceeded(kind, limit, 61.0 if kind != "memory" else None)
    monkeypatch.setattr(work, "validate", over)
    with client(tmp_path) as c:
        r = c.post("/validate?select=MD4,MD5", files=[("file", ("my mesh.md5mesh", VALID_MESH))])
        assert r.status_code == 422 and r.headers["content-type"].startswith(PROBLEM)
        doc = r.json()
        assert doc["type"] == "/problems/budget-exceeded" and doc["budget"] == kind
        assert doc["title"] == f"Validation exceeded its {what} budget of {limit} {'MB' if kind == 'memory' else 's'}"
        command = "md5lint check --select MD4,MD5 'my mesh.md5mesh'"
        assert doc["command"] == command
        assert f"run `{command}` locally to check it without limits" in doc["detail"]
        assert c.get("/readyz").json()["in_flight"] == 0


def test_the_new_settings_and_their_defaults(monkeypatch):
    s = Settings(_env_file=None)
    assert s.body_idle_timeout_seconds == 30 and s.spool_threshold_bytes == 1 << 20
    assert s.body_memory_bytes == 256 << 20 and s.spool_dir is None
    assert (s.job_timeout_seconds, s.job_cpu_seconds, s.worker_memory_mb) == (60, 60, 2048)
    monkeypatch.setenv("MD5LINT_BODY_IDLE_TIMEOUT_SECONDS", "2.5")
    monkeypatch.setenv("MD5LINT_SPOOL_THRESHOLD_BYTES", "0")
    monkeypatch.setenv("MD5LINT_BODY_MEMORY_BYTES", "1000")
    monkeypatch.setenv("MD5LINT_SPOOL_DIR", " ")
    s = Settings(_env_file=None)
    assert s.body_idle_timeout_seconds == 2.5 and s.spool_threshold_bytes == 0
    assert s.body_memory_bytes == 1000 and s.spool_dir is None
    app = create_app(s)
    assert app.state.admission.capacity == s.max_concurrent_validations + s.queue_size
    assert app.state.pool.budget.cpu_seconds == 60 and app.state.body_memory.limit == 1000
