"""app.api.pool with real worker processes: isolation, budgets, cancellation, the queue, shutdown.

Nothing of the pool is mocked: each test starts a pool of spawned workers, kills or overloads
them for real and checks what the callers see. The job functions are in pool_jobs.py (workers
import them by name); most pools use its trivial warm-up so they start quickly, and one test
checks the real ``app.api.work.warm_up``. Every test also checks that it left no child process
(not even a zombie) behind.
"""
from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import textwrap
import time
from contextlib import asynccontextmanager
from pathlib import Path

import pytest

from app.api import work
from app.api.pool import Budget, BudgetExceeded, QueueFull, ValidationPool, WorkerCrashed
from tests.service import pool_jobs as jobs

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")

ROOT = Path(__file__).resolve().parents[2]


# --- helpers -----------------------------------------------------------------------------------

def _stat(pid: int) -> list[str] | None:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def alive(pid: int) -> bool:
    """Running (a zombie does not count)."""
    stat = _stat(pid)
    return stat is not None and stat[0] != "Z"


def children() -> set[int]:
    """This process's children, zombies included, except multiprocessing's resource tracker."""
    from multiprocessing import resource_tracker

    me = os.getpid()
    out = {int(d.name) for d in Path("/proc").iterdir()
           if d.name.isdigit() and (s := _stat(int(d.name))) is not None and int(s[1]) == me}
    out.discard(getattr(resource_tracker._resource_tracker, "_pid", None))
    return out


@pytest.fixture(autouse=True)
def no_leftover_processes():
    before = children()
    yield
    deadline = time.monotonic() + 5
    while (left := children() - before) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not left, f"processes left behind: {sorted(left)}"


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 50))


@asynccontextmanager
async def started_pool(max_concurrent: int = 1, queue_size: int = 0, **budget):
    limits = {"wall_seconds": 20, "cpu_seconds": 20, "memory_mb": 1024, **budget}
    pool = ValidationPool("process", max_concurrent, queue_size, budget=Budget(**limits),
                          warm_up=jobs.warm_up)
    await pool.start()
    try:
        yield pool
    finally:
        await pool.stop()


async def until(predicate, timeout: float = 10.0, what: str = "condition") -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        await asyncio.sleep(0.01)


async def pid_from(path: Path) -> int:
    """The pid a ``record_then_sleep`` job wrote once it started."""
    await until(path.exists, what=f"{path.name} to be written")
    return int(path.read_text())


# --- results, errors, the worker is reused -------------------------------------------------------

def test_results_and_exceptions_come_back_and_the_worker_is_reused():
    async def scenario():
        async with started_pool() as pool:
            assert pool.ready and pool.mode == "process" and pool.capacity == 1
            pid = await pool.run(jobs.pid)
            assert pid != os.getpid() and pool.worker_pids == [pid]
            big = os.urandom(3 * 1024 * 1024)               # travels out of band, both ways
            assert await pool.run(jobs.echo, big) == big
            nested = {"a": [1, b"x" * 100_000, ("t", None)], "b": "é"}
            assert await pool.run(jobs.echo, nested) == nested
            with pytest.raises(ValueError, match="boom") as e:
                await pool.run(jobs.fail, "boom")
            assert "pool_jobs.py" in str(e.value.__cause__)     # the worker's traceback
            assert await pool.run(jobs.pid) == pid               # an exception is not a crash
            assert pool.in_flight == 0
    run(scenario())


def test_jobs_that_cannot_travel_fail_alone():
    import types

    ghost = types.ModuleType("ghost_module")             # importable here, not in a worker
    exec("def job():\n    return 1\n", ghost.__dict__)
    sys.modules["ghost_module"] = ghost

    async def scenario():
        async with started_pool() as pool:
            pid = pool.worker_pids[0]
            with pytest.raises(Exception, match="pickle|lambda"):
                await pool.run(jobs.echo, lambda: None)  # never sent
            with pytest.raises(RuntimeError, match="could not be sent back"):
                await pool.run(jobs.unpicklable_result)
            assert pool.worker_pids == [pid]             # both times the worker was fine
            with pytest.raises(ModuleNotFoundError, match="ghost_module"):
                await pool.run(ghost.job)
            assert await pool.run(jobs.pid) != pid       # that worker was replaced
            assert pool.in_flight == 0
    try:
        run(scenario())
    finally:
        del sys.modules["ghost_module"]


# --- a dead worker fails only its own job ---------------------------------------------------------

def test_a_killed_worker_fails_only_its_job_and_the_next_job_gets_no_503(tmp_path):
    async def scenario():
        async with started_pool(max_concurrent=2, queue_size=0) as pool:
            flag = tmp_path / "a.pid"
            a = asyncio.ensure_future(pool.run(jobs.record_then_sleep, str(flag), 30))
            b = asyncio.ensure_future(pool.run(jobs.sleep_then, 2.0, "b"))
            victim = await pid_from(flag)
            os.kill(victim, signal.SIGKILL)
            with pytest.raises(WorkerCrashed, match="SIGKILL"):
                await asyncio.wait_for(a, 5)
            assert not b.done()                  # the other worker's job is untouched ...
            # ... and the next request is admitted at once (no QueueFull) while the killed
            # worker's replacement warms up: it waits for a worker instead of failing
            c = asyncio.ensure_future(pool.run(jobs.pid))
            assert await b == "b"
            assert await c != victim
            await until(lambda: len(pool.worker_pids) == 2 and victim not in pool.worker_pids,
                        what="the replacement worker")
            assert not alive(victim)
            assert pool.in_flight == 0
    run(scenario())


