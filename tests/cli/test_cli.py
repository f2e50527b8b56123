"""The md5lint CLI: exit codes, formats, paths, stdin, selection, docs commands; in-process, and as a
real process where only a process will do (the console script, serve, a closed stdin, start-up imports)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import md5lint, md5lint_process, write
from tests.paths import ROOT
from tests.seeds import ANIM_OK, BAD_LINE, MESH_BAD, MESH_INFO, MESH_OK

# Most tests run ``app.cli.main(argv)`` in-process (``md5lint``: the same code as the console script
# after its argument list, without a new interpreter per run); the few at the end need a real process.


def test_clean_file_exits_0(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_OK)
    r = md5lint("check", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "All checks passed" in r.stdout


def test_error_exits_1_with_ruff_style_line_and_caret(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    lines = r.stdout.splitlines()
    head = next(i for i, s in enumerate(lines) if "[weight-joint-out-of-range]" in s)
    assert lines[head].startswith(f"box.md5mesh:{BAD_LINE}:")
    assert " error: " in lines[head] and " MD" in lines[head]
    col = int(lines[head].split(":")[2])
    assert "weight 1 5 1" in lines[head + 1]
    src, caret = lines[head + 1], lines[head + 2]
    bar = src.index("| ") + 2
    assert caret.index("^") - bar == col - 1      # the caret sits under the column (tabs kept)
    assert lines[-1].startswith("Found 1 error")


def test_concise_is_one_line_per_finding(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "--format", "concise", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1
    out = r.stdout.strip().splitlines()
    assert len(out) == 2 and out[0].startswith(f"box.md5mesh:{BAD_LINE}:")
    assert out[0].endswith("[weight-joint-out-of-range]")


@pytest.mark.parametrize("fail_on,code", [("error", 0), ("warning", 0), ("info", 1), ("never", 0)])
def test_fail_on_threshold(tmp_path, fail_on, code):
    write(tmp_path, "tri.md5mesh", MESH_INFO)
    r = md5lint("check", "--fail-on", fail_on, "tri.md5mesh", cwd=tmp_path)
    assert r.returncode == code, r.stdout + r.stderr
    assert "degenerate-triangle" in r.stdout


def test_fail_on_never_still_reports_errors(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "--fail-on", "never", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 0 and "weight-joint-out-of-range" in r.stdout


def test_json_is_the_report_contract(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    write(tmp_path, "a.md5anim", ANIM_OK)
    r = md5lint("check", "--format", "json", ".", cwd=tmp_path)
    assert r.returncode == 1
    rep = json.loads(r.stdout)
    assert set(rep) == {"tool", "files", "summary"}
    assert rep["tool"]["name"] == "md5lint" and rep["tool"]["version"]
    assert set(rep["summary"]) >= {"files", "errors", "warnings", "infos"}
    assert rep["summary"]["files"] == 2 and rep["summary"]["errors"] >= 1
    kinds = {f["path"]: f["kind"] for f in rep["files"]}
    assert kinds == {"a.md5anim": "md5anim", "box.md5mesh": "md5mesh"}
    diag = next(d for f in rep["files"] for d in f["diagnostics"] if d["rule"] == "weight-joint-out-of-range")
    assert set(diag) == {"code", "rule", "severity", "message", "line", "column", "end_line",
                         "end_column", "path", "help", "fix"}
    assert diag["help"]                         # every diagnostic says how to fix it
    assert diag["line"] == BAD_LINE and diag["severity"] == "error"
    assert diag["path"].startswith("meshes[0].weights[1]")
    from schemas.report import Report
    Report.model_validate(rep)


def test_json_lines(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "--format", "json-lines", "box.md5mesh", cwd=tmp_path)
    rows = [json.loads(s) for s in r.stdout.splitlines()]
    assert rows and all(row["file"] == "box.md5mesh" and "code" in row for row in rows)


def test_folder_recursion_and_sniffing(tmp_path):
    write(tmp_path, "models/a/box.md5mesh", MESH_OK)
    write(tmp_path, "models/b/walk.md5anim", ANIM_OK)
    write(tmp_path, "models/b/notes.txt", "not a model")
    write(tmp_path, "models/.git/x.md5mesh", MESH_BAD)   # VCS folders are skipped
    write(tmp_path, "odd.mesh_export", MESH_BAD)          # another extension: sniffed when named
    r = md5lint("check", "--format", "json", "models", cwd=tmp_path)
    paths = [f["path"] for f in json.loads(r.stdout)["files"]]
    assert paths == [os.path.join("models", "a", "box.md5mesh"), os.path.join("models", "b", "walk.md5anim")]
    assert r.returncode == 0
    r = md5lint("check", "--format", "json", "odd.mesh_export", cwd=tmp_path)
    rep = json.loads(r.stdout)
    assert rep["files"][0]["kind"] == "md5mesh" and r.returncode == 1


def test_stdin_with_filename(tmp_path):
    r = md5lint("check", "--format", "json", "--stdin-filename", "models/box.md5mesh", "-",
            cwd=tmp_path, stdin=MESH_BAD)
    assert r.returncode == 1, r.stderr
    f = json.loads(r.stdout)["files"][0]
    assert f["path"] == "models/box.md5mesh" and f["kind"] == "md5mesh"
    r = md5lint("check", "--stdin-filename", "box.md5mesh", "-", cwd=tmp_path, stdin=MESH_BAD)
    assert "weight 1 5 1" in r.stdout     # the text excerpt comes from the stdin bytes


def test_camera_and_unknown_files_are_reported_not_crashed_on(tmp_path):
    write(tmp_path, "x.md5camera", "garbage\n")
    write(tmp_path, "y.bin", "\x00\x01 nothing md5 here")
    r = md5lint("check", "--format", "json", "x.md5camera", "y.bin", cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    kinds = [f["kind"] for f in json.loads(r.stdout)["files"]]
    assert kinds[0] == "md5camera" and kinds[1] == "unknown"


def test_missing_path_is_usage_error(tmp_path):
    r = md5lint("check", "nope.md5mesh", cwd=tmp_path)
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.parametrize("flag", ["--select", "--ignore", "--extend-select"])
def test_unknown_selector_is_usage_error(tmp_path, flag):
    write(tmp_path, "box.md5mesh", MESH_OK)
    r = md5lint("check", flag, "no-such-rule", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 2 and "no-such-rule" in r.stderr


@pytest.mark.parametrize("sel", ["weight-joint-out-of-range", "MD4", "MD"])
def test_ignore_by_name_prefix_or_code(tmp_path, sel):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "--ignore", sel, "--format", "json", "box.md5mesh", cwd=tmp_path)
    rules = {d["rule"] for f in json.loads(r.stdout)["files"] for d in f["diagnostics"]}
    assert "weight-joint-out-of-range" not in rules
    assert r.returncode == 0


def test_select_only_listed(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD.replace("tri 0 0 1 2", "tri 0 0 0 2"))
    r = md5lint("check", "--select", "degenerate-triangle", "--format", "json", "box.md5mesh", cwd=tmp_path)
    rules = {d["rule"] for f in json.loads(r.stdout)["files"] for d in f["diagnostics"]}
    assert rules == {"degenerate-triangle"} and r.returncode == 0


def test_severity_override_flag(tmp_path):
    write(tmp_path, "tri.md5mesh", MESH_INFO)
    r = md5lint("check", "--severity", "degenerate-triangle=error", "tri.md5mesh", cwd=tmp_path)
    assert r.returncode == 1 and "error: " in r.stdout


def test_output_writes_extra_files_alongside_console(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_BAD)
    r = md5lint("check", "--output", "sarif:out/md5lint.sarif", "--output", "json:out/r.json",
            "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1
    assert "[weight-joint-out-of-range]" in r.stdout
    sarif = json.loads((tmp_path / "out/md5lint.sarif").read_text())
    assert sarif["version"] == "2.1.0" and sarif["runs"][0]["results"]
    assert json.loads((tmp_path / "out/r.json").read_text())["summary"]["errors"] >= 1
    bad = md5lint("check", "--output", "sarif", "box.md5mesh", cwd=tmp_path)
    assert bad.returncode == 2 and "FORMAT:PATH" in bad.stderr


def test_statistics(tmp_path):
    write(tmp_path, "a.md5mesh", MESH_BAD)
    write(tmp_path, "b.md5mesh", MESH_BAD)
    r = md5lint("check", "--statistics", ".", cwd=tmp_path)
    line = next(s for s in r.stdout.splitlines() if "weight-joint-out-of-range" in s)
    assert line.split()[0] == "2" and "in 2 files" in line
    r = md5lint("check", "--statistics", "--format", "json", ".", cwd=tmp_path)
    row = next(x for x in json.loads(r.stdout) if x["rule"] == "weight-joint-out-of-range")
    assert row["count"] == 2 and row["files"] == 2


def test_explicit_mesh_pairing_runs(tmp_path):
    write(tmp_path, "m/box.md5mesh", MESH_OK)
    write(tmp_path, "a/walk.md5anim", ANIM_OK)
    r = md5lint("check", "--format", "json", "--mesh", "m/box.md5mesh", "a/walk.md5anim", cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    files = json.loads(r.stdout)["files"]
    assert [f["path"] for f in files] == ["m/box.md5mesh", "a/walk.md5anim"]
    r = md5lint("check", "--mesh", "m/missing.md5mesh", "a/walk.md5anim", cwd=tmp_path)
    assert r.returncode == 2


def test_internal_error_exits_2_never_0(tmp_path, monkeypatch):
    write(tmp_path, "box.md5mesh", MESH_OK)

    def boom(*a, **k):
        raise RuntimeError("kaboom")
    monkeypatch.setattr("app.pipeline.check", boom)
    r = md5lint("check", tmp_path / "box.md5mesh")
    assert r.returncode == 2
    assert "internal error" in r.stderr and "kaboom" in r.stderr


def test_usage_errors_exit_2():
    assert md5lint("check", "--format", "nope").returncode == 2
    assert md5lint("bogus-command").returncode == 2
    assert md5lint().returncode == 2
    assert md5lint("check", "--jobs", "0", ".").returncode == 2


def test_rules_listing_formats():
    r = md5lint("rules")
    assert r.returncode == 0 and "MD901" in r.stdout and "weight-joint-out-of-range" in r.stdout
    rows = json.loads(md5lint("rules", "--format", "json").stdout)
    one = next(x for x in rows if x["name"] == "unused-suppression")
    assert one["code"] == "MD901" and one["severity"] == "info" and one["summary"]
    md = md5lint("rules", "--format", "markdown").stdout
    assert md.startswith("| Code | Name | Severity")


@pytest.mark.parametrize("name", ["unused-suppression", "MD901", "md901"])
def test_rule_docs(name):
    r = md5lint("rule", name)
    assert r.returncode == 0
    assert r.stdout.startswith("MD901 unused-suppression") and "What it does" in r.stdout


def test_unknown_rule_docs_exit_2():
    r = md5lint("rule", "unused-supression")
    assert r.returncode == 2 and "did you mean" in r.stderr


def test_help_and_version_exit_0():
    assert md5lint("--help").returncode == 0
    assert md5lint("check", "--help").returncode == 0
    r = md5lint("--version")
    assert r.returncode == 0 and r.stdout.startswith("md5lint ")


def test_fifo_argument_does_not_hang(tmp_path):
    os.mkfifo(tmp_path / "pipe.md5mesh")
    write(tmp_path, "box.md5mesh", MESH_OK)
    r = md5lint("check", "pipe.md5mesh", "box.md5mesh", cwd=tmp_path)
    assert r.returncode == 1 and "pipe.md5mesh:1:1: MD903 error: Not read: a FIFO (named pipe)" in r.stdout
    r = md5lint("check", ".", cwd=tmp_path)
    assert r.returncode == 0 and "pipe.md5mesh: skipped (a FIFO (named pipe))" in r.stdout


def test_new_flags_and_rules_are_listed():
    r = md5lint("check", "--help")
    assert "--no-disk-pairing" in r.stdout and "--disk-bounds" in r.stdout
    listing = md5lint("rules").stdout
    assert all(code in listing for code in ("MD605", "MD606", "MD903"))


# ---- as a real process: what only a process has (more untrusted input: tests/cli/test_untrusted.py) ----

def test_import_is_light_and_check_path_avoids_server_deps(tmp_path):
    p = write(tmp_path, "box.md5mesh", MESH_OK)
    code = ("import sys\nimport app.cli\n"
            "heavy = ('fastapi', 'uvicorn', 'jsonschema', 'starlette', 'httpx')\n"
            "print(sorted(m for m in (*heavy, 'pydantic', 'numpy') if m in sys.modules))\n"
            f"rc = app.cli.main(['check', '--format', 'json', {str(p)!r}])\n"
            "print(sorted(m for m in heavy if m in sys.modules), rc, file=sys.stderr)\n")
    e = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=e, timeout=120)
    assert r.stdout.splitlines()[0] == "[]"
    assert r.stderr.strip().splitlines()[-1] == "[] 0"


def test_console_script_installed(tmp_path):
    exe = Path(sys.executable).parent / "md5lint"
    if not exe.exists():
        pytest.skip("md5lint console script not installed in this environment")
    r = subprocess.run([str(exe), "rules"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "MD901" in r.stdout
    # stdin and stdout real pipes: a file piped in, the report piped out
    env = {k: v for k, v in os.environ.items() if k != "GITHUB_ACTIONS"}
    r = subprocess.run([str(exe), "check", "--stdin-filename", "box.md5mesh", "-"], input=MESH_BAD, cwd=tmp_path,
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 1 and "weight 1 5 1" in r.stdout and "[weight-joint-out-of-range]" in r.stdout


def test_serve_starts_uvicorn_with_the_app(tmp_path):
    pytest.importorskip("uvicorn")
    httpx = pytest.importorskip("httpx")
    if not (ROOT / "app" / "main.py").is_file():
        pytest.skip("app/main.py (the REST app) not written yet")
    import socket
    import time
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    e = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)], cwd=tmp_path,
                            env=e, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 120
        status = None
        while time.monotonic() < deadline and proc.poll() is None:
            try:
                status = httpx.get(f"http://127.0.0.1:{port}/docs", timeout=2).status_code
                break
            except httpx.HTTPError:
                time.sleep(0.3)
        assert status == 200, proc.stdout.read().decode() if proc.poll() is not None else "no answer"
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def test_closed_stdin_is_a_usage_error_not_a_crash(tmp_path):
    write(tmp_path, "box.md5mesh", MESH_OK)
    e = dict(os.environ, PYTHONPATH=str(ROOT))
    e.pop("GITHUB_ACTIONS", None)

    def closed(*args):
        return subprocess.run([sys.executable, "-m", "app.cli", *args], cwd=tmp_path, capture_output=True,
                              text=True, env=e, timeout=300, preexec_fn=lambda: os.close(0))
    r = closed("check", "-")
    assert r.returncode == 2 and "cannot read stdin" in r.stderr and "internal error" not in r.stderr
    r = closed("check", "box.md5mesh")          # stdin is only read for `-`
    assert r.returncode == 0 and "All checks passed" in r.stdout


def test_bad_md5lint_setting_names_the_variable(tmp_path):
    """A process of its own: the settings are read once per process (app.settings.get_settings), and
    were this to start the server after all, it would serve until killed."""
    pytest.importorskip("uvicorn")
    r = md5lint_process("serve", cwd=tmp_path, env={"MD5LINT_PORT": "abc"}, timeout=120)
    assert r.returncode == 2
    assert "MD5LINT_PORT='abc'" in r.stderr and "65535" in r.stderr and "report this bug" not in r.stderr
