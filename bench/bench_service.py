"""Service benchmark: a real uvicorn server on loopback, N concurrent httpx clients.

    .venv/bin/python bench/bench_service.py                      # 8 clients, 400 requests each phase
    .venv/bin/python bench/bench_service.py --clients 8 --requests 800 --executor thread
    .venv/bin/python bench/bench_service.py --probe-large mesh100  # /healthz while a 100 MB file validates
    .venv/bin/python bench/bench_service.py --probe-large FILE     # ... or while any file validates
    .venv/bin/python bench/bench_service.py --json bench/out/service.json

For each executor (``process``/``thread``, default both) it starts ``python -m uvicorn
app.main:app`` on a free 127.0.0.1 port, then in the same run on the same server:

* ``/healthz`` (trivial endpoint): N clients share a fixed number of requests;
* ``POST /validate`` with the 0.2 MB mesh as a raw body (the same number of requests).

* ``POST /validate`` with a body made unique per request (a trailing comment), so that no
  report can come from the server's report cache (app/api/cache.py): the cost of validating.

It prints requests/s, p50 and p99 latency and failures for each, and the ratios to /healthz. With
``--probe-large`` it also measures ``/healthz`` latency (one request every 20 ms) while one large
file validates: the figure behind the default executor (app/api/pool.py).

Targets on the 2-core machine: p50 < 30 ms for the 0.2 MB file at 8 clients, zero failures.
Loops are bounded by request count and by ``--deadline`` seconds; only loopback is used.
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import REPO, SPECS, Spec, ensure_file  # noqa: E402

# the 0.2 MB file
SMALL = Spec("service-0.2mb.md5mesh", False,
             ("mesh", "--joints", "71", "--meshes", "1", "--verts", "900", "--weights-per-vert", "2"),
             "0.2 MB mesh for the service benchmark")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    def __init__(self, executor: str, pool: int | None, max_upload: int):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        env = {**os.environ, "PYTHONPATH": str(REPO), "MD5LINT_EXECUTOR": executor,
               "MD5LINT_QUEUE_SIZE": "64", "MD5LINT_MAX_UPLOAD_BYTES": str(max_upload)}
        if pool:
            env["MD5LINT_MAX_CONCURRENT_VALIDATIONS"] = str(pool)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "uvicorn", "app.main:app", "--host", "127.0.0.1", "--port",
             str(self.port), "--log-level", "warning", "--no-access-log"],
            cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise SystemExit(f"server exited with code {self.proc.returncode}")
            try:
                if httpx.get(self.url + "/readyz", timeout=2).status_code == 200:
                    return
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        self.stop()
        raise SystemExit("server not ready in 60 s")

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)   # pool workers left in our own group
        except (ProcessLookupError, PermissionError):
            pass


def pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    v = sorted(values)
    k = min(len(v) - 1, max(0, round(q / 100 * (len(v) - 1))))
    return v[k]


async def load(url: str, clients: int, total: int, deadline: float, make_request) -> dict:
    """``clients`` concurrent connections share ``total`` requests; latencies in ms."""
    lat: list[float] = []
    failures: list[str] = []
    todo = iter(range(total))

    async def worker():
        async with httpx.AsyncClient(base_url=url, timeout=60) as client:
            for _ in todo:
                if time.monotonic() > deadline:
                    failures.append("deadline")
                    return
                t0 = time.perf_counter()
                try:
                    r = await make_request(client)
                    ok = r.status_code == 200
                    if not ok:
                        failures.append(f"HTTP {r.status_code}")
                except httpx.HTTPError as e:
                    ok = False
                    failures.append(type(e).__name__)
                if ok:
                    lat.append((time.perf_counter() - t0) * 1000)

    t0 = time.perf_counter()
    await asyncio.gather(*(worker() for _ in range(clients)))
    wall = time.perf_counter() - t0
    return {"requests": total, "ok": len(lat), "failures": len(failures),
            "failure_kinds": sorted(set(failures)), "wall_s": round(wall, 3),
            "rps": round(len(lat) / wall, 1) if wall else 0.0,
            "p50_ms": round(pct(lat, 50), 2), "p99_ms": round(pct(lat, 99), 2),
            "mean_ms": round(statistics.fmean(lat), 2) if lat else None}


async def probe_large(url: str, data: bytes, name: str, deadline: float) -> dict:
    """/healthz latency (one request every 20 ms) while one large file validates."""
    async with httpx.AsyncClient(base_url=url, timeout=600) as big, \
            httpx.AsyncClient(base_url=url, timeout=60) as probe:
        t0 = time.perf_counter()
        task = asyncio.create_task(big.post("/validate", params={"filename": name}, content=data,
                                            headers={"content-type": "application/octet-stream"}))
        lat: list[float] = []
        while not task.done() and time.monotonic() < deadline and len(lat) < 20000:
            s = time.perf_counter()
            r = await probe.get("/healthz")
            if r.status_code == 200:
                lat.append((time.perf_counter() - s) * 1000)
            await asyncio.sleep(0.02)
        resp = await task
        validate_s = time.perf_counter() - t0
    return {"file": name, "bytes": len(data), "validate_status": resp.status_code,
            "validate_s": round(validate_s, 2), "healthz_samples": len(lat),
            "healthz_p50_ms": round(pct(lat, 50), 2), "healthz_p99_ms": round(pct(lat, 99), 2),
            "healthz_max_ms": round(max(lat), 2) if lat else None}


async def bench_one(executor: str, args, small: bytes, large: tuple[str, bytes] | None) -> dict:
    srv = Server(executor, args.pool, max(64 << 20, (len(large[1]) if large else 0) + (1 << 20)))
    deadline = time.monotonic() + args.deadline
    try:
        def healthz(c):
            return c.get("/healthz")

        def validate(c):
            return c.post("/validate", params={"filename": SMALL.name}, content=small,
                          headers={"content-type": "application/octet-stream"})

        counter = iter(range(10**9))

        def validate_unique(c):
            # a trailing comment makes every body distinct: no report can come from the cache
            body = small + b"\n// bench request %d\n" % next(counter)
            return c.post("/validate", params={"filename": SMALL.name}, content=body,
                          headers={"content-type": "application/octet-stream"})

        await load(srv.url, args.clients, min(40, args.requests), deadline, validate)   # warm-up
        out = {"executor": executor, "clients": args.clients,
               "healthz": await load(srv.url, args.clients, args.requests, deadline, healthz),
               "validate": await load(srv.url, args.clients, args.requests, deadline, validate),
               "validate_unique": await load(srv.url, args.clients, args.requests, deadline,
                                             validate_unique)}
        if large:
            out["probe_large"] = await probe_large(srv.url, large[1], large[0], deadline)
        return out
    finally:
        srv.stop()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--requests", type=int, default=400, help="requests per phase (shared by the clients)")
    ap.add_argument("--executor", choices=("process", "thread", "both"), default="both")
    ap.add_argument("--pool", type=int, default=None, help="MD5LINT_MAX_CONCURRENT_VALIDATIONS (default: cores)")
    ap.add_argument("--probe-large", metavar="SPEC", default=None,
                    help="also validate one large file: a generated one "
                         f"({', '.join(s.name.split('.')[0] for s in SPECS)}) or a path")
    ap.add_argument("--deadline", type=float, default=600, help="seconds per server before giving up")
    ap.add_argument("--json", metavar="PATH")
    args = ap.parse_args(argv)

    small_path = ensure_file(SMALL)
    small = small_path.read_bytes()
    large = None
    if args.probe_large:
        spec = next((s for s in SPECS if s.name.split(".")[0] == args.probe_large), None)
        if spec is not None:
            p = ensure_file(spec)
        elif Path(args.probe_large).is_file():
            p = Path(args.probe_large)
        else:
            ap.error(f"--probe-large: not a spec name or a file: {args.probe_large!r}")
        large = (p.name, p.read_bytes())
    executors = ("process", "thread") if args.executor == "both" else (args.executor,)
    print(f"file: {SMALL.name} ({len(small) / 1e6:.2f} MB), {args.clients} clients, "
          f"{args.requests} requests per phase, {os.cpu_count()} CPUs", flush=True)
    results = []
    for ex in executors:
        r = asyncio.run(bench_one(ex, args, small, large))
        results.append(r)
        h, v, u = r["healthz"], r["validate"], r["validate_unique"]
        print(f"\nexecutor={ex}")
        print(f"  {'endpoint':<36}{'req/s':>9}{'p50 ms':>9}{'p99 ms':>9}{'failures':>10}")
        for label, m in (("GET /healthz", h), ("POST /validate 0.2MB (same file)", v),
                         ("POST /validate 0.2MB (every body new)", u)):
            print(f"  {label:<36}{m['rps']:>9}{m['p50_ms']:>9}{m['p99_ms']:>9}{m['failures']:>10}")
        for label, m in (("same file", v), ("every body new", u)):
            if h["p50_ms"] and m["p50_ms"]:
                print(f"  {label} / healthz: p50 x{m['p50_ms'] / h['p50_ms']:.1f}, "
                      f"throughput /{h['rps'] / max(m['rps'], 0.1):.1f}")
            kinds = m["failure_kinds"]
            if kinds:
                print(f"  {label} failure kinds: {kinds}")
            target = m["p50_ms"] < 30 and m["failures"] == 0 and h["failures"] == 0
            print(f"  target for {label} (p50 < 30 ms, 0 failures): {'met' if target else 'NOT met'}")
        if "probe_large" in r:
            pl = r["probe_large"]
            print(f"  /healthz while {pl['file']} ({pl['bytes'] / 1e6:.0f} MB) validated in {pl['validate_s']} s "
                  f"(HTTP {pl['validate_status']}): p50 {pl['healthz_p50_ms']} ms, p99 {pl['healthz_p99_ms']} ms, "
                  f"max {pl['healthz_max_ms']} ms over {pl['healthz_samples']} probes")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"file_bytes": len(small), "results": results}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
