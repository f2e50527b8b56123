"""Folder walks respect .gitignore, .ignore and .git/info/exclude as ruff does (issue #10 item 6),
and an input that matches no model file says so. Real git repositories in tmp_path; git itself
(`git ls-files --others --exclude-standard`, `git check-ignore`) is the reference for the
semantics. The CLI runs in-process (``app.cli.main``)."""
from __future__ import annotations

import json
import os
import subprocess

import pytest

from app.cli import main
from app.inputs import _repo_top
from tests.generate import make_mesh

MESH = make_mesh(joints=3, verts=30, seed=1).data
MODEL = (".md5mesh", ".md5anim", ".md5camera", ".def")
NONE_FOUND = "no .md5mesh, .md5anim, .md5camera or .def files found"


@pytest.fixture
def git(tmp_path_factory):
    """``git ARGS`` in a folder, away from the user's and the system's git configuration."""
    home = tmp_path_factory.mktemp("home")
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home), "XDG_CONFIG_HOME": str(home),
           "GIT_CONFIG_NOSYSTEM": "1", "GIT_CONFIG_GLOBAL": os.devnull}

    def run(cwd, *args, check=True, stdin=None):
        return subprocess.run(["git", *args], cwd=cwd, env=env, capture_output=True, input=stdin, check=check)
    return run


@pytest.fixture
def cli(monkeypatch, capsys):
    """``md5lint check ARGS`` in-process in a folder: (exit code, stdout, stderr)."""
    monkeypatch.delenv("GITHUB_ACTIONS", raising=False)

    def run(cwd, *args):
        monkeypatch.chdir(cwd)
        code = main(["check", *map(str, args)])
        out = capsys.readouterr()
        return code, out.out, out.err
    return run


def build(root, tree: dict[str, str | None]):
    """Files of ``tree`` under ``root``: model files hold a valid mesh, the others their text; a
    path ending in / is an empty folder."""
    for rel, text in tree.items():
        p = root / rel
        if rel.endswith("/"):
            p.mkdir(parents=True, exist_ok=True)
            continue
        p.parent.mkdir(parents=True, exist_ok=True)
        if text is None:
            p.write_bytes(MESH)
        else:
            p.write_text(text)
    return root


def repo(root, git, tree, exclude: str = ""):
    git(root, "init", "-q")
    if exclude:
        (root / ".git" / "info").mkdir(parents=True, exist_ok=True)
        (root / ".git" / "info" / "exclude").write_text(exclude)
    return build(root, tree)


def walked(cli, root, *args):
    """The paths md5lint checks for ``md5lint check --format json ARGS`` run in ``root``."""
    code, out, err = cli(root, "--format", "json", "--no-disk-pairing", *args)
    assert code in (0, 1), err
    return sorted(f["path"] for f in json.loads(out)["files"]), err


def git_untracked(git, root) -> list[str]:
    out = git(root, "ls-files", "--others", "--exclude-standard", "-z").stdout.decode()
    return sorted(p for p in out.split("\0") if p.endswith(MODEL))


def git_ignored(git, root, paths) -> set[str]:
    p = git(root, "check-ignore", "--stdin", "-z", check=False, stdin="\0".join(paths).encode())
    assert p.returncode in (0, 1), p.stderr
    return {x for x in p.stdout.decode().split("\0") if x}


# ---- the same files as git, on trees that are easy to get wrong ----------------------------------

