"""The 3D view in real headless Chromium (WebGL2 through SwiftShader): it draws something, a
selected finding changes the pixels where it points (a joint, vertices, a triangle, a frame's
bounds), the frame slider changes the pose, and joint names show on hover. Screenshots go to
tests/artifacts/ for a person to look at."""
from __future__ import annotations

import re

import numpy as np

from tests.browser.conftest import (base_pair, canvas_pixels, duplicate_joint_name, one_error_250_warnings,
                                    shrink_bounds, upload, write)


def region(px: np.ndarray, x: float, y: float, r: int = 5) -> np.ndarray:
    h, w = px.shape[:2]
    x, y = int(round(x)), int(round(y))
    return px[max(0, y - r):min(h, y + r + 1), max(0, x - r):min(w, x + r + 1)].astype(int)


def changed(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a.astype(int) - b.astype(int)).sum(axis=-1) > 30).sum())


def click_finding(page, code: str, nth: int = 0):
    row = page.locator(f'li.diag[data-code="{code}"]').nth(nth)
    row.locator(".loc").click()
    page.evaluate("() => window.md5view.whenDrawn()")
    return row


def test_the_canvas_draws_the_model(page, server, tmp_path, artifacts):
    m, a = base_pair(joints=16, verts=2000)
    upload(page, server, write(tmp_path, {"imp.md5mesh": m.data, "imp_walk.md5anim": a.data}))
    assert page.evaluate("() => window.md5view.state().error") is None
    page.select_option("#view-model", label="imp.md5mesh (bind pose)")
    px = canvas_pixels(page)
    colours = np.unique(px.reshape(-1, 3), axis=0)
    assert len(colours) > 20, "the canvas is blank"
    background = px[2, 2]
    assert (np.abs(px.astype(int) - background).sum(axis=-1) > 30).mean() > 0.01   # >1% covered
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-bind-pose.png"))
    page.check("#view-wire")
    wire = canvas_pixels(page)
    assert changed(px, wire) > 100
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-wireframe.png"))
    page.uncheck("#view-wire")
    # joint names on hover
    p = page.evaluate("() => window.md5view.project(6)")
    box = page.locator("#view-canvas").bounding_box()
    page.mouse.move(box["x"] + p["x"], box["y"] + p["y"])
    tip = page.locator("#view-tip")
    tip.wait_for(state="visible")
    assert "“" in tip.inner_text() and tip.inner_text().startswith("joint ")
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-hover-joint.png"))
    assert page.js_errors == []


def test_a_joint_finding_highlights_the_joint(page, server, tmp_path, artifacts):
    m, _ = base_pair(joints=16, verts=2000)
    upload(page, server, write(tmp_path, {"dup.md5mesh": duplicate_joint_name(m.data, 5)}))
    row = page.locator('li.diag[data-code="MD305"]').first
    assert row.get_attribute("data-path").startswith("joints[5]")
    p = page.evaluate("() => window.md5view.project(5)")
    assert p["visible"] and 0 <= p["x"] < 480 and 0 <= p["y"] < 400
    before = canvas_pixels(page)
    click_finding(page, "MD305")
    after = canvas_pixels(page)
    assert page.evaluate("() => window.md5view.state().joints") == [5]
    assert changed(region(before, p["x"], p["y"]), region(after, p["x"], p["y"])) >= 10
    assert "joint 5" in page.locator("#view-info").inner_text()
    assert "selected" in row.get_attribute("class")
    page.locator("#result").screenshot(path=str(artifacts / "viewer-joint-finding.png"))


