"""Inside GitHub Actions (GITHUB_ACTIONS=true) the console format defaults to workflow annotations."""
from __future__ import annotations

from tests.helpers import md5lint
from tests.paths import ROOT


def run(*args, github: bool):
    return md5lint("check", *args, cwd=ROOT, env={"GITHUB_ACTIONS": "true"} if github else None)


def test_annotations_by_default_in_github_actions():
    p = run("examples/broken/crate.md5mesh", github=True)
    assert p.returncode == 1
    assert p.stdout.startswith("::error ")


def test_text_by_default_elsewhere_and_explicit_format_wins():
    assert not run("examples/broken/crate.md5mesh", github=False).stdout.startswith("::")
    p = run("--format", "concise", "examples/broken/crate.md5mesh", github=True)
    assert p.stdout.startswith("examples/broken/crate.md5mesh:")
