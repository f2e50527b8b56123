"""docs/ARCHITECTURE.md is a map of the code: what it names must exist, and its tables must be the code's.

* every path in backticks exists (``tests/x.py::test_name``: that test function too);
* every code name in backticks (a call ``name()``, ``CamelCase``, ``UPPER_CASE``, ``snake_case``,
  ``Class.attr``, ``module.attr``) is defined in a Python file or folder named in backticks in the
  same paragraph, list item or table row; a dotted lowercase name (``rules.syntax``) is a module;
* the pipeline diagram has the steps of app/pipeline.py's docstring, in order, and names every
  module that calls the pipeline;
* the tables of rule packages, output formats and constants match ``RULE_PACKAGES``, ``FORMATS``
  and the constants' values;
* the recipes' invariants hold: file kinds, output formats, settings and configuration keys are
  registered everywhere the recipes say.
"""
from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import re
from functools import lru_cache
from pathlib import Path
from typing import get_args

import pytest

from tests.paths import FIXTURES, ROOT

DOC_PATH = ROOT / "docs" / "ARCHITECTURE.md"
DOC = DOC_PATH.read_text(encoding="utf-8")

TOP_DIRS = ("app", "rules", "schemas", "tests", "docs", "bench", "examples")
TOP_FILES = ("README.md", "RULES.md", "pyproject.toml", "Dockerfile")
SPAN = re.compile(r"`([^`\n]+)`")
PATH = re.compile(r"^(?:%s)/[\w./-]*(?:::\w+)?$" % "|".join(TOP_DIRS))
NAME = re.compile(r"^@?([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)(\(.*\))?$")
FILE_LIKE = re.compile(r"\.(py|md|toml|json|ya?ml|txt)$")


# ---- reading the doc ------------------------------------------------------------------------

def fenced(text: str) -> tuple[list[str], list[str]]:
    """(lines outside fenced code, the first fenced block's lines)."""
    out, blocks, fence = [], [], None
    for line in text.splitlines():
        m = re.match(r"^ {0,3}(`{3,}|~{3,})", line)
        if fence is not None:
            if m and m.group(1)[0] == fence:
                fence = None
            else:
                blocks[-1].append(line)
        elif m:
            fence = m.group(1)[0]
            blocks.append([])
        else:
            out.append(line)
    return out, (blocks[0] if blocks else [])


def units(text: str) -> list[str]:
    """Paragraphs, list items and table rows (outside fenced code)."""
    lines, _ = fenced(text)
    out: list[list[str]] = []
    for line in lines:
        s = line.strip()
        if not s:
            out.append([])
        elif s.startswith("|") or s.startswith("#"):
            out.append([s])
            out.append([])
        elif re.match(r"^(?:[-*]|\d+\.)\s", s) or not out or not out[-1]:
            out.append([s])
        else:
            out[-1].append(s)
    return [" ".join(u) for u in out if u]


def is_path(span: str) -> bool:
    return span in TOP_FILES or bool(PATH.match(span))


# ---- what a module defines ------------------------------------------------------------------