def test_the_frame_slider_changes_the_pose(page, server, tmp_path, artifacts):
    m, a = base_pair(joints=16, verts=2000, frames=24)
    upload(page, server, write(tmp_path, {"imp.md5mesh": m.data, "imp_walk.md5anim": a.data}))
    assert page.evaluate("() => window.md5view.state().view") == "imp_walk.md5anim"
    first = canvas_pixels(page)
    joint0 = page.evaluate("() => window.md5view.project(8)")
    page.locator("#view-frame").focus()
    page.keyboard.press("End")
    page.evaluate("() => window.md5view.whenDrawn()")
    assert page.evaluate("() => window.md5view.state().frame") == 23
    assert "frame 23 of 0–23" in page.locator("#view-frame-label").inner_text()
    last = canvas_pixels(page)
    assert changed(first, last) > 200
    assert page.evaluate("() => window.md5view.project(8)") != joint0
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-frame-23.png"))
    page.click("#view-play")
    page.wait_for_function("() => window.md5view.state().frame !== 23")
    page.click("#view-play")
    assert page.evaluate("() => window.md5view.state().playing") is False


def test_an_md604_finding_jumps_to_its_frame_and_draws_the_box(page, server, tmp_path, artifacts):
    m, a = base_pair(joints=16, verts=2000, frames=24)
    bad = shrink_bounds(a.data, 7, "maxz", 10.0)
    upload(page, server, write(tmp_path, {"imp.md5mesh": m.data, "imp_walk.md5anim": bad}))
    row = page.locator('li.diag[data-code="MD604"]')
    assert row.get_attribute("data-path") == "bounds[7].maxz"
    assert page.locator("#view-marks .mark").count() == 1          # the bad frame on the timeline
    before = canvas_pixels(page)
    click_finding(page, "MD604")
    s = page.evaluate("() => window.md5view.state()")
    assert s["frame"] == 7 and s["boundsFrame"] == 7 and s["outside"] > 0
    assert page.locator("#view-frame").input_value() == "7"
    after = canvas_pixels(page)
    red = (after[..., 0] > 200) & (after[..., 1] < 90) & (after[..., 2] < 90)
    assert red.sum() > 50, "no red bounds box or outside vertices"
    assert changed(before, after) > 100
    info = page.locator("#view-info").inner_text()
    assert "frame 7" in info and "outside the frame's bounds" in info and "maxz" in info
    page.locator("#result").screenshot(path=str(artifacts / "viewer-md604-frame-7.png"))


def test_vertex_triangle_and_weight_findings_point_at_the_mesh(page, server, tmp_path, artifacts):
    m, _ = base_pair(joints=16, verts=2000)
    data = re.sub(rb"(\tweight 10 )\d+", rb"\g<1>77", m.data, count=1)     # weight-joint-out-of-range
    data = re.sub(rb"(\ttri 20 )\d+", rb"\g<1>9999", data, count=1)         # tri-index-out-of-range
    upload(page, server, write(tmp_path, {"bad.md5mesh": data}))
    codes = set(page.locator("li.diag").evaluate_all("els => els.map(e => e.dataset.code)"))
    assert {"MD403", "MD406"} <= codes, codes
    before = canvas_pixels(page)
    click_finding(page, "MD403")
    s = page.evaluate("() => window.md5view.state()")
    assert s["verts"], "the weight's vertex is not highlighted"
    assert "weight" in page.locator("#view-info").inner_text()
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-weight-finding.png"))
    click_finding(page, "MD406")
    info = page.locator("#view-info").inner_text()
    assert "triangle" in info and "out of range" in info
    after = canvas_pixels(page)
    assert changed(before, after) > 10
    page.locator("#viewer").screenshot(path=str(artifacts / "viewer-triangle-finding.png"))
    # a finding in the issue-11 mesh: a vertex
    upload(page, server, write(tmp_path, one_error_250_warnings()))
    page.locator('li.group[data-code="MD405"] li.diag .loc').first.click()
    page.evaluate("() => window.md5view.whenDrawn()")
    s = page.evaluate("() => window.md5view.state()")
    assert s["view"] == "imp.md5mesh" and s["verts"] == [0]
    v = page.evaluate("() => window.md5view.projectVertex(0)")
    px = canvas_pixels(page)
    green = (px[..., 1] > 200) & (px[..., 0] < 120)
    ys, xs = np.nonzero(green)
    assert xs.size and np.hypot(xs.mean() - v["x"], ys.mean() - v["y"]) < 8
    page.locator("#result").screenshot(path=str(artifacts / "viewer-vertex-finding.png"))
