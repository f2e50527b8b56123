"""The catalogue: codes, names, modules, docs, and the docs' examples run through the linter."""
from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest
from pydantic import BaseModel

from rules import registry
from rules.base import NoOptions
from rules.config import LintConfig
from rules.engine import lint
from schemas.reader import read
from schemas.issues import READER_RULES

RULES = registry.all_rules()
RULES_DIR = Path(registry.__file__).parent
MD5_KINDS = ("md5mesh", "md5anim", "md5camera")
SECTIONS = ("What it does", "Why it matters", "Example", "Use instead")
HEADING_RE = re.compile(r"^(?:#{1,6}[ \t]*)?(What it does|Why it matters|Example|Use instead|Fix|Options)[ \t]*:?[ \t]*$")
UNDERLINE_RE = re.compile(r"^[ \t]*(-{3,}|={3,})[ \t]*$")
FENCE_RE = re.compile(r"^```([A-Za-z0-9_-]*)[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def _ids(rules):
    return [f"{r.code}-{r.name}" for r in rules]


def sections(doc: str) -> list[tuple[str, str]]:
    """(title, body) of each section heading of a rule doc, in order (headings inside code skipped)."""
    out: list[tuple[str, list[str]]] = []
    lines = doc.splitlines()
    in_code = False
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.lstrip().startswith("```"):
            in_code = not in_code
        m = None if in_code else HEADING_RE.match(line)
        if m:
            out.append((m.group(1), []))
            if i + 1 < len(lines) and UNDERLINE_RE.match(lines[i + 1]):
                i += 1
        elif out:
            out[-1][1].append(line)
        i += 1
    return [(t, "\n".join(b)) for t, b in out]


def code_blocks(body: str) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in FENCE_RE.finditer(body)]


def is_file_rule(r) -> bool:
    return any(t in MD5_KINDS for t in r.targets)


# ---------------------------------------------------------------- codes, names, modules

def test_codes_and_names_unique_and_well_formed():
    codes = [r.code for r in RULES]
    names = [r.name for r in RULES]
    assert len(set(codes)) == len(codes), "duplicate codes"
    assert len(set(names)) == len(names), "duplicate names"
    for r in RULES:
        assert re.fullmatch(r"MD\d{3}", r.code), r.code
        assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", r.name), r.name
        assert r.severity in ("error", "warning", "info"), r
        assert all(v in ("error", "warning", "info") for v in r.kind_severity.values()), r


@pytest.mark.parametrize("pkg", registry.RULE_PACKAGES)
def test_every_module_file_is_listed(pkg):
    folder = RULES_DIR / pkg.split(".", 1)[1]
    if not folder.is_dir():
        pytest.skip(f"{pkg} not written yet")
    files = {p.stem for p in folder.glob("*.py") if p.stem != "__init__"}
    listed = importlib.import_module(pkg).MODULES
    assert len(set(listed)) == len(listed), f"{pkg}.MODULES lists a module twice"
    assert files - set(listed) == set(), f"module files not in {pkg}.MODULES"
    assert set(listed) - files == set(), f"{pkg}.MODULES lists missing files"


@pytest.mark.parametrize("r", RULES, ids=_ids(RULES))
def test_module_is_named_after_rule(r):
    assert r.module.rsplit(".", 1)[1] == r.name.replace("-", "_")
    assert r.module.rsplit(".", 1)[0] in registry.RULE_PACKAGES


def test_reader_rules_are_registered():
    missing = [n for n in READER_RULES if registry.get(n) is None]
    assert not missing, f"reader rules without a rule module: {missing}"


def test_code_ranges_follow_packages():
    ranges = {"rules.syntax": "MD0", "rules.structure": ("MD1", "MD2"), "rules.skeleton": "MD3",
              "rules.mesh": "MD4", "rules.anim": "MD5", "rules.pair": "MD6", "rules.camera": "MD7",
              "rules.defs": "MD8", "rules.meta": "MD9"}
    for r in RULES:
        pkg = r.module.rsplit(".", 1)[0]
        assert r.code.startswith(ranges[pkg]), f"{r.code} {r.name} is in {pkg}"


# ---------------------------------------------------------------- docs

