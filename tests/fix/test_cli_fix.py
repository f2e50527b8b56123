"""``md5lint check --fix`` / ``--unsafe-fixes`` / ``--diff`` / ``--fixable`` / ``--unfixable`` in-process
(``app.cli.main``): what is written, what is printed, the exit codes (from what remains), stdin,
configuration, pairing groups, and the files that must never be written (symlinks leading out of the
checked folders, FIFOs, files that changed meanwhile)."""
from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess

import pytest

from tests.fix.conftest import MUTANTS, small_mesh, small_pair, write

BY = {m.name: m for m in MUTANTS}


def plant(name: str, data: bytes) -> bytes:
    return BY[name].plant(data)


def bad_joint(data: bytes) -> bytes:
    """An unfixable error: weight 0's joint out of range (MD403)."""
    import re
    return re.sub(rb"(\tweight 0 )\d+", rb"\g<1>99", data, count=1)


# ---- --fix ------------------------------------------------------------------------------------
def test_fix_writes_the_fixed_file_and_exits_0_when_nothing_remains(cli, tmp_path):
    mesh = small_mesh(2)
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", mesh.data)})["m.md5mesh"]
    os.chmod(p, 0o640)
    r = cli("check", "--fix", p, cwd=tmp_path)
    assert r.code == 0, r.out + r.err
    assert p.read_bytes() == mesh.data
    assert stat.S_IMODE(p.stat().st_mode) == 0o640
    assert "All checks passed" in r.out
    assert r.out.rstrip().endswith("Fixed 1 finding (1 safe, 0 unsafe) in 1 file; 0 remain.")
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".md5lint-fix")], "a temporary file was left"


def test_a_second_fix_changes_nothing_and_writes_nothing(cli, tmp_path):
    mesh = small_mesh(2)
    p = write(tmp_path, {"m.md5mesh": plant("vert-misnumbered", plant("numtris-high", mesh.data))})["m.md5mesh"]
    assert cli("check", "--fix", p, cwd=tmp_path).code == 0
    assert p.read_bytes() == mesh.data
    before = os.stat(p)
    r = cli("check", "--fix", p, cwd=tmp_path)
    after = os.stat(p)
    assert r.code == 0 and "No fixes applied; 0 findings remain." in r.out
    assert (before.st_ino, before.st_mtime_ns) == (after.st_ino, after.st_mtime_ns), "an unchanged file was rewritten"


def test_exit_code_follows_the_remaining_findings(cli, tmp_path):
    mesh = small_mesh(2)
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", bad_joint(mesh.data))})["m.md5mesh"]
    r = cli("check", "--fix", p, cwd=tmp_path)
    assert r.code == 1, r.out + r.err
    assert "MD403" in r.out and "MD203" not in r.out          # the report shows what remains
    assert "Fixed 1 finding (1 safe, 0 unsafe) in 1 file; 1 remains." in r.out
    assert p.read_bytes() == bad_joint(mesh.data)


def test_fail_on_applies_to_what_remains(cli, tmp_path):
    mesh = small_mesh(2)
    info = plant("degenerate-tri", mesh.data)               # an info (its fix is not allowed below)
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", info)})["m.md5mesh"]
    r = cli("check", "--fix", "--unfixable", "degenerate-triangle", "--fail-on", "info", p, cwd=tmp_path)
    assert r.code == 1 and "MD407" in r.out and "MD203" not in r.out
    assert p.read_bytes() == info
    r = cli("check", "--fix", "--unfixable", "degenerate-triangle", p, cwd=tmp_path)
    assert r.code == 0 and "No fixes applied; 1 finding remains." in r.out


