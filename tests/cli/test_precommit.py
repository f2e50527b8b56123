"""The .pre-commit-hooks.yaml hook, exercised with the real pre-commit in throwaway repositories.

pre-commit installs the hook from a git repository: here a snapshot of this working tree's package
files (committed or not, so the test checks the code being changed), kept at a fixed path with a
deterministic commit so pre-commit reuses its environment while those files do not change. The
first run pip-installs the package into pre-commit's own virtualenv, which needs the package index
for the dependencies; the test skips (with the reason) when that fails. PRE_COMMIT_HOME and the
snapshot are kept under tests/artifacts/.
"""
from __future__ import annotations

import fcntl
import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.generate import make_anim, make_mesh
from tests.paths import ARTIFACTS, ROOT as REPO
from tests.seeds import MESH_BAD, MESH_OK
PACKAGE = ("pyproject.toml", "README.md", ".pre-commit-hooks.yaml", "app", "rules", "schemas")
NETWORK_HINTS = ("Could not find a version", "No matching distribution", "Failed to establish",
                 "Temporary failure in name resolution", "Network is unreachable", "ProxyError",
                 "Connection refused", "Read timed out", "HTTPError")
IDENTITY = {"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@example.invalid", "GIT_COMMITTER_NAME": "t",
            "GIT_COMMITTER_EMAIL": "t@example.invalid"}
FIXED_DATE = {"GIT_AUTHOR_DATE": "2000-01-01T00:00:00+0000", "GIT_COMMITTER_DATE": "2000-01-01T00:00:00+0000"}


def _pre_commit() -> str | None:
    cand = Path(sys.executable).parent / "pre-commit"
    return str(cand) if cand.exists() else shutil.which("pre-commit")


