"""The report page in real headless Chromium (Debian's /usr/bin/chromium driven by Playwright)
against a real uvicorn server on loopback: worst first (issue #11), folding, filters, pairing and
statistics lines, downloads, untrusted names, and the time to first paint of 10,000 findings.
Screenshots go to tests/artifacts/ for a person to look at."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tests.browser.conftest import VIEWPORT, base_pair, one_error_250_warnings, upload, write
from tests.paths import ROOT as REPO, SARIF_SCHEMA
from tests.seeds import BROKEN_MESH, VALID_MESH

STATIC = REPO / "app" / "static"
SCHEMA = SARIF_SCHEMA


def test_page_scripts_never_parse_html():
    """File names, messages, paths, help and source lines are untrusted: the page builds its DOM
    with textContent/setAttribute only."""
    for name in ("app.js", "viewer.js"):
        text = (STATIC / name).read_text()
        for bad in ("innerHTML", "outerHTML", "insertAdjacentHTML", "document.write", "eval(", "new Function"):
            assert bad not in text.replace("never innerHTML", ""), f"{name} uses {bad}"


def test_upload_broken_then_valid_file(page, server, tmp_path, artifacts):
    page.goto(server.url + "/")
    assert "not stored" in page.locator("#privacy").inner_text()
    assert page.locator("body[data-state=idle]").count() == 1
    (broken,) = write(tmp_path, {"broken.md5mesh": BROKEN_MESH})
    upload(page, server, broken, preview=False)
    assert page.locator("#verdict").inner_text().startswith("Invalid")
    assert "invalid" in page.locator("#verdict").get_attribute("class")
    assert int(page.locator(".count-error b").inner_text()) >= 1
    section = page.locator('section.file[data-path="broken.md5mesh"]')
    assert section.count() == 1
    first = section.locator('li.diag[data-code="MD403"]').first
    text = first.inner_text()
    assert "line " in text and "col " in text and "joint" in text
    # the offending source line comes from the file the page already has
    assert "weight" in first.locator("pre.src").inner_text() and first.locator("pre.src mark").count() == 1
    link = first.locator("a.rule-link")
    assert link.get_attribute("href") == "/rules/MD403"
    page.screenshot(path=str(artifacts / "browser-invalid.png"), full_page=True)
    docs = page.context.new_page()
    docs.goto(server.url + link.get_attribute("href"))        # a browser asks for HTML
    assert "weight-joint-out-of-range" in docs.locator("h1").inner_text()
    docs.screenshot(path=str(artifacts / "browser-rule-docs.png"), full_page=True)
    docs.close()
    (valid,) = write(tmp_path, {"valid.md5mesh": VALID_MESH})
    page.set_input_files("#file-input", valid)
    page.wait_for_selector("#verdict.valid")
    assert page.locator("#verdict").inner_text().startswith("Valid")
    assert page.locator(".count-error b").inner_text() == "0"
    assert page.locator('section.file[data-path="valid.md5mesh"] p.clean').count() == 1
    page.screenshot(path=str(artifacts / "browser-valid.png"), full_page=True)
    assert page.outside_requests == []          # no CDN, nothing from elsewhere


def test_issue_11_the_error_comes_first(page, server, tmp_path, artifacts):
    """One error (the anim will not load) and 250 warnings, mesh uploaded first: the verdict, the
    worst finding and the error row are all in the first viewport; the 250 fold into one group."""
    paths = write(tmp_path, one_error_250_warnings())
    upload(page, server, paths)
    page.evaluate("() => window.scrollTo(0, 0)")
    page.screenshot(path=str(artifacts / "browser-issue11-first-viewport.png"))
    assert page.locator("#verdict").inner_text().startswith("Invalid")
    worst = page.locator("#worst")
    assert "MD602" in worst.inner_text() and "imp_walk.md5anim:13:2" in worst.inner_text()
    sections = page.locator("section.file")
    assert [sections.nth(i).get_attribute("data-path") for i in range(2)] == ["imp_walk.md5anim", "imp.md5mesh"]
    error = page.locator('li.diag[data-sev="error"]').first
    assert error.get_attribute("data-code") == "MD602"
    box = error.bounding_box()
    assert box["y"] + box["height"] <= VIEWPORT["height"], box
    # findings by severity, then rule, then position
    codes = page.locator('section.file[data-path="imp_walk.md5anim"] ol.findings > li').evaluate_all(
        "els => els.map(e => e.dataset.sev + ' ' + e.dataset.code)")
    assert codes == ["error MD602", "warning MD604"]
    # pairing and statistics lines
    anim = page.locator('section.file[data-path="imp_walk.md5anim"]')
    assert anim.locator("p.pairing").inner_text() == "checked against imp.md5mesh (same folder)"
    assert re.match(r"24 frames at 24 fps \(0\.96 s\) · 12 joints", anim.locator("p.stats").inner_text())
    mesh = page.locator('section.file[data-path="imp.md5mesh"]')
    assert mesh.locator("p.stats").inner_text().startswith("12 joints · 1 mesh · 300 vertices · ")
    # the 250 warnings of one rule fold: a count, the first three, expandable in pages
    group = mesh.locator('li.group[data-code="MD405"]')
    assert group.get_attribute("data-count") == "250"
    assert "×250" in group.locator(".group-head").inner_text()
    assert group.locator("li.diag").count() == 3
    assert mesh.locator("li.diag").count() == 3            # nothing else of the mesh is a row
    assert "Renormalise" in group.locator("p.group-help").inner_text()
    group.locator("button.expand").click()
    assert group.locator("li.diag").count() == 103
    more = group.locator("button.more")
    assert more.inner_text() == "show 100 more (147 left)"
    more.click()
    more.click()
    assert group.locator("li.diag").count() == 250 and more.is_hidden()
    group.locator("button.expand").click()
    assert group.locator("li.diag").count() == 3
    # rule codes link to the service's rule pages
    assert error.locator("a.rule-link").get_attribute("href") == "/rules/MD602"
    assert "Export the anim from the same skeleton" in error.locator("p.help").inner_text()
    page.screenshot(path=str(artifacts / "browser-issue11-full.png"), full_page=True)
    assert page.js_errors == [] and page.outside_requests == []


def test_an_anim_alone_says_it_was_not_checked_against_a_mesh(page, server, tmp_path, artifacts):
    _, a = base_pair()
    paths = write(tmp_path, {"walk.md5anim": a.data})
    upload(page, server, paths)
    sec = page.locator('section.file[data-path="walk.md5anim"]')
    assert sec.locator("p.pairing.unpaired").inner_text() == "not checked against a mesh: drop the mesh too"
    assert page.locator("#view-model option").first.inner_text() == "walk.md5anim (skeleton only)"
    page.screenshot(path=str(artifacts / "browser-anim-alone.png"))


def test_filter_by_severity_and_rule(page, server, tmp_path):
    paths = write(tmp_path, one_error_250_warnings())
    upload(page, server, paths, preview=False)
    page.uncheck("#show-warning")
    assert page.locator("li.diag").count() == 1 and page.locator("li.group").count() == 0
    assert page.locator('li.diag[data-sev="error"]').count() == 1
    note = page.locator("#filter-note").inner_text()
    assert note.startswith("Showing 1 finding of 252") and "1 file without a matching finding is hidden" in note
    assert page.locator('section.file[data-path="imp.md5mesh"]').count() == 0
    page.check("#show-warning")
    page.select_option("#rule-filter", "MD405")
    assert page.locator("section.file").count() == 1
    assert page.locator('li.group[data-code="MD405"]').get_attribute("data-count") == "250"
    options = page.locator("#rule-filter option").evaluate_all("els => els.map(e => e.value)")
    assert options == ["", "MD602", "MD405", "MD604"]          # worst first, then by code
    page.uncheck("#show-warning")
    assert page.locator("section.file").count() == 0
    page.select_option("#rule-filter", "")
    page.check("#show-warning")
    assert page.locator("#filter-note").is_hidden() and page.locator("section.file").count() == 2


def test_downloads_json_and_sarif(page, server, tmp_path, artifacts):
    jsonschema = pytest.importorskip("jsonschema")
    paths = write(tmp_path, one_error_250_warnings())
    upload(page, server, paths, preview=False)
    with page.expect_download() as got:
        page.click("#download-json")
    d = got.value
    assert d.suggested_filename == "md5lint-report.json"
    report = json.loads(Path(d.path()).read_text())
    assert report["verdict"] == "invalid" and report["summary"]["errors"] == 1
    assert report["summary"]["warnings"] == 251 and [f["path"] for f in report["files"]] == ["imp.md5mesh", "imp_walk.md5anim"]
    with page.expect_download() as got:
        page.click("#download-sarif")
    d = got.value
    assert d.suggested_filename == "md5lint-report.sarif"
    sarif = json.loads(Path(d.path()).read_text())
    validator = jsonschema.Draft4Validator(json.loads(SCHEMA.read_text()), format_checker=jsonschema.FormatChecker())
    validator.validate(sarif)
    assert len(sarif["runs"][0]["results"]) == 252
    (artifacts / "browser-download.sarif").write_text(json.dumps(sarif, indent=1))
    assert page.outside_requests == []


def test_untrusted_file_names_stay_text(page, server, tmp_path):
    name = "<img src=x onerror=window.pwned=1>.md5mesh"   # (a browser sends a quote as %22)
    paths = write(tmp_path, {name: BROKEN_MESH})
    upload(page, server, paths, preview=False)
    assert page.locator("section.file .file-name").inner_text() == name
    assert page.locator("#files img, #worst img, #view-model img").count() == 0
    assert page.evaluate("() => window.pwned") is None


# ---- 10,000 findings ------------------------------------------------------------------------------
def synthetic_report(total: int = 10_000) -> dict:
    """A report of ``total`` findings: one file of 5,000 (five rules: folded) and 500 files of 10
    findings of ten different rules each (nothing folds: 5,000 rows)."""
    from rules import registry

    rules = [r for r in registry.all_rules()][:40]
    def diag(r, i):
        return {"code": r.code, "rule": r.name, "severity": r.severity, "message": f"synthetic finding {i} of {r.name}",
                "line": 1 + i, "column": 1, "end_line": 1 + i, "end_column": 5, "path": f"meshes[0].verts[{i}]",
                "help": "A synthetic help line."}
    files = [{"path": "big.md5mesh", "kind": "md5mesh", "diagnostics": [diag(rules[i % 5], i) for i in range(total // 2)]}]
    left = total - total // 2
    for k in range(left // 10):
        files.append({"path": f"part{k:03d}.md5anim", "kind": "md5anim",
                      "diagnostics": [diag(rules[5 + (k + j) % 35], j) for j in range(10)]})
    for f in files:
        f.update(paired_mesh=None, pairing=None, truncated=False, omitted={}, suppressed=0, stats=None)
    count = {s: sum(d["severity"] == s for f in files for d in f["diagnostics"]) for s in ("error", "warning", "info")}
    return {"tool": {"name": "md5lint", "version": "0"}, "files": files, "verdict": "invalid",
            "summary": {"files": len(files), "errors": count["error"], "warnings": count["warning"],
                        "infos": count["info"]}}


def test_10000_findings_first_paint(page, server, tmp_path, artifacts):
    report = synthetic_report()
    assert sum(len(f["diagnostics"]) for f in report["files"]) == 10_000
    body = json.dumps(report)
    page.route(re.compile(r".*/validate\?.*"), lambda route: route.fulfill(
        status=200, content_type="application/json", body=body))
    paths = write(tmp_path, {"big.md5mesh": VALID_MESH})
    upload(page, server, paths, preview=False)
    page.wait_for_function("() => window.md5lintTiming.paint_ms !== null || window.md5lintTiming.frame_ms !== null")
    page.wait_for_timeout(300)
    t = page.evaluate("() => window.md5lintTiming")
    first_paint = t["paint_ms"] if t["paint_ms"] is not None else t["frame_ms"]
    print(f"\n10,000 findings: first finding row painted {first_paint:.1f} ms after the report JSON "
          f"(element timing {t['paint_ms']} ms, next frame {t['frame_ms']:.1f} ms, first render "
          f"{t['rendered_ms']:.1f} ms, {t['rows']} rows rendered)")
    (artifacts / "browser-10000-timing.json").write_text(json.dumps(t, indent=1))
    assert first_paint < 1000
    assert page.locator(".first-finding").count() == 1
    # lazily rendered: a bounded number of rows now, more as the page scrolls
    rows = page.locator("li.diag, li.group").count()
    assert rows < 600, rows
    assert page.locator('li.group[data-code]').first.get_attribute("data-count") == "1000"
    page.screenshot(path=str(artifacts / "browser-10000-findings.png"))
    for _ in range(6):
        page.mouse.wheel(0, 20_000)
        page.wait_for_timeout(100)
    assert page.locator("li.diag, li.group").count() > rows
    # the filter stays responsive too
    page.select_option("#rule-filter", report["files"][1]["diagnostics"][0]["code"])
    assert page.locator("#filter-note").is_visible()


def test_pairing_lines_a_chosen_mesh_and_a_bad_option(page, server, tmp_path):
    m, a = base_pair()
    other = base_pair(seed=1)[0]
    paths = write(tmp_path, {"zfat.md5mesh": other.data, "imp.md5mesh": m.data, "imp_walk.md5anim": a.data})
    upload(page, server, paths, preview=False)
    anim = page.locator('section.file[data-path="imp_walk.md5anim"] p.pairing')
    assert anim.inner_text() == "checked against imp.md5mesh (file-name prefix)"
    assert page.locator("#mesh option").count() == 3          # automatic + the two meshes
    page.click("#options summary")
    page.select_option("#mesh", "zfat.md5mesh")
    page.click("#recheck")
    page.wait_for_function("() => document.body.dataset.state === 'done' && "
                           "document.querySelector('section.file[data-path=\"imp_walk.md5anim\"] p.pairing')"
                           ".textContent.includes('zfat')")
    assert anim.inner_text() == "checked against zfat.md5mesh (chosen)"
    # a .def decl that lists the anim with its mesh
    page.select_option("#mesh", "")
    decl = b"model zfat {\n\tmesh models/zfat.md5mesh\n\tanim walk models/imp_walk.md5anim\n}\n"
    page.set_input_files("#file-input", [*paths, *write(tmp_path, {"zfat.def": decl})])
    page.wait_for_function("() => document.body.dataset.state === 'done' && "
                           "document.querySelector('section.file[data-path=\"imp_walk.md5anim\"] p.pairing')"
                           ".textContent.includes('.def')")
    assert anim.inner_text() == "checked against zfat.md5mesh (from zfat.def)"
    # a bad option shows the problem document's message instead of a report
    page.fill("#select", "NOT-A-RULE")
    page.click("#recheck")
    page.wait_for_selector("body[data-state=failed]")
    assert "NOT-A-RULE" in page.locator("#error").inner_text()


def test_the_page_assets_are_self_hosted(server):
    import httpx
    page = httpx.get(server.url + "/")
    csp = page.headers["content-security-policy"]
    assert "script-src 'self'" in csp and "connect-src 'self'" in csp
    for asset in ("/static/app.js", "/static/viewer.js", "/static/app.css"):
        r = httpx.get(server.url + asset)
        assert r.status_code == 200 and asset in page.text
        assert "https://" not in r.text and "http://" not in r.text, asset
