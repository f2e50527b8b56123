"""No invented URLs: nothing in the repository points at a project home nobody published."""
from __future__ import annotations

import re
import shutil
import subprocess

from .conftest import REPO

# built from parts so that this file does not match itself
PLACEHOLDERS = ("github.com/" + "md5lint", "example.com/" + "md5lint")
SKIP_DIRS = {".git", ".venv", "build", "dist", "node_modules", "artifacts", "__pycache__", ".hypothesis",
             ".pytest_cache"}


def _files():
    if shutil.which("git") and (REPO / ".git").exists():
        r = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"], cwd=REPO,
                           capture_output=True, check=False)
        if r.returncode == 0:
            for name in r.stdout.decode("utf-8", "surrogateescape").split("\0"):
                p = REPO / name
                if name and p.is_file() and not SKIP_DIRS & set(p.relative_to(REPO).parts):
                    yield p
            return
    for p in REPO.rglob("*"):
        if p.is_file() and not SKIP_DIRS & set(p.relative_to(REPO).parts):
            yield p


def test_no_placeholder_project_url_anywhere():
    hits = []
    for p in _files():
        try:
            text = p.read_bytes().decode("utf-8", "replace").lower()
        except OSError:
            continue
        for needle in PLACEHOLDERS:
            if needle in text:
                hits.append(f"{p.relative_to(REPO)}: {needle}")
    assert not hits, hits


def test_no_absolute_doc_link_without_a_docs_url(monkeypatch):
    """Unset MD5LINT_DOCS_URL: rule docs, the catalogue and SARIF hold no URL of md5lint's own."""
    monkeypatch.delenv("MD5LINT_DOCS_URL", raising=False)
    from app import docs
    from app.formats import RenderContext, render
    from rules import registry
    from schemas.report import Report, Tool
    texts = [docs.render_catalogue("json"), docs.render_catalogue("markdown"),
             render("sarif", RenderContext(report=Report(tool=Tool(version="1"))))]
    for r in registry.all_rules():
        texts += [docs.render_rule(r.code, "text"), docs.render_rule(r.code, "markdown"),
                  docs.render_rule(r.code, "json")]
    own = re.compile(r"https?://[^\s\"')]*(?:RULES\.md|engine\.md|README\.md)")
    for t in texts:
        assert not own.search(t), own.search(t).group(0)