def test_unsafe_fixes_only_with_the_flag(cli, tmp_path):
    _, anim = small_pair(4)
    planted = plant("numframes-low", anim.data)              # extra frames: raising numFrames is unsafe
    p = write(tmp_path, {"a.md5anim": planted})["a.md5anim"]
    r = cli("check", "--fix", "--fail-on", "warning", p, cwd=tmp_path)    # MD210 is a warning here
    assert r.code == 1 and p.read_bytes() == planted
    assert "No fixes applied; 1 finding remains (1 fixable with --unsafe-fixes)." in r.out
    r = cli("check", "--fix", "--unsafe-fixes", "--fail-on", "warning", p, cwd=tmp_path)
    assert r.code == 0 and p.read_bytes() == anim.data
    assert "Fixed 1 finding (0 safe, 1 unsafe) in 1 file; 0 remain." in r.out


# ---- --diff -----------------------------------------------------------------------------------
def test_diff_prints_a_patch_writes_nothing_and_exits_1(cli, tmp_path):
    mesh, anim = small_pair(5)
    files = write(tmp_path / "models", {"m.md5mesh": plant("numverts-high", mesh.data),
                                        "m_idle.md5anim": plant("frame-misnumbered", anim.data)})
    before = {n: p.read_bytes() for n, p in files.items()}
    r = cli("check", "--diff", "models", cwd=tmp_path)
    assert r.code == 1, r.err
    assert {n: p.read_bytes() for n, p in files.items()} == before
    assert r.out.startswith("--- a/models/m.md5mesh\n+++ b/models/m.md5mesh\n@@ ")
    assert "+++ b/models/m_idle.md5anim" in r.out
    assert "Would fix 2 findings (2 safe, 0 unsafe) in 2 files; 0 would remain." in r.err
    assert "MD203" not in r.out                                # the diff only, no report
    (tmp_path / "out.diff").write_bytes(r.out_bytes)
    if shutil.which("patch"):                                  # the diff is a working patch
        subprocess.run(["patch", "-s", "-p1", "-i", str(tmp_path / "out.diff")], cwd=tmp_path, check=True)
        assert files["m.md5mesh"].read_bytes() == mesh.data and files["m_idle.md5anim"].read_bytes() == anim.data
        r = cli("check", "--diff", "models", cwd=tmp_path)
        assert r.code == 0 and r.out == "" and "No fixes available; 0 findings would remain." in r.err


def test_diff_of_a_crlf_file_keeps_its_line_endings(cli, tmp_path):
    mesh = small_mesh(6, crlf=True)
    planted = plant("numweights-low", mesh.data)
    p = write(tmp_path, {"m.md5mesh": planted})["m.md5mesh"]
    r = cli("check", "--diff", "m.md5mesh", cwd=tmp_path)
    assert r.code == 1
    assert b"-\tnumweights " in r.out_bytes and b"\r\n+\tnumweights " in r.out_bytes
    assert all(line.endswith(b"\r") for line in r.out_bytes.split(b"\n")[3:-1] if line[:1] in b" +-")
    assert p.read_bytes() == planted
    assert cli("check", "--fix", "m.md5mesh", cwd=tmp_path).code == 0
    assert p.read_bytes() == mesh.data and p.read_bytes().count(b"\n") == p.read_bytes().count(b"\r\n")


def test_diff_marks_a_last_line_without_newline(cli, tmp_path):
    mesh = small_mesh(6)
    good = mesh.data.rstrip(b"\n")
    planted = plant("unused-weight", mesh.data).rstrip(b"\n")   # the fix is next to the last line
    p = write(tmp_path, {"m.md5mesh": planted})["m.md5mesh"]
    r = cli("check", "--diff", "m.md5mesh", cwd=tmp_path)
    assert r.code == 1 and r.out.endswith(" }\n\\ No newline at end of file\n"), r.out[-200:]
    (tmp_path / "out.diff").write_bytes(r.out_bytes)
    if shutil.which("patch"):
        subprocess.run(["patch", "-s", "-p1", "-i", "out.diff"], cwd=tmp_path, check=True)
        assert p.read_bytes() == good


