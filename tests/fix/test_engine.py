"""app/fix.py itself: its rounds report exactly what ``pipeline.check`` reports (they keep what did not
change between rounds, so this is checked), the per-file cap does not hide fixes, a fix that breaks a
file is undone, a fix that raises loses only itself, overlapping fixes wait for the next round, and
``write_atomic``'s guarantees."""
from __future__ import annotations

import os
import stat
from dataclasses import replace

import pytest

from app import fix
from app.baseline import Baseline
from app.fix import Selection, fix_group
from rules.base import Edit, Fix
from tests.fix.conftest import MUTANTS, small_mesh, small_pair
from tests.helpers import InputFile, Plan, check, resolve
from rules.config import LintConfig

BY = {m.name: m for m in MUTANTS}
NOTHING = Selection(fixable=())


def _dump(reports):
    return [fr.model_dump() for fr in reports]


def _group(seed: int = 1):
    """A mesh with fixable and unfixable findings, a suppression comment, and two anims (one of another
    rig) of it."""
    mesh, anim = small_pair(seed, verts=120)
    other = anim.data.replace(b'"spine1"', b'"spine_one"')
    m = BY["numverts-high"].plant(BY["unused-weight"].plant(mesh.data))
    m = m.replace(b"\tweight 0 ", b"\tweight 0 ", 1).replace(b"numJoints", b"// md5lint: ignore[MD999]\nnumJoints", 1)
    a = BY["shrunk-bounds"].plant(BY["frame-misnumbered"].plant(anim.data))
    return [InputFile("m/m.md5mesh", m), InputFile("m/m_idle.md5anim", a), InputFile("m/m_walk.md5anim", other)]


PLANS = {
    "default": Plan(rc=resolve(None)),
    "cap": Plan(rc=resolve(None), cap=2),
    "no-suppressions": Plan(rc=resolve(None), inline_suppressions=False),
    "per-file-ignores": Plan(rc=resolve(None), per_file_ignores=(("*_walk.md5anim", ("MD602",)),)),
    "select": Plan(rc=resolve(LintConfig(select=("MD2", "MD6")))),
    "severity": Plan(rc=resolve(LintConfig(severity={"MD604": "error"}))),
}


@pytest.mark.parametrize("name", sorted(PLANS))
def test_without_fixes_the_reports_are_the_pipelines(name):
    files = _group()
    plan = PLANS[name]
    out, reports = fix_group(plan, files, selection=NOTHING)
    assert not any(ff.changed for ff in out)
    assert _dump(reports) == _dump(check(plan, files))


@pytest.mark.parametrize("name", sorted(PLANS))
def test_after_fixing_the_reports_are_the_pipelines_on_the_fixed_files(name):
    files = _group()
    plan = PLANS[name]
    out, reports = fix_group(plan, files, selection=Selection(unsafe=True))
    assert any(ff.changed for ff in out)
    fixed = [InputFile(f.path, ff.data) for f, ff in zip(files, out)]
    assert _dump(reports) == _dump(check(plan, fixed))


def test_with_a_baseline_the_recorded_findings_are_neither_fixed_nor_reported(tmp_path):
    from app import baseline
    files = _group()
    plan = PLANS["default"]
    recorded = check(plan, files[:1], through_baseline=False)
    path = tmp_path / "baseline.json"
    baseline.write(path, recorded)
    planb = replace(plan, baseline=Baseline.load(path))
    out, reports = fix_group(planb, files[:1])
    assert not out[0].changed and not reports[0].diagnostics and reports[0].suppressed
    assert _dump(reports) == _dump(check(planb, files[:1]))


def test_the_per_file_cap_does_not_hide_fixes():
    mesh = small_mesh(3)
    data = mesh.data
    for name in ("numverts-high", "vert-misnumbered", "octal-tri-corner", "octal-small", "numjoints-high"):
        data = BY[name].plant(data)
    plan = Plan(rc=resolve(None), cap=2)
    assert len(check(Plan(rc=resolve(None)), [InputFile("m.md5mesh", data)])[0].diagnostics) == 5
    out, reports = fix_group(plan, [InputFile("m.md5mesh", data)])
    assert out[0].data == mesh.data and out[0].rounds == 1 and sum(out[0].applied.values()) == 5
    assert reports[0].diagnostics == [] and not reports[0].truncated


def test_the_final_reports_get_the_cap():
    mesh = small_mesh(3)
    data = mesh.data
    for k in range(3):
        data = data.replace(b"\tweight %d " % k, b"\tweight %d " % k, 1)
    bad = data.replace(b"numverts 40", b"numverts 41")
    import re
    for k in range(4):   # four weights on joint 99 (MD403, no fix)
        bad = re.sub(rb"(\tweight %d )\d+" % k, rb"\g<1>99", bad, count=1)
    plan = Plan(rc=resolve(None), cap=2)
    out, reports = fix_group(plan, [InputFile("m.md5mesh", bad)])
    assert out[0].applied == {"MD203": 1}
    assert len(reports[0].diagnostics) == 2 and reports[0].truncated and reports[0].omitted == {"error": 2}
    assert _dump(reports) == _dump(check(plan, [InputFile("m.md5mesh", out[0].data)]))