def _git(cwd, *args, env=None, check=True):
    return subprocess.run(["git", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          check=check, timeout=1800)


def _package_files() -> list[Path]:
    out = []
    for name in PACKAGE:
        p = REPO / name
        if p.is_file():
            out.append(p)
        elif p.is_dir():
            out.extend(f for f in sorted(p.rglob("*"))
                       if f.is_file() and "__pycache__" not in f.parts and f.suffix != ".pyc")
    return out


def _hook_repo(env) -> tuple[Path, str]:
    """(path, rev) of a git repository holding the working tree's package files."""
    snap = ARTIFACTS / "hook-repo"
    files = _package_files()
    digest = hashlib.sha256()
    for f in files:
        digest.update(str(f.relative_to(REPO)).encode() + b"\0" + f.read_bytes() + b"\0")
    stamp = ARTIFACTS / "hook-repo.sha256"
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with open(ARTIFACTS / "hook-repo.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)       # colleagues' test runs share tests/artifacts/
        if not (snap / ".git").is_dir() or not stamp.is_file() or stamp.read_text() != digest.hexdigest():
            shutil.rmtree(snap, ignore_errors=True)
            for f in files:
                dest = snap / f.relative_to(REPO)
                dest.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(f, dest)
            fixed = dict(env, **FIXED_DATE)
            _git(snap, "init", "-q", env=fixed)
            _git(snap, "config", "commit.gpgsign", "false", env=fixed)
            _git(snap, "add", "-A", env=fixed)
            _git(snap, "commit", "-q", "-m", "md5lint working tree snapshot", env=fixed)
            stamp.write_text(digest.hexdigest())
        rev = _git(snap, "rev-parse", "HEAD", env=env).stdout.strip()
    return snap, rev


@pytest.fixture(scope="module")
def hooked(tmp_path_factory):
    """A function that makes a fresh git repository with the md5lint hook installed: its path."""
    exe = _pre_commit()
    if exe is None or shutil.which("git") is None:
        pytest.skip("pre-commit or git not available")
    home = ARTIFACTS / "pre-commit-home"
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PRE_COMMIT_HOME=str(home), **IDENTITY)
    env.pop("PYTHONPATH", None)
    env["PATH"] = str(Path(exe).parent) + os.pathsep + env.get("PATH", "")
    repo, rev = _hook_repo(env)
    made = []

    def make() -> Path:
        work = tmp_path_factory.mktemp("models-repo")
        _git(work, "init", "-q", env=env)
        _git(work, "config", "commit.gpgsign", "false", env=env)
        (work / ".pre-commit-config.yaml").write_text(
            f"repos:\n- repo: {repo}\n  rev: {rev}\n  hooks:\n  - id: md5lint\n")
        install = subprocess.run([exe, "install-hooks"], cwd=work, env=env, capture_output=True, text=True,
                                 timeout=1800)
        if install.returncode != 0:
            out = install.stdout + install.stderr
            if any(h in out for h in NETWORK_HINTS):
                pytest.skip(f"pre-commit could not install the hook's dependencies (no package index?): "
                            f"{out.strip().splitlines()[-1][:200]}")
            pytest.fail(f"pre-commit install-hooks failed:\n{out[-3000:]}")
        subprocess.run([exe, "install"], cwd=work, env=env, check=True, capture_output=True, timeout=300)
        made.append(work)
        return work

    make.env = env
    return make


def commit(work: Path, env, message: str, *paths: str):
    _git(work, "add", *(paths or (".",)), env=env)
    return _git(work, "commit", "-m", message, env=env, check=False)


def test_hook_manifest_fields():
    text = (REPO / ".pre-commit-hooks.yaml").read_text()
    assert "- id: md5lint" in text and "entry: md5lint check" in text
    assert "language: python" in text and "require_serial: true" in text
    assert r"files: \.md5(mesh|anim|camera)$" in text


def test_commit_fails_on_broken_model_and_passes_when_fixed(hooked):
    work, env = hooked(), hooked.env
    (work / "models").mkdir()
    (work / "models" / "box.md5mesh").write_text(MESH_BAD)
    (work / "README.txt").write_text("not a model\n")
    bad = commit(work, env, "broken model")
    assert bad.returncode != 0, bad.stdout + bad.stderr
    out = bad.stdout + bad.stderr
    assert "md5lint" in out and "weight-joint-out-of-range" in out and "models/box.md5mesh" in out
    assert _git(work, "rev-parse", "--verify", "-q", "HEAD", env=env, check=False).returncode != 0

    (work / "models" / "box.md5mesh").write_text(MESH_OK)
    good = commit(work, env, "fixed model")
    assert good.returncode == 0, good.stdout + good.stderr
    assert "Passed" in good.stdout + good.stderr


def test_anim_committed_alone_is_checked_against_its_mesh_on_disk(hooked):
    """Issue #10: committing human_idle.md5anim alone, after its mesh, used to pass."""
    work, env = hooked(), hooked.env
    mesh = make_mesh(joints=12, verts=200, seed=1)
    (work / "models").mkdir()
    (work / "models" / "human.md5mesh").write_bytes(mesh.data)
    first = commit(work, env, "the mesh")
    assert first.returncode == 0, first.stdout + first.stderr
    anim = make_anim(mesh, frames=4, seed=2).data.replace(b'"l_upperarm"', b'"L_UpperArm"')
    (work / "models" / "human_idle.md5anim").write_bytes(anim)
    bad = commit(work, env, "an anim of another rig", "models/human_idle.md5anim")
    out = bad.stdout + bad.stderr
    assert bad.returncode != 0, out
    assert "models/human_idle.md5anim" in out and "MD602" in out and "anim-joint-name-mismatch" in out
    assert "checked against models/human.md5mesh (folder, found on disk)" in out


def test_mesh_committed_alone_fails_when_it_breaks_anims_on_disk(hooked):
    work, env = hooked(), hooked.env
    mesh = make_mesh(joints=12, verts=200, seed=1)
    (work / "models").mkdir()
    (work / "models" / "zfat.md5mesh").write_bytes(mesh.data)
    for k in range(12):
        (work / "models" / f"zfat_{k:02d}.md5anim").write_bytes(make_anim(mesh, frames=3, seed=k).data)
    first = commit(work, env, "a rig and its anims")
    assert first.returncode == 0, first.stdout + first.stderr
    (work / "models" / "zfat.md5mesh").write_bytes(mesh.data.replace(b'"l_upperarm"', b'"L_UpperArm"'))
    bad = commit(work, env, "a renamed joint", "models/zfat.md5mesh")
    out = bad.stdout + bad.stderr
    assert bad.returncode != 0, out
    lines = [s for s in out.splitlines() if "MD605" in s]
    assert len(lines) == 12 and all(s.startswith("models/zfat.md5mesh:") for s in lines)
    assert {f"models/zfat_{k:02d}.md5anim" for k in range(12)} == {s.split("Anim ")[1].split(" ")[0] for s in lines}
