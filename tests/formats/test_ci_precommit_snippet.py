"""docs/ci.md's pre-commit snippets: valid YAML and pre-commit configuration, pinned to a commit SHA
(there are no release tags), and the local hook works as written."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import REPO

yaml = pytest.importorskip("yaml")
DOC = (REPO / "docs" / "ci.md").read_text(encoding="utf-8")
SECTION = DOC[DOC.index("## pre-commit"):DOC.index("## Untrusted checkouts")]
REMOTE, LOCAL = re.findall(r"```yaml\n(.*?)```", SECTION, re.S)[:2]
SHA = "9f1c2d3e4b5a69788796a5b4c3d2e1f00f1e2d3c"


def _pre_commit() -> str | None:
    exe = Path(sys.executable).with_name("pre-commit")
    return str(exe) if exe.is_file() else shutil.which("pre-commit")


def test_snippets_parse_and_pin_a_sha():
    remote, local = yaml.safe_load(REMOTE), yaml.safe_load(LOCAL)
    repo = remote["repos"][0]
    assert repo["rev"] == "<40-hex commit sha>" and [h["id"] for h in repo["hooks"]] == ["md5lint"]
    assert "commit SHA" in SECTION and "pre-commit autoupdate" in SECTION and "no release tags" in SECTION
    assert not re.search(r"rev:\s*v\d", DOC)                           # no tag that does not exist
    hook = local["repos"][0]["hooks"][0]
    assert local["repos"][0]["repo"] == "local" and hook["entry"] == "md5lint check --force-exclude"
    assert hook["require_serial"] is True and re.search(hook["files"], "a/b.md5anim")
    manifest = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())[0]
    assert hook["files"] == manifest["files"] and hook["entry"] == manifest["entry"]


def test_pre_commit_accepts_both_configurations(tmp_path):
    exe = _pre_commit()
    if exe is None:
        pytest.skip("pre-commit not installed")
    (tmp_path / "remote.yaml").write_text(REMOTE.replace("<md5lint Git URL or path to a clone>", str(REPO))
                                          .replace("<40-hex commit sha>", SHA))
    (tmp_path / "local.yaml").write_text(LOCAL)
    r = subprocess.run([exe, "validate-config", "remote.yaml", "local.yaml"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr


def test_local_hook_runs_as_written(tmp_path):
    exe = _pre_commit()
    if exe is None or shutil.which("git") is None:
        pytest.skip("pre-commit or git not available")
    from tests.seeds import MESH_BAD, MESH_OK
    env = dict(os.environ, PRE_COMMIT_HOME=str(tmp_path / "home"), GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t",
               GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t")
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")   # md5lint installed
    env.pop("GITHUB_ACTIONS", None)
    work = tmp_path / "work"
    work.mkdir()
    subprocess.run(["git", "init", "-q"], cwd=work, env=env, check=True)
    (work / ".pre-commit-config.yaml").write_text(LOCAL)
    (work / "bad.md5mesh").write_text(MESH_BAD)
    (work / "ok.md5mesh").write_text(MESH_OK)
    subprocess.run(["git", "add", "."], cwd=work, env=env, check=True)
    bad = subprocess.run([exe, "run", "--files", "bad.md5mesh", "ok.md5mesh"], cwd=work, env=env,
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 1 and "MD403" in bad.stdout, bad.stdout + bad.stderr
    ok = subprocess.run([exe, "run", "--files", "ok.md5mesh"], cwd=work, env=env, capture_output=True,
                        text=True, timeout=300)
    assert ok.returncode == 0, ok.stdout + ok.stderr
