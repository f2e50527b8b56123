"""Corpus tests on ../shared/corpus (or $MD5LINT_CORPUS): real files from id Software's exporter
and elsewhere, with known defects listed in tests/corpus/corpus_expectations.tsv.

Skipped cleanly when the corpus folder is absent. Files are read in place, never copied.
"""
from __future__ import annotations

import csv
import re
from functools import lru_cache
from pathlib import Path

import pytest

from tests.paths import CORPUS

TABLE = Path(__file__).with_name("corpus_expectations.tsv")
KINDS = ("md5mesh", "md5anim", "md5camera")

if not (CORPUS / "MANIFEST.tsv").is_file():
    pytest.skip(f"MD5 corpus not found at {CORPUS} (set MD5LINT_CORPUS)", allow_module_level=True)

from rules import registry  # noqa: E402
from rules.engine import lint, resolve  # noqa: E402
from schemas.reader import read  # noqa: E402


def corpus_files() -> list[str]:
    return sorted(str(p.relative_to(CORPUS)) for p in CORPUS.rglob("*")
                  if p.is_file() and p.suffix.lstrip(".") in KINDS)


@lru_cache(maxsize=1)
def _config():
    return resolve()   # every rule, default options


@lru_cache(maxsize=None)
def check(rel: str):
    """(data, diagnostics) of one corpus file, read + linted with every rule."""
    data = (CORPUS / rel).read_bytes()
    doc = read(data, Path(rel).suffix.lstrip("."))
    return data, tuple(lint(doc, _config()))


def _id_exporter(rel: str) -> bool:
    """The commandline says `-game Doom`: id Software's Maya exporter, Doom 3 assets."""
    head = (CORPUS / rel).read_bytes()[:4096].decode("latin-1")
    m = re.search(r'^\s*commandline\s+"([^"\n]*)"', head, re.M)
    return bool(m and re.search(r"-game\s+Doom\b", m.group(1)))


ID_FILES = [f for f in corpus_files() if f.endswith((".md5mesh", ".md5anim")) and _id_exporter(f)]


def _table() -> list[dict]:
    lines = [ln for ln in TABLE.read_text().splitlines() if ln and not ln.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


def _names(cell: str | None) -> list[str]:
    return [n.strip() for n in (cell or "").split(",") if n.strip()]


ROWS = _table()


def test_corpus_has_id_exporter_files():
    assert len(ID_FILES) >= 15, ID_FILES


@pytest.mark.parametrize("rel", ID_FILES)
def test_id_exporter_file_has_no_errors(rel):
    _, diags = check(rel)
    errors = [f"{d.line}:{d.column} {d.rule}: {d.message}" for d in diags if d.severity == "error"]
    assert errors == []


def test_expectation_table_is_consistent():
    files = set(corpus_files())
    known = {r.name for r in registry.all_rules()}
    for row in ROWS:
        assert row["file"] in files, f"{row['file']} is not in the corpus"
        assert row["when"] in ("always", "if-registered"), row
        assert _names(row["present"]) or _names(row["absent"]), row
        if row["when"] == "always":
            missing = set(_names(row["present"]) + _names(row["absent"])) - known
            assert not missing, f"{row['file']}: unknown rules {sorted(missing)}"


@pytest.mark.parametrize("row", ROWS, ids=[r["file"] for r in ROWS])
def test_known_defect_is_reported(row):
    expected, forbidden = _names(row["present"]), _names(row["absent"])
    unregistered = [n for n in expected + forbidden if registry.get(n) is None]
    if unregistered and row["when"] == "if-registered":
        pytest.skip(f"rule(s) not registered yet: {', '.join(unregistered)}")
    _, diags = check(row["file"])
    found = {d.rule for d in diags}
    assert [n for n in expected if n not in found] == [], f"{row['source']}; found {sorted(found)}"
    assert [n for n in forbidden if n in found] == [], row["source"]


@pytest.mark.parametrize("rel", corpus_files())
def test_no_file_raises_and_all_diagnostics_are_located(rel):
    data, diags = check(rel)
    n_lines = data.count(b"\n") + data.count(b"\r") + 1   # an upper bound whatever the line endings
    for d in diags:
        assert d.line >= 1 and d.column >= 1, d
        assert d.end_line >= d.line, d
        assert d.line <= n_lines, d
