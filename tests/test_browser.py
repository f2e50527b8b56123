"""The web page in real headless Chromium (Debian's /usr/bin/chromium driven by Playwright)
against a real uvicorn server on loopback. Screenshots go to tests/artifacts/ for a person to
look at.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest

try:
    from test_api_support import BROKEN_MESH, REPO, VALID_MESH, Server, corpus_file
except ImportError:  # tests/ collected as a package
    from tests.test_api_support import BROKEN_MESH, REPO, VALID_MESH, Server, corpus_file

CHROMIUM = os.environ.get("MD5LINT_CHROMIUM", "/usr/bin/chromium")
ARTIFACTS = REPO / "tests" / "artifacts"

if not Path(CHROMIUM).exists():
    pytest.skip(f"{CHROMIUM} is not installed (apt-get install -y chromium)", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (pip install playwright)")

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 "--disable-dev-shm-usage"]


@pytest.fixture(scope="module")
def server():
    with Server({"MD5LINT_EXECUTOR": "thread"}) as s:
        yield s


@pytest.fixture(scope="module")
def page(server):
    profile = tempfile.mkdtemp(prefix="md5lint-chromium-")
    with sync_api.sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport={"width": 1200, "height": 900})
        try:
            pg = ctx.new_page()
            pg.set_default_timeout(30_000)
            outside: list[str] = []
            pg.on("request", lambda req: None if req.url.startswith((server.url, "blob:", "data:"))
                  else outside.append(req.url))
            pg.outside_requests = outside
            yield pg
        finally:
            ctx.close()
            shutil.rmtree(profile, ignore_errors=True)


def _broken_file(tmp: Path) -> Path:
    src = corpus_file("assimp/invalid-InvalidBoneIndex.md5mesh")
    if src is not None:
        return src
    p = tmp / "broken.md5mesh"
    p.write_bytes(BROKEN_MESH)
    return p


def test_upload_broken_then_valid_file(page, server, tmp_path):
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    page.goto(server.url + "/")
    assert "not stored" in page.locator("#privacy").inner_text()
    assert page.locator("body[data-state=idle]").count() == 1

    broken = _broken_file(tmp_path)
    page.set_input_files("#file-input", str(broken))
    page.wait_for_selector("body[data-state=done]")
    assert page.locator("#verdict").inner_text().startswith("Invalid")
    assert "invalid" in page.locator("#verdict").get_attribute("class")
    errors = int(page.locator(".count-error b").inner_text())
    assert errors >= 1
    section = page.locator(f'section.file[data-path="{broken.name}"]')
    assert section.count() == 1
    md403 = section.locator('details.rule[data-code="MD403"]')
    assert md403.count() == 1
    first = md403.locator("li.diag").first
    text = first.inner_text()
    assert "line " in text and "col " in text and "joint" in text
    # the offending source line comes from the file the page already has
    src_line = first.locator("pre.src").inner_text()
    assert "weight" in src_line and first.locator("pre.src mark").count() == 1
    link = md403.locator("a.rule-link").first
    assert link.get_attribute("href") == "/rules/MD403?format=html"
    page.screenshot(path=str(ARTIFACTS / "browser-invalid.png"), full_page=True)

    docs = page.context.new_page()
    docs.goto(server.url + link.get_attribute("href"))
    assert "weight-joint-out-of-range" in docs.locator("h1").inner_text()
    docs.screenshot(path=str(ARTIFACTS / "browser-rule-docs.png"), full_page=True)
    docs.close()

    valid = tmp_path / "valid.md5mesh"
    valid.write_bytes(VALID_MESH)
    page.set_input_files("#file-input", str(valid))
    page.wait_for_selector("#verdict.valid")
    assert page.locator("#verdict").inner_text().startswith("Valid")
    assert page.locator(".count-error b").inner_text() == "0"
    assert page.locator('section.file[data-path="valid.md5mesh"]').count() == 1
    page.screenshot(path=str(ARTIFACTS / "browser-valid.png"), full_page=True)
    assert page.outside_requests == []          # no CDN, nothing from elsewhere


def test_mesh_with_anims_and_an_error_message(page, server, tmp_path):
    mesh, anim = corpus_file("assimp/Bob.md5mesh"), corpus_file("assimp/Bob.md5anim")
    if not (mesh and anim):
        pytest.skip("Bob pair not in the corpus")
    page.goto(server.url + "/")
    page.set_input_files("#file-input", [str(mesh), str(anim)])
    page.wait_for_selector("body[data-state=done]")
    assert page.locator("section.file").count() == 2
    assert page.locator(".count-files b").inner_text() == "2"
    assert page.locator("#mesh option").count() == 2          # automatic + Bob.md5mesh
    page.screenshot(path=str(ARTIFACTS / "browser-pair.png"), full_page=True)
    # a bad option shows the problem document's message instead of a report
    page.click("#options summary")
    page.fill("#select", "NOT-A-RULE")
    page.click("#recheck")
    page.wait_for_selector("body[data-state=failed]")
    assert "NOT-A-RULE" in page.locator("#error").inner_text()
    page.fill("#select", "")
