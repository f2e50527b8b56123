"""Colour in the text and concise formats: on for a terminal, off for pipes and files, NO_COLOR,
FORCE_COLOR and --color never/always (ruff-like)."""
from __future__ import annotations

import io

import pytest

from app.formats import use_color

from .conftest import ESC, cli, cli_on_tty, diag, rendered, report


class _Tty(io.StringIO):
    def isatty(self):
        return True


@pytest.mark.parametrize("mode, env, tty, want", [
    ("auto", {}, True, True),                                   # a terminal
    ("auto", {}, False, False),                                 # a pipe or a file
    ("auto", {"NO_COLOR": "1"}, True, False),
    ("auto", {"NO_COLOR": "anything"}, True, False),            # any non-empty value
    ("auto", {"NO_COLOR": ""}, True, True),                     # empty = unset
    ("auto", {"FORCE_COLOR": "1"}, False, True),
    ("auto", {"FORCE_COLOR": ""}, False, False),
    ("auto", {"FORCE_COLOR": "1", "NO_COLOR": "1"}, True, False),   # NO_COLOR wins
    ("auto", {"TERM": "dumb"}, True, False),
    ("always", {"NO_COLOR": "1"}, False, True),                 # the option wins over both
    ("never", {"FORCE_COLOR": "1"}, True, False),
])
def test_use_color(mode, env, tty, want):
    stream = _Tty() if tty else io.StringIO()
    assert use_color(mode, stream, env) is want


def test_use_color_survives_odd_streams():
    assert use_color("auto", None, {}) is False
    closed = io.StringIO()
    closed.close()
    assert use_color("auto", closed, {}) is False


SOURCE = {"a.md5mesh": b"MD5Version 10\n\tweight 1 5 1 ( 1 0 0 )\n"}


def _rep():
    return report(("a.md5mesh", [
        diag("error", 2, code="MD403", rule="weight-joint-out-of-range", help="Point the weight at a joint",
             fix="safe", column=10),
        diag("warning", 2, column=12), diag("info", 2, code="MD407", rule="degenerate-triangle")]))


def test_text_colours_severity_code_caret_and_help():
    out = rendered("text", _rep(), SOURCE, color=True)
    assert f"{ESC}1;31merror{ESC}0m" in out and f"{ESC}1;33mwarning{ESC}0m" in out \
        and f"{ESC}1;34minfo{ESC}0m" in out                       # severity coloured
    assert f"{ESC}1mMD403{ESC}0m" in out                          # code bold
    assert f"{ESC}36m[*]{ESC}0m" in out                           # the fix marker
    assert f"{ESC}1;31m^^^{ESC}0m" in out                         # caret in the severity's colour
    assert f"{ESC}1;36m= help:{ESC}0m Point the weight at a joint" in out
    # the same text once the escape codes are gone
    import re
    assert re.sub(r"\x1b\[[0-9;]*m", "", out) == rendered("text", _rep(), SOURCE)


def test_concise_colours_and_plain_has_none():
    out = rendered("concise", _rep(), color=True)
    assert f"{ESC}1;31merror{ESC}0m" in out and f"{ESC}1mMD403{ESC}0m" in out
    for fmt in ("text", "concise", "github", "json", "sarif", "junit", "gitlab", "json-lines"):
        assert ESC not in rendered(fmt, _rep(), SOURCE), fmt
    # colour is for the console formats only
    for fmt in ("github", "json", "sarif", "junit", "gitlab", "json-lines"):
        assert ESC not in rendered(fmt, _rep(), SOURCE, color=True), fmt


def test_cli_pipe_is_plain_and_color_always_forces(models):
    plain = cli("check", "box.md5mesh", cwd=models)
    assert plain.returncode == 1 and ESC not in plain.stdout and "error" in plain.stdout
    forced = cli("check", "--color", "always", "box.md5mesh", cwd=models, NO_COLOR="1")
    assert forced.returncode == 1 and f"{ESC}1;31merror" in forced.stdout
    env_forced = cli("check", "--format", "concise", "box.md5mesh", cwd=models, FORCE_COLOR="1")
    assert f"{ESC}1;31merror" in env_forced.stdout
    both = cli("check", "box.md5mesh", cwd=models, FORCE_COLOR="1", NO_COLOR="1")
    assert ESC not in both.stdout
    never = cli("check", "--color", "never", "box.md5mesh", cwd=models, FORCE_COLOR="1")
    assert ESC not in never.stdout and never.returncode == 1


def test_cli_terminal_gets_colour_unless_no_color_or_never(models):
    code, out = cli_on_tty("check", "box.md5mesh", cwd=models)
    assert code == 1 and f"{ESC}1;31merror" in out
    code, out = cli_on_tty("check", "box.md5mesh", cwd=models, NO_COLOR="1")
    assert code == 1 and ESC not in out and "error" in out
    code, out = cli_on_tty("check", "--color", "never", "--format", "concise", "box.md5mesh", cwd=models)
    assert code == 1 and ESC not in out


def test_files_written_with_output_never_get_colour(models):
    r = cli("check", "--color", "always", "--output", "text:report.txt", "--output", "concise:c.txt",
            "box.md5mesh", cwd=models)
    assert r.returncode == 1 and ESC in r.stdout
    for name in ("report.txt", "c.txt"):
        text = (models / name).read_text()
        assert "weight-joint-out-of-range" in text and ESC not in text, name


def test_bad_color_value_is_a_usage_error(models):
    r = cli("check", "--color", "sometimes", "box.md5mesh", cwd=models)
    assert r.returncode == 2 and "--color" in r.stderr
