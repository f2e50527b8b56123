"""The code's shape (issue #8): small functions, thin front ends, no module-global mutable state.

* every function in app/, rules/ and schemas/ has a McCabe cyclomatic complexity of at most
  ``MAX_COMPLEXITY`` (the mccabe package's own graph: nested functions count in their parent);
* app/cli.py is argument parsing and output only, app/api/routes.py the HTTP layer only, and they
  stay small (``MAX_LINES``): the work lives in app/check.py, app/console.py, app/serve.py and the
  service modules of app/api/;
* no module keeps mutable state in a global: a module-level name bound to a mutable container (a
  list, dict or set display or comprehension, or a ``list()``/``dict()``/``set()``/``defaultdict()``/
  ``Counter()``/``OrderedDict()``/``deque()``/``bytearray()`` call) that a function of the module
  mutates (``.append()``, ``.add()``, ``.update()``, ``.setdefault()``, ``.pop()`` ...,
  ``NAME[key] = ...``, ``del NAME[key]``), a class-level container mutated the same way through the
  class (``Class.NAME``, ``cls.NAME``, or ``self.NAME`` when no method gives the instance its own), and
  any ``global`` statement. Tables filled in at import time and read afterwards are fine; a cache is a
  ``functools.lru_cache`` or an object that is passed in.

The checks are run on synthetic sources too, so each of them is known to be able to fail.
"""
from __future__ import annotations

import ast
from pathlib import Path

import mccabe
import pytest

from tests.paths import ROOT

PACKAGES = ("app", "rules", "schemas")
MAX_COMPLEXITY = 15
MAX_LINES = {"app/cli.py": 250, "app/api/routes.py": 150}

MUTABLE_CALLS = frozenset({"list", "dict", "set", "defaultdict", "Counter", "OrderedDict", "deque", "bytearray"})
MUTATORS = frozenset({"append", "extend", "insert", "add", "update", "setdefault", "pop", "popitem", "remove",
                      "discard", "clear", "appendleft", "extendleft", "popleft", "sort", "reverse",
                      "move_to_end", "__setitem__", "__delitem__"})
FUNCTIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)


def sources(root: Path = ROOT) -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (root / pkg).rglob("*.py"))


def _parse(path: Path) -> ast.Module:
    return ast.parse(path.read_text(encoding="utf-8"), filename=str(path))


# ---- complexity -----------------------------------------------------------------------------

def complexities(tree: ast.Module) -> list[tuple[int, str, int]]:
    """(line, function, complexity) of every function and method of a module, as mccabe graphs them."""
    visitor = mccabe.PathGraphingAstVisitor()
    visitor.preorder(tree, visitor)
    return [(g.lineno, g.entity, g.complexity()) for g in visitor.graphs.values()]


def too_complex(tree: ast.Module, limit: int = MAX_COMPLEXITY) -> list[tuple[int, str, int]]:
    return sorted(c for c in complexities(tree) if c[2] > limit)


def test_no_function_is_too_complex():
    bad = [f"{p.relative_to(ROOT)}:{line} {name} has complexity {n}"
           for p in sources() for line, name, n in too_complex(_parse(p))]
    assert not bad, (f"functions with a cyclomatic complexity above {MAX_COMPLEXITY} (split them into named "
                     "helpers):\n" + "\n".join(bad))


def test_the_complexity_check_can_fail():
    branches = "\n".join(f"    if x == {i}:\n        return {i}" for i in range(MAX_COMPLEXITY))
    tree = ast.parse(f"def tangled(x):\n{branches}\n    return -1\n\n"
                     "class K:\n    def fine(self, x):\n        return x if x else 0\n")
    assert too_complex(tree) == [(1, "tangled", MAX_COMPLEXITY + 1)]
    assert ("K.fine", 1) in {(name, n) for _, name, n in complexities(tree)}


# ---- thin front ends --------------------------------------------------------------------------

@pytest.mark.parametrize("path, limit", sorted(MAX_LINES.items()))
def test_front_ends_stay_thin(path, limit):
    n = len((ROOT / path).read_text(encoding="utf-8").splitlines())
    assert n <= limit, (f"{path} has {n} lines (at most {limit}): it is argument parsing and output "
                        "(app/cli.py) or HTTP (app/api/routes.py) only; move the work to the modules they call")


# ---- module-global mutable state -------------------------------------------------------------

def _is_container(value: ast.expr | None) -> bool:
    if isinstance(value, (ast.List, ast.Dict, ast.Set, ast.ListComp, ast.DictComp, ast.SetComp)):
        return True
    if isinstance(value, ast.Call):
        f = value.func
        return (f.id if isinstance(f, ast.Name) else getattr(f, "attr", None)) in MUTABLE_CALLS
    return False


def _containers(body: list[ast.stmt]) -> dict[str, int]:
    """Names a module or class body binds to a mutable container -> the line."""
    out: dict[str, int] = {}
    for node in body:
        if isinstance(node, ast.Assign) and _is_container(node.value):
            targets = node.targets
        elif isinstance(node, ast.AnnAssign) and _is_container(node.value):
            targets = [node.target]
        else:
            continue
        out.update((t.id, node.lineno) for t in targets if isinstance(t, ast.Name))
    return out


def _own_nodes(fn):
    """The nodes of a function's own scope (not those of the functions and classes nested in it)."""
    stack = list(ast.iter_child_nodes(fn))
    while stack:
        node = stack.pop()
        yield node
        if not isinstance(node, (*FUNCTIONS, ast.ClassDef)):
            stack.extend(ast.iter_child_nodes(node))