def test_a_crashing_job_is_worker_crashed_and_the_pool_recovers():
    async def scenario():
        async with started_pool() as pool:
            with pytest.raises(WorkerCrashed, match="exit code 3"):
                await pool.run(jobs.exit_now, 3)
            assert await pool.run(jobs.echo, "ok") == "ok"
    run(scenario())


def test_an_idle_worker_that_dies_is_replaced_and_the_next_job_succeeds():
    async def scenario():
        async with started_pool(max_concurrent=1, queue_size=0) as pool:
            victim = pool.worker_pids[0]
            os.kill(victim, signal.SIGKILL)
            # sent at once: it may even reach the dying worker, which never acknowledges it
            assert await pool.run(jobs.pid) != victim
            victim = pool.worker_pids[0]
            os.kill(victim, signal.SIGKILL)
            # replaced without any job asking for it
            await until(lambda: pool.worker_pids and victim not in pool.worker_pids,
                        what="the idle worker's replacement")
            assert await pool.run(jobs.pid) == pool.worker_pids[0]
    run(scenario())


# --- budgets -----------------------------------------------------------------------------------

def test_wall_clock_budget_kills_the_worker(tmp_path):
    async def scenario():
        async with started_pool(wall_seconds=1) as pool:
            flag = tmp_path / "slow.pid"
            t = time.monotonic()
            with pytest.raises(BudgetExceeded) as e:
                await pool.run(jobs.record_then_sleep, str(flag), 30)
            assert time.monotonic() - t < 4
            assert e.value.kind == "wall" and e.value.limit == 1 and 1 <= e.value.used < 4
            assert "wall-clock" in str(e.value)
            victim = int(flag.read_text())
            await until(lambda: not alive(victim), what="the slow worker to die")
            assert await pool.run(jobs.sleep_then, 0.2, "fine") == "fine"
    run(scenario())


def test_cpu_budget_is_per_job_and_stops_a_spinning_job():
    async def scenario():
        async with started_pool(wall_seconds=20, cpu_seconds=1) as pool:
            # two jobs under the budget: 1.2 s together, more than one budget
            await pool.run(jobs.burn_cpu, 0.6)
            await pool.run(jobs.burn_cpu, 0.6)
            t = time.monotonic()
            with pytest.raises(BudgetExceeded) as e:
                await pool.run(jobs.burn_cpu, 30)
            assert time.monotonic() - t < 8, "stopped by the CPU limit, not the wall clock"
            assert e.value.kind == "cpu" and e.value.limit == 1 and e.value.used >= 1
            assert "CPU" in str(e.value)
            assert await pool.run(jobs.echo, 1) == 1
    run(scenario())


def test_memory_budget_fails_the_job_and_recycles_the_worker():
    async def scenario():
        async with started_pool(memory_mb=400) as pool:
            before = pool.worker_pids[0]
            assert await pool.run(jobs.allocate, 64) == 64 * jobs.MIB
            with pytest.raises(BudgetExceeded) as e:
                await pool.run(jobs.allocate, 1024)
            assert e.value.kind == "memory" and e.value.limit == 400
            assert "memory" in str(e.value)
            after = await pool.run(jobs.pid)
            assert after != before                       # a fresh worker
            assert await pool.run(jobs.allocate, 64) == 64 * jobs.MIB
    run(scenario())


# --- cancellation and the queue -----------------------------------------------------------------

def test_cancelling_kills_a_running_job_and_drops_a_queued_one(tmp_path):
    async def scenario():
        async with started_pool(max_concurrent=1, queue_size=1) as pool:
            ran, queued = tmp_path / "running.pid", tmp_path / "queued.pid"
            a = asyncio.ensure_future(pool.run(jobs.record_then_sleep, str(ran), 30))
            victim = await pid_from(ran)
            b = asyncio.ensure_future(pool.run(jobs.record_then_sleep, str(queued), 0))
            await asyncio.sleep(0.2)
            assert pool.in_flight == 2 and pool.full
            b.cancel()
            a.cancel()
            for task in (a, b):
                with pytest.raises(asyncio.CancelledError):
                    await task
            assert pool.in_flight == 0
            await until(lambda: not alive(victim), timeout=5, what="the cancelled job's worker to die")
            assert await pool.run(jobs.pid) != victim    # replaced
            await asyncio.sleep(0.3)
            assert not queued.exists(), "the cancelled queued job ran"
    run(scenario())


