"""docs/severities.md stays true: one row per rule of the catalogue with the catalogue's severity
and a written reason (always), and corpus counts that match a fresh check of the real-file corpus
(only when the corpus is there: ../shared/corpus or $MD5LINT_CORPUS, found by tests/paths.py;
skipped cleanly otherwise).

The counts come from bench/severity_table.py, which checks the corpus the way ``md5lint check
CORPUS`` does and rewrites the counts columns (keeping the reasons):

    .venv/bin/python bench/severity_table.py
"""
from __future__ import annotations

import importlib.util
import re
import sys
import time

import pytest

from rules import registry
from tests.paths import ROOT as REPO

REGENERATE = ".venv/bin/python bench/severity_table.py"


def _load_script():
    name = "md5lint_bench_severity_table"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, REPO / "bench" / "severity_table.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod        # dataclasses look their module up while the class is built
    spec.loader.exec_module(mod)
    return mod


st = _load_script()
TEXT = st.DOC.read_text(encoding="utf-8")
_, GENERATED, _ = st.split_doc(TEXT)
ROWS = st.parse_rows(GENERATED)
RULES = registry.all_rules()
BY_CODE = {r.code: r for r in RULES}
PLACEHOLDER_WORDS = re.compile(r"\b(todo|tbd|fixme|xxx)\b", re.I)
PLACEHOLDER_CELLS = {"", "-", "—", "...", "…", "?", "n/a", "none", "tbd", "todo"}
FINDINGS = re.compile(r"^(\d+)(?: \((?:all (\w+)|(\d+ \w+(?:, \d+ \w+)*))\))?$")


def _stale(detail: str) -> str:
    return (f"docs/severities.md does not match the corpus:\n  {detail.strip()}\nIf the change is intended "
            f"(a rule or the corpus changed), regenerate the table with `{REGENERATE}` "
            "(MD5LINT_CORPUS=DIR to point it at the corpus) and review the reasons of the rules whose "
            "counts moved")


# ---- without the corpus: the table against the catalogue -----------------------------------

def test_one_row_per_registered_rule_in_catalogue_order():
    codes = [row.code for row in ROWS]
    assert len(codes) == len(set(codes)), f"duplicate rows: {sorted(c for c in codes if codes.count(c) > 1)}"
    missing = [r.code for r in RULES if r.code not in codes]
    extra = [c for c in codes if c not in BY_CODE]
    assert not missing and not extra, (f"rows missing for {missing}, rows for unknown rules {extra}; "
                                       f"`{REGENERATE}` adds and drops rows")
    assert codes == [r.code for r in RULES]
    assert [row.rule for row in ROWS] == [r.name for r in RULES]


def test_the_table_has_the_columns_asked_for():
    assert st.HEADER.splitlines()[0] in GENERATED
    assert st.corpus_line_of(GENERATED) is not None


@pytest.mark.parametrize("row", ROWS, ids=[row.code for row in ROWS])
def test_severity_column_is_the_catalogue_severity(row):
    r = BY_CODE[row.code]
    assert row.base_severity == st.catalogue_severity(r), (
        f"{row.code}: the table says {row.base_severity!r}, the catalogue {st.catalogue_severity(r)!r}; "
        f"`{REGENERATE}` rewrites the column from the catalogue (then check the reason still holds)")
    if row.note:    # severities the rule sets per finding, e.g. "extra mesh blocks: warning"
        levels = set(re.findall(r"\b(error|warning|info)\b", row.note))
        assert levels, f"{row.code}: the note {row.note!r} names no severity"


def test_catalogue_severity_format():
    mrj = registry.get("multiple-root-joints")
    assert st.catalogue_severity(mrj) == "warning (md5mesh) / error (md5anim)"
    assert st.catalogue_severity(registry.get("MD403")) == "error"


