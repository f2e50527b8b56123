"""The property behind ``--fix`` (issue #12): plant one fixable defect into a valid generated file,
fix it, and get a file md5lint reports exactly as the valid one (nothing), which the reader reads
with every value of the valid file except the ones the fix had to choose (a recomputed bounds side,
the added ``commandline ""``), and whose bytes differ from the mutant only in the fixed tokens; LF
and CRLF. A second fix changes nothing."""
from __future__ import annotations

import pytest

from app.fix import Selection, fix_group
from schemas.reader import read
from tests.fix.conftest import MUTANTS, differing, small_pair, token_changes, values
from tests.helpers import InputFile, Plan, check, resolve

PLAN = Plan(rc=resolve(None))


def _inputs(mutant, crlf: bool, seed: int):
    mesh, anim = small_pair(seed, crlf, verts=120 if mutant.target == "pair" else 40)
    if mutant.target == "md5mesh":
        names, datas = ["m.md5mesh"], [mesh.data]
    elif mutant.target == "md5anim":
        names, datas = ["m_idle.md5anim"], [anim.data]
    else:
        names, datas = ["m.md5mesh", "m_idle.md5anim"], [mesh.data, anim.data]
    planted = list(datas)
    planted[-1] = mutant.plant(datas[-1])
    assert planted[-1] != datas[-1]
    return names, datas, planted


def _dump(reports):
    """The reports, less the byte size (a fix may lengthen or shorten the file)."""
    return [fr.model_dump(exclude={"stats": {"bytes"}}) for fr in reports]


@pytest.mark.parametrize("crlf", [False, True], ids=["lf", "crlf"])
@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.name for m in MUTANTS])
def test_fixing_one_planted_defect_gives_the_valid_file_back(mutant, crlf):
    names, valid, planted = _inputs(mutant, crlf, seed=3)
    valid_in = [InputFile(n, d) for n, d in zip(names, valid)]
    planted_in = [InputFile(n, d) for n, d in zip(names, planted)]
    expected = check(PLAN, valid_in)
    assert all(not fr.diagnostics for fr in expected), "the generated file is not clean"
    found = check(PLAN, planted_in)
    codes = {d.code for fr in found for d in fr.diagnostics}
    assert set(mutant.rules) <= codes, codes
    assert all(d.fix is not None for fr in found for d in fr.diagnostics if d.code in mutant.rules)

    safe, safe_reports = fix_group(PLAN, planted_in, selection=Selection(unsafe=False))
    if mutant.unsafe:        # only --unsafe-fixes repairs it
        assert not safe[-1].changed and {d.code for d in safe_reports[-1].diagnostics} >= set(mutant.rules)
    out, reports = fix_group(PLAN, planted_in, selection=Selection(unsafe=mutant.unsafe))
    assert _dump(reports) == _dump(expected)
    assert all(ff.refused is None and not ff.errors for ff in out)
    fixed = out[-1].data
    for ff, v in zip(out[:-1], valid):             # the mesh of a pair is not touched
        assert ff.data == v and not ff.changed
    assert out[-1].applied and set(out[-1].applied) <= set(mutant.rules)
    nl = b"\r\n" if crlf else b"\n"
    assert fixed.count(b"\n") == (fixed.count(b"\r\n") if crlf else fixed.count(b"\n")), "line endings changed"
    if crlf:
        assert b"\n" not in fixed.replace(b"\r\n", b""), "a bare LF in a CRLF file"
    if mutant.exact:                               # byte for byte the valid file
        assert fixed == valid[-1]
    changes = [] if mutant.exact else token_changes(planted[-1], fixed)
    got, want = values(read(fixed)), values(read(valid[-1]))
    assert differing(got, want) <= set(mutant.fixed)
    if mutant.name.startswith("shrunk-bounds"):
        # one number replaced, and by the mesh's extent (the generator's exact bounds, to 1e-4)
        assert len(changes) == 1 and changes[0][0] == "replace" and len(changes[0][1]) == 1, changes
        new, original = float(changes[0][2][0]), _original_side(valid[-1], planted[-1])
        assert abs(new - original) < 1e-4, (new, original)
    if mutant.name.startswith("missing-commandline"):   # one line added after MD5Version, nothing else
        head = b"MD5Version 10" + nl
        assert fixed == planted[-1].replace(head, head + b'commandline ""' + nl, 1)
    again, _ = fix_group(PLAN, [InputFile(n, ff.data) for n, ff in zip(names, out)],
                         selection=Selection(unsafe=True))
    assert not any(ff.changed for ff in again), "fixing again changes the file"


def _original_side(valid: bytes, planted: bytes) -> float:
    """The value of the token the mutant changed, in the valid file."""
    (_, old, _), = token_changes(valid, planted)
    return float(old[0])


@pytest.mark.parametrize("crlf", [False, True], ids=["lf", "crlf"])
def test_several_defects_in_one_file_are_fixed_together(crlf):
    """A wrong count, a misnumbered record, an octal number, an unused weight and a degenerate tri in
    one mesh: one fix run, the valid file back."""
    by = {m.name: m for m in MUTANTS}
    mesh, _ = small_pair(5, crlf)
    data = mesh.data
    for name in ("unused-weight", "degenerate-tri", "vert-misnumbered", "octal-tri-corner", "numverts-high"):
        data = by[name].plant(data)
    out, reports = fix_group(PLAN, [InputFile("m.md5mesh", data)])
    assert not reports[0].diagnostics, [d.code for d in reports[0].diagnostics]
    assert out[0].data == mesh.data
    assert sum(out[0].applied.values()) >= 5


def test_every_bounds_side_of_a_folder_of_anims_is_fixed_against_the_mesh():
    """bounds-do-not-contain-mesh's fix for every anim paired with the mesh, in one group."""
    from tests.fix.conftest import _shrink_bounds
    from tests.generate import make_anim
    mesh, _ = small_pair(7, verts=120)
    anims = [make_anim(mesh, frames=5, seed=k) for k in range(3)]
    planted = [_shrink_bounds(_shrink_bounds(a.data, k, k), 4 - k, 3 + k) for k, a in enumerate(anims)]
    files = [InputFile("m.md5mesh", mesh.data)] + [InputFile(f"m_{k}.md5anim", d) for k, d in enumerate(planted)]
    before = check(PLAN, files)
    assert [sum(d.code == "MD604" for d in fr.diagnostics) for fr in before] == [0, 1, 1, 1]
    out, reports = fix_group(PLAN, files)
    assert all(not fr.diagnostics for fr in reports)
    for ff, a, p in zip(out[1:], anims, planted):
        assert ff.applied == {"MD604": 1}
        changes = token_changes(p, ff.data)
        assert len(changes) == 2 and all(t == "replace" and len(o) == 1 for t, o, _ in changes)
        got, want = values(read(ff.data)), values(read(a.data))
        assert differing(got, want) <= {"bounds"}
