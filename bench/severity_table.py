#!/usr/bin/env python3
"""Rewrite the counts of docs/severities.md from a check of the real-file corpus.

    .venv/bin/python bench/severity_table.py [--corpus DIR] [--check]

The corpus is ``--corpus``, else ``$MD5LINT_CORPUS``, else ``../shared/corpus`` beside the repository
(as tests/paths.py finds it). It is checked the way ``md5lint check DIR`` checks it: one run over
the folder, pairing among its files and on disk, the default configuration (``--isolated``, so no
stray configuration file changes it), every finding listed (none is folded into a count).

The script rewrites what lies between the two ``severity-table`` markers of docs/severities.md: the
corpus line and the table. Per rule it takes from the catalogue (rules/registry.py) the code, the
name and the severity, and from the corpus run the files and findings columns; it keeps, from the
table as it was, the reason column and any note after the catalogue severity (``error; extra
mesh blocks: warning``: severities a rule sets per finding). A rule new to the catalogue gets a
``TODO`` reason, which tests/app/test_severity_table.py rejects until someone writes the real one.

``--check`` writes nothing and exits 1 when the file would change. tests/app/test_severity_table.py
imports this module and compares its output with the table.
"""
from __future__ import annotations

import argparse
import os
import sys
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

DOC = REPO / "docs" / "severities.md"
START = "<!-- severity-table:start"
END = "<!-- severity-table:end -->"
START_LINE = (START + " (generated: the counts come from `.venv/bin/python bench/severity_table.py`; "
              "edit the reasons and severity notes by hand) -->")
HEADER = ("| code | rule | severity | corpus files | findings | why this severity |\n"
          "|---|---|---|---|---|---|")
LEVELS = ("error", "warning", "info")
KINDS = ("md5mesh", "md5anim", "md5camera", "def")
PLACEHOLDER = "TODO: say which engine behaviour earns this severity"


def corpus_path(arg: str | None = None) -> Path:
    if arg:
        return Path(arg)
    return Path(os.environ.get("MD5LINT_CORPUS", REPO.parent / "shared" / "corpus"))


# ---- the catalogue ---------------------------------------------------------------------------

def catalogue_severity(r) -> str:
    """A rule's default severity as the catalogue defines it: ``error``, or per file kind
    ``warning (md5mesh) / error (md5anim)``."""
    if not r.kind_severity:
        return r.severity
    groups: dict[str, list[str]] = {}
    for kind in r.targets:
        groups.setdefault(r.default_severity(kind), []).append(kind)
    for kind, level in r.kind_severity.items():     # a kind the rule does not target, still stated
        if kind not in r.targets:
            groups.setdefault(level, []).append(kind)
    return " / ".join(f"{level} ({', '.join(kinds)})" for level, kinds in groups.items())


def rules():
    from rules import registry
    return registry.all_rules()


# ---- the corpus run --------------------------------------------------------------------------

@dataclass
class RuleCount:
    files: int = 0
    findings: int = 0
    levels: Counter = field(default_factory=Counter)   # severity -> findings
    seen: set = field(default_factory=set)             # (file kind, severity) pairs


@dataclass
class CorpusCounts:
    kinds: Counter                    # file kind -> corpus files
    summary: Counter                  # severity -> findings
    rules: dict[str, RuleCount]       # rule code -> counts (every rule of the catalogue)

    def corpus_line(self) -> str:
        n = sum(self.kinds.values())
        kinds = ", ".join(f"{self.kinds[k]} {k}" for k in KINDS if self.kinds[k])
        others = sum(v for k, v in self.kinds.items() if k not in KINDS)
        if others:
            kinds += f", {others} other"
        s = self.summary
        return (f"Corpus: {n} files ({kinds}), checked as `md5lint check CORPUS` checks them "
                f"(pairing among the files given, default configuration): {s['error']} errors, "
                f"{s['warning']} warnings and {s['info']} infos.")


def check_corpus(corpus: Path, jobs: int = 1) -> list:
    """The FileReports of ``md5lint check --isolated --jobs JOBS CORPUS``: the command line's own
    request (app/cli.py) run by app/check.py, in this process (the output does not depend on --jobs)."""
    from app import check, cli
    args = cli.build_parser().parse_args(["check", "--isolated", "--jobs", str(jobs), str(corpus)])
    outcome = check.run(cli._request(args))
    if outcome.crashed:
        raise RuntimeError(f"md5lint crashed (MD902) on {outcome.crashed}")
    return outcome.report.files


