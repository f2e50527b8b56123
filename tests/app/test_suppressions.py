"""Inline suppressions and MD901 unused-suppression (app/suppressions.py)."""
from __future__ import annotations

import json
import re

from app import suppressions
from schemas.report import Diagnostic
from tests.helpers import md5lint, write
from tests.paths import ROOT as REPO
from tests.seeds import BAD_LINE, MESH_BAD, MESH_OK


def apply(diags, data: bytes, report_unused: bool = True):
    """suppressions.apply on raw bytes (MD901 on unless ``report_unused`` is False)."""
    from types import SimpleNamespace

    from rules.config import LintConfig
    from rules.engine import resolve
    from schemas.source import SourceMap
    doc = SimpleNamespace(source=SourceMap(data), directive_offsets=None, kind="md5mesh")
    rc = resolve(LintConfig(ignore=() if report_unused else ("MD901",)))
    return suppressions.apply(diags, doc, rc)


def diag(line, code="MD404", rule="degenerate-triangle"):
    return Diagnostic(code=code, rule=rule, severity="info", message="m", line=line, column=1,
                      end_line=line, end_column=2, path="p")


def with_comment(text: str, line: int, comment: str) -> str:
    lines = text.splitlines()
    lines[line - 1] += " " + comment
    return "\n".join(lines) + "\n"


def test_same_line_and_next_line_only():
    data = b"a\n// md5lint: ignore[degenerate-triangle] -- known\nb\nc\n"
    code = _code_of("degenerate-triangle")
    kept, n = apply([diag(2, code), diag(3, code), diag(4, code)], data, report_unused=False)
    assert n == 2 and [d.line for d in kept] == [4]


def _code_of(name):
    from rules import registry
    return registry.get(name).code


def test_codes_prefixes_and_all():
    code = _code_of("degenerate-triangle")
    for sel in (code, code[:3], "ALL", "degenerate-triangle"):
        data = f"x // md5lint: ignore[{sel}]\n".encode()
        kept, n = apply([diag(1, code)], data)
        assert n == 1 and kept == [], sel


def test_ignore_file_anywhere():
    code = _code_of("degenerate-triangle")
    data = b"a\nb\nc\n// md5lint: ignore-file[degenerate-triangle]\n"
    kept, n = apply([diag(1, code), diag(3, code)], data)
    assert n == 2 and kept == []


def test_comment_inside_string_is_not_a_directive():
    code = _code_of("degenerate-triangle")
    data = b'shader "a // md5lint: ignore[ALL]"\n'
    kept, n = apply([diag(1, code)], data)
    assert n == 0 and len(kept) == 1
    assert suppressions.parse(b'/* // md5lint: ignore[ALL] */\n') == []


def test_unused_and_unknown_entries_are_md901():
    code = _code_of("degenerate-triangle")
    data = b"a // md5lint: ignore[degenerate-triangle, no-such-rule] -- why\nb\nc\n"
    kept, n = apply([diag(3, code)], data)
    md901 = [d for d in kept if d.code == "MD901"]
    assert n == 0 and len(md901) == 2
    assert md901[0].rule == "unused-suppression" and md901[0].severity == "info"
    assert md901[0].line == 1 and data[md901[0].column - 1:].startswith(b"degenerate-triangle")
    assert "unknown" in md901[1].message


def test_multiple_entries_partly_used():
    code = _code_of("degenerate-triangle")
    data = b"a // md5lint: ignore[degenerate-triangle, MD9] -- x\n"
    kept, n = apply([diag(1, code)], data)
    assert n == 1 and [d.code for d in kept] == ["MD901"]


def test_cli_suppression_turns_failure_into_success(tmp_path):
    text = with_comment(MESH_BAD, BAD_LINE, "// md5lint: ignore[weight-joint-out-of-range] -- legacy rig")
    write(tmp_path, "box.md5mesh", text)
    r = md5lint("check", "--format", "json", "box.md5mesh", cwd=tmp_path)
    f = json.loads(r.stdout)["files"][0]
    assert r.returncode == 0, r.stdout
    assert f["suppressed"] == 1 and not any(d["rule"] == "weight-joint-out-of-range" for d in f["diagnostics"])
    r = md5lint("check", "--no-inline-suppressions", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1


def test_cli_unused_suppression_reported_and_selectable(tmp_path):
    text = with_comment(MESH_OK, 3, "// md5lint: ignore[MD4] -- stale")
    write(tmp_path, "box.md5mesh", text)
    r = md5lint("check", "--format", "json", "box.md5mesh", cwd=tmp_path)
    diags = json.loads(r.stdout)["files"][0]["diagnostics"]
    assert [d["code"] for d in diags] == ["MD901"] and r.returncode == 0
    r = md5lint("check", "--ignore", "unused-suppression", "--format", "json", "box.md5mesh", cwd=tmp_path)
    assert json.loads(r.stdout)["files"][0]["diagnostics"] == []
    r = md5lint("check", "--severity", "MD901=error", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1


def test_md901_doc_examples_through_the_cli(tmp_path):
    doc = (REPO / "rules/meta/unused_suppression.py").read_text()
    bad, good = re.findall(r"```md5mesh\n(.*?)```", doc, re.S)
    write(tmp_path, "bad.md5mesh", bad)
    write(tmp_path, "good.md5mesh", good)
    r = md5lint("check", "--format", "json", "bad.md5mesh", "good.md5mesh", cwd=tmp_path)
    files = json.loads(r.stdout)["files"]
    assert {d["rule"] for d in files[0]["diagnostics"]} == {"unused-suppression"}
    assert files[1]["diagnostics"] == []


def test_reader_directive_offsets_find_the_same_directives():
    """The reader records every '//' comment naming md5lint:; parsing those equals scanning the bytes."""
    from app.suppressions import parse
    from schemas.reader import read
    data = (b'MD5Version 10 // md5lint: ignore-file[degenerate-triangle]\ncommandline "// md5lint: ignore[x]"\n'
            b'numJoints 1 // md5lint: ignore[MD4] -- reason\nnumMeshes 0\njoints {\n"a" -1 ( 0 0 0 ) ( 0 0 0 )\n}\n')
    doc = read(data, "md5mesh")
    assert len(doc.directive_offsets) == 2   # the one inside the string is not a comment
    by_offsets = [(d.file_level, d.line, [e.selector for e in d.entries]) for d in parse(data, doc.source, doc.directive_offsets)]
    by_scan = [(d.file_level, d.line, [e.selector for e in d.entries]) for d in parse(data)]
    assert by_offsets == by_scan == [(True, 1, ["degenerate-triangle"]), (False, 3, ["MD4"])]
