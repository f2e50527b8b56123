"""The ``md5lint-fix`` hook of .pre-commit-hooks.yaml with the real pre-commit in a throwaway git
repository (tests/cli/test_precommit.py's snapshot of this working tree as the hook repository): a staged
mesh with a wrong numverts is fixed in place and the commit fails ("files were modified by this
hook", as with ruff's hook); staged again, the commit passes. An unfixable error fails the hook
without touching the file."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from tests.fix.conftest import MUTANTS, small_mesh
from tests.cli.test_precommit import ARTIFACTS, IDENTITY, NETWORK_HINTS, _git, _hook_repo, _pre_commit, commit

pytestmark = pytest.mark.slow
BY = {m.name: m for m in MUTANTS}


def test_hook_manifest_has_the_fix_hook():
    text = (Path(__file__).resolve().parents[2] / ".pre-commit-hooks.yaml").read_text()
    block = text[text.index("- id: md5lint-fix"):]
    assert "entry: md5lint check --fix --force-exclude" in block
    assert "language: python" in block and "require_serial: true" in block
    assert r"files: \.md5(mesh|anim|camera)$" in block


@pytest.fixture(scope="module")
def fix_repo(tmp_path_factory):
    exe = _pre_commit()
    if exe is None or shutil.which("git") is None:
        pytest.skip("pre-commit or git not available")
    home = ARTIFACTS / "pre-commit-home"
    home.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PRE_COMMIT_HOME=str(home), **IDENTITY)
    env.pop("PYTHONPATH", None)
    env["PATH"] = str(Path(exe).parent) + os.pathsep + env.get("PATH", "")
    repo, rev = _hook_repo(env)
    work = tmp_path_factory.mktemp("fix-repo")
    _git(work, "init", "-q", env=env)
    _git(work, "config", "commit.gpgsign", "false", env=env)
    (work / ".pre-commit-config.yaml").write_text(
        f"repos:\n- repo: {repo}\n  rev: {rev}\n  hooks:\n  - id: md5lint-fix\n")
    install = subprocess.run([exe, "install-hooks"], cwd=work, env=env, capture_output=True, text=True,
                             timeout=1800)
    if install.returncode != 0:
        out = install.stdout + install.stderr
        if any(h in out for h in NETWORK_HINTS):
            pytest.skip(f"pre-commit could not install the hook's dependencies: {out.strip().splitlines()[-1][:200]}")
        pytest.fail(f"pre-commit install-hooks failed:\n{out[-3000:]}")
    subprocess.run([exe, "install"], cwd=work, env=env, check=True, capture_output=True, timeout=300)
    return work, env


def test_the_fix_hook_fixes_the_staged_mesh_fails_then_passes(fix_repo):
    work, env = fix_repo
    mesh = small_mesh(1)
    (work / "models").mkdir()
    box = work / "models" / "box.md5mesh"
    box.write_bytes(BY["numverts-high"].plant(mesh.data))
    first = commit(work, env, "a mesh with a wrong numverts")
    out = first.stdout + first.stderr
    assert first.returncode != 0, out
    assert "md5lint --fix" in out and "Failed" in out and "files were modified by this hook" in out
    assert "Fixed 1 finding (1 safe, 0 unsafe) in 1 file; 0 remain." in out
    assert box.read_bytes() == mesh.data                     # fixed in place
    assert _git(work, "rev-parse", "--verify", "-q", "HEAD", env=env, check=False).returncode != 0
    second = commit(work, env, "the fixed mesh")
    assert second.returncode == 0, second.stdout + second.stderr
    assert "Passed" in second.stdout + second.stderr


def test_the_fix_hook_fails_on_what_it_cannot_fix_and_leaves_the_file(fix_repo):
    import re
    work, env = fix_repo
    bad = re.sub(rb"(\tweight 0 )\d+", rb"\g<1>99", small_mesh(2).data, count=1)
    (work / "models").mkdir(exist_ok=True)
    p = work / "models" / "bad.md5mesh"
    p.write_bytes(bad)
    r = commit(work, env, "an unfixable mesh", "models/bad.md5mesh")
    out = r.stdout + r.stderr
    assert r.returncode != 0 and "MD403" in out and "files were modified" not in out, out
    assert p.read_bytes() == bad