@pytest.mark.parametrize("row", ROWS, ids=[row.code for row in ROWS])
def test_reason_is_written(row):
    reason = row.reason.strip()
    assert reason.lower() not in PLACEHOLDER_CELLS and reason != st.PLACEHOLDER, (
        f"{row.code}: write the reason for its severity")
    assert not PLACEHOLDER_WORDS.search(reason), f"{row.code}: the reason is a placeholder: {reason!r}"
    assert len(reason) >= 40, f"{row.code}: the reason is too short to say which engine behaviour earns it"
    assert reason.endswith("."), f"{row.code}: the reason is one sentence ending with a full stop"
    assert not re.search(r"[.!?] [A-Z]", reason), f"{row.code}: the reason is one sentence: {reason!r}"


def test_count_cells_are_well_formed():
    for row in ROWS:
        assert row.files.isdigit(), f"{row.code}: corpus files {row.files!r}"
        m = FINDINGS.match(row.findings)
        assert m, f"{row.code}: findings {row.findings!r}"
        total = int(m.group(1))
        assert (int(row.files) == 0) == (total == 0) and int(row.files) <= total, row
        if m.group(3):
            parts = [p.split(" ") for p in m.group(3).split(", ")]
            assert sum(int(n) for n, _ in parts) == total, row
            assert all(lvl in st.LEVELS for _, lvl in parts), row
        if m.group(2):
            assert m.group(2) in st.LEVELS, row


# ---- with the corpus: the counts against a fresh check ---------------------------------------

@pytest.fixture(scope="module")
def corpus_counts(corpus_dir):
    """One check of the whole corpus, as `md5lint check CORPUS` runs it (shared by the tests below)."""
    if not (corpus_dir / "MANIFEST.tsv").is_file():
        pytest.skip(f"no corpus at {corpus_dir} (no MANIFEST.tsv; set MD5LINT_CORPUS)")
    t0 = time.perf_counter()
    counts = st.count(st.check_corpus(corpus_dir, jobs=1))
    print(f"corpus check: {time.perf_counter() - t0:.1f} s")
    return counts


def test_corpus_line_matches(corpus_counts):
    got = st.corpus_line_of(GENERATED)
    want = corpus_counts.corpus_line()
    assert got == want, _stale(f"the corpus line says\n  {got}\nbut the check gives\n  {want}")


def test_counts_match_the_corpus(corpus_counts):
    wrong = []
    for row in ROWS:
        r = BY_CODE[row.code]
        c = corpus_counts.rules[row.code]
        want_files, want_findings = str(c.files), st.findings_cell(r, c)
        if (row.files, row.findings) != (want_files, want_findings):
            wrong.append(f"{row.code} {row.rule}: table {row.files} files / {row.findings} findings, "
                         f"corpus {want_files} / {want_findings}")
    unknown = sorted(set(corpus_counts.rules) - set(BY_CODE))
    assert not unknown, f"findings of rules not in the catalogue: {unknown}"
    assert not wrong, _stale("\n  ".join(wrong))


def test_every_severity_seen_is_in_the_severity_column(corpus_counts):
    """A finding at a severity other than its kind's default is a severity the rule sets per
    finding: the severity column must say so (after the `;`)."""
    unexplained = []
    for row in ROWS:
        r = BY_CODE[row.code]
        for kind, level in sorted(corpus_counts.rules[row.code].seen):
            if level != r.default_severity(kind) and not re.search(rf"\b{level}\b", row.note):
                unexplained.append(f"{row.code}: {level} findings in {kind} files (default "
                                   f"{r.default_severity(kind)}), not in {row.severity!r}")
    assert not unexplained, "\n".join(unexplained)


def test_doc_is_what_the_script_writes(corpus_counts):
    assert st.regenerate(TEXT, corpus_counts) == TEXT, _stale("the generated part differs")


def test_engine_notes_name_every_rule_once():
    """docs/engine.md's 'Which rules rely on what' lists each rule of the catalogue exactly once,
    with its name (severities live in docs/severities.md only, so they cannot disagree)."""
    text = (REPO / "docs" / "engine.md").read_text(encoding="utf-8")
    section = text[text.index("## Which rules rely on what"):]
    rows = re.findall(r"^\| (MD\d{3}) \| `([a-z0-9-]+)` \|", section, re.M)
    assert [c for c, _ in rows] == sorted({c for c, _ in rows}), "a rule listed twice or out of order"
    assert dict(rows) == {r.code: r.name for r in registry.all_rules()}