TREES = {
    "nested-negation-dir-only": ({
        ".gitignore": "*.md5anim\n!keep.md5anim\nbuild/\nattic.md5mesh/\n",
        "walk.md5anim": None, "keep.md5anim": None, "hero.md5mesh": None,
        "build/a.md5mesh": None, "build/keep.md5anim": None,      # a folder ignored: nothing in it comes back
        "attic.md5mesh": None, "old/attic.md5mesh/inner.md5mesh": None,   # `attic.md5mesh/`: only the folder
        "models/.gitignore": "!*.md5anim\n",                      # deeper overrides shallower
        "models/run.md5anim": None,
        "models/sub/.gitignore": "run.md5anim\n",                 # ... and deeper again
        "models/sub/run.md5anim": None, "models/sub/jump.md5anim": None,
    }, ["hero.md5mesh", "keep.md5anim", "attic.md5mesh", "models/run.md5anim", "models/sub/jump.md5anim"],
       ["walk.md5anim", "build/a.md5mesh", "build/keep.md5anim", "old/attic.md5mesh/inner.md5mesh",
        "models/sub/run.md5anim"], ""),
    "anchored": ({
        ".gitignore": "/top.md5mesh\nart/raw/\nlevels/*.md5mesh\n**/tmp/**\na/**/z.md5mesh\n",
        "top.md5mesh": None, "sub/top.md5mesh": None,             # a leading / anchors
        "art/raw/x.md5mesh": None, "other/art/raw/x.md5mesh": None,   # a middle / anchors too
        "levels/a.md5mesh": None, "levels/deep/b.md5mesh": None,  # * stops at /
        "x/tmp/y/c.md5mesh": None, "tmp.md5mesh": None,
        "a/z.md5mesh": None, "a/b/c/z.md5mesh": None, "b/a/z.md5mesh": None,
        "sub/.gitignore": "/only.md5mesh\n",                      # anchored to its own folder
        "sub/only.md5mesh": None, "sub/deeper/only.md5mesh": None,
    }, ["sub/top.md5mesh", "other/art/raw/x.md5mesh", "levels/deep/b.md5mesh", "tmp.md5mesh",
        "b/a/z.md5mesh", "sub/deeper/only.md5mesh"],
       ["top.md5mesh", "art/raw/x.md5mesh", "levels/a.md5mesh", "x/tmp/y/c.md5mesh", "a/z.md5mesh",
        "a/b/c/z.md5mesh", "sub/only.md5mesh"], ""),
    "whole-path-pitfalls": ({
        ".gitignore": "*.md5mesh\nvendor/**/\nspaced.md5anim   \n\\#hash.md5anim\n\\!bang.md5anim\n",
        "sub/.gitignore": "!keep/\n!local.def\n",
        "sub/keep/x.md5mesh": None,           # `!keep/` re-includes the folder, not the files *.md5mesh ignores
        "sub/keep/y.md5anim": None,
        "vendor/top.md5anim": None, "vendor/lib/x.md5anim": None,   # `vendor/**/`: the folders inside vendor
        "spaced.md5anim": None, "#hash.md5anim": None, "!bang.md5anim": None, "plain.md5anim": None,
        "other.def": None, "sub/local.def": None,                   # .gitignore beats info/exclude
    }, ["sub/keep/y.md5anim", "vendor/top.md5anim", "plain.md5anim", "sub/local.def"],
       ["sub/keep/x.md5mesh", "vendor/lib/x.md5anim", "spaced.md5anim", "#hash.md5anim", "!bang.md5anim",
        "other.def"], "*.def\n"),
}


@pytest.mark.parametrize("name", sorted(TREES))
def test_walk_checks_exactly_what_git_does_not_ignore(tmp_path, git, cli, name):
    tree, kept, ignored, exclude = TREES[name]
    root = repo(tmp_path, git, tree, exclude)
    everything = sorted(p for p in tree if p.endswith(MODEL))
    got, err = walked(cli, root, ".")
    assert got == git_untracked(git, root), err                     # git's own walk
    assert set(everything) - set(got) == git_ignored(git, root, everything)   # and git check-ignore
    assert set(kept) <= set(got) and not set(ignored) & set(got)    # what the tree is about
    # a walk that starts below the top applies the .gitignore files above it
    for start in sorted({p.split("/")[0] for p in got if "/" in p}):
        sub, _ = walked(cli, root, start)
        assert sub == [p for p in got if p.startswith(start + "/")], start


def test_dot_ignore_beats_gitignore_at_any_depth(tmp_path, git, cli):
    root = repo(tmp_path, git, {
        ".ignore": "!hero.md5mesh\nwip/\n",        # ripgrep/ruff: any .ignore match beats any .gitignore one
        "sub/.gitignore": "*.md5mesh\n",
        "sub/hero.md5mesh": None, "sub/other.md5mesh": None,
        "wip/a.md5mesh": None,                     # git does not know .ignore
        "sub/.ignore": "!*.md5anim\n", "sub/deep/.gitignore": "*.md5anim\n", "sub/deep/run.md5anim": None,
    })
    got, _ = walked(cli, root, ".")
    assert got == ["sub/deep/run.md5anim", "sub/hero.md5mesh"]
    assert "wip/a.md5mesh" in git_untracked(git, root)


