"""Mutation fuzzing of the whole check pipeline (``app.pipeline.check``), the way an uploader sees it.

md5lint promises: every input gets a report, never an exception, and every MD902 internal-error is
a bug. This module tries to break that promise, deterministically for a given seed:

* **Seeds** (small valid or nearly valid files, mostly < 5 KB), in groups that are checked
  together: files of ``tests.generate`` (meshes, anims, mesh+anim pairs, .def decls naming them,
  cameras; several sizes, LF/CRLF, with and without comments), hand-written MD5Version 6 files,
  the rule fixtures of ``tests/fixtures/rules`` and ``tests/fixtures/regressions``, and the small
  files of the shared corpus when it is present (``tests/conftest.py: CORPUS``; runs without it).
* **Mutations** (1 to ~8 per input, on one or more files of the group):

  - numbers: any number token replaced by an attack value (400-digit integers, 300 hex digits,
    ``-0x..``, octal, binary, beyond int64 / float64, ``1e308``, ``1e400``, ``-0``, NaN spellings,
    suffixes, malformed numbers, small edge values, the old value scaled). The field is chosen
    first (header counts, element indices, parents, flags, start indices, counts, frame numbers,
    cut numbers, biases, quaternion components, ...: every "block/record/position" label of the
    seed is equally likely), then one of its tokens;
  - tokens: delete, duplicate, swap, glue two tokens, split one, change a keyword's case, replace
    by another class, insert comments / strings / braces / NUL / non-ASCII / keywords;
  - bytes: flip, insert, delete a range, duplicate a range, truncate anywhere;
  - structure: duplicate / remove / swap / repeat / nest / empty ``{ }`` blocks, lines likewise;
  - inline suppressions (``// md5lint: ignore[...]`` / ``ignore-file[...]``, valid, unknown,
    malformed, inside strings and block comments);
  - across the group: swap or concatenate files, move a block from one file to another, rename
    (extension, case), force a kind, add files, pass an explicit mesh.
* **Configurations**: random ``select`` / ``extend_select`` / ``ignore`` / ``severity`` /
  rule ``options`` (edge values), per-file cap, inline suppressions on/off, per-file-ignores,
  ``fail_on``, sometimes a baseline built from the input's own findings.

Every input runs through ``pipeline.check`` (no disk access, like the REST service), then
``make_report(...).model_dump_json()``, ``verdict`` and ``crashed``. Outcomes:

* ``crash``: an exception escaped (signature = type + innermost repository frame);
* ``md902``: a rule raised (captured where ``rules.engine.internal_error`` receives the exception,
  so it counts even when suppressions, per-file-ignores or the cap would hide the diagnostic;
  signature = rule + type + innermost repository frame);
* ``timeout``: one input took longer than ``timeout`` seconds (SIGALRM, main thread only).

``campaign(seconds, seed)`` runs a time-bounded campaign; ``bench/fuzz.py`` is its command line and
``tests/fuzz/test_fuzz.py`` its bounded test. Case ``i`` of seed ``S`` is generated from
``random.Random(f"md5lint-fuzz:{S}:{i}")`` alone, so any case can be regenerated (``make_case``);
the seed pool is fixed too (it includes the corpus when present, so runs with and without the
corpus differ).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import random
import re
import signal
import sys
import threading
import time
import traceback
import warnings
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from tests import seeds  # noqa: E402  (stdlib only)

DEFAULT_CORPUS = Path(os.environ.get("MD5LINT_CORPUS", REPO.parent / "shared" / "corpus"))
FIXTURES = REPO / "tests" / "fixtures"
MAX_FILE = 64 * 1024          # a mutation that grows a file beyond this is undone
CORPUS_MAX = 8 * 1024         # corpus files up to this size are seeds
KINDS = ("md5mesh", "md5anim", "md5camera", "def")
LEVELS = ("error", "warning", "info")
EXT_KIND = {".md5mesh": "md5mesh", ".md5anim": "md5anim", ".md5camera": "md5camera", ".def": "def"}


# ============================================================================================ seeds
@dataclass(frozen=True)
class SeedFile:
    path: str
    data: bytes
    kind: str | None = None


@dataclass(frozen=True)
class Seed:
    name: str
    files: tuple[SeedFile, ...]
    family: str = "generated"      # generated | handwritten | fixture | corpus


# the MD5Version 6 seeds: tests/seeds.py's mesh, and its anim with a second channel (two joints keyed)
V6_ANIM = seeds.V6_ANIM.replace(b"numchannels 1", b"numchannels 2") + b'''
channel 1 {
\tjoint "origin"
\tattribute "x"
\tstarttime 0.000000
\tendtime 0.125000
\tframerate 24.000000

\tstrings 0

\trange 0 2
\tkeys 2
\t\t0.0 0.5
}
'''

TINY_ANIM = b'''MD5Version 10
commandline ""

numFrames 2
numJoints 2
frameRate 24
numAnimatedComponents 2

hierarchy {
\t"origin" -1 0 0
\t"body" 0 9 0\t// ( Tx Qx )
}

bounds {
\t( -1 -1 -1 ) ( 1 1 2 )
\t( -1 -1 -1 ) ( 1 1 2 )
}

baseframe {
\t( 0 0 0 ) ( 0 0 0 )
\t( 0 0 1 ) ( 0 0 0 )
}

frame 0 {
\t0 0
}

frame 1 {
\t0.5 0.1
}
'''


def _generated() -> list[Seed]:
    from tests import generate as g

    seeds: list[Seed] = []
    meshes = [
        dict(joints=1, meshes=1, verts=3, weights_per_vert=1, seed=1),
        dict(joints=2, meshes=2, verts=4, weights_per_vert=2, seed=2),
        dict(joints=5, meshes=1, verts=12, weights_per_vert=3, seed=3),
        dict(joints=8, meshes=3, verts=6, weights_per_vert=4, seed=4, crlf=True),
        dict(joints=12, meshes=1, verts=24, weights_per_vert=2, seed=5, comments=False),
        dict(joints=34, meshes=1, verts=9, weights_per_vert=3, seed=6, vary_weights=False),
        dict(joints=3, meshes=0, verts=3, weights_per_vert=1, seed=7),
    ]
    anims = [
        dict(frames=1), dict(frames=3, flags="all"), dict(frames=4, baseframe="rest"),
        dict(frames=2, root_offset=(3.0, -2.0, 1.5), bounds="naive"), dict(frames=5, crlf=True),
        dict(frames=3, bounds="conservative", comments=False), dict(frames=2, bounds="joints"),
    ]
    for k, mk in enumerate(meshes):
        m = g.make_mesh(**mk)
        base = f"models/gen{k}/gen{k}"
        seeds.append(Seed(f"gen-mesh{k}", (SeedFile(base + ".md5mesh", m.data),)))
        if mk["meshes"] == 0:
            continue
        ak = dict(anims[k % len(anims)])
        a = g.make_anim(m, seed=k, **ak)
        seeds.append(Seed(f"gen-anim{k}", (SeedFile(base + "_idle.md5anim", a.data),)))
        seeds.append(Seed(f"gen-pair{k}", (SeedFile(base + ".md5mesh", m.data),
                                           SeedFile(base + "_idle.md5anim", a.data))))
        a2 = g.make_anim(m, seed=k + 100, **dict(anims[(k + 3) % len(anims)]))
        d = g.make_def([(f"gen{k}", base + ".md5mesh", [("idle", base + "_idle.md5anim"),
                                                         ("walk", base + "_walk.md5anim")])],
                       quote=bool(k % 2))
        seeds.append(Seed(f"gen-def{k}", (SeedFile(f"def/gen{k}.def", d), SeedFile(base + ".md5mesh", m.data),
                                          SeedFile(base + "_idle.md5anim", a.data),
                                          SeedFile(base + "_walk.md5anim", a2.data))))
    # anims without a mesh
    for k, ak in enumerate(anims[:4]):
        ak = dict(ak)
        ak.pop("bounds", None)
        ak.pop("root_offset", None)
        a = g.make_anim(joints=3 + 4 * k, seed=20 + k, **ak)
        seeds.append(Seed(f"gen-lone-anim{k}", (SeedFile(f"anims/lone{k}.md5anim", a.data),)))
    # cameras
    for k, (frames, cuts) in enumerate(((1, []), (2, []), (6, [2]), (12, [1, 5, 9]), (20, None))):
        c = g.make_camera(frames=frames, cuts=cuts, seed=30 + k, crlf=k == 3)
        seeds.append(Seed(f"gen-camera{k}", (SeedFile(f"cameras/cam{k}.md5camera", c),)))
    # a .def alone, with several decls
    d = g.make_def([("a_model", "models/a/a.md5mesh", [("idle", "models/a/a_idle.md5anim")]),
                    ("b_model", "models/b/b.md5mesh", [("run", "models/b/b_run.md5anim"),
                                                        ("af_pose", "models/b/b_af.md5anim")])])
    d += (b'model c_model {\n\tinherit a_model\n\tmesh models\\C\\C.MD5MESH\n\tchannel torso ( *origin )\n'
          b'\toffset ( 0 0 1 )\n\tanim walk models/c/walk.md5anim, models/c/walk2.md5anim {\n'
          b'\t\tframe 1 sound_body snd_footstep\n\t}\n}\nentityDef x {\n\t"model" "c_model"\n}\n')
    seeds.append(Seed("gen-def-alone", (SeedFile("def/models.def", d),)))
    return seeds


def _handwritten() -> list[Seed]:
    return [
        Seed("v6-mesh", (SeedFile("v6/v6.md5mesh", seeds.V6_MESH),), "handwritten"),
        Seed("v6-anim", (SeedFile("v6/v6_anim.md5anim", V6_ANIM),), "handwritten"),
        Seed("tiny-anim", (SeedFile("t/tiny.md5anim", TINY_ANIM),), "handwritten"),
        Seed("unknown", (SeedFile("u/blob.txt", b"MD5Version 10\ncommandline \"\"\n"),), "handwritten"),
    ]


def _files_under(folder: Path, max_bytes: int) -> list[Path]:
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.rglob("*")
                  if p.is_file() and p.suffix.lower() in EXT_KIND and p.stat().st_size <= max_bytes)


def _grouped(paths: list[Path], root: Path, family: str, prefix: str) -> list[Seed]:
    """Files as seeds; those of one folder that pair (mesh stem a prefix of the anim stem) also as
    groups."""
    seeds = []
    by_dir: dict[Path, list[Path]] = {}
    for p in paths:
        rel = p.relative_to(root).as_posix()
        seeds.append(Seed(f"{prefix}:{rel}", (SeedFile(rel, p.read_bytes()),), family))
        by_dir.setdefault(p.parent, []).append(p)
    for d, ps in sorted(by_dir.items()):
        meshes = [p for p in ps if p.suffix == ".md5mesh"]
        anims = [p for p in ps if p.suffix == ".md5anim"]
        for m in meshes:
            for a in anims:
                if a.stem.startswith(m.stem.split("_")[0]) or len(meshes) == 1:
                    seeds.append(Seed(f"{prefix}:{m.relative_to(root).as_posix()}+{a.name}", (
                        SeedFile(m.relative_to(root).as_posix(), m.read_bytes()),
                        SeedFile(a.relative_to(root).as_posix(), a.read_bytes())), family))
    return seeds


def _fixtures() -> list[Seed]:
    seeds = []
    for sub in ("rules", "regressions"):
        root = FIXTURES / sub
        paths = [p for p in _files_under(root, 16 * 1024)
                 if b"(cost)" not in p.read_bytes()[:200]]    # cost-bomb reproducers would only be slow
        seeds += _grouped(paths, root, "fixture", sub)
    return seeds


def _corpus(corpus: Path | None) -> list[Seed]:
    if corpus is None or not Path(corpus).is_dir():
        return []
    root = Path(corpus)
    return _grouped(_files_under(root, CORPUS_MAX), root, "corpus", "corpus")


@lru_cache(maxsize=4)
def seed_pool(corpus: str | None = str(DEFAULT_CORPUS)) -> tuple[Seed, ...]:
    return tuple(_generated() + _handwritten() + _fixtures() + _corpus(Path(corpus) if corpus else None))


# ====================================================================================== tokenizing
_TOK = re.compile(
    rb'(?P<str>"[^"\r\n]*"?)|(?P<com>//[^\r\n]*|/\*.*?(?:\*/|\Z))'
    rb'|(?P<num>-?(?:0[xXbB][0-9A-Fa-f]*|(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)[fFlLuU]?)'
    rb'|(?P<name>[A-Za-z_][A-Za-z0-9_./\\:]*)|(?P<punct>\S)', re.S)


@dataclass
class Tok:
    kind: str       # str com num name punct
    start: int
    end: int


def tokenize(data: bytes) -> list[Tok]:
    return [Tok(m.lastgroup, m.start(), m.end()) for m in _TOK.finditer(data)]


def number_fields(data: bytes, toks: list[Tok]) -> dict[str, list[int]]:
    """Number tokens grouped by field label ``block/record head/position``: e.g.
    ``mesh/vert/3`` (a vert's weight start), ``/numJoints/0`` (a header count),
    ``joints/<str>/0`` (a parent), ``hierarchy/<str>/1`` (flags), ``frame/<num>/2``."""
    fields: dict[str, list[int]] = {}
    stack: list[str] = []
    head, pos, line_start_tok = "", 0, True
    last_end = 0
    line_first_name = ""
    for i, t in enumerate(toks):
        if data.find(b"\n", last_end, t.start) >= 0 or i == 0:
            line_start_tok = True
        last_end = t.end
        if t.kind == "com":
            continue
        if line_start_tok:
            line_start_tok = False
            text = data[t.start:t.end]
            head = {"str": "<str>", "num": "<num>"}.get(t.kind, text.decode("latin-1")[:20])
            line_first_name = head
            pos = 0
            if t.kind == "num":
                fields.setdefault(f"{stack[-1] if stack else ''}/{head}/{pos}", []).append(i)
                pos += 1
                continue
        if t.kind == "punct":
            c = data[t.start:t.end]
            if c == b"{":
                stack.append(line_first_name if line_first_name not in ("{", "<num>") else "?")
                line_start_tok = True
            elif c == b"}":
                if stack:
                    stack.pop()
            continue
        if t.kind == "num":
            fields.setdefault(f"{stack[-1] if stack else ''}/{head}/{pos}", []).append(i)
            pos += 1
    return fields


def blocks(data: bytes, toks: list[Tok]) -> list[tuple[int, int]]:
    """(start, end) byte spans of brace blocks, from the start of the line holding ``{`` (so the
    keyword and e.g. a frame number come along) to just after the matching ``}`` and its newline."""
    out, stack = [], []
    for t in toks:
        if t.kind != "punct":
            continue
        c = data[t.start:t.end]
        if c == b"{":
            stack.append(t.start)
        elif c == b"}" and stack:
            s = stack.pop()
            ls = data.rfind(b"\n", 0, s) + 1
            e = t.end
            if data[e:e + 1] == b"\r":
                e += 1
            if data[e:e + 1] == b"\n":
                e += 1
            out.append((ls, e))
    return out


def lines(data: bytes) -> list[tuple[int, int]]:
    out, s = [], 0
    while s < len(data):
        e = data.find(b"\n", s)
        e = len(data) if e < 0 else e + 1
        out.append((s, e))
        s = e
    return out


# ================================================================================== attack values
def _attack_values() -> list[bytes]:
    v = [
        b"9" * 400, b"1" + b"0" * 399, b"9" * 20, b"99999999999999999999", b"1" * 40,
        b"0x" + b"f" * 300, b"0X" + b"F" * 300, b"0x" + b"7" * 16, b"0xffffffffffffffff", b"0x8000000000000000",
        b"0b" + b"1" * 1100, b"0b" + b"1" * 64, b"0" + b"7" * 400, b"0777", b"0" + b"7" * 30,
        b"9223372036854775807", b"9223372036854775808", b"18446744073709551615", b"18446744073709551616",
        b"4294967295", b"4294967296", b"2147483647", b"2147483648", b"9007199254740993", b"65536",
        b"1e308", b"1.7976931348623157e308", b"1.8e308", b"1e309", b"1e400", b"1e99999", b"4.9e-324",
        b"1e-400", b"1e-99999", b"0." + b"0" * 400 + b"1", b"9" * 400 + b".5", b"1" * 310 + b".0",
        b"123456789012345678901234567890.5", b"-0", b"-0.0", b"0.0", b"0", b"00", b"-00", b"0.", b"-0.",
        b"08", b"09.5", b"0x", b"0X", b"0b", b"0b2", b"0x1g", b"1e", b"1e+", b"1e-", b"1.", b".5", b".",
        b"1.5", b"0.5", b"3.5", b"1.0000001", b"0.9999999", b"-1", b"-2", b"1", b"2", b"3", b"255", b"256",
        b"nan", b"NaN", b"-nan", b"inf", b"-inf", b"INF", b"1.#INF", b"-1.#IND", b"1.#QNAN", b"1#QNAN",
        b"1,5", b"1_000", b"1E5", b"1e5", b"1E-5", b"5f", b"5L", b"5u", b"1.5f", b"0x7fffffffffffffffL",
        b"1..2", b"1.2.3", b"--1", b"+1", b"+", b"-", b"1e1e1", b"0e0", b"1e-7", b"1e7", b"999999",
        b"1000000000000", b"-1000000000000", b"\xd9\xa3",
    ]
    return v


ATTACK = _attack_values()


def _is_huge(v: bytes) -> bool:
    """An integer (decimal, hex, binary or octal spelling) of magnitude >= 2**63: the values the
    reader and the rules first crashed on. Floats (1e400, NaN, 400 decimals) are not "huge"."""
    t = v.lstrip(b"-+")
    if t[:2].lower() != b"0x":
        t = t.rstrip(b"fFlLuU")
    else:
        t = t.rstrip(b"lLuU")
    try:
        if t[:2].lower() == b"0x":
            return int(t[2:] or b"0", 16) >= 2 ** 63
        if t[:2].lower() == b"0b":
            return int(t[2:] or b"0", 2) >= 2 ** 63
        return t.isdigit() and int(t) >= 2 ** 63
    except ValueError:
        return False


ATTACK_SMALL = [v for v in ATTACK if not _is_huge(v)]


def attack_number(rng: random.Random, old: bytes, huge: bool = True) -> bytes:
    """An attack value for a number token (``huge=False``: only values within int64/float64 range,
    so that inputs get past the crashes huge values cause and reach deeper code)."""
    v = _attack(rng, old)
    while not huge and _is_huge(v):
        v = _attack(rng, old)
    return v


def _attack(rng: random.Random, old: bytes) -> bytes:
    r = rng.random()
    neg = rng.random() < 0.25
    if r < 0.7:
        v = rng.choice(ATTACK)
    else:
        # derived from the old value
        s = old.lstrip(b"-")
        try:
            x = float(s) if s and not s[:2].lower() in (b"0x", b"0b") else 0.0
        except ValueError:
            x = 0.0
        choice = rng.randrange(7)
        if choice == 0:
            v = s + b"0" * rng.choice((3, 12, 30, 400))
        elif choice == 1:
            v = str(int(x) + rng.choice((-1, 1, 2, -2))).encode() if math.isfinite(x) else b"1"
        elif choice == 2:
            v = b"0" + s
        elif choice == 3:
            v = repr(x * rng.choice((1e10, 1e100, 1e300, -1.0, 0.5))).encode()
        elif choice == 4:
            v = s + b"." + b"9" * rng.choice((1, 20, 400))
        elif choice == 5:
            v = s + b"e" + str(rng.choice((308, 309, 400, -400, 5000))).encode()
        else:
            v = str(rng.choice((0, 1, -1, 2 ** 31, 2 ** 63, 2 ** 64, 10 ** 19, 10 ** 400))).encode()
    if neg and not v.startswith(b"-"):
        v = b"-" + v
    return v


INSERT_TOKENS = [
    b"{", b"}", b"(", b")", b"{ }", b"( )", b'"', b'""', b'"x"', b'"a b"', b"//", b"// x", b"/*", b"*/",
    b"/* x */", b"/* /* */", b"\x00", b"\xff", b"\xc3\xa9", b"\xe2\x80\x8b", b"\r", b"\n", b"\t", b"\r\n",
    b",", b";", b"=", b"#", b"@", b"`", b"\\", b"'", b"'x'", b"\x7f", b"\x01", b"-", b"--", b"...", b"::",
    b"frame", b"mesh", b"vert", b"tri", b"weight", b"joints", b"hierarchy", b"bounds", b"baseframe",
    b"camera", b"cuts", b"numverts", b"numtris", b"numweights", b"numJoints", b"numMeshes", b"numFrames",
    b"numAnimatedComponents", b"frameRate", b"numCuts", b"MD5Version", b"MD5Version 10", b"MD5Version 6",
    b"commandline", b"shader", b"bone", b"numbones", b"nummeshes", b"channel", b"numchannels", b"keys",
    b"range", b"model", b"anim", b"inherit", b"offset", b"name", b"bindpos", b"bindmat", b"parent",
    b"attribute", b"x.md5mesh", b"y.md5anim", b"models/gen1/gen1.md5mesh", b"md5lint:",
]


# ======================================================================================== configs
@lru_cache(maxsize=1)
def _catalogue():
    from rules import registry

    rules = registry.all_rules()
    selectors = ["ALL", "all", "MD", "md4"] + [f"MD{d}" for d in range(10)] + \
        sorted({r.code[:4] for r in rules}) + [r.code for r in rules] + [r.name for r in rules]
    options = {}
    for r in rules:
        fields = getattr(r.options, "model_fields", {})
        if fields:
            options[r.name] = {name: f.annotation for name, f in fields.items()}
    return selectors, options, [r.name for r in rules], [r.code for r in rules]


_FLOATS = (0.0, 1e-300, 1e-12, 0.001, 0.5, 1.0, 2.0, 1e6, 1e300, 1.7976931348623157e308, float("inf"))
_INTS = (1, 2, 3, 4, 8, 64, 2 ** 31, 2 ** 63 - 1, 2 ** 64, 10 ** 30)

SUPPRESSION_SELECTORS = ["ALL", "all", "MD", "MD4", "MD40", "MD999", "MD4000", "nope", "", " ", "é",
                         "x" * 300, "MD4*", "*", "md403", "ignore", "[", "a"]


def random_config(rng: random.Random) -> dict:
    selectors, options, _, _ = _catalogue()
    if rng.random() < 0.45:
        return {}
    cfg: dict = {}
    if rng.random() < 0.5:
        cfg["select"] = rng.sample(selectors, rng.randint(1, 6)) if rng.random() < 0.7 else ["ALL"]
    if rng.random() < 0.3:
        cfg["extend_select"] = rng.sample(selectors, rng.randint(1, 3))
    if rng.random() < 0.4:
        cfg["ignore"] = rng.sample(selectors, rng.randint(1, 4))
    if rng.random() < 0.4:
        cfg["severity"] = {rng.choice(selectors): rng.choice(LEVELS) for _ in range(rng.randint(1, 4))}
    if rng.random() < 0.6:
        opts = {}
        for name in rng.sample(sorted(options), rng.randint(1, len(options))):
            vals = {}
            for f, ann in options[name].items():
                if ann is bool:
                    vals[f] = rng.random() < 0.7
                elif ann is int:
                    vals[f] = rng.choice(_INTS)
                else:
                    vals[f] = rng.choice(_FLOATS)
            opts[name] = vals
        cfg["options"] = opts
    return cfg


def random_plan(rng: random.Random, paths: list[str]) -> dict:
    selectors, _, _, _ = _catalogue()
    plan: dict = {}
    r = rng.random()
    if r < 0.3:
        plan["cap"] = rng.choice((1, 2, 5, 50, 10_000))
    if rng.random() < 0.1:
        plan["inline_suppressions"] = False
    if rng.random() < 0.15:
        pats = ["*.md5mesh", "*.md5anim", "*.def", "*", "models/**", "[", "**/*_idle.*", "./x",
                rng.choice(paths) if paths else "x"]
        plan["per_file_ignores"] = [[rng.choice(pats), rng.sample(selectors, rng.randint(1, 3))]
                                    for _ in range(rng.randint(1, 3))]
    if rng.random() < 0.2:
        plan["fail_on"] = rng.choice(("error", "warning", "info", "never"))
    if rng.random() < 0.08:
        plan["baseline"] = rng.choice(("half", "all", "garbage"))
    if rng.random() < 0.1:
        globs = ["*.md5anim", "*", "**/*", "models/*/*_idle.md5anim", "[", "nope/*.md5anim"]
        meshes = [p for p in paths if p.lower().endswith(".md5mesh")] + ["*.md5mesh", "x.md5mesh", ""]
        plan["pairs"] = [[rng.choice(meshes), rng.sample(globs, rng.randint(1, 2))] for _ in range(rng.randint(1, 2))]
    return plan


# =========================================================================================== cases
@dataclass
class FileCase:
    path: str
    data: bytes
    kind: str | None = None


@dataclass
class Case:
    seed: int
    index: int
    seed_name: str
    files: list[FileCase]
    config: dict = field(default_factory=dict)
    plan: dict = field(default_factory=dict)
    mesh: str | None = None
    ops: list[str] = field(default_factory=list)

    def size(self) -> int:
        return sum(len(f.data) for f in self.files)

    def to_json(self) -> dict:
        return {"seed": self.seed, "index": self.index, "seed_name": self.seed_name,
                "config": self.config, "plan": self.plan, "mesh": self.mesh, "ops": self.ops,
                "files": [{"path": f.path, "kind": f.kind, "bytes": len(f.data)} for f in self.files]}


class Mutator:
    """The mutation operators; each takes a FileCase (and the group) and edits it in place."""

    def __init__(self, rng: random.Random, huge: bool = True):
        self.rng = rng
        self.huge = huge

    # ---------------------------------------------------------------------------- numbers
    def number(self, f: FileCase) -> str:
        toks = tokenize(f.data)
        fields = number_fields(f.data, toks)
        if not fields:
            return self.token_insert(f)
        label = self.rng.choice(sorted(fields))
        t = toks[self.rng.choice(fields[label])]
        old = f.data[t.start:t.end]
        new = attack_number(self.rng, old, self.huge)
        f.data = f.data[:t.start] + new + f.data[t.end:]
        return f"number {label} {old[:20]!r}->{new[:24]!r}{'...' if len(new) > 24 else ''}"

    def every_count(self, f: FileCase) -> str:
        """All header counts and all integers of one field at once (one attack value)."""
        toks = tokenize(f.data)
        fields = number_fields(f.data, toks)
        if not fields:
            return self.token_insert(f)
        label = self.rng.choice(sorted(fields))
        new = attack_number(self.rng, b"1", self.huge)
        data = f.data
        for i in sorted(fields[label], reverse=True):
            t = toks[i]
            data = data[:t.start] + new + data[t.end:]
        f.data = data
        return f"field {label} all->{new[:24]!r}"

    # ----------------------------------------------------------------------------- tokens
    def _tok(self, f: FileCase, toks=None):
        toks = toks if toks is not None else tokenize(f.data)
        return (toks, self.rng.randrange(len(toks))) if toks else (toks, None)

    def token_delete(self, f):
        toks, i = self._tok(f)
        if i is None:
            return self.token_insert(f)
        t = toks[i]
        f.data = f.data[:t.start] + f.data[t.end:]
        return f"delete token {i}"

    def token_duplicate(self, f):
        toks, i = self._tok(f)
        if i is None:
            return self.token_insert(f)
        t = toks[i]
        n = self.rng.choice((1, 1, 2, 5))
        f.data = f.data[:t.end] + (b" " + f.data[t.start:t.end]) * n + f.data[t.end:]
        return f"duplicate token {i} x{n}"

    def token_swap(self, f):
        toks = tokenize(f.data)
        if len(toks) < 2:
            return self.token_insert(f)
        i = self.rng.randrange(len(toks) - 1)
        j = i + 1 if self.rng.random() < 0.6 else self.rng.randrange(i + 1, len(toks))
        a, b = toks[i], toks[j]
        d = f.data
        f.data = d[:a.start] + d[b.start:b.end] + d[a.end:b.start] + d[a.start:a.end] + d[b.end:]
        return f"swap tokens {i} {j}"

    def token_glue(self, f):
        toks = tokenize(f.data)
        if len(toks) < 2:
            return self.token_insert(f)
        i = self.rng.randrange(len(toks) - 1)
        a, b = toks[i], toks[i + 1]
        f.data = f.data[:a.end] + f.data[b.start:]
        return f"glue tokens {i}"

    def token_split(self, f):
        toks, i = self._tok(f)
        if i is None or toks[i].end - toks[i].start < 2:
            return self.token_insert(f)
        t = toks[i]
        k = self.rng.randrange(t.start + 1, t.end)
        f.data = f.data[:k] + self.rng.choice((b" ", b"\n", b"\x00", b"/**/", b"\xff")) + f.data[k:]
        return f"split token {i}"

    def token_case(self, f):
        toks = [t for t in tokenize(f.data) if t.kind == "name"]
        if not toks:
            return self.token_insert(f)
        t = self.rng.choice(toks)
        w = f.data[t.start:t.end]
        new = self.rng.choice((w.upper(), w.lower(), w.swapcase(), w.capitalize(), w[:1].lower() + w[1:]))
        f.data = f.data[:t.start] + new + f.data[t.end:]
        return f"case {w[:20]!r}->{new[:20]!r}"

    def token_replace(self, f):
        toks, i = self._tok(f)
        if i is None:
            return self.token_insert(f)
        t = toks[i]
        new = self.rng.choice(INSERT_TOKENS + (ATTACK if self.huge else ATTACK_SMALL)[:20])
        f.data = f.data[:t.start] + new + f.data[t.end:]
        return f"replace token {i} -> {new[:20]!r}"

    def token_insert(self, f):
        toks = tokenize(f.data)
        pos = self.rng.choice([t.start for t in toks] + [t.end for t in toks] + [0, len(f.data)])
        new = self.rng.choice(INSERT_TOKENS)
        sep = self.rng.choice((b" ", b" ", b"", b"\n"))
        f.data = f.data[:pos] + sep + new + sep + f.data[pos:]
        return f"insert {new[:20]!r} at {pos}"

    # ------------------------------------------------------------------------------ bytes
    def byte_flip(self, f):
        if not f.data:
            return self.token_insert(f)
        i = self.rng.randrange(len(f.data))
        b = bytearray(f.data)
        b[i] ^= 1 << self.rng.randrange(8)
        f.data = bytes(b)
        return f"flip byte {i}"

    def byte_insert(self, f):
        i = self.rng.randint(0, len(f.data))
        new = bytes(self.rng.randrange(256) for _ in range(self.rng.randint(1, 4)))
        f.data = f.data[:i] + new + f.data[i:]
        return f"insert bytes at {i}"

    def byte_delete(self, f):
        if not f.data:
            return self.token_insert(f)
        i = self.rng.randrange(len(f.data))
        n = self.rng.choice((1, 2, 8, 40, 200))
        f.data = f.data[:i] + f.data[i + n:]
        return f"delete bytes {i}+{n}"

    def byte_duplicate(self, f):
        if not f.data:
            return self.token_insert(f)
        i = self.rng.randrange(len(f.data))
        n = self.rng.choice((1, 8, 40, 200))
        f.data = f.data[:i] + f.data[i:i + n] + f.data[i:]
        return f"duplicate bytes {i}+{n}"

    def truncate(self, f):
        if self.rng.random() < 0.5:
            toks = tokenize(f.data)
            cut = self.rng.choice([t.end for t in toks] + [t.start for t in toks]) if toks else 0
        else:
            cut = self.rng.randint(0, len(f.data))
        f.data = f.data[:cut]
        return f"truncate at {cut}"

    # -------------------------------------------------------------------------- structure
    def _block(self, f):
        bl = blocks(f.data, tokenize(f.data))
        return (bl, self.rng.choice(bl)) if bl else (bl, None)

    def block_duplicate(self, f):
        bl, b = self._block(f)
        if b is None:
            return self.line_duplicate(f)
        n = self.rng.choice((1, 1, 2, 3, 10))
        s, e = b
        f.data = f.data[:e] + f.data[s:e] * n + f.data[e:]
        return f"duplicate block {s}:{e} x{n}"

    def block_remove(self, f):
        bl, b = self._block(f)
        if b is None:
            return self.line_delete(f)
        s, e = b
        f.data = f.data[:s] + f.data[e:]
        return f"remove block {s}:{e}"

    def block_empty(self, f):
        toks = tokenize(f.data)
        bl = blocks(f.data, toks)
        if not bl:
            return self.line_delete(f)
        s, e = self.rng.choice(bl)
        o = f.data.find(b"{", s, e)
        c = f.data.rfind(b"}", s, e)
        if o < 0 or c < o:
            return self.line_delete(f)
        f.data = f.data[:o + 1] + self.rng.choice((b" ", b"", b"\n")) + f.data[c:]
        return f"empty block {s}:{e}"

    def block_swap(self, f):
        bl = blocks(f.data, tokenize(f.data))
        disjoint = [(a, b) for a in bl for b in bl if a[1] <= b[0]]
        if not disjoint:
            return self.block_duplicate(f)
        (s1, e1), (s2, e2) = self.rng.choice(disjoint)
        d = f.data
        f.data = d[:s1] + d[s2:e2] + d[e1:s2] + d[s1:e1] + d[e2:]
        return f"swap blocks {s1} {s2}"

    def block_move(self, f):
        bl, b = self._block(f)
        if b is None:
            return self.line_swap(f)
        s, e = b
        chunk = f.data[s:e]
        rest = f.data[:s] + f.data[e:]
        where = self.rng.choice((0, len(rest), self.rng.randint(0, len(rest))))
        f.data = rest[:where] + chunk + rest[where:]
        return f"move block {s}:{e} to {where}"

    def block_nest(self, f):
        bl = blocks(f.data, tokenize(f.data))
        if len(bl) < 1:
            return self.brace(f)
        s, e = self.rng.choice(bl)
        ts, te = self.rng.choice(bl)
        inner = f.data.find(b"{", ts, te)
        if inner < 0:
            return self.brace(f)
        f.data = f.data[:inner + 1] + b"\n" + f.data[s:e] + f.data[inner + 1:]
        return f"nest block {s}:{e} into {ts}"

    def brace(self, f):
        toks = [t for t in tokenize(f.data) if t.kind == "punct" and f.data[t.start:t.end] in b"{}()"]
        if toks and self.rng.random() < 0.5:
            t = self.rng.choice(toks)
            f.data = f.data[:t.start] + f.data[t.end:]
            return f"remove brace at {t.start}"
        i = self.rng.randint(0, len(f.data))
        n = self.rng.choice((1, 2, 50))
        new = self.rng.choice((b"{", b"}", b"(", b")", b"{ }")) * n
        f.data = f.data[:i] + new + f.data[i:]
        return f"insert {new[:8]!r}x at {i}"

    def line_duplicate(self, f):
        ls = lines(f.data)
        if not ls:
            return self.token_insert(f)
        s, e = self.rng.choice(ls)
        n = self.rng.choice((1, 1, 2, 5, 30))
        f.data = f.data[:e] + f.data[s:e] * n + f.data[e:]
        return f"duplicate line {s} x{n}"

    def line_delete(self, f):
        ls = lines(f.data)
        if not ls:
            return self.token_insert(f)
        s, e = self.rng.choice(ls)
        f.data = f.data[:s] + f.data[e:]
        return f"delete line {s}"

    def line_swap(self, f):
        ls = lines(f.data)
        if len(ls) < 2:
            return self.token_insert(f)
        i, j = sorted(self.rng.sample(range(len(ls)), 2))
        (s1, e1), (s2, e2) = ls[i], ls[j]
        d = f.data
        f.data = d[:s1] + d[s2:e2] + d[e1:s2] + d[s1:e1] + d[e2:]
        return f"swap lines {i} {j}"

    def line_shuffle(self, f):
        ls = lines(f.data)
        if len(ls) < 3:
            return self.line_swap(f)
        i = self.rng.randrange(len(ls) - 2)
        j = min(len(ls), i + self.rng.randint(2, 12))
        part = [f.data[s:e] for s, e in ls[i:j]]
        if part and not part[-1].endswith(b"\n"):
            part[-1] += b"\n"
        self.rng.shuffle(part)
        f.data = f.data[:ls[i][0]] + b"".join(part) + f.data[ls[j - 1][1]:]
        return f"shuffle lines {i}:{j}"

    def line_endings(self, f):
        choice = self.rng.randrange(4)
        if choice == 0:
            f.data = f.data.replace(b"\r\n", b"\n").replace(b"\n", b"\r\n")
        elif choice == 1:
            f.data = f.data.replace(b"\r\n", b"\n").replace(b"\n", b"\r")
        elif choice == 2:
            f.data = f.data.replace(b"\t", b" ").replace(b"\n", b" ")
        else:
            f.data = b"\xef\xbb\xbf" + f.data
        return f"line endings {choice}"

    # ----------------------------------------------------------------------- suppressions
    def suppression(self, f):
        selectors, _, names, codes = _catalogue()
        pool = SUPPRESSION_SELECTORS + names + codes + selectors[:20]
        n = self.rng.choice((1, 1, 2, 5))
        sel = self.rng.choice((b",", b", ", b" ", b",,")).join(
            self.rng.choice(pool).encode() for _ in range(n))
        what = self.rng.choice((b"ignore", b"ignore-file", b"ignore", b"IGNORE", b"ignore-next"))
        forms = [b"// md5lint: %s[%s] -- fuzz" % (what, sel), b"//md5lint:%s[%s]" % (what, sel),
                 b"// md5lint: %s[%s" % (what, sel), b"// md5lint: %s[]" % what,
                 b'"// md5lint: %s[%s]"' % (what, sel), b"/* // md5lint: %s[%s] */" % (what, sel),
                 b"// md5lint: %s[%s] // md5lint: ignore[ALL]" % (what, sel)]
        text = self.rng.choice(forms)
        ls = lines(f.data)
        if ls and self.rng.random() < 0.4:
            s, e = self.rng.choice(ls)       # at the end of an existing line
            e2 = e - 1 if f.data[e - 1:e] == b"\n" else e
            f.data = f.data[:e2] + b" " + text + f.data[e2:]
        else:
            pos = self.rng.choice([s for s, _ in ls] + [len(f.data)]) if ls else 0
            f.data = f.data[:pos] + text + b"\n" + f.data[pos:]
        reps = self.rng.choice((1, 1, 1, 3, 20))
        if reps > 1:
            f.data = (text + b"\n") * reps + f.data
        return f"suppression {text[:60]!r} x{reps}"

    # ---------------------------------------------------------------------------- .def
    def def_decl(self, f, group):
        others = [g.path for g in group if g is not f] or ["models/x/x.md5mesh"]
        p = self.rng.choice(others)
        variant = self.rng.randrange(6)
        alias = self.rng.choice((b"idle", b"x", b"7", b"a1", b"walk", b'"quoted alias"', b"{"))
        path = p.encode()
        if variant == 1:
            path = path.upper().replace(b"/", b"\\")
        elif variant == 2:
            path = path.rsplit(b"/", 1)[-1]
        elif variant == 3:
            path = b"../" + path
        decl = self.rng.choice((
            b"model fuzz%d {\n\tmesh %s\n\tanim %s %s\n}\n" % (self.rng.randrange(99), path, alias, path),
            b'model "fz" {\n\tmesh "%s"\n\tanim %s "%s", "%s" {\n\t\tframe 1 x\n\t}\n}\n' % (path, alias, path, path),
            b"model m { inherit m mesh %s anim %s %s anim %s }\n" % (path, alias, path, alias),
            b"model { mesh %s }\n" % path, b"model m {\n\tanim idle %s,\n}\n" % path,
            b"model m {\n\tchannel torso ( a b\n\tmesh %s\n}\n" % path,
        ))
        pos = self.rng.choice((0, len(f.data), self.rng.randint(0, len(f.data))))
        f.data = f.data[:pos] + decl + f.data[pos:]
        return f"def decl {variant}"


FILE_OPS = [
    ("number", 22), ("every_count", 3), ("token_delete", 5), ("token_duplicate", 3), ("token_swap", 3),
    ("token_glue", 3), ("token_split", 2), ("token_case", 3), ("token_replace", 4), ("token_insert", 6),
    ("byte_flip", 3), ("byte_insert", 2), ("byte_delete", 2), ("byte_duplicate", 2), ("truncate", 4),
    ("block_duplicate", 4), ("block_remove", 3), ("block_empty", 3), ("block_swap", 2), ("block_move", 2),
    ("block_nest", 1), ("brace", 3), ("line_duplicate", 3), ("line_delete", 3), ("line_swap", 2),
    ("line_shuffle", 1), ("line_endings", 1), ("suppression", 6),
]
_OP_NAMES = [n for n, _ in FILE_OPS]
_OP_WEIGHTS = [w for _, w in FILE_OPS]


def _group_op(rng: random.Random, m: Mutator, case: Case) -> str:
    files = case.files
    r = rng.randrange(9)
    if r == 0 and len(files) >= 2:
        a, b = rng.sample(files, 2)
        a.data, b.data = b.data, a.data
        return f"swap data {a.path} {b.path}"
    if r == 1 and files:
        a = rng.choice(files)
        b = rng.choice(files)
        a.data = a.data + rng.choice((b"\n", b"")) + b.data
        return f"concat {a.path}+{b.path}"
    if r == 2 and len(files) >= 2:
        a, b = rng.sample(files, 2)
        bl = blocks(b.data, tokenize(b.data))
        if bl:
            s, e = rng.choice(bl)
            pos = rng.choice([s for s, _ in lines(a.data)] + [len(a.data)])
            a.data = a.data[:pos] + b.data[s:e] + a.data[pos:]
            return f"transplant block {b.path}->{a.path}"
    if r == 3 and files:
        a = rng.choice(files)
        if rng.random() < 0.3:       # names an uploader may send
            ext = a.path.rsplit(".", 1)[-1] if "." in a.path else "md5mesh"
            a.path = rng.choice(("", ".", "/", "..", f".{ext}", f"a\x00b.{ext}", f"\u00fc\u00df/\u00e9.{ext}",
                                 "x" * 300 + f".{ext}", f"models\\gen\\x.{ext}", f"C:\\x.{ext}", f"../../x.{ext}",
                                 f"/abs/x.{ext}", f"a b/c d.{ext}", f"x.{ext}.{ext}", f"[x]*?.{ext}"))
            return f"rename -> {a.path!r}"
        stem, dot, ext = a.path.rpartition(".")
        new_ext = rng.choice(("md5mesh", "md5anim", "md5camera", "def", "MD5MESH", "Md5Anim", "txt", ""))
        a.path = (stem or a.path) + ("." + new_ext if new_ext else "")
        return f"rename -> {a.path}"
    if r == 4 and files:
        a = rng.choice(files)
        a.kind = rng.choice(KINDS + (None,))
        return f"force kind {a.path} {a.kind}"
    if r == 5 and files:
        a = rng.choice(files)
        folder = a.path.rsplit("/", 1)[0] if "/" in a.path else ""
        new = FileCase(f"{folder}/extra{len(files)}{rng.choice(('.md5mesh', '.md5anim', '.def'))}".lstrip("/"),
                       rng.choice((a.data, b"", a.data[: len(a.data) // 2])))
        files.append(new)
        return f"add file {new.path}"
    if r == 6 and files:
        meshes = [f.path for f in files if f.path.lower().endswith(".md5mesh")]
        case.mesh = rng.choice(meshes + [files[0].path, "nope.md5mesh", ""]) if meshes else rng.choice(
            [files[0].path, "nope.md5mesh"])
        return f"explicit mesh {case.mesh!r}"
    if r == 7:
        defs = [f for f in files if f.path.endswith(".def")]
        if defs:
            return m.def_decl(rng.choice(defs), files)
        if files and rng.random() < 0.5:
            d = FileCase("def/fuzz.def", b"")
            m.def_decl(d, files)
            files.append(d)
            return "add .def"
    if r == 8 and len(files) >= 2:
        a, b = rng.sample(files, 2)
        a.path = b.path
        return f"same path {a.path}"
    return _file_op(rng, m, case)


def _file_op(rng: random.Random, m: Mutator, case: Case) -> str:
    if not case.files:
        case.files.append(FileCase("empty.md5mesh", b""))
    f = rng.choice(case.files)
    if f.path.endswith(".def") and rng.random() < 0.25:
        return f"{f.path}: " + m.def_decl(f, case.files)
    name = rng.choices(_OP_NAMES, _OP_WEIGHTS)[0]
    before = f.data
    desc = getattr(m, name)(f)
    if len(f.data) > MAX_FILE:
        f.data = before
        return f"{f.path}: {desc} (undone: too big)"
    return f"{f.path}: {desc}"


def make_case(seed: int, index: int, pool: tuple[Seed, ...], huge: bool = True) -> Case:
    """Case ``index`` of the campaign of ``seed``: a function of (seed, index, pool, huge) only."""
    rng = random.Random(f"md5lint-fuzz:{seed}:{index}")
    families: dict[str, list[Seed]] = {}
    for s in pool:
        families.setdefault(s.family, []).append(s)
    weights = {"generated": 5, "handwritten": 1, "fixture": 2, "corpus": 2}
    fam = rng.choices(sorted(families), [weights.get(k, 1) for k in sorted(families)])[0]
    s = rng.choice(families[fam])
    case = Case(seed, index, s.name, [FileCase(f.path, f.data, f.kind) for f in s.files])
    m = Mutator(rng, huge)
    n_ops = 0 if rng.random() < 0.02 else min(12, 1 + int(rng.expovariate(0.5)))
    for _ in range(n_ops):
        op = _group_op(rng, m, case) if rng.random() < 0.15 else _file_op(rng, m, case)
        case.ops.append(op)
    case.config = random_config(rng)
    case.plan = random_plan(rng, [f.path for f in case.files])
    return case


# ========================================================================================= running
class FuzzTimeout(BaseException):
    """Raised by SIGALRM inside a slow check (a BaseException, so no ``except Exception`` eats it)."""


@dataclass
class Failure:
    kind: str                  # crash | md902 | timeout
    signature: str
    exc_type: str
    message: str
    where: str                 # innermost repository frame, "path:line (function)"
    tb: str
    rule: str | None = None
    stage: str = ""


def _repo_frame(tb_list) -> str:
    best = None
    for fr in tb_list:
        p = Path(fr.filename)
        try:
            rel = p.resolve().relative_to(REPO)
        except ValueError:
            continue
        if rel.parts and rel.parts[0] in (".venv", "tests"):
            continue
        best = f"{rel.as_posix()}:{fr.lineno if fr.lineno is not None else '?'} ({fr.name})"
    if best is None and tb_list:
        fr = tb_list[-1]
        best = f"{fr.filename}:{fr.lineno} ({fr.name})"
    return best or "?"


def _short(msg: str, n: int = 160) -> str:
    msg = " ".join(str(msg).split())
    return msg if len(msg) <= n else msg[:n - 3] + "..."


class _Capture:
    """Wraps rules.engine.internal_error to record each rule exception with its traceback."""

    def __init__(self):
        self.events: list[tuple[str, BaseException, list]] = []
        self._orig = None

    def __enter__(self):
        from rules import engine
        self._orig = getattr(engine, "internal_error", None)
        orig = self._orig
        if orig is None:        # renamed: run_case still finds MD902 in the reports (without a traceback)
            return self

        def hook(what, e, *args, **kwargs):
            self.events.append((what, e, traceback.extract_tb(e.__traceback__)))
            return orig(what, e, *args, **kwargs)
        engine.internal_error = hook
        return self

    def __exit__(self, *exc):
        if self._orig is not None:
            from rules import engine
            engine.internal_error = self._orig
        return False


_RC_CACHE: dict[str, object] = {}


def _resolved(config: dict):
    from rules.config import LintConfig
    from rules.engine import ConfigError, resolve

    key = json.dumps(config, sort_keys=True, default=str)
    if key not in _RC_CACHE:
        try:
            _RC_CACHE[key] = resolve(LintConfig(**config))
        except (ConfigError, ValueError):      # pydantic ValidationError is a ValueError
            _RC_CACHE[key] = None
        if len(_RC_CACHE) > 512:
            _RC_CACHE.pop(next(iter(_RC_CACHE)))
    return _RC_CACHE[key]


def build_plan(case: Case, inputs):
    """(Plan, config_rejected). A rejected configuration (ConfigError: the CLI/REST answer with an
    error before checking) falls back to the default one."""
    from app.baseline import Baseline
    from app.plan import Plan

    rc = _resolved(case.config)
    rejected = rc is None
    if rc is None:
        rc = _resolved({})
    known = {f.name for f in dataclasses.fields(Plan)}
    p = {k: v for k, v in case.plan.items() if k in known or k == "baseline"}   # the Plan may evolve
    baseline = p.pop("baseline", None)
    pfi = tuple((pat, tuple(sels)) for pat, sels in p.pop("per_file_ignores", ()))
    if "pairs" in p:
        p["pairs"] = tuple((m, tuple(g)) for m, g in p["pairs"])
    plan = Plan(rc=rc, disk=False, per_file_ignores=pfi, **p)
    if baseline:
        from app.pipeline import check
        entries: dict = {}
        if baseline == "garbage":
            entries = {f.path: {("nope", "x"): 3, ("unexpected-token", ""): 2 ** 40} for f in inputs}
        else:
            for fr in check(plan, inputs, case.mesh):
                ds = fr.diagnostics if baseline == "all" else fr.diagnostics[::2]
                per = entries.setdefault(fr.path, {})
                for d in ds:
                    per[(d.rule, d.path)] = per.get((d.rule, d.path), 0) + 1
        plan = Plan(rc=rc, disk=False, per_file_ignores=pfi, baseline=Baseline(Path.cwd(), entries), **p)
    return plan, rejected


def _alarm_ok() -> bool:
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


def _on_alarm(signum, frame):
    raise FuzzTimeout()


def run_case(case: Case, timeout: float | None = 5.0) -> tuple[list[Failure], float, bool]:
    """Run one case through the whole pipeline: (failures, seconds, config rejected)."""
    from app.pipeline import InputFile, check, crashed, make_report, verdict

    inputs = [InputFile(f.path, f.data, f.kind) for f in case.files]
    failures: list[Failure] = []
    use_alarm = bool(timeout) and _alarm_ok()
    old = signal.signal(signal.SIGALRM, _on_alarm) if use_alarm else None
    stage = "plan"
    rejected = False
    t0 = time.perf_counter()
    with _Capture() as cap, warnings.catch_warnings():
        warnings.simplefilter("ignore")     # numpy overflow warnings on hostile values are not failures
        try:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, timeout)
            plan, rejected = build_plan(case, inputs)
            stage = "check"
            reports = check(plan, inputs, case.mesh)
            stage = "report"
            make_report(reports).model_dump_json()
            verdict((fr, plan.fail_on) for fr in reports)
            listed = crashed(reports)
            if listed and not cap.events:       # an MD902 the hook did not see (no traceback then)
                for fr in reports:
                    for d in fr.diagnostics:
                        if d.code == "MD902":
                            cap.events.append((d.message.split(" failed", 1)[0].removeprefix("Check "),
                                               RuntimeError(d.message), []))
        except FuzzTimeout:
            tb = traceback.extract_tb(sys.exc_info()[2])
            failures.append(Failure("timeout", f"timeout:{stage}:{_repo_frame(tb)}", "FuzzTimeout",
                                    f"> {timeout} s", _repo_frame(tb), "".join(traceback.format_list(tb[-12:])),
                                    stage=stage))
        except Exception as e:  # noqa: BLE001 - that is what we are looking for
            tb = traceback.extract_tb(e.__traceback__)
            where = _repo_frame(tb)
            failures.append(Failure("crash", f"crash:{type(e).__name__}:{where}", type(e).__name__,
                                    _short(e), where, "".join(traceback.format_exception(e)), stage=stage))
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)
    elapsed = time.perf_counter() - t0
    seen = set()
    for what, e, tb in cap.events:
        where = _repo_frame(tb)
        sig = f"md902:{what}:{type(e).__name__}:{where}"
        if sig in seen:
            continue
        seen.add(sig)
        failures.append(Failure("md902", sig, type(e).__name__, _short(e), where,
                                "".join(traceback.format_exception(type(e), e, e.__traceback__)), rule=what,
                                stage="rule"))
    return failures, elapsed, rejected


# ======================================================================================== minimize
def minimize(case: Case, signature: str, budget: float = 20.0) -> Case:
    """Shrink ``case`` while it still fails with ``signature``: drop files, the configuration,
    then chunks of lines and single tokens of each file (greedy delta debugging, time-bounded)."""
    deadline = time.monotonic() + budget

    def fails(c: Case) -> bool:
        fl, _, _ = run_case(c, timeout=max(1.0, min(10.0, deadline - time.monotonic() + 1)))
        return any(f.signature == signature for f in fl)

    cur = _clone(case)
    if not fails(cur):
        return cur
    # files
    i = 0
    while i < len(cur.files) and len(cur.files) > 1 and time.monotonic() < deadline:
        c = _clone(cur)
        del c.files[i]
        if fails(c):
            cur = c
        else:
            i += 1
    for attr, empty in (("config", {}), ("plan", {}), ("mesh", None)):
        if getattr(cur, attr) != empty and time.monotonic() < deadline:
            c = _clone(cur)
            setattr(c, attr, empty)
            if fails(c):
                cur = c
    for fi in range(len(cur.files)):
        for unit in ("lines", "tokens"):
            n = 2
            while time.monotonic() < deadline:
                data = cur.files[fi].data
                spans = lines(data) if unit == "lines" else [(t.start, t.end) for t in tokenize(data)]
                if len(spans) < 1:
                    break
                n = min(n, len(spans))
                size = max(1, len(spans) // n)
                progressed = False
                for k in range(0, len(spans), size):
                    if time.monotonic() >= deadline:
                        break
                    s = spans[k][0]
                    e = spans[min(len(spans), k + size) - 1][1]
                    c = _clone(cur)
                    c.files[fi].data = data[:s] + (b" " if unit == "tokens" else b"") + data[e:]
                    if fails(c):
                        cur = c
                        progressed = True
                        break
                if progressed:
                    n = max(2, n - 1)
                    continue
                if size == 1:
                    break
                n *= 2
    cur.ops = cur.ops + ["minimized"]
    return cur


def _clone(c: Case) -> Case:
    return Case(c.seed, c.index, c.seed_name, [FileCase(f.path, f.data, f.kind) for f in c.files],
                json.loads(json.dumps(c.config, default=_json_default)), json.loads(json.dumps(c.plan)), c.mesh,
                list(c.ops))


def _json_default(o):
    if isinstance(o, float):
        return repr(o)
    raise TypeError(type(o))


# ======================================================================================= campaigns
@dataclass
class Result:
    seed: int
    tried: int = 0
    seconds: float = 0.0
    rejected_configs: int = 0
    counts: Counter = field(default_factory=Counter)            # signature -> inputs that hit it
    first: dict[str, tuple[Failure, Case]] = field(default_factory=dict)
    saved: dict[str, list[str]] = field(default_factory=dict)
    minimal: dict[str, Case] = field(default_factory=dict)
    slowest: list[tuple[float, int, str, int]] = field(default_factory=list)   # (s, index, seed name, bytes)
    pool_size: int = 0

    def of_kind(self, kind: str) -> list[str]:
        return [s for s in self.counts if self.first[s][0].kind == kind]

    @property
    def crashes(self) -> list[str]:
        return self.of_kind("crash")

    @property
    def md902(self) -> list[str]:
        return self.of_kind("md902")

    @property
    def timeouts(self) -> list[str]:
        return self.of_kind("timeout")

    def md902_by_rule(self) -> Counter:
        c: Counter = Counter()
        for s in self.md902:
            c[self.first[s][0].rule] += self.counts[s]
        return c

    def root_causes(self) -> list[tuple[str, str, int, list[str]]]:
        """(exception type, where, inputs, [rules or 'reader']) grouped over rules: one bug that many
        rules hit is one root cause."""
        groups: dict[tuple[str, str], list] = {}
        for s, n in self.counts.items():
            f = self.first[s][0]
            g = groups.setdefault((f.exc_type, f.where), [0, []])
            g[0] += n
            g[1].append(f.rule or f.kind)
        return sorted(((t, w, n, sorted(set(r))) for (t, w), (n, r) in groups.items()), key=lambda x: -x[2])

    def rate(self) -> float:
        return self.tried / self.seconds * 60 if self.seconds else 0.0

    def summary(self, limit: int = 50, tracebacks: bool = False) -> str:
        out = [f"fuzz seed {self.seed}: {self.tried} inputs in {self.seconds:.1f} s ({self.rate():.0f}/min), "
               f"seed pool {self.pool_size}, {self.rejected_configs} configurations rejected (ConfigError)",
               f"  crashes (exceptions escaping pipeline.check): {len(self.crashes)} distinct, "
               f"{sum(self.counts[s] for s in self.crashes)} inputs",
               f"  MD902 internal errors: {len(self.md902)} distinct, {sum(self.counts[s] for s in self.md902)} "
               f"inputs; by rule: {dict(self.md902_by_rule().most_common())}",
               f"  timeouts: {len(self.timeouts)} distinct, {sum(self.counts[s] for s in self.timeouts)} inputs"]
        out.append("  root causes (exception type, innermost repository frame):")
        for t, w, n, who in self.root_causes()[:limit]:
            out.append(f"    {t} at {w}: {n} inputs; {', '.join(who)}")
        for kind in ("crash", "md902", "timeout"):
            sigs = sorted(self.of_kind(kind), key=lambda s: -self.counts[s])
            for s in sigs[:limit]:
                f, c = self.first[s]
                out.append(f"  [{kind}] x{self.counts[s]}  {f.rule + ': ' if f.rule else ''}{f.exc_type}: "
                           f"{f.message}\n      at {f.where}; first: case {c.index} from {c.seed_name} "
                           f"({c.size()} bytes; ops: {'; '.join(c.ops)[:300]})")
                if s in self.minimal:
                    m = self.minimal[s]
                    out.append("      minimal: " + " + ".join(
                        f"{x.path}={x.data[:300]!r}{'...' if len(x.data) > 300 else ''}" for x in m.files)
                        + (f" config={m.config}" if m.config else "") + (f" plan={m.plan}" if m.plan else ""))
                if s in self.saved:
                    out.append(f"      saved: {self.saved[s][0]}")
                if tracebacks:
                    out.append("      " + f.tb.strip().replace("\n", "\n      "))
            if len(sigs) > limit:
                out.append(f"  ... {len(sigs) - limit} more {kind} signatures")
        if self.slowest:
            out.append("  slowest inputs: " + ", ".join(f"{s:.2f} s (case {i}, {n}, {b} B)"
                                                         for s, i, n, b in self.slowest[:5]))
        return "\n".join(out)


def _slug(sig: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", sig)[:120].strip("_")


def save_case(case: Case, folder: Path, failure: Failure | None = None) -> Path:
    """Write the case's files (under their own relative paths, so pairs stay pairs), case.json and
    the traceback. ``load_case`` reads it back."""
    folder.mkdir(parents=True, exist_ok=True)
    meta = case.to_json()
    for k, f in enumerate(case.files):
        rel = f.path.lstrip("/").replace("..", "__") or f"file{k}"
        name = f"files/{k}/{rel}"
        p = folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(f.data)
        meta["files"][k]["saved_as"] = name
    if failure is not None:
        meta["failure"] = {"kind": failure.kind, "signature": failure.signature, "rule": failure.rule,
                           "exception": failure.exc_type, "message": failure.message, "where": failure.where}
        (folder / "traceback.txt").write_text(failure.tb)
    (folder / "case.json").write_text(json.dumps(meta, indent=1, default=_json_default))
    return folder


def load_case(folder: Path) -> Case:
    meta = json.loads((Path(folder) / "case.json").read_text())
    files = [FileCase(f["path"], (Path(folder) / f["saved_as"]).read_bytes(), f["kind"]) for f in meta["files"]]

    def floats(o):
        if isinstance(o, dict):
            return {k: floats(v) for k, v in o.items()}
        if isinstance(o, list):
            return [floats(v) for v in o]
        if isinstance(o, str) and o in ("inf", "-inf", "nan"):
            return float(o)
        return o
    return Case(meta["seed"], meta["index"], meta["seed_name"], files, floats(meta["config"]), meta["plan"],
                meta["mesh"], meta["ops"])


def campaign(seconds: float, seed: int = 0, *, corpus: Path | str | None = DEFAULT_CORPUS,
             out: Path | None = None, keep: int = 3, timeout: float = 5.0, minimize_budget: float = 0.0,
             max_cases: int | None = None, progress=None, progress_every: float = 15.0,
             huge: bool = True) -> Result:
    """Fuzz for ``seconds`` (or ``max_cases`` inputs). ``out``: save up to ``keep`` inputs per
    failure signature there. ``minimize_budget`` > 0: shrink the first input of each signature
    (seconds per signature, after the campaign). ``progress(result)`` is called now and then.
    ``huge=False`` leaves out the numbers beyond int64/float64 range (to get past their crashes)."""
    pool = seed_pool(str(corpus) if corpus else None)
    res = Result(seed=seed, pool_size=len(pool))
    t0 = time.perf_counter()
    next_progress = t0 + progress_every
    i = 0
    slow: list = []
    while True:
        now = time.perf_counter()
        if (max_cases is not None and i >= max_cases) or (max_cases is None and now - t0 >= seconds):
            break
        case = make_case(seed, i, pool, huge)
        failures, elapsed, rejected = run_case(case, timeout)
        res.rejected_configs += rejected
        slow.append((elapsed, i, case.seed_name, case.size()))
        if len(slow) > 64:
            slow.sort(reverse=True)
            del slow[16:]
        for f in failures:
            res.counts[f.signature] += 1
            if f.signature not in res.first:
                res.first[f.signature] = (f, case)
            if out is not None and len(res.saved.get(f.signature, ())) < keep:
                d = save_case(case, Path(out) / _slug(f.signature) / f"case{i}", f)
                res.saved.setdefault(f.signature, []).append(str(d))
        i += 1
        res.tried = i
        if progress is not None and time.perf_counter() >= next_progress:
            res.seconds = time.perf_counter() - t0
            progress(res)
            next_progress += progress_every
    res.seconds = time.perf_counter() - t0
    slow.sort(reverse=True)
    res.slowest = slow[:16]
    if minimize_budget > 0:
        for sig, (f, c) in list(res.first.items()):
            m = minimize(c, sig, minimize_budget)
            res.minimal[sig] = m
            if out is not None:
                save_case(m, Path(out) / _slug(sig) / "minimal", f)
    return res
