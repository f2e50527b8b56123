"""md5lint on a checkout anyone can send as a pull request (issue #9): the CLI never opens anything but
regular files, never follows a walk out of the checked folders, reports what it cannot read and
goes on, handles any file name in every format, and turns bad input from the environment into
clear errors. The CLI runs in-process (``app.cli.main``)."""
from __future__ import annotations

import json
import os
import signal
import sys
import xml.etree.ElementTree as ET

import pytest

from app.cli import FORMAT_NAMES, main
from tests.generate import make_anim, make_def, make_mesh
from tests.seeds import MESH_BAD     # weight-joint-out-of-range

SECRET = "md5lint-test-secret-9f31c2"


@pytest.fixture
def cli(monkeypatch, capsys):
    """``md5lint ARGS`` in-process in a folder: (exit code, stdout, stderr), with a watchdog (a
    blocked open of a FIFO would hang forever)."""
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)
    monkeypatch.setenv("MD5LINT_TEST_SECRET", SECRET)

    def run(cwd, *args):
        monkeypatch.chdir(cwd)
        old = signal.signal(signal.SIGALRM, lambda *a: pytest.fail("md5lint blocked (opened a FIFO?)"))
        signal.alarm(60)
        try:
            code = main([*map(str, args)])
        finally:
            signal.alarm(0)
            signal.signal(signal.SIGALRM, old)
        out = capsys.readouterr()
        return code, out.out, out.err
    return run


@pytest.fixture
def tree(tmp_path):
    """A checkout with one valid mesh in models/."""
    (tmp_path / ".git").mkdir()
    (tmp_path / "models").mkdir()
    (tmp_path / "models" / "box.md5mesh").write_bytes(make_mesh(joints=3, verts=30, seed=1).data)
    return tmp_path


def reports(stdout):
    return {f["path"]: f for f in json.loads(stdout)["files"]}


def md903(report):
    return [d for d in report["diagnostics"] if d["code"] == "MD903"]


# ---- walks open only regular files inside the checked folders ----------------------------------

def test_symlink_to_proc_environ_is_skipped_never_read(tree, cli):
    (tree / "models" / "readme.md5mesh").symlink_to("/proc/self/environ")
    for fmt in FORMAT_NAMES:
        code, out, err = cli(tree, "check", "--format", fmt, "models")
        assert SECRET not in out + err, fmt
        assert code == 0, (fmt, out, err)
    code, out, _ = cli(tree, "check", "models")
    assert "models/readme.md5mesh: skipped (a symlink to a file outside the checked folders" in out
    assert out.rstrip().endswith("All checks passed: 1 file, no findings.")
    code, out, err = cli(tree, "check", "--format", "json", "models")
    assert list(reports(out)) == ["models/box.md5mesh"] and "readme.md5mesh: skipped" in err


def test_named_proc_file_is_an_error_not_read(tree, cli):
    (tree / "models" / "readme.md5mesh").symlink_to("/proc/self/environ")
    code, out, err = cli(tree, "check", "models/readme.md5mesh", "models/box.md5mesh")
    assert code == 1 and SECRET not in out + err
    assert "models/readme.md5mesh:1:1: MD903 error: Not read: a /proc-like pseudo file [unreadable-file]" in out
    code, out, _ = cli(tree, "check", "/proc/self/environ")
    assert code == 1 and SECRET not in out and "MD903" in out


def test_fifo_found_by_a_walk_is_skipped(tree, cli):
    os.mkfifo(tree / "models" / "pipe.md5anim")
    code, out, _ = cli(tree, "check", "models")
    assert code == 0 and "models/pipe.md5anim: skipped (a FIFO (named pipe))" in out


def test_named_fifo_is_an_error(tree, cli):
    os.mkfifo(tree / "models" / "pipe.md5anim")
    code, out, _ = cli(tree, "check", "--format", "json", "models/pipe.md5anim", "models/box.md5mesh")
    got = reports(out)
    assert code == 1 and [d["message"] for d in md903(got["models/pipe.md5anim"])] == ["Not read: a FIFO (named pipe)"]
    assert got["models/box.md5mesh"]["diagnostics"] == []