# ---- what may be fixed: --fixable / --unfixable and the configuration --------------------------
def test_fixable_and_unfixable_on_the_command_line(cli, tmp_path):
    mesh = small_mesh(7)
    planted = plant("vert-misnumbered", plant("numverts-high", mesh.data))
    p = write(tmp_path, {"m.md5mesh": planted})["m.md5mesh"]
    r = cli("check", "--diff", "--fixable", "MD203", p, cwd=tmp_path)
    assert "numverts" in r.out and "-\tvert 5" not in r.out and "+\tvert 5" not in r.out
    r = cli("check", "--diff", "--unfixable", "MD2", p, cwd=tmp_path)
    assert r.code == 0 and r.out == ""
    r = cli("check", "--diff", "--fixable", "MD2", "--unfixable", "vert-count-mismatch", p, cwd=tmp_path)
    assert "+\tvert 5 " in r.out and "numverts" not in r.out
    r = cli("check", "--fix", "--fixable", "MD203,element-index-mismatch", p, cwd=tmp_path)
    assert r.code == 0 and p.read_bytes() == mesh.data
    r = cli("check", "--fix", "--fixable", "MD999", p, cwd=tmp_path)
    assert r.code == 2 and "--fixable" in r.err and "MD999" in r.err


def test_fixable_and_unfixable_in_the_configuration(cli, tmp_path):
    mesh = small_mesh(7)
    planted = plant("vert-misnumbered", plant("numverts-high", mesh.data))
    p = write(tmp_path, {"m.md5mesh": planted})["m.md5mesh"]
    (tmp_path / "md5lint.toml").write_text('unfixable = ["element-index-mismatch"]\n')
    r = cli("check", "--diff", "m.md5mesh", cwd=tmp_path)
    assert "numverts" in r.out and "+\tvert 5 " not in r.out
    r = cli("check", "--show-settings", "m.md5mesh", cwd=tmp_path)
    assert 'unfixable: ["element-index-mismatch"]' in r.out and 'fixable: ["ALL"]' in r.out
    (tmp_path / "md5lint.toml").write_text('fixable = ["MD206"]\n')
    r = cli("check", "--diff", "m.md5mesh", cwd=tmp_path)
    assert "+\tvert 5 " in r.out and "numverts" not in r.out
    r = cli("check", "--diff", "--fixable", "MD203", "m.md5mesh", cwd=tmp_path)   # the command line replaces it
    assert "numverts" in r.out and "+\tvert 5 " not in r.out
    (tmp_path / "md5lint.toml").write_text('unfixable = ["vert-count-mismatchh"]\n')
    r = cli("check", "--fix", "m.md5mesh", cwd=tmp_path)
    assert r.code == 2 and "unfixable" in r.err and "did you mean 'vert-count-mismatch'" in r.err
    (tmp_path / "md5lint.toml").write_text('fixable = "MD2"\nunfixable = 3\n')
    r = cli("check", "--fix", "m.md5mesh", cwd=tmp_path)
    assert r.code == 2 and "unfixable must be a list" in r.err
    assert p.read_bytes() == planted


# ---- stdin --------------------------------------------------------------------------------------
def test_fix_on_stdin_writes_the_fixed_file_to_stdout_and_the_report_to_stderr(cli, tmp_path):
    mesh = small_mesh(8, crlf=True)
    planted = plant("octal-tri-corner", bad_joint(mesh.data))
    r = cli("check", "--fix", "-", "--stdin-filename", "m.md5mesh", stdin=planted, cwd=tmp_path)
    assert r.code == 1
    assert r.out_bytes == bad_joint(mesh.data)             # byte-exact, CRLF kept
    assert "MD403" in r.err and "MD010" not in r.err
    assert "Fixed 1 finding (1 safe, 0 unsafe) in 1 file; 1 remains." in r.err
    r = cli("check", "--fix", "-", "--stdin-filename", "m.md5mesh", stdin=mesh.data, cwd=tmp_path)
    assert r.code == 0 and r.out_bytes == mesh.data         # nothing to fix: the input as it was
    r = cli("check", "--diff", "-", "--stdin-filename", "m.md5mesh", stdin=planted, cwd=tmp_path)
    assert r.code == 1 and r.out.startswith("--- a/m.md5mesh\n+++ b/m.md5mesh\n")


