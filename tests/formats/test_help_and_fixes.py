"""Help lines and fix markers: ``  = help:`` under the caret, ``[*]`` after the code of what --fix
repairs, the summary line counting them (ruff-like), and the help in every machine format."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET
import pytest

from tests.paths import SARIF_SCHEMA

from .conftest import cli, diag, rendered, report

SOURCE = {"a.md5mesh": b"MD5Version 10\n\tvert 2 ( 1 1 ) 1 2\n\tweight 1 5 1 ( 1 0 0 )\n"}
SAFE = diag("error", 3, code="MD403", rule="weight-joint-out-of-range", help="Point the weight at a joint",
            fix="safe", path="meshes[0].weights[1].joint")
UNSAFE = diag("warning", 2, fix="unsafe")
NONE = diag("info", 2, code="MD407", rule="degenerate-triangle", help="Remove the triangle", path="")


def test_help_goes_under_the_caret_then_the_fix():
    lines = rendered("text", report(("a.md5mesh", [SAFE])), SOURCE).splitlines()
    head = next(i for i, s in enumerate(lines) if "weight-joint-out-of-range" in s)
    assert lines[head].startswith("a.md5mesh:3:2: MD403 [*] error: ")
    assert lines[head + 1].startswith(" 3 | ") and "^" in lines[head + 2]
    assert lines[head + 3] == "  = at meshes[0].weights[1].joint"
    assert lines[head + 4] == "  = help: Point the weight at a joint"
    assert lines[head + 5] == "  = fix: Fix MD403 at line 3"


def test_help_without_source_or_path_and_unsafe_fix_note():
    out = rendered("text", report(("a.md5mesh", [UNSAFE, NONE])))          # no source available
    assert "  = help: Renormalise the vert's weights so their biases sum to 1" in out
    assert "  = fix: Fix MD405 at line 2 (unsafe: --unsafe-fixes)" in out
    assert "  = help: Remove the triangle" in out
    no_help = rendered("text", report(("a.md5mesh", [diag(help=None)])))
    assert "= help" not in no_help


def test_fix_marker_only_for_what_fix_applies():
    rep = report(("a.md5mesh", [SAFE, UNSAFE, NONE]))
    concise = rendered("concise", rep).splitlines()
    assert " MD403 [*] error: " in concise[0]
    assert " MD405 warning: " in concise[1] and "[*]" not in concise[1]      # unsafe: not by --fix
    assert " MD407 info: " in concise[2] and "[*]" not in concise[2]
    with_unsafe = rendered("concise", rep, unsafe_fixes=True).splitlines()
    assert " MD405 [*] warning: " in with_unsafe[1] and "[*]" not in with_unsafe[2]


@pytest.mark.parametrize("diags, unsafe, tail", [
    ([SAFE, UNSAFE, NONE], False, " [*] 1 fixable with --fix (1 more with --unsafe-fixes)."),
    ([SAFE, SAFE, NONE], False, " [*] 2 fixable with --fix."),
    ([UNSAFE, UNSAFE], False, " 2 fixable with --fix --unsafe-fixes."),
    ([SAFE, UNSAFE], True, " [*] 2 fixable with --fix --unsafe-fixes."),
    ([NONE], False, " in 1 of 1 file."),
])
def test_summary_line_counts_the_fixes(diags, unsafe, tail):
    for fmt in ("text", "concise", "github"):
        last = rendered(fmt, report(("a.md5mesh", diags)), unsafe_fixes=unsafe).splitlines()[-1]
        assert last.startswith("Found ") and last.endswith(tail), (fmt, last)


def test_json_formats_carry_help_and_fix():
    rep = report(("a.md5mesh", [SAFE, NONE]))
    d0 = json.loads(rendered("json", rep))["files"][0]["diagnostics"][0]
    assert d0["help"] == "Point the weight at a joint"
    assert d0["fix"] == {"applicability": "safe", "title": "Fix MD403 at line 3"}
    lines = [json.loads(s) for s in rendered("json-lines", rep).splitlines()]
    assert lines[0]["help"] and lines[0]["fix"]["applicability"] == "safe" and lines[1]["fix"] is None


def test_junit_and_gitlab_carry_help_and_fix():
    rep = report(("a.md5mesh", [SAFE, UNSAFE, diag(help=None)]))
    root = ET.fromstring(rendered("junit", rep))
    texts = [f.text for f in root.iter("failure")]
    assert "help: Point the weight at a joint" in texts[0].splitlines()
    assert "fix (safe, --fix): Fix MD403 at line 3" in texts[0].splitlines()
    assert "fix (unsafe, --fix --unsafe-fixes): Fix MD405 at line 2" in texts[1]
    assert "help:" not in texts[2]
    issues = json.loads(rendered("gitlab", rep))
    assert "**Help:** Point the weight at a joint" in issues[0]["content"]["body"]
    assert "`md5lint check --fix`" in issues[0]["content"]["body"]
    assert "--unsafe-fixes" in issues[1]["content"]["body"]
    assert issues[2]["content"]["body"] == "At `meshes[0].verts[0]`"


def test_sarif_results_carry_help_and_fix(monkeypatch):
    monkeypatch.delenv("MD5LINT_DOCS_URL", raising=False)
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SARIF_SCHEMA.read_text())
    doc = json.loads(rendered("sarif", report(("a.md5mesh", [SAFE, NONE, diag(help=None)]))))
    assert not list(jsonschema.Draft4Validator(schema).iter_errors(doc))
    res = doc["runs"][0]["results"]
    assert res[0]["properties"]["help"] == "Point the weight at a joint"
    assert res[0]["properties"]["fix"] == {"applicability": "safe", "title": "Fix MD403 at line 3"}
    assert "fix" not in res[1]["properties"] and "help" not in res[2]["properties"]


def test_cli_text_shows_help_and_counts(models):
    r = cli("check", "box.md5mesh", cwd=models)
    assert r.returncode == 1
    lines = r.stdout.splitlines()
    head = next(i for i, s in enumerate(lines) if "[weight-joint-out-of-range]" in s)
    helps = [s for s in lines[head:head + 6] if s.startswith("  = help: ")]
    assert helps and "joint" in helps[0]
    assert lines[-1].startswith("Found 1 error")