def _locals(fn, own: list[ast.AST]) -> set[str]:
    """The names local to a function (parameters, names it binds, nonlocals), less its globals."""
    a = fn.args
    names = {x.arg for x in (*a.posonlyargs, *a.args, *a.kwonlyargs, a.vararg, a.kwarg) if x is not None}
    declared_global: set[str] = set()
    for node in own:
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            names.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((n.asname or n.name).split(".")[0] for n in node.names)
        elif isinstance(node, ast.Nonlocal):
            names.update(node.names)
        elif isinstance(node, ast.Global):
            declared_global.update(node.names)
    return names - declared_global


def _mutated(node: ast.AST) -> ast.expr | None:
    """The object a node mutates in place (``x.append(...)``, ``x[k] = ...``, ``del x[k]``), if any."""
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in MUTATORS:
        return node.func.value
    if isinstance(node, ast.Subscript) and isinstance(node.ctx, (ast.Store, ast.Del)):
        return node.value
    return None


def global_state(tree: ast.Module) -> list[tuple[int, str]]:
    """(line, what) for each place a function mutates module-global state (see the module docstring)."""
    module = _containers(tree.body)
    classes = {c.name: c for c in tree.body if isinstance(c, ast.ClassDef)}
    class_level = {name: _containers(c.body) for name, c in classes.items()}
    found: list[tuple[int, str]] = []
    for fn in ast.walk(tree):
        if not isinstance(fn, FUNCTIONS):
            continue
        own = list(_own_nodes(fn))
        local = _locals(fn, own)
        for node in own:
            target = _mutated(node)
            if isinstance(node, ast.Global):
                found.append((node.lineno, f"global {', '.join(node.names)}"))
            elif isinstance(target, ast.Name) and target.id in module and target.id not in local:
                found.append((node.lineno, f"mutates the module-level {target.id} (line {module[target.id]})"))
            elif isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name) and \
                    target.value.id not in local and target.attr in class_level.get(target.value.id, ()):
                found.append((node.lineno, f"mutates the class-level {target.value.id}.{target.attr}"))
    for name, cls in classes.items():
        found += _shared_through_instances(name, cls, class_level[name])
    return sorted(set(found))


def _shared_through_instances(name: str, cls: ast.ClassDef, containers: dict[str, int]) -> list[tuple[int, str]]:
    """Class-level containers a method mutates through ``cls``, or through ``self`` when no method
    gives the instance its own (then every instance shares it)."""
    if not containers:
        return []
    instance_own = {n.attr for n in ast.walk(cls) if isinstance(n, ast.Attribute) and isinstance(n.ctx, ast.Store)
                    and isinstance(n.value, ast.Name) and n.value.id == "self"}
    found = []
    for fn in ast.walk(cls):
        if not isinstance(fn, FUNCTIONS):
            continue
        for node in _own_nodes(fn):
            target = _mutated(node)
            if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name) and \
                    target.attr in containers and (target.value.id == "cls" or
                                                   (target.value.id == "self" and target.attr not in instance_own)):
                found.append((node.lineno, f"mutates the class-level {name}.{target.attr}"))
    return found


def test_no_module_global_mutable_state():
    bad = [f"{p.relative_to(ROOT)}:{line}: {what}" for p in sources() for line, what in global_state(_parse(p))]
    assert not bad, ("module-global mutable state (use functools.lru_cache, or an object that is passed in):\n"
                     + "\n".join(bad))


PLANTED = '''
import collections
_CACHE = {}
_SEEN: set = set()
_COUNTS = collections.Counter()
QUEUE = []
_state = None
TABLE = {"a": 1}                     # read-only: fine
_BUILT = {}
_BUILT["x"] = 1                      # filled in at import time: fine


def remember(key, value):
    _CACHE[key] = value


def see(x):
    _SEEN.add(x)
    _COUNTS.update([x])


def drain():
    while QUEUE:
        QUEUE.pop()


def reset():
    global _state
    _state = None


def shadowed(_CACHE, QUEUE=()):
    _CACHE[1] = 2
    _SEEN = set()
    _SEEN.add(1)
    return TABLE.get("a"), [QUEUE for QUEUE in ([],)]


class Registry:
    ITEMS = []
    OWN = {}

    def __init__(self):
        self.OWN = {}

    def add(self, x):
        self.ITEMS.append(x)
        self.OWN[x] = 1

    @classmethod
    def forget(cls):
        cls.ITEMS.clear()


def register(x):
    Registry.ITEMS.append(x)
'''


def test_the_global_state_check_can_fail():
    got = global_state(ast.parse(PLANTED))
    lines = PLANTED.splitlines()
    found = {(lines[line - 1].strip(), what) for line, what in got}
    assert found == {
        ("_CACHE[key] = value", "mutates the module-level _CACHE (line 3)"),
        ("_SEEN.add(x)", "mutates the module-level _SEEN (line 4)"),
        ("_COUNTS.update([x])", "mutates the module-level _COUNTS (line 5)"),
        ("QUEUE.pop()", "mutates the module-level QUEUE (line 6)"),
        ("global _state", "global _state"),
        ("self.ITEMS.append(x)", "mutates the class-level Registry.ITEMS"),
        ("cls.ITEMS.clear()", "mutates the class-level Registry.ITEMS"),
        ("Registry.ITEMS.append(x)", "mutates the class-level Registry.ITEMS"),
    }, sorted(found)


def test_the_global_state_check_accepts_caches_and_objects():
    source = ('from functools import lru_cache\n\n\n@lru_cache(maxsize=None)\ndef table():\n    return {}\n\n\n'
              'class Cache:\n    def __init__(self):\n        self.items = {}\n\n'
              '    def put(self, k, v):\n        self.items[k] = v\n')
    assert global_state(ast.parse(source)) == []