def test_fix_on_stdin_with_json_keeps_stdout_for_the_file(cli, tmp_path):
    mesh = small_mesh(8)
    r = cli("check", "--fix", "--format", "json", "-", "--stdin-filename", "m.md5mesh",
            stdin=plant("numverts-high", mesh.data), cwd=tmp_path)
    assert r.code == 0 and r.out_bytes == mesh.data
    report = json.loads(r.err[:r.err.rindex("}") + 1])
    assert report["summary"]["errors"] == 0


def test_json_report_of_what_remains_and_summary_on_stderr(cli, tmp_path):
    mesh = small_mesh(8)
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", bad_joint(mesh.data))})["m.md5mesh"]
    out = tmp_path / "r.sarif"
    r = cli("check", "--fix", "--format", "json", "--output", f"sarif:{out}", p, cwd=tmp_path)
    assert r.code == 1
    report = json.loads(r.out)
    assert [d["code"] for d in report["files"][0]["diagnostics"]] == ["MD403"]
    assert "Fixed 1 finding" in r.err
    results = json.loads(out.read_text())["runs"][0]["results"]
    assert [x["ruleId"] for x in results] == ["MD403"]


# ---- files that cannot be fixed ------------------------------------------------------------------
def test_a_file_that_cannot_be_read_far_enough_is_left_untouched_with_a_message(cli, tmp_path):
    mesh = small_mesh(9)
    broken = plant("numverts-high", mesh.data).replace(b"\ttri 3 ", b"\ttri 3 } ", 1)
    p = write(tmp_path, {"m.md5mesh": broken})["m.md5mesh"]
    r = cli("check", "--fix", p, cwd=tmp_path)
    assert r.code == 1 and p.read_bytes() == broken
    assert "m.md5mesh: not fixed: line " in r.err and "cannot be read far enough to fix it safely" in r.err
    assert "No fixes applied" in r.out


def test_a_symlink_out_of_the_checked_folders_is_never_written(cli, tmp_path):
    outside = tmp_path / "outside"
    mesh = small_mesh(10)
    planted = plant("numverts-high", mesh.data)
    target = write(outside, {"t.md5mesh": planted})["t.md5mesh"]
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "link.md5mesh").symlink_to(target)
    r = cli("check", "--fix", "proj/link.md5mesh", cwd=tmp_path)
    assert r.code == 1 and target.read_bytes() == planted and (proj / "link.md5mesh").is_symlink()
    assert "proj/link.md5mesh: not fixed: a symlink to a file outside the checked folders" in r.err
    r = cli("check", "--fix", "proj", cwd=tmp_path)         # a folder walk skips it altogether
    assert r.code == 0 and target.read_bytes() == planted and "skipped" in r.out + r.err


def test_a_symlink_inside_the_checked_folders_is_fixed_through(cli, tmp_path):
    mesh = small_mesh(10)
    files = write(tmp_path / "proj", {"real.md5mesh": plant("numverts-high", mesh.data)})
    link = tmp_path / "proj" / "alias.md5mesh"
    link.symlink_to("real.md5mesh")
    r = cli("check", "--fix", "proj/alias.md5mesh", cwd=tmp_path)
    assert r.code == 0, r.err
    assert link.is_symlink() and files["real.md5mesh"].read_bytes() == mesh.data