def test_info_exclude_and_nested_repository(tmp_path, git, cli):
    root = repo(tmp_path, git, {".gitignore": "*.md5anim\n", "a.md5anim": None, "m.md5mesh": None,
                                "local.md5mesh": None}, exclude="local.md5mesh\n")
    vendor = root / "vendor"
    vendor.mkdir()
    repo(vendor, git, {".gitignore": "skip.md5mesh\n", "run.md5anim": None, "skip.md5mesh": None})
    got, _ = walked(cli, root, ".")
    # the .gitignore files above a repository stop at its top; its own apply
    assert got == ["m.md5mesh", "vendor/run.md5anim"]
    assert [f"vendor/{p}" for p in git_untracked(git, vendor)] == ["vendor/run.md5anim"]


def test_ignored_folder_is_not_entered(tmp_path, git, cli, monkeypatch):
    root = repo(tmp_path, git, {".gitignore": "build/\n", "m.md5mesh": None,
                                "build/.gitignore": "!*\n", "build/a.md5mesh": None, "build/deep/b.md5mesh": None})
    os.mkfifo(root / "build" / "pipe.md5mesh")      # entered, the walk would report it as skipped
    entered = []
    scandir = os.scandir
    monkeypatch.setattr(os, "scandir", lambda p=".": (entered.append(os.path.normpath(p)), scandir(p))[1])
    code, out, err = cli(root, "--no-disk-pairing", ".")
    assert code == 0 and "pipe.md5mesh" not in out + err
    assert "All checks passed: 1 file" in out
    assert not [d for d in entered if os.path.basename(d) in ("build", "deep")], entered


# ---- named paths: checked even when ignored, unless --force-exclude ------------------------------

def test_named_file_is_checked_even_when_ignored_unless_force_exclude(tmp_path, git, cli):
    root = repo(tmp_path, git, {".gitignore": "build/\n*.tmp.md5mesh\n", "build/a.md5mesh": None,
                                "x.tmp.md5mesh": None, "m.md5mesh": None})
    got, err = walked(cli, root, "build/a.md5mesh", "x.tmp.md5mesh", "m.md5mesh")
    assert got == ["build/a.md5mesh", "m.md5mesh", "x.tmp.md5mesh"] and not err
    got, err = walked(cli, root, "--force-exclude", "build/a.md5mesh", "x.tmp.md5mesh", "m.md5mesh")
    assert got == ["m.md5mesh"] and not err           # as `exclude` with --force-exclude: silently
    got, _ = walked(cli, root, "--force-exclude", "--no-respect-gitignore", "build/a.md5mesh")
    assert got == ["build/a.md5mesh"]


def test_named_ignored_folder_is_walked_unless_force_exclude(tmp_path, git, cli):
    root = repo(tmp_path, git, {".gitignore": "build/\n*.tmp.md5mesh\n", "build/a.md5mesh": None,
                                "build/b.tmp.md5mesh": None, "build/sub/c.md5mesh": None})
    got, err = walked(cli, root, "build")   # as ruff: a named folder is walked; the patterns still apply inside
    assert got == ["build/a.md5mesh", "build/sub/c.md5mesh"] and not err
    got, err = walked(cli, root, "--force-exclude", "build")
    assert got == []
    assert err == (f"md5lint: warning: build: {NONE_FOUND} (--force-exclude: the folder is ignored by "
                   ".gitignore; --no-respect-gitignore checks them)\n")


# ---- turning it off: --no-respect-gitignore and respect-gitignore --------------------------------

def test_flag_and_configuration_key(tmp_path, git, cli):
    root = repo(tmp_path, git, {".gitignore": "*.md5anim\n", ".ignore": "raw/\n", "m.md5mesh": None,
                                "a.md5anim": None, "raw/r.md5mesh": None})
    assert walked(cli, root, ".")[0] == ["m.md5mesh"]
    everything = ["a.md5anim", "m.md5mesh", "raw/r.md5mesh"]
    assert walked(cli, root, "--no-respect-gitignore", ".")[0] == everything
    (root / "md5lint.toml").write_text("respect-gitignore = false\n")
    assert walked(cli, root, ".")[0] == everything
    assert walked(cli, root, "--respect-gitignore", ".")[0] == ["m.md5mesh"]     # the flag wins
    code, out, _ = cli(root, "--show-settings", ".")
    assert code == 0 and "  respect-gitignore: false\n" in out
    code, out, _ = cli(root, "--show-settings", "--respect-gitignore", ".")
    assert "  respect-gitignore: true\n" in out
    (root / "md5lint.toml").write_text('respect-gitignore = "no"\n')
    code, _, err = cli(root, ".")
    assert code == 2 and "respect-gitignore must be true or false" in err