def test_devices_are_never_opened(tree, cli):
    (tree / "models" / "null.md5mesh").symlink_to("/dev/null")
    code, out, _ = cli(tree, "check", "models/null.md5mesh")
    assert code == 1 and "MD903 error: Not read: a character device" in out


def test_walks_do_not_follow_symlinks_out_of_the_checked_folders(tree, cli, tmp_path_factory):
    outside = tmp_path_factory.mktemp("outside")
    (outside / "x.md5mesh").write_text(MESH_BAD)
    (tree / "models" / "linked.md5mesh").symlink_to(outside / "x.md5mesh")
    (tree / "models" / "shared").symlink_to(outside, target_is_directory=True)
    (tree / "models" / "sub").mkdir()
    (tree / "models" / "inside.md5mesh").symlink_to(tree / "models" / "box.md5mesh")   # inside: same file, once
    code, out, _ = cli(tree, "check", "models")
    assert code == 0
    outward = "skipped (a symlink to a {} outside the checked folders ({}){}"
    assert "models/linked.md5mesh: " + outward.format("file", f"{outside}/x.md5mesh", ")") in out
    assert "models/shared: " + outward.format("folder", outside, ", not followed)") in out
    assert "All checks passed: 1 file" in out
    # named on the command line, a symlink is read as given
    code, out, _ = cli(tree, "check", "models/linked.md5mesh")
    assert code == 1 and "weight-joint-out-of-range" in out


def test_exclude_applies_to_skipped_notices(tree, cli):
    os.mkfifo(tree / "models" / "pipe.md5anim")
    (tree / "md5lint.toml").write_text('exclude = ["*.md5anim"]\n')
    code, out, _ = cli(tree, "check", "models")
    assert code == 0 and "skipped" not in out


# ---- what cannot be read is reported, and the run goes on --------------------------------------

def test_dangling_and_looping_symlinks_are_reported_and_the_run_goes_on(tree, cli):
    (tree / "models" / "dangling.md5mesh").symlink_to(tree / "models" / "gone.md5mesh")
    (tree / "models" / "loop.md5anim").symlink_to("loop.md5anim")
    code, out, _ = cli(tree, "check", "--format", "json", "models")
    got = reports(out)
    assert code == 1
    assert md903(got["models/dangling.md5mesh"])[0]["message"] == \
        "Not read: a dangling symlink (its target does not exist)"
    assert "a symlink loop" in md903(got["models/loop.md5anim"])[0]["message"]
    assert got["models/box.md5mesh"]["diagnostics"] == [] and got["models/loop.md5anim"]["paired_mesh"] is None
    (d,) = md903(got["models/dangling.md5mesh"])
    assert (d["line"], d["column"], d["severity"]) == (1, 1, "error")
    # named: the same, never a usage error (a path that does not exist at all still is)
    code, out, _ = cli(tree, "check", "models/dangling.md5mesh", "models/box.md5mesh")
    assert code == 1 and "models/dangling.md5mesh:1:1: MD903" in out
    code, _, err = cli(tree, "check", "models/typo.md5mesh")
    assert code == 2 and "no such file or folder" in err


def _deny(monkeypatch, fn_name, target):
    """Make os.<fn_name> raise PermissionError for ``target`` (root reads everything, so chmod cannot)."""
    real = getattr(os, fn_name)

    def denied(path, *a, **k):
        if os.path.abspath(os.fsdecode(path)) == str(target):
            raise PermissionError(13, "Permission denied", str(path))
        return real(path, *a, **k)
    monkeypatch.setattr(os, fn_name, denied)


