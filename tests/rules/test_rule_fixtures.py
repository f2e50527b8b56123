"""Data fixtures of every rule: tests/fixtures/rules/<rule-name>/<fails_|passes_><case>.<ext>.

Each fixture carries its expectations as comments, which the engine ignores:
``// expect: rule-name`` (several comma-separated allowed) on the line where a diagnostic must
start, or ``// expect-none`` anywhere when the rule must not fire. The rule of the folder is the only
rule selected; the multiset of (rule, line) must equal the expectations. Every fixture is also
read and linted with all rules selected, which must never raise.
"""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path
import pytest

from rules import registry
from rules.config import LintConfig
from rules.engine import lint
from schemas.reader import read
from schemas.source import SourceMap
from tests.paths import FIXTURES as ALL_FIXTURES

FIXTURES = ALL_FIXTURES / "rules"
EXTS = ("md5mesh", "md5anim", "md5camera")
SKIP_TARGETS = {"pair", "def"}     # pair and .def rules are tested with their own harness
EXPECT_RE = re.compile(rb"//[ \t]*expect:[ \t]*([A-Za-z0-9_, \t-]+)")
NONE_RE = re.compile(rb"//[ \t]*expect-none\b")


def _cases() -> list:
    out = []
    for path in sorted(FIXTURES.glob("*/*")):
        if path.suffix.lstrip(".") not in EXTS:
            continue
        out.append(pytest.param(path, id=f"{path.parent.name}/{path.stem}"))
    return out


CASES = _cases()


def expectations(data: bytes) -> tuple[Counter, bool]:
    """(Counter of (rule, line), whether the file says expect-none)."""
    src = SourceMap(data)
    want: Counter = Counter()
    for m in EXPECT_RE.finditer(data):
        line = src.line_col(m.start())[0]
        for name in m.group(1).decode().split(","):
            if name.strip():
                want[(name.strip(), line)] += 1
    return want, bool(NONE_RE.search(data))


def _rule_for(path: Path):
    r = registry.get(path.parent.name)
    assert r is not None and r.name == path.parent.name, \
        f"fixture folder {path.parent.name!r} does not name a registered rule"
    if set(r.targets) <= SKIP_TARGETS:
        pytest.skip(f"{r.name} targets {'/'.join(r.targets)}; tested elsewhere")
    return r


def _describe(diags, keys) -> str:
    lines = []
    for rule, line in sorted(keys, key=lambda k: (k[1], k[0])):
        msgs = [d.message for d in diags if (d.rule, d.line) == (rule, line)]
        lines.append(f"  line {line}: {rule}" + (f" -- {msgs[0]}" if msgs else ""))
    return "\n".join(lines)


@pytest.mark.parametrize("path", CASES)
def test_fixture(path: Path):
    r = _rule_for(path)
    assert path.stem.startswith(("fails_", "passes_")), "fixture names start with fails_ or passes_"
    data = path.read_bytes()
    want, none = expectations(data)
    assert not (want and none), "a fixture has either '// expect:' lines or '// expect-none', not both"
    assert want or none, "a fixture must carry '// expect: <rule>' lines or '// expect-none'"
    if path.stem.startswith("passes_"):
        assert none, "a passes_ fixture must say '// expect-none'"
    else:
        assert want, "a fails_ fixture must carry at least one '// expect:' line"
    unknown = {name for name, _ in want if registry.get(name) is None}
    assert not unknown, f"expectations name unknown rules: {sorted(unknown)}"
    kind = path.suffix.lstrip(".")
    diags = lint(read(data, kind), LintConfig(select=(r.name,)))
    got = Counter((d.rule, d.line) for d in diags)
    missing, unexpected = want - got, got - want
    if missing or unexpected:
        report = []
        if missing:
            report.append("missing:\n" + _describe(diags, missing))
        if unexpected:
            report.append("unexpected:\n" + _describe(diags, unexpected))
        pytest.fail(f"{path.parent.name}/{path.name}\n" + "\n".join(report), pytrace=False)


@pytest.mark.parametrize("path", CASES)
def test_fixture_all_rules_never_raise(path: Path):
    data = path.read_bytes()
    diags = lint(read(data, path.suffix.lstrip(".")), LintConfig())
    for d in diags:
        assert d.line >= 1 and d.column >= 1
