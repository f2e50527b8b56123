"""Shared fixtures of the web-page tests: a real uvicorn server on loopback, Debian's headless
Chromium driven by Playwright, the models the tests upload (all from tests/generate.py, never the
corpus), and a PNG decoder for pixel checks. Screenshots go to tests/artifacts/ (gitignored) for a
person to look at.

The browser fixtures skip when /usr/bin/chromium (or $MD5LINT_CHROMIUM) or playwright is missing;
the API tests in this folder need neither.
"""
from __future__ import annotations

import os
import re
import shutil
import struct
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pytest

from tests.generate import make_anim, make_mesh
from tests.service.test_api_support import REPO, Server

CHROMIUM = os.environ.get("MD5LINT_CHROMIUM", "/usr/bin/chromium")
ARTIFACTS = REPO / "tests" / "artifacts"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 "--disable-dev-shm-usage"]
VIEWPORT = {"width": 1200, "height": 900}


# ---- models ------------------------------------------------------------------------------------
def base_pair(joints: int = 12, verts: int = 300, frames: int = 24, seed: int = 0):
    m = make_mesh(joints=joints, verts=verts, seed=seed)
    return m, make_anim(m, frames=frames, seed=seed)


def halve_biases(mesh_data: bytes, vertices: int) -> bytes:
    """The first weight of each of the first ``vertices`` vertices at half its bias: that many
    weight-sum-not-one (MD405) warnings."""
    lines = mesh_data.split(b"\n")
    starts = [int(x.split()[6]) for x in lines if x.startswith(b"\tvert ")]
    targets = set(starts[:vertices])
    out = []
    for x in lines:
        if x.startswith(b"\tweight "):
            p = x.split(b" ")
            if int(p[1]) in targets:
                p[3] = b"%.6f" % (float(p[3]) * 0.5)
            x = b" ".join(p)
        out.append(x)
    return b"\n".join(out)


def one_error_250_warnings() -> dict[str, bytes]:
    """Issue #11's pair: a mesh with 250 warnings and an anim that will not load (one error: a
    joint renamed), uploaded mesh first."""
    m, a = base_pair()
    return {"imp.md5mesh": halve_biases(m.data, 250),
            "imp_walk.md5anim": a.data.replace(b'"spine2"', b'"spine_two"')}


def shrink_bounds(anim_data: bytes, frame: int, field: str = "maxz", by: float = 10.0) -> bytes:
    """The anim with bounds[frame].<field> moved inwards by ``by`` (MD604 at that frame)."""
    lines = anim_data.split(b"\n")
    at = lines.index(b"bounds {") + 1 + frame
    nums = [float(x) for x in re.findall(rb"-?\d+(?:\.\d+)?", lines[at])]
    k = ["minx", "miny", "minz", "maxx", "maxy", "maxz"].index(field)
    nums[k] += by if k < 3 else -by
    lines[at] = b"\t( %.10f %.10f %.10f ) ( %.10f %.10f %.10f )" % tuple(nums)
    return b"\n".join(lines)


def duplicate_joint_name(mesh_data: bytes, joint: int) -> bytes:
    """The mesh with joint ``joint`` renamed to its predecessor's name (duplicate-joint-name on it)."""
    lines = mesh_data.split(b"\n")
    first = lines.index(b"joints {") + 1
    prev = re.match(rb'\t"([^"]*)"', lines[first + joint - 1]).group(1)
    lines[first + joint] = re.sub(rb'^\t"[^"]*"', b'\t"' + prev + b'"', lines[first + joint])
    return b"\n".join(lines)


def write(folder: Path, files: dict[str, bytes]) -> list[str]:
    out = []
    for name, data in files.items():
        p = folder / name
        p.write_bytes(data)
        out.append(str(p))
    return out


# ---- pixels -------------------------------------------------------------------------------------
def png_pixels(png: bytes) -> np.ndarray:
    """(H, W, C) uint8 of an 8-bit non-interlaced RGB/RGBA PNG (what Chromium's screenshots are)."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(png):
        n, kind = struct.unpack(">I4s", png[pos:pos + 8])
        body = png[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, (depth, color, interlace)
            channels = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, 1 + width * channels)
    out = np.zeros((height, width * channels), np.int32)
    bpp = channels
    for y in range(height):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        prior = out[y - 1] if y else np.zeros_like(line)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prior) & 255
        elif f == 1:
            cur = (np.cumsum(line.reshape(-1, bpp), axis=0) & 255).reshape(-1)
        else:
            cur = np.zeros_like(line)
            for x in range(line.size):
                a = cur[x - bpp] if x >= bpp else 0
                b = prior[x]
                c = prior[x - bpp] if x >= bpp else 0
                if f == 1:
                    v = a
                elif f == 3:
                    v = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    v = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + v) & 255
        out[y] = cur
    return out.reshape(height, width, channels).astype(np.uint8)[..., :3]


# ---- server and browser -------------------------------------------------------------------------
@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


@pytest.fixture(scope="session")
def server():
    # the process pool, as deployed: /preview's job must pickle and import in a worker
    with Server({"MD5LINT_MAX_CONCURRENT_VALIDATIONS": "2", "MD5LINT_REPORT_CACHE_BYTES": "0"}) as s:
        yield s


@pytest.fixture(scope="module")
def browser_context():
    # module scope: Playwright's sync API keeps an event loop running while it is open, which
    # would break later tests that call asyncio.run
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install -y chromium)")
    sync_api = pytest.importorskip("playwright.sync_api",
                                   reason="playwright is not installed (pip install playwright)")
    profile = tempfile.mkdtemp(prefix="md5lint-chromium-")
    with sync_api.sync_playwright() as pw:
        ctx = pw.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=CHROMIUM_ARGS,
            viewport=VIEWPORT, accept_downloads=True)
        try:
            yield ctx
        finally:
            ctx.close()
            shutil.rmtree(profile, ignore_errors=True)


@pytest.fixture
def page(browser_context, server):
    pg = browser_context.new_page()
    pg.set_default_timeout(30_000)
    outside: list[str] = []
    pg.on("request", lambda req: None if req.url.startswith((server.url, "blob:", "data:"))
          else outside.append(req.url))
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    pg.outside_requests = outside
    pg.js_errors = errors
    yield pg
    pg.close()


def upload(page, server, paths, preview: bool = True) -> None:
    """Open the page, choose ``paths``, wait for the report (and the 3D view)."""
    page.goto(server.url + "/")
    page.wait_for_selector("body[data-state=idle]")
    page.set_input_files("#file-input", paths)
    page.wait_for_selector("body[data-state=done]")
    if preview:
        page.wait_for_selector("body[data-preview=shown]")
        page.evaluate("() => window.md5view.whenDrawn()")


def canvas_pixels(page) -> np.ndarray:
    page.evaluate("() => window.md5view.whenDrawn()")
    return png_pixels(page.locator("#view-canvas").screenshot())