def test_a_job_queued_behind_a_cancelled_one_runs_on_the_replacement(tmp_path):
    async def scenario():
        async with started_pool(max_concurrent=1, queue_size=1) as pool:
            ran = tmp_path / "running.pid"
            a = asyncio.ensure_future(pool.run(jobs.record_then_sleep, str(ran), 30))
            victim = await pid_from(ran)
            b = asyncio.ensure_future(pool.run(jobs.pid))
            await asyncio.sleep(0.1)
            a.cancel()
            assert await asyncio.wait_for(b, 10) != victim
            assert a.cancelled()
    run(scenario())


def test_queue_full_is_immediate():
    async def scenario():
        async with started_pool(max_concurrent=1, queue_size=1) as pool:
            a = asyncio.ensure_future(pool.run(jobs.sleep_then, 5))
            b = asyncio.ensure_future(pool.run(jobs.sleep_then, 0))
            await asyncio.sleep(0.1)
            assert pool.full and pool.in_flight == 2
            t = time.monotonic()
            with pytest.raises(QueueFull):
                await pool.run(jobs.pid)
            assert time.monotonic() - t < 0.1
            assert pool.in_flight == 2
            a.cancel()
            assert await b == "done"
    run(scenario())


# --- start and stop -----------------------------------------------------------------------------

def test_ready_only_after_warm_up_with_the_real_engine():
    async def scenario():
        pool = ValidationPool("process", 1, 0)           # default warm-up: app.api.work.warm_up
        assert not pool.ready
        starting = asyncio.ensure_future(pool.start())
        await asyncio.sleep(0.05)
        assert not pool.ready
        try:
            await starting
            assert pool.ready
            assert await pool.run(work.warm_up) is True
        finally:
            await pool.stop()
        assert not pool.ready
    run(scenario())


def test_stop_ends_every_worker_even_mid_job():
    async def scenario():
        pool = ValidationPool("process", 2, 0, warm_up=jobs.warm_up)
        await pool.start()
        pids = pool.worker_pids
        assert len(pids) == 2 and all(alive(p) for p in pids)
        a = asyncio.ensure_future(pool.run(jobs.sleep_then, 30))
        await asyncio.sleep(0.2)
        t = time.monotonic()
        await pool.stop()
        assert time.monotonic() - t < 5
        with pytest.raises(WorkerCrashed):
            await a
        assert not any(alive(p) for p in pids) and pool.worker_pids == []
        await pool.stop()                                  # idempotent
    run(scenario())


def test_workers_exit_when_the_server_is_killed():
    script = textwrap.dedent("""
        import asyncio, sys
        from app.api.pool import ValidationPool
        from tests.service import pool_jobs

        async def main():
            pool = ValidationPool("process", 2, 0, warm_up=pool_jobs.warm_up)
            await pool.start()
            print(*pool.worker_pids, flush=True)
            await asyncio.sleep(60)

        if __name__ == "__main__":
            asyncio.run(main())
    """)
    server = subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, stdout=subprocess.PIPE,
                              text=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    try:
        workers = [int(p) for p in server.stdout.readline().split()]
        assert len(workers) == 2 and all(alive(p) for p in workers)
    finally:
        server.kill()                       # SIGKILL: no shutdown code runs at all
        server.wait(10)
        server.stdout.close()
    deadline = time.monotonic() + 10
    while any(alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(p) for p in workers), "workers outlived the server"


# --- big uploads ---------------------------------------------------------------------------------

def test_a_60_mb_job_does_not_stall_the_event_loop():
    big = [("big.md5mesh", os.urandom(60 * 1024 * 1024), None)]

    async def worst_gap(pool) -> float:
        gaps: list[float] = []
        stop = asyncio.Event()

        async def ticker():
            last = time.perf_counter()
            while not stop.is_set():
                await asyncio.sleep(0.001)
                now = time.perf_counter()
                gaps.append(now - last)
                last = now

        task = asyncio.ensure_future(ticker())
        await asyncio.sleep(0.02)
        assert await pool.run(jobs.total_bytes, big) == len(big[0][1])
        stop.set()
        await task
        return max(gaps)

    async def scenario():
        async with started_pool() as pool:
            # best of three, so that one unlucky scheduling hiccup on a busy machine is not
            # blamed on the pool; copying 60 MB in the loop costs far more than this every time
            best = min([await worst_gap(pool) for _ in range(3)])
            assert best < 0.04, f"the event loop stalled {best * 1000:.0f} ms"
    run(scenario())


# --- thread mode -------------------------------------------------------------------------------

def test_thread_mode_runs_jobs_and_has_the_same_queue():
    async def scenario():
        pool = ValidationPool("thread", 1, 0, warm_up=jobs.warm_up)
        await pool.start()
        assert pool.ready and pool.mode == "thread"
        assert await pool.run(jobs.pid) == os.getpid()
        a = asyncio.ensure_future(pool.run(jobs.sleep_then, 0.3))
        await asyncio.sleep(0.05)
        with pytest.raises(QueueFull):
            await pool.run(jobs.pid)
        assert await a == "done"
        await pool.stop()
        assert not pool.ready
    run(scenario())
