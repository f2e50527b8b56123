"""Docs that resolve: GitHub anchors for docs/engine.md's headings, every rule citation resolving to a
heading, RULES.md / README / service pages linking to anchors that exist, plain text elsewhere."""
from __future__ import annotations

import re

import pytest

from app import docs
from rules import registry

from .conftest import REPO

ENGINE = (REPO / "docs" / "engine.md").read_text(encoding="utf-8")


def _fenced_out(text: str) -> list[str]:
    """The lines of a Markdown text outside fenced code."""
    out, fence = [], None
    for line in text.splitlines():
        m = re.match(r"^ {0,3}(`{3,}|~{3,})", line)
        if fence:
            if m and m.group(1)[0] == fence[0]:
                fence = None
        elif m:
            fence = m.group(1)
        else:
            out.append(line)
    return out


@pytest.mark.parametrize("heading, anchor", [
    # what GitHub gives these headings (lowercase, punctuation removed, spaces to '-')
    ("0. Engine versions and sources", "0-engine-versions-and-sources"),
    ("1. Token grammar (idLexer)", "1-token-grammar-idlexer"),
    ("2.3 What the mesh loader does not check", "23-what-the-mesh-loader-does-not-check"),
    ("6. Limits, binding anims to meshes, and .def files", "6-limits-binding-anims-to-meshes-and-def-files"),
    ("7.1 assimp: how it parses", "71-assimp-how-it-parses"),
    ("9.1 id's Maya exporter", "91-ids-maya-exporter"),
    ("9.3 der_ton and Keless Blender exporter", "93-der_ton-and-keless-blender-exporter"),
    ("Which rules rely on what", "which-rules-rely-on-what"),
    ("MD405 weight-sum-not-one", "md405-weight-sum-not-one"),
    ("The `numJoints` **header** and [links](x.md)", "the-numjoints-header-and-links"),
    ("Ünïcode — dash", "ünïcode--dash"),
    ("  Trailing  ", "trailing"),
])
def test_github_anchor(heading, anchor):
    assert docs.github_anchor(heading) == anchor


def test_repeated_headings_are_numbered_as_on_github():
    heads = docs.heading_anchors("# A\n## Why\n```\n# not a heading\n```\n## Why\n### Why\n#5 not one\n")
    assert [h.anchor for h in heads] == ["a", "why", "why-1", "why-2"]


def test_every_engine_heading_has_an_anchor():
    """Each heading of docs/engine.md (ATX, outside code; no setext headings there) gets a unique anchor
    that is its title lowercased with spaces as '-' and only letters, digits, '_' and '-' kept."""
    lines = _fenced_out(ENGINE)
    atx = [s for s in lines if re.match(r"^#{1,6} ", s)]
    heads = docs.heading_anchors(ENGINE)
    assert len(heads) == len(atx) > 40
    for h in heads:
        expect = "".join(c for c in h.title.lower() if c.isalnum() or c in "_- ").replace(" ", "-")
        assert h.anchor == expect, h.title
        assert re.fullmatch(r"[a-z0-9_-]+", h.anchor), h.title
    assert len({h.anchor for h in heads}) == len(heads)
    for i, line in enumerate(lines[1:], 1):       # a '---' under text would be a setext heading
        if re.fullmatch(r"-{3,}\s*", line):
            assert not lines[i - 1].strip(), f"setext heading? {lines[i - 1]!r}"
    # the anchors docs/engine.md itself links to (written for GitHub) are the computed ones
    own = set(re.findall(r"\]\(#([^)]+)\)", ENGINE))
    assert own and own <= {h.anchor for h in heads}


def test_every_citation_in_every_rule_resolves():
    sections = docs.engine_sections()
    assert {"1", "1.6", "2.3", "5.5", "9.4", "11", "checklist"} <= set(sections)
    checklist_ids = set(re.findall(r"^\| ([A-Z]\d{2}) \|", ENGINE, re.M))
    cited = 0
    for r in registry.all_rules():
        doc = r.doc or ""
        for key in docs.citations(doc):
            assert key == "" or key in sections, f"{r.code} cites docs/engine.md §{key}, which has no heading"
            cited += 1
        # no § the citation reader misses (e.g. "§ 2.3")
        plain = "".join(part for part, protected in docs._segments(doc) if not protected)
        assert len(re.findall("§", plain)) == len(re.findall(r"§\d+(?:\.\d+)*", plain)), r.code
        for cid in re.findall(r"checklist\s+((?:[A-Z]\d{2}(?:[-–][A-Z]\d{2})?(?:,\s*)?)+)", doc):
            for one in re.findall(r"[A-Z]\d{2}", cid):
                assert one in checklist_ids, f"{r.code} cites checklist {one}, which is not in the checklist"
    assert cited > 100


def test_rules_md_links_resolve():
    text = (REPO / "RULES.md").read_text(encoding="utf-8")
    engine_anchors = {h.anchor for h in docs.heading_anchors(ENGINE)}
    own = {h.anchor for h in docs.heading_anchors(text)}
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    to_engine = [u for u in links if u.startswith("docs/engine.md")]
    assert len(to_engine) > 150
    for u in to_engine:
        _, _, frag = u.partition("#")
        assert frag == "" or frag in engine_anchors, u
    for u in links:
        if u.startswith("#"):
            assert u[1:] in own, u
    # no citation left as plain text outside code
    body = "\n".join(_fenced_out(text))
    body = re.sub(r"`[^`]*`", "", re.sub(r"\[[^\]]*\]\([^)]*\)", "", body))
    assert "§" not in body and "docs/engine.md" not in body