def test_show_settings_default(tmp_path, git, cli):
    root = repo(tmp_path, git, {"m.md5mesh": None})
    code, out, _ = cli(root, "--show-settings", ".")
    assert code == 0 and "  respect-gitignore: true\n" in out


def test_outside_a_repository_the_walked_folders_own_ignore_files_apply(tmp_path, cli):
    if _repo_top(str(tmp_path)) is not None:
        pytest.skip(f"{tmp_path} is inside a git repository")
    build(tmp_path, {".gitignore": "*.md5anim\n",     # above the walked folder: not applied outside a repository
                     "models/.gitignore": "old/\n*.tmp.md5mesh\n", "models/.ignore": "!keep.tmp.md5mesh\n",
                     "models/a.md5anim": None, "models/m.md5mesh": None, "models/x.tmp.md5mesh": None,
                     "models/keep.tmp.md5mesh": None, "models/old/o.md5mesh": None,
                     "models/sub/.gitignore": "s.md5mesh\n", "models/sub/s.md5mesh": None})
    got, _ = walked(cli, tmp_path, "models")
    assert got == ["models/a.md5anim", "models/keep.tmp.md5mesh", "models/m.md5mesh"]
    got, _ = walked(cli, tmp_path, ".")
    assert got == ["models/keep.tmp.md5mesh", "models/m.md5mesh"]


def test_symlinked_gitignore_is_not_followed(tmp_path, git, cli):
    root = repo(tmp_path, git, {"patterns": "*.md5mesh\n", "sub/m.md5mesh": None})
    (root / "sub" / ".gitignore").symlink_to("../patterns")
    code, out, _ = cli(root, "--no-disk-pairing", ".")
    assert code == 0 and "All checks passed: 1 file" in out        # as git, which warns and reads nothing
    assert "sub/.gitignore: skipped (a symlinked ignore file, not read" in out
    assert git_untracked(git, root) == ["sub/m.md5mesh"]


# ---- an input that matches no model file says so -------------------------------------------------

def test_folder_without_model_files_says_what_was_left_out(tmp_path, git, cli):
    root = repo(tmp_path, git, {".gitignore": "assets/*.md5mesh\nassets/cache/\n", ".ignore": "*.md5anim\n",
                                "assets/a.md5mesh": None, "assets/b.md5mesh": None, "assets/c.md5anim": None,
                                "assets/cache/d.md5mesh": None, "assets/readme.txt": "hi",
                                "docs/readme.txt": "hi", "empty/": None, "m.md5mesh": None})
    code, out, err = cli(root, "assets", "docs", "empty")
    assert code == 0 and "All checks passed: 0 files, no findings." in out    # nothing to check is no failure
    assert err.splitlines() == [
        f"md5lint: warning: assets: {NONE_FOUND} (1 file ignored by .ignore, 2 files and 1 folder ignored by "
        ".gitignore; --no-respect-gitignore checks them)",
        f"md5lint: warning: docs: {NONE_FOUND}",
        f"md5lint: warning: empty: {NONE_FOUND}"]
    code, out, err = cli(root, "--format", "json", "assets")
    assert code == 0 and json.loads(out)["files"] == [] and "assets: no .md5mesh" in err
    code, out, err = cli(root, "--no-disk-pairing", ".")     # a folder with something to check: no warning
    assert code == 0 and err == ""


def test_folder_whose_files_are_all_excluded_says_so(tmp_path, git, cli):
    root = repo(tmp_path, git, {"pyproject.toml": '[tool.md5lint]\nexclude = ["legacy"]\n',
                                "legacy/a.md5mesh": None, "legacy/b.md5mesh": None})
    code, _, err = cli(root, "legacy")
    assert code == 0 and err == f"md5lint: warning: legacy: {NONE_FOUND} (2 files excluded by `exclude`)\n"
    code, out, err = cli(root, "legacy/a.md5mesh", "legacy")    # named, so checked: the folder did match one
    assert code == 0 and "All checks passed: 1 file" in out and err == ""


def test_named_file_that_is_not_a_model_file_says_so(tmp_path, git, cli):
    root = repo(tmp_path, git, {"notes.txt": "hello\n", "model.txt": MESH.decode()})
    code, out, err = cli(root, "--format", "concise", "notes.txt", "model.txt")
    assert code == 1 and "notes.txt:1:1: MD001" in out      # checked anyway, as before
    assert err == ("md5lint: warning: notes.txt: not a .md5mesh, .md5anim, .md5camera or .def file "
                   "(neither its name nor its content says which); checked anyway\n")