def test_folder_that_cannot_be_entered_is_an_error(tree, cli, monkeypatch):
    locked = tree / "models" / "locked"
    locked.mkdir()
    (locked / "x.md5mesh").write_bytes(b"broken")
    _deny(monkeypatch, "scandir", locked)
    code, out, _ = cli(tree, "check", "models")
    assert code == 1 and "All checks passed" not in out
    assert "models/locked:1:1: MD903 error: Not read: cannot enter the folder: permission denied" in out


def test_file_that_cannot_be_read_is_an_error(tree, cli, monkeypatch):
    secret = tree / "models" / "secret.md5anim"
    secret.write_bytes(make_anim(joints=3, frames=2).data)
    _deny(monkeypatch, "open", secret)
    code, out, _ = cli(tree, "check", "--format", "json", "models")
    got = reports(out)
    assert code == 1 and md903(got["models/secret.md5anim"])[0]["message"] == "Not read: permission denied"
    assert got["models/box.md5mesh"]["diagnostics"] == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files regardless of their mode")
def test_chmod_000_file_and_folder(tree, cli):
    (tree / "models" / "locked").mkdir()
    (tree / "models" / "no.md5mesh").write_bytes(b"x")
    os.chmod(tree / "models" / "no.md5mesh", 0)
    os.chmod(tree / "models" / "locked", 0)
    try:
        code, out, _ = cli(tree, "check", "models")
    finally:
        os.chmod(tree / "models" / "locked", 0o755)
    assert code == 1 and out.count("MD903") == 2


def test_file_that_vanishes_during_the_run_is_an_error(tree, cli, monkeypatch):
    import app.check
    gone = tree / "models" / "gone.md5mesh"
    gone.write_bytes(make_mesh(joints=3, verts=30, seed=3).data)
    real = app.check.collect

    def collect_then_delete(*a, **k):
        got = real(*a, **k)
        gone.unlink()
        return got
    monkeypatch.setattr(app.check, "collect", collect_then_delete)
    code, out, _ = cli(tree, "check", "--format", "json", "models")
    got = reports(out)
    assert code == 1 and "does not exist" in md903(got["models/gone.md5mesh"])[0]["message"]
    assert got["models/box.md5mesh"]["diagnostics"] == []


def test_md903_follows_the_configuration(tree, cli):
    (tree / "models" / "dangling.md5mesh").symlink_to("nowhere")
    code, out, _ = cli(tree, "check", "--ignore", "unreadable-file", "models")
    assert code == 0
    code, out, _ = cli(tree, "check", "--severity", "MD903=warning", "models")
    assert code == 0 and "MD903 warning" in out


# ---- pairing's own disk reads stay inside the project ------------------------------------------

def test_def_cannot_make_pairing_read_outside_the_project(tree, cli, monkeypatch):
    import app.disk
    base = tree / "base"
    m = make_mesh(joints=3, verts=30, seed=1)
    (base / "models").mkdir(parents=True)
    (base / "models" / "a_idle.md5anim").write_bytes(make_anim(m, frames=2).data)
    (base / "models" / "evil.md5mesh").symlink_to("/etc/hostname")
    (base / "def").mkdir()
    (base / "def" / "x.def").write_bytes(make_def([
        ("one", "models/evil.md5mesh", [("idle", "models/a_idle.md5anim")])]) + (
        b'model two { mesh "/proc/self/environ" anim walk models/a_idle.md5anim }\n'
        b'model three { mesh "../../../../../../../etc/passwd.md5mesh" anim run models/a_idle.md5anim }\n'))
    read: list[str] = []
    real = app.disk.open_regular

    def spy(path, limit=None):
        read.append(os.path.realpath(path))
        return real(path, limit)
    monkeypatch.setattr(app.disk, "open_regular", spy)
    code, out, err = cli(tree, "check", "--format", "json", "base/models/a_idle.md5anim")
    assert SECRET not in out + err
    (a,) = reports(out).values()
    assert a["paired_mesh"] is None
    assert all(p.startswith(str(tree.resolve())) for p in read), read


# ---- any file name in every format --------------------------------------------------------------

