"""RULES.md, the README catalogue and the packaged copy of docs/engine.md are generated and must be
current (links that resolve: tests/formats/test_doc_links.py)."""
from __future__ import annotations

import pytest

from app import docs
from rules import registry
from tests.paths import ROOT as REPO


def test_rules_md_is_current():
    path = REPO / "RULES.md"
    assert path.is_file(), "RULES.md missing: run `python -m app.docs`"
    assert path.read_text(encoding="utf-8") == docs.rules_md(), "RULES.md is stale: run `python -m app.docs`"


def test_readme_catalogue_is_current():
    text = (REPO / "README.md").read_text(encoding="utf-8")
    if docs.START not in text:
        pytest.skip("README has no <!-- rules:start --> / <!-- rules:end --> markers yet")
    assert docs.replace_between_markers(text, docs.catalogue_table()) == text, \
        "README rule table is stale: run `python -m app.docs`"


def test_packaged_engine_facts_are_current():
    """The service renders app/data/engine.md (installed with the package): docs/engine.md's copy."""
    copy = REPO / docs.PACKAGED_ENGINE
    assert copy.is_file(), "app/data/engine.md missing: run `python -m app.docs`"
    assert copy.read_text(encoding="utf-8") == (REPO / docs.ENGINE_MD).read_text(encoding="utf-8"), \
        "app/data/engine.md is stale: run `python -m app.docs`"
    assert docs.engine_text() == copy.read_text(encoding="utf-8")


def test_every_rule_is_documented_with_its_anchor():
    md = docs.rules_md()
    for r in registry.all_rules():
        assert f"## {r.code} {r.name}\n" in md
        assert f"(#{docs.anchor(r)})" in md
        assert r.summary, r.code
        assert docs.rule_url(r).endswith("#" + docs.anchor(r))
        assert docs.anchor(r) == docs.github_anchor(f"{r.code} {r.name}")


def test_options_are_documented():
    for r in registry.all_rules():
        md = docs.rule_markdown(r)
        for o in docs.options_rows(r):
            assert f"`{o['name']}`" in md and f"[tool.md5lint.rules.{r.name}]" in md


def test_marker_replacement_touches_only_the_table(tmp_path):
    (tmp_path / "README.md").write_text(f"# x\nintro\n{docs.START}\nOLD-TABLE\n{docs.END}\ntail\n")
    (tmp_path / "RULES.md").write_text("stale")
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "engine.md").write_text("# Engine\n")
    assert docs.main(["--check", str(tmp_path)]) == 1
    assert not (tmp_path / "app" / "data" / "engine.md").exists()     # --check writes nothing
    assert docs.main([str(tmp_path)]) == 0
    text = (tmp_path / "README.md").read_text()
    assert text.startswith("# x\nintro\n") and text.endswith(f"{docs.END}\ntail\n")
    assert "| MD901 |" in text and "OLD-TABLE" not in text
    assert (tmp_path / "app" / "data" / "engine.md").read_text() == "# Engine\n"
    assert docs.main(["--check", str(tmp_path)]) == 0
