"""The command lines of docs/ci.md, run for real (in-process: ``app.cli.main`` with their arguments)."""
from __future__ import annotations

import json
import re
import shlex
import xml.etree.ElementTree as ET

import pytest

from tests.helpers import md5lint, write
from tests.paths import DOCS
from tests.seeds import MESH_BAD, MESH_OK

DOC = DOCS / "ci.md"


def doc_commands() -> list[str]:
    text = DOC.read_text()
    cmds = []
    for block in re.findall(r"```(?:sh|yaml)\n(.*?)```", text, re.S):
        for line in block.splitlines():
            line = line.strip().lstrip("- ").removeprefix("run: ").strip()
            if line.startswith("md5lint check"):
                cmds.append(line.split("#")[0].strip())
    return cmds


@pytest.fixture
def tree(tmp_path):
    write(tmp_path, "models/bad.md5mesh", MESH_BAD)
    write(tmp_path, "models/ok.md5mesh", MESH_OK)
    return tmp_path


def test_every_documented_command_runs(tree):
    cmds = doc_commands()
    assert len(cmds) >= 7
    for cmd in cmds:
        argv = shlex.split(cmd.replace("|| true", ""))[1:]
        r = md5lint(*argv, cwd=tree)
        assert r.returncode in (0, 1), (cmd, r.stderr)


def test_github_recipe_outputs(tree):
    r = md5lint("check", "--format", "github", "--output", "sarif:md5lint.sarif", "models/", cwd=tree)
    assert r.returncode == 1
    assert r.stdout.startswith("::error file=models/bad.md5mesh,line=")
    sarif = json.loads((tree / "md5lint.sarif").read_text())
    assert sarif["runs"][0]["results"]


def test_gitlab_recipe_output(tree):
    r = md5lint("check", "--output", "gitlab:gl-code-quality-report.json", "models/", cwd=tree)
    assert r.returncode == 1
    issues = json.loads((tree / "gl-code-quality-report.json").read_text())
    assert issues and all(i["location"]["path"].startswith("models/") for i in issues)


def test_junit_recipe_output(tree):
    md5lint("check", "--output", "junit:md5lint-junit.xml", "models/", cwd=tree)
    root = ET.parse(tree / "md5lint-junit.xml").getroot()
    assert int(root.get("failures")) >= 1


def test_baseline_recipe(tree):
    md5lint("check", "--write-baseline", "md5lint-baseline.json", "models/", cwd=tree)
    assert md5lint("check", "--baseline", "md5lint-baseline.json", "models/", cwd=tree).returncode == 0