@lru_cache(maxsize=None)
def definitions(path: Path) -> dict[str, set[str]]:
    """Top-level names of a Python file -> the names defined in their bodies (classes)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: dict[str, set[str]] = {}
    for node in tree.body:
        for name in _bound(node):
            out[name] = set()
        if isinstance(node, ast.ClassDef):
            out[node.name] = {n for child in node.body for n in _bound(child)}
    return out


def _bound(node) -> list[str]:
    if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return [node.name]
    if isinstance(node, ast.Assign):
        targets = [e for t in node.targets for e in (t.elts if isinstance(t, ast.Tuple) else [t])]
        return [t.id for t in targets if isinstance(t, ast.Name)]
    if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
        return [node.target.id]
    return []


def py_files(spans: list[str]) -> list[Path]:
    files: list[Path] = []
    for s in spans:
        p = ROOT / s.split("::")[0]
        if p.is_file() and p.suffix == ".py":
            files.append(p)
        elif p.is_dir():
            files.extend(sorted(p.rglob("*.py")))
    return files


def is_code_name(name: str, call: bool) -> bool:
    return call or "." in name or "_" in name or name[0].isupper()


def defined(name: str, files: list[Path]) -> bool:
    head, _, attr = name.partition(".")
    for f in files:
        defs = definitions(f)
        if not attr and head in defs:
            return True
        if attr and "." not in attr:
            if head in defs and attr in defs[head]:          # Class.attr
                return True
            if f.stem == head and attr in defs:              # module.attr
                return True
    return False


def problems(text: str) -> tuple[list[str], int, int]:
    """(what the doc names that does not exist, paths checked, names checked)."""
    bad: list[str] = []
    n_paths = n_names = 0
    for unit in units(text):
        spans = SPAN.findall(unit)
        paths = [s for s in spans if is_path(s)]
        for s in paths:
            n_paths += 1
            file, _, test = s.partition("::")
            p = ROOT / file
            if not p.exists():
                bad.append(f"{s}: no such path")
            elif test and test not in definitions(p):
                bad.append(f"{s}: no test {test} in {file}")
        files = py_files(paths)
        for s in spans:
            if is_path(s) or FILE_LIKE.search(s):
                continue
            m = NAME.match(s)
            if not m:
                continue
            name, call = m.group(1), bool(m.group(2))
            if "." in name and name.split(".")[0].islower() and not any(
                    f.stem == name.split(".")[0] for f in files):
                n_names += 1
                if importlib.util.find_spec(name) is None:        # a module such as rules.syntax
                    bad.append(f"{s}: no such module")
                continue
            if not is_code_name(name, call) or not files:
                continue
            n_names += 1
            if not defined(name, files):
                bad.append(f"{s}: not defined in {', '.join(str(f.relative_to(ROOT)) for f in files)}")
    return bad, n_paths, n_names


def table_rows(pattern: str) -> list[re.Match]:
    return [m for line in DOC.splitlines() if (m := re.match(pattern, line))]


# ---- the doc names what exists ----------------------------------------------------------------

def test_every_path_and_name_in_the_doc_exists():
    bad, n_paths, n_names = problems(DOC)
    assert not bad, "docs/ARCHITECTURE.md names what does not exist:\n" + "\n".join(bad)
    assert n_paths >= 60 and n_names >= 100, (n_paths, n_names)   # the check looked at the doc


@pytest.mark.parametrize("text, complaint", [
    ("See `app/pipeline.py`: `no_such_step()`.", "no_such_step()"),
    ("`app/pipeline.py` has `Plan.nope()`.", "Plan.nope()"),
    ("Stale: `app/service.py` and `check_files()`.", "app/service.py"),
    ("`tests/app/test_layering.py::test_missing`", "test_missing"),
    ("Package `rules.nothing_here`.", "rules.nothing_here"),
    ("- `LISTED_BASE` is in\n  `rules/engine.py`.", "LISTED_BASE"),
])
def test_the_name_check_can_fail(text, complaint):
    bad, _, _ = problems(text)
    assert any(complaint in b for b in bad), bad


def test_the_name_check_accepts_what_exists():
    text = ("`app/pipeline.py`: `check()`, `listed_cap()`, `InputFile`, `LISTED_BASE`; `Plan.ignored_for()` "
            "(`app/plan.py`); `fast.parse_records()` (`schemas/reader/fast.py`); `rules.syntax`; `md5mesh`.")
    assert problems(text) == ([], 3, 7)


def test_the_reader_signature_is_the_real_one():
    from schemas.reader import read
    from schemas.reader.base import MODES
    sig = inspect.signature(read)
    parts, star = [], False
    for p in sig.parameters.values():
        if p.kind is p.KEYWORD_ONLY and not star:
            parts.append("*")
            star = True
        parts.append(p.name if p.default is p.empty else f"{p.name}={p.default!r}".replace("'", '"'))
    shown = f"read({', '.join(parts)})"
    assert f"`{shown}`" in DOC, f"the doc must show the reader as `{shown}`"
    assert " | ".join(f'"{m}"' for m in MODES) in DOC


# ---- the pipeline diagram ------------------------------------------------------------------------

PIPELINE_STEPS = ("read", "lint", "pair", "inline suppressions", "per-file-ignores", "baseline", "finish")


def test_the_diagram_has_the_pipeline_steps_in_order():
    import app.pipeline
    numbered = re.findall(r"^(\d+)\.\s+(.+)$", app.pipeline.__doc__, re.M)
    assert [int(n) for n, _ in numbered] == list(range(1, len(PIPELINE_STEPS) + 1)), \
        "app/pipeline.py's steps changed: update the diagram in docs/ARCHITECTURE.md and this test"
    for (_, text), step in zip(numbered, PIPELINE_STEPS):
        assert text.startswith(step), (text, step)
    _, diagram = fenced(DOC)
    text = "\n".join(diagram)
    at = [text.find(f"{n} {step}") for n, step in enumerate(PIPELINE_STEPS, 1)]
    assert -1 not in at and at == sorted(at), dict(zip(PIPELINE_STEPS, at))


def _calls_the_pipeline(path: Path) -> bool:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return any(isinstance(n, ast.ImportFrom) and n.module == "app.pipeline" and
               any(a.name in ("check", "finish_report", "_lint", "_suppress") for a in n.names)
               for n in ast.walk(tree))


def test_the_diagram_names_every_caller_of_the_pipeline():
    _, diagram = fenced(DOC)
    text = "\n".join(diagram)
    callers = [p.relative_to(ROOT).as_posix() for p in sorted((ROOT / "app").rglob("*.py")) if _calls_the_pipeline(p)]
    assert {"app/jobs.py", "app/api/work.py", "app/fix.py"} <= set(callers)
    for c in callers + ["app/cli.py", "app/check.py"]:
        assert c in text, f"{c} calls app/pipeline.py but the diagram does not show it"


def test_diagnostic_is_built_in_one_place():
    """The doc says rules/engine.py's diagnostic() is the one place a Diagnostic is built."""
    builders = set()
    for pkg in ("app", "rules", "schemas"):
        for p in (ROOT / pkg).rglob("*.py"):
            for n in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
                if isinstance(n, ast.Call) and getattr(n.func, "id", getattr(n.func, "attr", None)) == "Diagnostic":
                    builders.add(p.relative_to(ROOT).as_posix())
    assert builders == {"rules/engine.py"}
    assert "`diagnostic()` is the one place a `Diagnostic`" in DOC


