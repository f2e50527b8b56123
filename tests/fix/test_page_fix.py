"""The page's fixes in real headless Chromium against a real uvicorn (tests/browser's fixtures): after
a check with fixable findings it offers "Fix" and "Fix including unsafe", shows each changed file's
diff as text, downloads the fixed file (a Blob, no server round trip), and checks the fixed files
again. A screenshot goes to tests/artifacts/browser-fix.png."""
from __future__ import annotations

from tests.browser.conftest import artifacts, browser_context, page, server, upload, write  # noqa: F401
from tests.fix.conftest import MUTANTS, small_pair

BY = {m.name: m for m in MUTANTS}


def test_fix_shows_the_diff_and_downloads_the_fixed_file(page, server, tmp_path, artifacts):  # noqa: F811
    mesh, anim = small_pair(8, verts=120)
    planted = {"imp.md5mesh": BY["numverts-high"].plant(mesh.data),
               "imp_idle.md5anim": BY["shrunk-bounds"].plant(anim.data)}
    upload(page, server, write(tmp_path, planted), preview=False)
    assert page.locator("#verdict").inner_text().startswith("Invalid")
    bar = page.locator("#fixbar")
    assert bar.is_visible() and "2 findings can be fixed" in bar.inner_text()
    assert page.locator("#fix-safe").is_enabled() and page.locator("#fix-unsafe").is_disabled()
    page.click("#fix-safe")
    page.wait_for_selector("body[data-fix=done]")
    summary = page.locator("#fix-summary").inner_text()
    assert "Fixed 2 findings in 2 files" in summary and "valid" in summary
    box = page.locator('.fixed-file[data-path="imp.md5mesh"]')
    diff = box.locator("pre.diff")
    assert "-\tnumverts 123" in diff.inner_text() and "+\tnumverts 120" in diff.inner_text()
    assert diff.locator("span.del").count() == 1 and diff.locator("span.add").count() == 1
    assert "MD203 ×1" in box.locator(".fixed-rules").inner_text()
    assert "MD604 ×1" in page.locator('.fixed-file[data-path="imp_idle.md5anim"] .fixed-rules').inner_text()
    page.locator("#fixes").screenshot(path=str(artifacts / "browser-fix.png"))
    page.screenshot(path=str(artifacts / "browser-fix-page.png"), full_page=True)
    with page.expect_download() as got:
        box.locator("button.download-fixed").click()
    download = got.value
    assert download.suggested_filename == "imp.md5mesh"
    saved = tmp_path / "downloaded.md5mesh"
    download.save_as(saved)
    assert saved.read_bytes() == mesh.data
    page.click("#fix-recheck")                         # the fixed files replace the chosen ones
    page.wait_for_selector("#verdict.valid")
    assert page.locator("#fixbar").is_hidden() and page.locator("#fixes").is_hidden()
    assert page.js_errors == [] and page.outside_requests == []


def test_an_unsafe_fix_is_offered_only_as_unsafe(page, server, tmp_path):  # noqa: F811
    _, anim = small_pair(9)
    paths = write(tmp_path, {"walk.md5anim": BY["numframes-low"].plant(anim.data)})
    upload(page, server, paths, preview=False)
    assert page.locator("#fix-safe").is_disabled() and page.locator("#fix-unsafe").is_enabled()
    assert "only by an unsafe fix" in page.locator("#fix-note").inner_text()
    page.click("#fix-unsafe")
    page.wait_for_selector("body[data-fix=done]")
    assert "unsafe fixes included" in page.locator("#fix-summary").inner_text()
    assert "(1 unsafe)" in page.locator(".fixed-rules").inner_text()


def test_nothing_to_fix_offers_nothing_and_names_stay_text(page, server, tmp_path):  # noqa: F811
    mesh, _ = small_pair(10)
    name = "<img src=x onerror=window.pwned=1>.md5mesh"
    paths = write(tmp_path, {name: BY["numverts-high"].plant(mesh.data)})
    upload(page, server, paths, preview=False)
    page.click("#fix-safe")
    page.wait_for_selector("body[data-fix=done]")
    assert page.locator(".fixed-file .file-name").inner_text() == name
    assert page.locator(".fixed-file img").count() == 0 and page.evaluate("() => window.pwned") is None
    (clean,) = write(tmp_path, {"clean.md5mesh": mesh.data})
    page.set_input_files("#file-input", clean)
    page.wait_for_selector("#verdict.valid")
    assert page.locator("#fixbar").is_hidden()
