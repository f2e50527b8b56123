"""A crashing check loses only its own findings: MD902 is reported, the CLI exits 2, REST answers 200."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from rules import registry
from rules.engine import lint, resolve
from schemas.reader import read

ROOT = Path(__file__).resolve().parent.parent
BROKEN = ROOT / "examples" / "broken" / "crate.md5mesh"


@pytest.fixture
def crashing_rule():
    """weight-sum-not-one raises on every file (Rule is frozen: swap its check and restore it)."""
    rule = registry.get("weight-sum-not-one")
    original = rule.check

    def boom(ctx, options):
        raise IndexError("index 7 is out of bounds")
        yield  # pragma: no cover - makes this a generator like every check

    object.__setattr__(rule, "check", boom)
    yield rule
    object.__setattr__(rule, "check", original)


def test_other_rules_still_report(crashing_rule):
    diags = lint(read(BROKEN.read_bytes(), "md5mesh"), resolve())
    codes = [d.code for d in diags]
    assert "MD902" in codes and "MD405" not in codes
    assert {"MD401", "MD403", "MD406"} <= set(codes)       # the other checks ran
    crash = next(d for d in diags if d.code == "MD902")
    assert crash.severity == "error" and "weight-sum-not-one" in crash.message and "IndexError" in crash.message


def test_cli_exits_2(crashing_rule, capsys):
    from app.cli import main
    assert main(["check", "--jobs", "1", str(BROKEN)]) == 2
    assert "internal error" in capsys.readouterr().err


def test_rest_reports_it_in_a_200_body(crashing_rule):
    from app.api.work import plan_for, validate
    body = json.loads(validate([("crate.md5mesh", BROKEN.read_bytes(), None)], plan_for({}, "error"), None))
    assert body["verdict"] == "invalid"
    assert any(d["code"] == "MD902" for d in body["files"][0]["diagnostics"])


def test_without_a_crash_there_is_no_md902():
    assert not any(d.code == "MD902" for d in lint(read(BROKEN.read_bytes(), "md5mesh"), resolve()))
