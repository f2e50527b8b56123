"""The .pre-commit-hooks.yaml hook, exercised with the real pre-commit in a throwaway repository.

pre-commit clones this checkout at HEAD and pip-installs it into its own virtualenv, which needs
the package index for the dependencies; the test skips (with the reason) when that fails.
PRE_COMMIT_HOME is kept under tests/artifacts/ so later runs reuse the built environment.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from test_cli import MESH_BAD, MESH_OK

REPO = Path(__file__).resolve().parent.parent
NETWORK_HINTS = ("Could not find a version", "No matching distribution", "Failed to establish",
                 "Temporary failure in name resolution", "Network is unreachable", "ProxyError",
                 "Connection refused", "Read timed out", "HTTPError")


def _pre_commit() -> str | None:
    cand = Path(sys.executable).parent / "pre-commit"
    return str(cand) if cand.exists() else shutil.which("pre-commit")


def _git(cwd, *args, env=None, check=True):
    return subprocess.run(["git", *args], cwd=cwd, env=env, capture_output=True, text=True,
                          check=check, timeout=1800)


def test_hook_manifest_fields():
    text = (REPO / ".pre-commit-hooks.yaml").read_text()
    assert "- id: md5lint" in text and "entry: md5lint check" in text
    assert "language: python" in text and "require_serial: true" in text
    assert r"files: \.md5(mesh|anim|camera)$" in text


def test_commit_fails_on_broken_model_and_passes_when_fixed(tmp_path):
    exe = _pre_commit()
    if exe is None or shutil.which("git") is None:
        pytest.skip("pre-commit or git not available")
    head = _git(REPO, "rev-parse", "HEAD", check=False)
    if head.returncode != 0:
        pytest.skip("this checkout is not a git repository")
    listed = _git(REPO, "ls-tree", "--name-only", "HEAD", ".pre-commit-hooks.yaml", check=False)
    if ".pre-commit-hooks.yaml" not in listed.stdout:
        pytest.skip(".pre-commit-hooks.yaml is not committed at HEAD")
    home = REPO / "tests" / "artifacts" / "pre-commit-home"
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PRE_COMMIT_HOME=str(home), GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@example.invalid",
               GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@example.invalid")
    env.pop("PYTHONPATH", None)
    env["PATH"] = str(Path(exe).parent) + os.pathsep + env.get("PATH", "")
    work = tmp_path / "models-repo"
    work.mkdir()
    _git(work, "init", "-q", env=env)
    _git(work, "config", "commit.gpgsign", "false", env=env)
    (work / ".pre-commit-config.yaml").write_text(
        f"repos:\n- repo: {REPO}\n  rev: {head.stdout.strip()}\n  hooks:\n  - id: md5lint\n")
    install = subprocess.run([exe, "install-hooks"], cwd=work, env=env, capture_output=True, text=True,
                             timeout=1800)
    if install.returncode != 0:
        out = install.stdout + install.stderr
        if any(h in out for h in NETWORK_HINTS):
            pytest.skip(f"pre-commit could not install the hook's dependencies (no package index?): "
                        f"{out.strip().splitlines()[-1][:200]}")
        pytest.fail(f"pre-commit install-hooks failed:\n{out[-3000:]}")
    subprocess.run([exe, "install"], cwd=work, env=env, check=True, capture_output=True, timeout=300)

    (work / "models").mkdir()
    (work / "models" / "box.md5mesh").write_text(MESH_BAD)
    (work / "README.txt").write_text("not a model\n")
    _git(work, "add", ".", env=env)
    bad = _git(work, "commit", "-m", "broken model", env=env, check=False)
    assert bad.returncode != 0, bad.stdout + bad.stderr
    out = bad.stdout + bad.stderr
    assert "md5lint" in out and "weight-joint-out-of-range" in out and "models/box.md5mesh" in out
    assert _git(work, "rev-parse", "--verify", "-q", "HEAD", env=env, check=False).returncode != 0

    (work / "models" / "box.md5mesh").write_text(MESH_OK)
    _git(work, "add", ".", env=env)
    good = _git(work, "commit", "-m", "fixed model", env=env, check=False)
    assert good.returncode == 0, good.stdout + good.stderr
    assert "Passed" in good.stdout + good.stderr