def test_a_fifo_is_never_opened_for_writing(cli, tmp_path):
    fifo = tmp_path / "pipe.md5mesh"
    os.mkfifo(fifo)
    r = cli("check", "--fix", "pipe.md5mesh", cwd=tmp_path)     # named: MD903, never opened
    assert r.code == 1 and "MD903" in r.out and stat.S_ISFIFO(os.stat(fifo).st_mode)
    write(tmp_path / "d", {"m.md5mesh": small_mesh(1).data})
    os.mkfifo(tmp_path / "d" / "p.md5mesh")
    r = cli("check", "--fix", "d", cwd=tmp_path)                # in a folder: skipped
    assert r.code == 0 and "p.md5mesh: skipped" in r.out + r.err


def test_a_file_changed_while_it_was_fixed_is_not_overwritten(cli, tmp_path, monkeypatch):
    from app import fix
    mesh = small_mesh(11)
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", mesh.data)})["m.md5mesh"]
    real = fix.fix_group
    theirs = mesh.data.replace(b"commandline", b"// edited meanwhile\ncommandline", 1)

    def meanwhile(*args, **kwargs):
        got = real(*args, **kwargs)
        p.write_bytes(theirs)              # someone saves the file while md5lint fixes it
        return got
    monkeypatch.setattr(fix, "fix_group", meanwhile)
    r = cli("check", "--fix", p, cwd=tmp_path)
    assert r.code == 2 and p.read_bytes() == theirs
    assert "could not write the fixed file: it changed on disk while md5lint fixed it" in r.err


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write any file")
def test_a_read_only_file_is_not_written(cli, tmp_path):
    p = write(tmp_path, {"m.md5mesh": plant("numverts-high", small_mesh(11).data)})["m.md5mesh"]
    os.chmod(p, 0o444)
    r = cli("check", "--fix", p, cwd=tmp_path)
    assert r.code == 2 and "read-only" in r.err


def test_write_baseline_and_fix_do_not_mix(cli, tmp_path):
    write(tmp_path, {"m.md5mesh": small_mesh(1).data})
    r = cli("check", "--fix", "--write-baseline", "b.json", "m.md5mesh", cwd=tmp_path)
    assert r.code == 2 and "--write-baseline" in r.err


# ---- pairing groups and --jobs -------------------------------------------------------------------
def test_a_folders_mesh_and_anims_are_fixed_together(cli, tmp_path):
    """bounds-do-not-contain-mesh's fix needs the mesh: the folder's files are one group."""
    mesh, anim = small_pair(12, verts=120)
    planted = plant("shrunk-bounds", anim.data)
    files = write(tmp_path / "m", {"m.md5mesh": mesh.data, "m_idle.md5anim": planted})
    r = cli("check", "--fix", "m", cwd=tmp_path)
    assert r.code == 0, r.out + r.err
    assert files["m.md5mesh"].read_bytes() == mesh.data and files["m_idle.md5anim"].read_bytes() != planted
    assert "Fixed 1 finding (1 safe, 0 unsafe) in 1 file; 0 remain." in r.out
    files["m_idle.md5anim"].write_bytes(planted)               # the anim alone: its mesh is found on disk
    r = cli("check", "--fix", "m/m_idle.md5anim", cwd=tmp_path)
    assert r.code == 0 and "found on disk" in r.out and files["m_idle.md5anim"].read_bytes() != planted


def test_jobs_do_not_change_what_is_fixed(cli, tmp_path):
    names = ["numverts-high", "tri-misnumbered", "octal-small", "unused-weight", "degenerate-tri"]
    planted = {}
    for k in range(20):                     # 20 meshes: past the pool's threshold, one group each
        mesh = small_mesh(k)
        planted[f"m{k:02d}.md5mesh"] = (mesh.data, plant(names[k % len(names)], mesh.data))
    for jobs in ("1", "2"):
        write(tmp_path / jobs, {n: bad for n, (_, bad) in planted.items()})
        r = cli("check", "--fix", "--jobs", jobs, jobs, cwd=tmp_path)
        assert r.code == 0, r.err
        assert all((tmp_path / jobs / n).read_bytes() == good for n, (good, _) in planted.items())
        assert "Fixed 20 findings (20 safe, 0 unsafe) in 20 files; 0 remain." in r.out