@pytest.mark.parametrize("fmt", FORMAT_NAMES)
def test_every_format_handles_a_non_utf8_file_name(tree, cli, fmt, tmp_path_factory):
    name = os.fsdecode(b"caf\xe9 \xff.md5mesh")
    (tree / "models" / name).write_text(MESH_BAD)
    out_file = tmp_path_factory.mktemp("out") / f"report.{fmt}"
    code, out, err = cli(tree, "check", "--format", fmt, "--output", f"{fmt}:{out_file}", "models")
    assert code == 1, err
    out.encode("utf-8")                      # valid text: no lone surrogates
    written = out_file.read_text(encoding="utf-8")
    shown = "caf\\xe9 \\xff.md5mesh"
    if fmt == "json":
        assert f"models/{shown}" in [f["path"] for f in json.loads(written)["files"]]
    elif fmt == "json-lines":
        assert f"models/{shown}" in [json.loads(line)["file"] for line in written.splitlines()]
    elif fmt == "gitlab":
        assert f"models/{shown}" in [i["location"]["path"] for i in json.loads(written)]
    elif fmt == "sarif":
        uris = [r["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]
                for r in json.loads(written)["runs"][0]["results"]]
        assert "models/caf%E9%20%FF.md5mesh" in uris
    elif fmt == "junit":
        assert any(s.get("name") == f"models/{shown}" for s in ET.fromstring(written).iter("testsuite"))
    else:
        assert f"models/{shown}" in written


# ---- stdin, --jobs, service settings --------------------------------------------------------------

def test_closed_stdin_is_a_clear_error(tree, cli, monkeypatch):
    monkeypatch.setattr(sys, "stdin", None)
    code, _, err = cli(tree, "check", "-")
    assert code == 2 and "cannot read stdin (`-`): it is closed" in err
    code, out, _ = cli(tree, "check", "models")          # without `-`, stdin is never touched
    assert code == 0 and "All checks passed" in out


def test_unreadable_stdin_is_a_clear_error(tree, cli, monkeypatch):
    class Broken:
        class buffer:
            @staticmethod
            def read():
                raise OSError(9, "Bad file descriptor")
    monkeypatch.setattr(sys, "stdin", Broken)
    code, _, err = cli(tree, "check", "-")
    assert code == 2 and "cannot read stdin" in err and "Bad file descriptor" in err


def test_jobs_is_clamped_to_the_cpus(tree, cli, monkeypatch):
    import concurrent.futures
    from app.check import usable_jobs
    cpus = len(os.sched_getaffinity(0))
    assert usable_jobs(300) == cpus and usable_jobs(None) == cpus and usable_jobs(1) == 1
    for k in range(20):
        (tree / "models" / f"m{k:02d}.md5mesh").write_bytes(make_mesh(joints=3, verts=30, seed=k).data)
    asked: list[int] = []

    class Serial(concurrent.futures.ThreadPoolExecutor):
        def __init__(self, max_workers=None, mp_context=None):
            asked.append(max_workers)
            super().__init__(max_workers=1)
    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", Serial)
    code, out, _ = cli(tree, "check", "--jobs", "300", "models")
    assert code == 0 and "21 files" in out
    assert asked and max(asked) <= cpus


@pytest.mark.parametrize("env,needle", [
    ({"MD5LINT_PORT": "abc"}, "MD5LINT_PORT='abc'"),
    ({"MD5LINT_PORT": "70000"}, "<= 65535"),
    ({"MD5LINT_EXECUTOR": "fork"}, "one of process, thread"),
])
def test_bad_service_setting_is_a_configuration_error(tmp_path, cli, monkeypatch, env, needle):
    pytest.importorskip("uvicorn")
    from app.settings import get_settings
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    get_settings.cache_clear()
    try:
        code, _, err = cli(tmp_path, "serve")
    finally:
        get_settings.cache_clear()
    assert code == 2 and needle in err and "internal error" not in err and "report this bug" not in err
    assert "MD5LINT_" in err
