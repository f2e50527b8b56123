"""RULES.md and the README catalogue are generated from the registry and must be current."""
from __future__ import annotations

from pathlib import Path

import pytest

from app import docs
from rules import registry

REPO = Path(__file__).resolve().parent.parent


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


def test_every_rule_is_documented_with_its_anchor():
    md = docs.rules_md()
    for r in registry.all_rules():
        assert f"## {r.code} {r.name}\n" in md
        assert f"(#{docs.anchor(r)})" in md
        assert r.summary, r.code
        assert docs.rule_url(r).endswith("#" + docs.anchor(r))


def test_options_are_documented():
    for r in registry.all_rules():
        md = docs.rule_markdown(r)
        for o in docs.options_rows(r):
            assert f"`{o['name']}`" in md and f"[tool.md5lint.rules.{r.name}]" in md


def test_marker_replacement_touches_only_the_table(tmp_path):
    (tmp_path / "README.md").write_text(f"# x\nintro\n{docs.START}\nOLD-TABLE\n{docs.END}\ntail\n")
    (tmp_path / "RULES.md").write_text("stale")
    assert docs.main(["--check", str(tmp_path)]) == 1
    assert docs.main([str(tmp_path)]) == 0
    text = (tmp_path / "README.md").read_text()
    assert text.startswith("# x\nintro\n") and text.endswith(f"{docs.END}\ntail\n")
    assert "| MD901 |" in text and "OLD-TABLE" not in text
    assert docs.main(["--check", str(tmp_path)]) == 0
