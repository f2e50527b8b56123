"""Inside GitHub Actions (GITHUB_ACTIONS=true) the console format defaults to workflow annotations."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def run(*args, github: bool):
    env = {k: v for k, v in os.environ.items() if k != "GITHUB_ACTIONS"}
    if github:
        env["GITHUB_ACTIONS"] = "true"
    return subprocess.run([sys.executable, "-m", "app.cli", "check", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True)


def test_annotations_by_default_in_github_actions():
    p = run("examples/broken/crate.md5mesh", github=True)
    assert p.returncode == 1
    assert p.stdout.startswith("::error ")


def test_text_by_default_elsewhere_and_explicit_format_wins():
    assert not run("examples/broken/crate.md5mesh", github=False).stdout.startswith("::")
    p = run("--format", "concise", "examples/broken/crate.md5mesh", github=True)
    assert p.stdout.startswith("examples/broken/crate.md5mesh:")