# ---- the tables ------------------------------------------------------------------------------------

def test_every_rule_package_has_a_row():
    from rules import registry
    rows = {m.group(1): re.findall(r"MD(\d)xx", m.group(2))
            for m in table_rows(r"^\| `rules/(\w+)/` \| (MD\dxx(?:, MD\dxx)*) \|")}
    packages = [p.split(".", 1)[1] for p in registry.RULE_PACKAGES]
    assert sorted(rows) == sorted(packages), "one row per package of rules/registry.py RULE_PACKAGES"
    for pkg, digits in rows.items():
        codes = {r.code[2] for r in registry.all_rules() if r.module.startswith(f"rules.{pkg}.")}
        assert codes == set(digits), f"rules/{pkg}/ holds MD{sorted(codes)}xx, the doc says MD{digits}xx"


def test_every_output_format_has_a_row():
    from app.cli import FORMAT_NAMES
    from app.formats import FORMATS
    assert FORMAT_NAMES == tuple(FORMATS), "app/cli.py FORMAT_NAMES must list app/formats FORMATS"
    rows = {m.group(1): m.group(2) for m in table_rows(r"^\| `([a-z][\w-]*)` \| `(app/formats/\w+\.py)` \|")}
    want = {name: module.replace(".", "/") + ".py" for name, module in FORMATS.items()}
    assert rows == want, f"the doc's format table {rows} is not app/formats FORMATS {want}"