@pytest.mark.parametrize("r", RULES, ids=_ids(RULES))
def test_doc_sections(r):
    assert r.summary, "the first docstring line is the summary"
    assert "\n" not in r.summary
    titles = [t for t, _ in sections(r.doc)]
    expected = list(SECTIONS) + (["Fix"] if r.fix != "never" else []) + (["Options"] if "Options" in titles else [])
    assert titles == expected, f"sections must be {expected} in order, found {titles} (fix={r.fix})"
    body = dict(sections(r.doc))
    assert all(body[t].strip() for t in titles), "a section is empty"
    assert re.search(r"docs/engine\.md\s+§\d", body["Why it matters"]), \
        "Why it matters cites docs/engine.md with a section (e.g. 'docs/engine.md §3.2')"
    if r.fix != "never":
        assert re.match(r"(Safe|Unsafe)\b", body["Fix"].strip()), "the Fix section starts with Safe or Unsafe"


@pytest.mark.parametrize("r", RULES, ids=_ids(RULES))
def test_options_model_and_docs(r):
    if r.options is NoOptions:
        return
    assert issubclass(r.options, BaseModel)
    cfg = r.options.model_config
    assert cfg.get("frozen") and cfg.get("extra") == "forbid", "Options is frozen with extra='forbid'"
    opts = dict(sections(r.doc)).get("Options", "")
    assert opts, "a rule with options documents them in an Options section"
    for name, field in r.options.model_fields.items():
        assert not field.is_required(), f"option {name} has a default"
        assert field.description, f"option {name} has a description"
        assert name in opts, f"option {name} is documented"
    r.options()   # the defaults validate


# meta rules (suppression hygiene) are computed by the front end from suppression comments, not by
# lint(); their examples are exercised by the suppression tests.
FILE_RULES = [r for r in RULES if is_file_rule(r) and not r.module.startswith("rules.meta.")]


def _run(r, title):
    blocks = code_blocks(dict(sections(r.doc))[title])
    files = [(k, t) for k, t in blocks if k in MD5_KINDS]
    assert len(files) == 1, f"{title} holds exactly one ```md5mesh/md5anim/md5camera code block"
    kind, text = files[0]
    assert kind in r.targets, f"{title} is a {kind} but the rule targets {r.targets}"
    return lint(read(text.encode("utf-8"), kind), LintConfig())


def _show(diags):
    return "\n".join(f"  {d.line}:{d.column} {d.rule} {d.severity}: {d.message}" for d in diags)


@pytest.mark.parametrize("r", FILE_RULES, ids=_ids(FILE_RULES))
def test_example_triggers_the_rule(r):
    diags = _run(r, "Example")
    assert any(d.rule == r.name for d in diags), f"the Example does not trigger {r.name}:\n{_show(diags)}"
    others = [d for d in diags if d.rule != r.name and d.severity == "error"]
    assert not others, f"the Example triggers other rules at error level:\n{_show(others)}"


@pytest.mark.parametrize("r", FILE_RULES, ids=_ids(FILE_RULES))
def test_use_instead_triggers_nothing(r):
    diags = _run(r, "Use instead")
    assert not diags, f"the Use instead file triggers diagnostics:\n{_show(diags)}"


FIXABLE = [r for r in RULES if r.fix != "never" and is_file_rule(r)]


def _fixed(kind: str, text: str) -> str:
    from app.fix import Selection, fix_group
    from tests.helpers import InputFile, Plan, resolve
    out, _ = fix_group(Plan(rc=resolve(None)), [InputFile("x." + kind, text.encode())], selection=Selection(unsafe=True))
    return out[0].data.decode()


@pytest.mark.parametrize("r", FIXABLE, ids=_ids(FIXABLE))
def test_fix_section_is_what_the_fix_does(r):
    """No block: the Example, fixed, is the Use instead; one block: the Example, fixed; two blocks:
    the second is the first, fixed. Fixing again changes nothing."""
    body = dict(sections(r.doc))
    blocks = [(k, t) for k, t in code_blocks(body["Fix"]) if k in MD5_KINDS]
    example = [(k, t) for k, t in code_blocks(body["Example"]) if k in MD5_KINDS]
    if not example:
        pytest.skip("the rule's example is not a file (it needs a mesh and an anim: tested in tests/fix/)")
    before, after = (blocks[0], blocks[1]) if len(blocks) == 2 else (
        example[0], blocks[0] if blocks else code_blocks(body["Use instead"])[0])
    got = _fixed(*before)
    assert got == after[1], f"the fix of {r.name} gives:\n{got}"
    assert _fixed(before[0], got) == got, "fixing the result again changes it"