def test_a_fix_that_makes_the_file_unreadable_is_undone(monkeypatch):
    mesh = small_mesh(4)
    planted = BY["numverts-high"].plant(mesh.data)
    real = fix._apply

    def breaking(data, fixes):
        out, taken, failed = real(data, fixes)
        return out.replace(b"numJoints", b"{ numJoints", 1), taken, failed
    monkeypatch.setattr(fix, "_apply", breaking)
    out, reports = fix_group(Plan(rc=resolve(None)), [InputFile("m.md5mesh", planted)])
    ff = out[0]
    assert ff.data == planted and not ff.changed and not ff.applied
    assert ff.errors and "made the file unreadable" in ff.errors[0] and "MD203" in ff.errors[0]
    assert ff.refused
    assert [d.code for d in reports[0].diagnostics] == ["MD203"]


def test_a_fix_that_raises_loses_only_itself():
    boom = Fix("boom", True, lambda: 1 / 0)
    good = Fix("good", True, (Edit(0, 2, b"XY"),))
    data, applied, failed = fix._apply(b"abcdef", [("MD203", boom), ("MD204", good)])
    assert data == b"XYcdef" and [c for c, _ in applied] == ["MD204"]
    assert failed and "MD203" in failed[0] and "ZeroDivisionError" in failed[0]
    outside = Fix("outside", True, (Edit(4, 99, b""),))
    data, applied, failed = fix._apply(b"abcdef", [("MD203", outside)])
    assert data == b"abcdef" and not applied and "outside the file" in failed[0]


def test_overlapping_fixes_wait_for_the_next_round():
    a = Fix("a", True, (Edit(2, 4, b"AA"),))
    b = Fix("b", True, (Edit(3, 5, b"BB"),))
    c = Fix("c", True, (Edit(6, 6, b"+"),))
    d = Fix("d", True, (Edit(6, 6, b"-"),))
    data, applied = fix.apply(b"0123456789", [("MD2", b), ("MD1", a), ("MD3", c), ("MD4", d)])
    assert data == b"01AA45+6789" and applied == {"MD1": 1, "MD3": 1}
    many = [("MD5", Fix(str(k), True, (Edit(k, k + 1, b"x"),))) for k in range(0, 10, 2)]
    data, applied = fix.apply(b"0123456789", many)
    assert data == b"x1x3x5x7x9" and applied == {"MD5": 5}


def test_unsafe_fixes_are_counted_apart():
    _, anim = small_pair(4)
    planted = BY["numframes-low"].plant(BY["frame-misnumbered"].plant(anim.data))
    out, _ = fix_group(Plan(rc=resolve(None)), [InputFile("a.md5anim", planted)], selection=Selection(unsafe=True))
    assert out[0].applied == {"MD210": 1, "MD211": 1} and out[0].unsafe == {"MD210": 1}


def test_unified_diff_bytes():
    assert fix.unified_diff_bytes("x", b"a\n", b"a\n") == b""
    d = fix.unified_diff_bytes("dir/x.md5mesh", b"a\r\nb\r\nc", b"a\r\nB\r\nc")
    assert d.startswith(b"--- a/dir/x.md5mesh\n+++ b/dir/x.md5mesh\n@@ -1,3 +1,3 @@\n")
    assert b" a\r\n-b\r\n+B\r\n c\n\\ No newline at end of file\n" in d
    assert fix.unified_diff("x", b"\xe9t\xc3\xa9\n", b"ete\n").splitlines()[3] == "-\ufffdt\u00e9"


def test_write_atomic_keeps_the_mode_and_refuses_what_changed(tmp_path):
    p = tmp_path / "f.md5mesh"
    p.write_bytes(b"old")
    os.chmod(p, 0o604)
    seen = fix.identity(os.stat(p))
    fix.write_atomic(str(p), b"new", seen)
    assert p.read_bytes() == b"new" and stat.S_IMODE(os.stat(p).st_mode) == 0o604
    with pytest.raises(OSError, match="changed on disk"):
        fix.write_atomic(str(p), b"newer", seen)
    assert p.read_bytes() == b"new" and os.listdir(tmp_path) == ["f.md5mesh"]
    os.unlink(p)
    os.mkfifo(p)
    with pytest.raises(OSError, match="FIFO"):
        fix.write_atomic(str(p), b"x")
    assert stat.S_ISFIFO(os.stat(p).st_mode)


def test_write_roots_and_outside():
    from app.check import CheckRequest, _write_roots
    roots = _write_roots(CheckRequest(paths=["/tmp/a/b.md5mesh", "-"], mesh=None))
    assert roots == [os.path.realpath("/tmp/a")]
    assert fix.outside_roots("/tmp/a/b.md5mesh", roots) is None
    assert "outside the checked folders" in fix.outside_roots("/etc/passwd", roots)
