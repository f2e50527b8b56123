"""Output formats: github (limits, escaping, order), junit, gitlab, text/concise folding."""
from __future__ import annotations

import json
import xml.etree.ElementTree as ET

from app.formats import RenderContext, render
from schemas.report import Diagnostic, FileReport, Report, Tool
from tests.helpers import md5lint, write
from tests.seeds import MESH_BAD, MESH_OK


def d(sev, line=1, code="MD404", rule="degenerate-triangle", msg="m", path="meshes[0].tris[0]"):
    return Diagnostic(code=code, rule=rule, severity=sev, message=msg, line=line, column=2,
                      end_line=line, end_column=5, path=path)


def report(*files):
    frs = [FileReport(path=p, kind="md5mesh", diagnostics=list(ds)) for p, ds in files]
    return Report(tool=Tool(version="1"), files=frs, summary=Report.summarise(frs))


def annotations(text):
    return [s for s in text.splitlines() if s.startswith("::")]


def test_github_limits_errors_first_and_summary_notice():
    diags = [d("info", i) for i in range(1, 16)] + [d("warning", i) for i in range(1, 13)] + \
        [d("error", i, code="MD403", rule="weight-joint-out-of-range") for i in range(1, 14)]
    out = render("github", RenderContext(report=report(("a.md5mesh", diags))))
    ann = annotations(out)
    kinds = [a.split(" ", 1)[0] for a in ann]
    assert kinds[:10] == ["::error"] * 10
    assert kinds.count("::error") == 10 and kinds.count("::warning") == 10
    assert kinds.count("::notice") == 10                 # 9 findings + the summary notice
    assert kinds.index("::warning") > kinds.index("::error")
    summary = ann[-1]
    assert summary.startswith("::notice title=md5lint::") and "11 of 40" in summary
    # the full list is still in the log as plain lines
    assert sum(1 for s in out.splitlines() if s.startswith("a.md5mesh:")) == 40


def test_github_no_summary_when_within_limits():
    out = render("github", RenderContext(report=report(("a.md5mesh", [d("error"), d("info")]))))
    ann = annotations(out)
    assert len(ann) == 2 and not any("not annotated" in a for a in ann)


def test_github_escaping():
    tricky = d("error", msg="50% done\r\nnext: a, b")
    out = render("github", RenderContext(report=report(("dir,x:y/a%.md5mesh", [tricky]))))
    ann = annotations(out)[0]
    assert ann.startswith("::error file=dir%2Cx%3Ay/a%25.md5mesh,line=1,col=2,endLine=1,endColumn=5,"
                          "title=MD404 degenerate-triangle::")
    assert ann.endswith("::50%25 done%0D%0Anext: a, b")


def test_junit_is_valid_xml_with_failures():
    rep = report(("a.md5mesh", [d("error", msg="bad <&> \x01")]), ("b.md5mesh", []))
    root = ET.fromstring(render("junit", RenderContext(report=rep)))
    assert root.tag == "testsuites" and root.get("failures") == "1"
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["a.md5mesh", "b.md5mesh"]
    fail = suites[0].find("testcase/failure")
    assert fail.get("type") == "error" and "bad <&>" in fail.get("message")
    assert suites[1].find("testcase/failure") is None


def test_gitlab_code_quality_fields_and_stable_fingerprints():
    a = report(("a.md5mesh", [d("error", 3), d("warning", 4, path="x"), d("info", 5, path="x")]))
    b = report(("a.md5mesh", [d("error", 13), d("warning", 14, path="x"), d("info", 15, path="x")]))
    ia = json.loads(render("gitlab", RenderContext(report=a)))
    ib = json.loads(render("gitlab", RenderContext(report=b)))
    assert [i["severity"] for i in ia] == ["major", "minor", "info"]
    for i in ia:
        assert set(i) >= {"description", "check_name", "fingerprint", "severity", "location"}
        assert i["location"]["path"] == "a.md5mesh" and i["location"]["positions"]["begin"]["line"] >= 1
    assert len({i["fingerprint"] for i in ia}) == 3          # unique, even for the same key twice
    assert [i["fingerprint"] for i in ia] == [i["fingerprint"] for i in ib]   # lines moved


def test_text_and_concise_fold_many_findings_of_one_rule():
    many = [d("info", i, path=f"meshes[0].tris[{i}]") for i in range(1, 2001)] + \
        [d("error", 5000, code="MD403", rule="weight-joint-out-of-range")]
    rep = report(("a.md5mesh", many))
    concise = render("concise", RenderContext(report=rep)).splitlines()
    assert len(concise) == 3
    assert "2,000 MD404 degenerate-triangle findings" in concise[0] and "2:2, 3:2" in concise[0]
    assert "weight-joint-out-of-range" in concise[1]
    assert concise[2].startswith("Found 1 error, 0 warnings and 2,000 infos")
    text = render("text", RenderContext(report=rep))
    assert text.count("[degenerate-triangle]") == 1 and "2,000 MD404" in text
    # JSON keeps every diagnostic
    assert len(json.loads(render("json", RenderContext(report=rep)))["files"][0]["diagnostics"]) == 2001


def test_ten_findings_are_not_folded():
    rep = report(("a.md5mesh", [d("info", i) for i in range(1, 11)]))
    assert len(render("concise", RenderContext(report=rep)).splitlines()) == 11


def test_cli_formats_run_end_to_end(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    write(tmp_path, "ok.md5mesh", MESH_OK)
    for fmt in ("github", "junit", "gitlab", "sarif", "json-lines", "concise", "text", "json"):
        r = md5lint("check", "--format", fmt, ".", cwd=tmp_path)
        assert r.returncode == 1, (fmt, r.stderr)
        assert r.stdout
    r = md5lint("check", "--format", "gitlab", ".", cwd=tmp_path)
    assert any(i["location"]["path"] == "box.md5mesh" for i in json.loads(r.stdout))