UNITS = {"": 1, "KiB": 1 << 10, "MiB": 1 << 20}


def test_the_numbers_are_the_code_s():
    rows = table_rows(r"^\| `([A-Z][A-Z0-9_]+)` \| `([\w/]+)\.py` \| ([\d,]+) ?(KiB|MiB)? \|")
    assert len(rows) >= 10
    for m in rows:
        name, module, number, unit = m.groups()
        value = getattr(importlib.import_module(module.replace("/", ".").removesuffix(".__init__")), name)
        assert value == int(number.replace(",", "")) * UNITS[unit or ""], f"{name} is {value:,}, the doc says {number} {unit or ''}"


# ---- the recipes' invariants --------------------------------------------------------------------

def test_every_file_kind_is_known_everywhere():
    from app.api import routes, viewer
    from app.api.uploads import KIND_ALIASES
    from app.inputs import unreadable_report
    from app.plan import Plan
    from rules._shared.reader import READER_TARGETS
    from rules.base import TARGETS
    from rules.engine import resolve
    from schemas.document import Document
    from schemas.reader.read import empty_document
    from schemas.reader.sniff import EXTENSIONS
    from schemas.report import Kind

    plan = Plan(rc=resolve())
    kinds = set(EXTENSIONS.values())
    assert set(READER_TARGETS) <= set(TARGETS)
    for kind in kinds | {"unknown"}:
        assert kind in TARGETS and kind in get_args(Kind), kind
        assert kind in get_args(Document.model_fields["kind"].annotation), kind
        assert empty_document(b"", kind).kind == kind
        assert unreadable_report(plan, "x", kind, "unreadable").kind == kind
    for kind in kinds:
        assert kind in KIND_ALIASES.values(), kind
        assert kind in get_args(routes.Kind) and kind in get_args(viewer.Kind), kind


def test_every_setting_has_a_row():
    import app.settings
    from app.settings import Settings
    table = set(re.findall(r"^\| ``(MD5LINT_[A-Z0-9_]+)`` \|", app.settings.__doc__, re.M))
    fields = {f"MD5LINT_{name.upper()}" for name in Settings.model_fields}
    assert fields <= table, f"settings without a row in app/settings.py's table: {sorted(fields - table)}"
    assert table - fields <= {"MD5LINT_DOCS_URL"}, sorted(table - fields)   # read by app/docs.py


def test_every_config_key_is_parsed_and_documented():
    from app import config
    assert set(config.KEYS) == set(config._PARSERS)
    assert set(config.KEYS) == set(config.Config().describe()) - {"source"}
    docs = (ROOT / "docs" / "ci.md").read_text(encoding="utf-8") + (ROOT / "README.md").read_text(encoding="utf-8")
    missing = [k for k in config.KEYS      # `key`, a TOML line `key = ...` or a [tool.md5lint.key] table
               if not re.search(r"(?:`{0}\b(?!-)|^{0} *=|\[tool\.md5lint\.{0}\b)".format(re.escape(k)), docs, re.M)]
    assert not missing, f"configuration keys documented in neither docs/ci.md nor README.md: {missing}"


def test_fixture_markers_are_the_fixture_test_s():
    from rules import registry
    from tests.rules import test_rule_fixtures as fx
    for marker in ("// expect: ", "// expect-none"):
        assert f"`{marker}" in DOC
    assert fx.EXPECT_RE.search(b"// expect: weight-sum-not-one") and fx.NONE_RE.search(b"// expect-none")
    for folder in sorted((FIXTURES / "rules").iterdir()):
        assert registry.get(folder.name) is not None, f"{folder.name} is not a rule name"
        for f in folder.iterdir():
            assert f.name.startswith(("fails_", "passes_")), f