def count(reports) -> CorpusCounts:
    truncated = [fr.path for fr in reports if fr.omitted]
    if truncated:   # omitted findings are only counted per severity, not per rule
        raise RuntimeError(f"reports truncated (findings counted only per severity), per-rule counts would "
                           f"be wrong: {truncated}")
    counts = {r.code: RuleCount() for r in rules()}
    summary: Counter = Counter()
    for fr in reports:
        fired = set()
        for d in fr.diagnostics:
            c = counts.setdefault(d.code, RuleCount())
            c.findings += 1
            c.levels[d.severity] += 1
            c.seen.add((fr.kind, d.severity))
            summary[d.severity] += 1
            fired.add(d.code)
        for code in fired:
            counts[code].files += 1
    return CorpusCounts(Counter(fr.kind for fr in reports), summary, counts)


def findings_cell(r, c: RuleCount) -> str:
    """The total, with the split by severity when the findings are not all at the rule's one
    default severity (a per-kind default, or a severity set per finding)."""
    if not c.findings:
        return "0"
    levels = [lvl for lvl in LEVELS if c.levels[lvl]]
    if levels == [r.severity] and not r.kind_severity:
        return str(c.findings)
    if len(levels) == 1:
        return f"{c.findings} (all {levels[0]})"
    return f"{c.findings} (" + ", ".join(f"{c.levels[lvl]} {lvl}" for lvl in levels) + ")"


# ---- the table -------------------------------------------------------------------------------

@dataclass
class Row:
    code: str
    rule: str
    severity: str         # the whole cell: catalogue severity, optionally "; note"
    files: str
    findings: str
    reason: str

    @property
    def base_severity(self) -> str:
        return self.severity.split(";", 1)[0].strip()

    @property
    def note(self) -> str:
        return self.severity.split(";", 1)[1].strip() if ";" in self.severity else ""

    def render(self) -> str:
        return f"| {self.code} | `{self.rule}` | {self.severity} | {self.files} | {self.findings} | {self.reason} |"


def split_doc(text: str) -> tuple[str, list[str], str]:
    """(before, the generated lines, after) of docs/severities.md."""
    lines = text.splitlines()
    try:
        i = next(k for k, ln in enumerate(lines) if ln.startswith(START))
        j = next(k for k, ln in enumerate(lines) if ln.strip() == END)
    except StopIteration:
        raise ValueError(f"{DOC.relative_to(REPO)}: the {START} ... {END} markers are missing") from None
    return "\n".join(lines[:i]), lines[i + 1:j], "\n".join(lines[j + 1:])


def parse_rows(generated: list[str]) -> list[Row]:
    rows = []
    for ln in generated:
        if not ln.startswith("| MD"):
            continue
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        if len(cells) != 6:
            raise ValueError(f"a table row needs 6 cells, not {len(cells)}: {ln}")
        code, name, sev, files, findings, reason = cells
        rows.append(Row(code, name.strip("`"), sev, files, findings, reason))
    return rows


def corpus_line_of(generated: list[str]) -> str | None:
    return next((ln for ln in generated if ln.startswith("Corpus:")), None)


def render_generated(counts: CorpusCounts, old_rows: list[Row]) -> list[str]:
    old = {r.code: r for r in old_rows}
    out = [counts.corpus_line(), "", HEADER]
    for r in rules():
        prev = old.get(r.code)
        sev = catalogue_severity(r)
        if prev is not None and prev.note:
            sev += "; " + prev.note
        c = counts.rules[r.code]
        out.append(Row(r.code, r.name, sev, str(c.files), findings_cell(r, c),
                       prev.reason if prev is not None and prev.reason else PLACEHOLDER).render())
    return out


def regenerate(text: str, counts: CorpusCounts) -> str:
    before, generated, after = split_doc(text)
    new = render_generated(counts, parse_rows(generated))
    return "\n".join([before, START_LINE, *new, END, after]).rstrip("\n") + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--corpus", help="the corpus folder (default: $MD5LINT_CORPUS, else ../shared/corpus)")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 when the table is stale")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for the check (default 1)")
    args = ap.parse_args(argv)
    corpus = corpus_path(args.corpus)
    if not (corpus / "MANIFEST.tsv").is_file():
        print(f"corpus not found at {corpus} (no MANIFEST.tsv); set MD5LINT_CORPUS or pass --corpus",
              file=sys.stderr)
        return 2
    text = DOC.read_text(encoding="utf-8")
    split_doc(text)     # the markers are there before the corpus is checked
    counts = count(check_corpus(corpus, args.jobs))
    new = regenerate(text, counts)
    if new == text:
        print(f"{DOC.relative_to(REPO)} is up to date")
        return 0
    if args.check:
        print(f"{DOC.relative_to(REPO)} is stale: run .venv/bin/python bench/severity_table.py", file=sys.stderr)
        return 1
    DOC.write_text(new, encoding="utf-8")
    print(f"rewrote {DOC.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