def test_readme_catalogue_and_engine_links_resolve():
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    rules_anchors = {h.anchor for h in docs.heading_anchors((REPO / "RULES.md").read_text(encoding="utf-8"))}
    found = re.findall(r"\(RULES\.md#([^)]+)\)", readme)
    assert len(found) == len(registry.all_rules())
    assert set(found) <= rules_anchors
    for frag in re.findall(r"\(\.\./RULES\.md#([^)]+)\)", ENGINE):
        assert frag in rules_anchors


def test_link_citations_leaves_code_and_links_alone():
    md = "see `docs/engine.md §2.3` and [§2.3](#x), then docs/engine.md §2.3, §5.4 and §99.9"
    out = docs.link_citations(md, docs.REPO_LINKS)
    assert out.startswith("see `docs/engine.md §2.3` and [§2.3](#x), then ")
    assert "[docs/engine.md §2.3](docs/engine.md#23-what-the-mesh-loader-does-not-check)" in out
    assert "[§5.4](docs/engine.md#54-vertex-positions-skinning)" in out
    assert out.endswith(" and §99.9")                       # unknown: stays text (and fails the test above)
    assert docs.link_citations(md, docs.PLAIN) == md


def test_rule_text_is_plain_with_the_docs_location(monkeypatch):
    monkeypatch.delenv("MD5LINT_DOCS_URL", raising=False)
    text = docs.rule_text(registry.get("MD405"))
    assert "](" not in text and "docs/engine.md §2.3" in text          # the citations as written
    assert "Engine facts cited (docs/engine.md in the md5lint repository; /docs/engine on `md5lint serve`):" in text
    assert "  §2.3 What the mesh loader does not check" in text and "  §11 Checklist" in text
    assert "Docs: RULES.md#md405-weight-sum-not-one" in text and "https://" not in text
    monkeypatch.setenv("MD5LINT_DOCS_URL", "https://docs.example.org/md5lint/")
    text = docs.rule_text(registry.get("MD405"))
    assert "https://docs.example.org/md5lint/docs/engine.md#23-what-the-mesh-loader-does-not-check" in text
    assert "Docs: https://docs.example.org/md5lint/RULES.md#md405-weight-sum-not-one" in text
    assert docs.rule_json(registry.get("MD405"))["url"] == \
        "https://docs.example.org/md5lint/RULES.md#md405-weight-sum-not-one"


def test_docs_url_must_be_an_absolute_http_url(monkeypatch):
    from app.errors import UsageError
    assert docs.normalise_docs_url("") is None and docs.normalise_docs_url("  ") is None
    assert docs.normalise_docs_url("https://x.org/a/") == "https://x.org/a"
    for bad in ("x.org/a", "ftp://x.org", "https://x.org/?q=1", "https://x.org/#a", "javascript:alert(1)"):
        with pytest.raises(ValueError):
            docs.normalise_docs_url(bad)
    monkeypatch.setenv("MD5LINT_DOCS_URL", "/relative")
    with pytest.raises(UsageError):
        docs.docs_base()
    monkeypatch.delenv("MD5LINT_DOCS_URL")
    assert docs.docs_base() is None and docs.rule_url(registry.get("MD405")) == "RULES.md#md405-weight-sum-not-one"


# --- the service's pages -------------------------------------------------------------------------

def _ids(page: str) -> set[str]:
    return set(re.findall(r'\bid="([^"]+)"', page))


def test_engine_page_has_githubs_anchors_and_its_links_resolve():
    from app.api import ruledocs
    page = ruledocs.engine_html()
    ids = _ids(page)
    assert {h.anchor for h in docs.heading_anchors(ENGINE)} <= ids
    hrefs = re.findall(r'href="([^"]+)"', page)
    local = [h for h in hrefs if h.startswith("#")]
    assert len(local) > 100 and all(h[1:] in ids for h in local)          # § references link in-page
    assert all(not h.startswith(("../", "docs/")) for h in hrefs)           # no repository paths
    assert "/rules?format=html" in hrefs and "<script" not in page


def test_rule_pages_link_citations_to_the_engine_page():
    from app.api import ruledocs
    ids = _ids(ruledocs.engine_html())
    linked = 0
    for r in registry.all_rules():
        page = ruledocs.rule_html(r)
        for frag in re.findall(r'href="/docs/engine#([^"]+)"', page):
            assert frag in ids, (r.code, frag)
            linked += 1
        if docs.cited_sections(r):
            assert 'href="/docs/engine#' in page, r.code
        assert "docs/engine.md#" not in page and "RULES.md" not in page, r.code
    assert linked > 150


def test_engine_route_serves_the_page():
    fastapi = pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from app.api import ruledocs
    app = fastapi.FastAPI()
    app.include_router(ruledocs.router)
    r = TestClient(app).get("/docs/engine")
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
    assert 'id="23-what-the-mesh-loader-does-not-check"' in r.text


def test_the_service_serves_the_engine_page():
    from fastapi.testclient import TestClient

    from app.main import create_app
    app = create_app()
    with TestClient(app) as client:
        page = client.get("/docs/engine")
        assert page.status_code == 200 and 'id="55-bounds"' in page.text
        rule = client.get("/rules/MD604?format=html").text
        assert 'href="/docs/engine#55-bounds"' in rule
