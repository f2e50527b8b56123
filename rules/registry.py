"""The catalogue: every rule the tool can report, from reader and checks alike.

One explicit, ordered list of rule modules. The CLI, the REST service and the docs all read it.
"""
from __future__ import annotations

import importlib
import re
from functools import lru_cache

from rules.base import Rule

# Each rule package lists its modules explicitly in MODULES (its __init__.py); a test checks that
# every module file under rules/<package>/ is listed.
RULE_PACKAGES: tuple[str, ...] = (
    "rules.syntax",     # MD0xx  what the reader reports (lexical and grammar)
    "rules.structure",  # MD1xx header values, MD2xx declared counts and record numbering
    "rules.skeleton",   # MD3xx joints / hierarchy
    "rules.mesh",       # MD4xx verts, tris, weights
    "rules.anim",       # MD5xx hierarchy flags, components, bounds
    "rules.pair",       # MD6xx mesh + anim together
    "rules.camera",     # MD7xx md5camera
    "rules.defs",       # MD8xx .def model declarations
    "rules.meta",       # MD9xx linter meta (suppressions)
)


def rule_modules() -> tuple[str, ...]:
    mods: list[str] = []
    for pkg in RULE_PACKAGES:
        try:
            p = importlib.import_module(pkg)
        except ModuleNotFoundError as e:
            if e.name == pkg:   # package not written yet
                continue
            raise
        mods.extend(f"{pkg}.{m}" for m in p.MODULES)
    return tuple(mods)

@lru_cache(maxsize=1)
def all_rules() -> tuple[Rule, ...]:
    rules: list[Rule] = []
    codes: dict[str, str] = {}
    names: dict[str, str] = {}
    for mod_name in rule_modules():
        mod = importlib.import_module(mod_name)
        r: Rule = mod.check.rule
        if r.code in codes or r.name in names:
            raise RuntimeError(f"duplicate rule {r.code} {r.name}")
        codes[r.code] = r.name
        names[r.name] = r.code
        rules.append(r)
    return tuple(sorted(rules, key=lambda r: r.code))


@lru_cache(maxsize=1)
def _index() -> dict[str, Rule]:
    idx: dict[str, Rule] = {}
    for r in all_rules():
        idx[r.code] = r
        idx[r.name] = r
    return idx


def get(code_or_name: str) -> Rule | None:
    return _index().get(code_or_name) or _index().get(code_or_name.upper())


def matches(selector: str, r: Rule) -> bool:
    s = selector.strip()
    if s.upper() == "ALL":
        return True
    if s == r.name:
        return True
    su = s.upper()
    return r.code.startswith(su) and bool(re.fullmatch(r"MD\d{0,3}", su))


def is_valid_selector(selector: str) -> bool:
    s = selector.strip()
    return s.upper() == "ALL" or get(s) is not None or any(matches(s, r) for r in all_rules())
