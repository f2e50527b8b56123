"""The ``md5lint`` command line: ``check``, ``rules``, ``rule`` and ``serve``.

Exit codes (ruff/ESLint convention): 0 = nothing at or above ``--fail-on``; 1 = findings at or
above it; 2 = a usage or configuration error, or an internal failure (never reported as 0).

Kept light on purpose: importing this module loads only the standard library. The check path
adds pydantic and numpy (through the reader and rules); fastapi/uvicorn are imported only by
``serve``, and each output format's module only when it is used.
"""
from __future__ import annotations

import argparse
import os
import sys

from app.console import console_format, write_stdout
from app.errors import UsageError

FAIL_ON = ("error", "warning", "info", "never")   # schemas.report.FAIL_ON (not imported: keeps start-up light)

FORMAT_NAMES = ("text", "concise", "json", "json-lines", "sarif", "github", "junit", "gitlab")


class _Parser(argparse.ArgumentParser):
    def error(self, message):   # argparse's own errors are usage errors too (exit 2)
        raise UsageError(f"{message}\n(see `{self.prog} --help`)")


def _split(values) -> list[str]:
    out: list[str] = []
    for v in values or ():
        out.extend(x.strip() for x in v.split(",") if x.strip())
    return out


def build_parser() -> argparse.ArgumentParser:
    from app import __version__
    p = _Parser(prog="md5lint", description="Validate and lint id Tech 4 MD5 model files "
                "(.md5mesh, .md5anim, .md5camera).")
    p.add_argument("--version", action="version", version=f"md5lint {__version__}")
    sub = p.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    c = sub.add_parser("check", help="check files and folders",
                       description="Check MD5 files. Folders are searched recursively for .md5mesh, "
                       ".md5anim, .md5camera and .def files; other files are sniffed; - reads stdin.")
    c.add_argument("paths", nargs="*", metavar="PATH", help="files or folders (default: .); - for stdin")
    c.add_argument("--stdin-filename", metavar="NAME", help="name (and so kind) of the stdin input")
    c.add_argument("--mesh", metavar="MESH", help="check every given md5anim against this md5mesh")
    c.add_argument("--format", choices=FORMAT_NAMES, default=None,
                   help="console output format (default: text; github when GITHUB_ACTIONS=true)")
    c.add_argument("--output", action="append", default=[], metavar="FORMAT:PATH",
                   help="also write FORMAT to PATH (repeatable), e.g. sarif:md5lint.sarif")
    c.add_argument("--statistics", action="store_true", help="print counts per rule instead of findings")
    c.add_argument("--color", choices=("auto", "always", "never"), default="auto",
                   help="colour the text and concise output: auto (default) = when stdout is a terminal and "
                        "NO_COLOR is unset (FORCE_COLOR forces it); files written with --output never are")
    c.add_argument("--force-exclude", action="store_true",
                   help="apply the configuration's exclude globs to files named on the command line too "
                        "(as pre-commit passes them)")
    c.add_argument("--respect-gitignore", action=argparse.BooleanOptionalAction, default=None,
                   help="folder walks skip what .gitignore, .ignore and .git/info/exclude ignore "
                        "(default: the configuration's respect-gitignore, else yes)")
    c.add_argument("--fail-on", choices=FAIL_ON,
                   help="lowest severity that makes the exit code 1 (default: error)")
    c.add_argument("--select", action="append", metavar="RULES",
                   help="only these rules (codes, prefixes or names, comma separated)")
    c.add_argument("--extend-select", action="append", metavar="RULES", help="add to the selection")
    c.add_argument("--ignore", action="append", metavar="RULES", help="rules to disable")
    c.add_argument("--severity", action="append", metavar="RULE=LEVEL",
                   help="override a rule's severity (repeatable)")
    c.add_argument("--max-diagnostics-per-file", type=int, metavar="N",
                   help="list at most N diagnostics per file, errors first "
                        "(0: only the safety cap, 1,000 + 1 per 200 bytes)")
    c.add_argument("--jobs", "-j", type=int, metavar="N", help="parallel workers (default: cores)")
    c.add_argument("--config", metavar="PATH", help="use this md5lint.toml or pyproject.toml for all files")
    c.add_argument("--isolated", action="store_true", help="ignore all configuration files")
    c.add_argument("--show-settings", action="store_true",
                   help="print the resolved configuration and its source, then exit")
    c.add_argument("--baseline", metavar="FILE", help="report only findings not recorded in FILE")
    c.add_argument("--write-baseline", metavar="FILE", help="record the current findings in FILE")
    c.add_argument("--no-inline-suppressions", action="store_true",
                   help="ignore `// md5lint: ignore[...]` comments")
    c.add_argument("--no-disk-pairing", action="store_true",
                   help="pair only among the given files (no .def, mesh or anim lookups on disk)")
    c.add_argument("--disk-bounds", action="store_true",
                   help="also check meshes against the bounds of their anims on disk (MD606; reads them whole)")
    c.add_argument("--fix", action="store_true", help="apply the safe fixes in place (stdin: print the fixed file)")
    c.add_argument("--unsafe-fixes", action="store_true", help="with --fix or --diff: apply unsafe fixes too")
    c.add_argument("--diff", action="store_true", help="print the fixes as a diff, write nothing (exit 1 if any)")
    c.add_argument("--fixable", action="append", metavar="RULES", help="only fix these rules (replaces fixable)")
    c.add_argument("--unfixable", action="append", metavar="RULES", help="never fix these rules")

    r = sub.add_parser("rules", help="list the rule catalogue")
    r.add_argument("--format", choices=("text", "json", "markdown"), default="text")
    one = sub.add_parser("rule", help="show one rule's documentation")
    one.add_argument("name", metavar="NAME-OR-CODE")
    one.add_argument("--format", choices=("text", "json", "markdown"), default="text")

    s = sub.add_parser("serve", help="run the REST service (uvicorn app.main:app)")
    s.add_argument("--host", default=None, help="interface to bind (default: MD5LINT_HOST, else 127.0.0.1)")
    s.add_argument("--port", type=int, default=None, help="TCP port (default: MD5LINT_PORT, else 8000)")
    s.add_argument("--workers", type=int, default=None, help="server processes (default: MD5LINT_WORKERS, else 1)")
    return p


# ---- check -------------------------------------------------------------------------------

def _request(args):
    from app.check import CheckRequest
    from app.config import cli_overrides
    from rules.engine import ConfigError
    if args.jobs is not None and args.jobs < 1:
        raise UsageError("--jobs must be >= 1")
    try:
        overrides = cli_overrides(select=_split(args.select) if args.select else None,
                                  extend_select=_split(args.extend_select), ignore=_split(args.ignore),
                                  fail_on=args.fail_on, severity=_split(args.severity),
                                  cap=args.max_diagnostics_per_file,
                                  disk_pairing=False if args.no_disk_pairing else None,
                                  disk_bounds=True if args.disk_bounds else None,
                                  fixable=_split(args.fixable) if args.fixable else None,
                                  unfixable=_split(args.unfixable), respect_gitignore=args.respect_gitignore)
    except ConfigError as e:
        raise UsageError(str(e)) from None
    return CheckRequest(paths=list(args.paths), stdin_name=args.stdin_filename, mesh=args.mesh,
                        config=args.config, isolated=args.isolated, overrides=overrides, jobs=args.jobs,
                        inline_suppressions=not args.no_inline_suppressions,
                        force_exclude=args.force_exclude, baseline=args.baseline,
                        write_baseline=args.write_baseline, fix=args.fix,
                        unsafe_fixes=args.unsafe_fixes, diff=args.diff)


def cmd_check(args) -> int:
    from app import check
    from app.console import emit
    from app.formats import parse_outputs
    try:
        outputs = parse_outputs(args.output)
    except ValueError as e:
        raise UsageError(str(e)) from None
    req = _request(args)
    if args.show_settings:
        write_stdout("\n".join(check.show_settings(req)) + "\n")
        return 0
    outcome = check.run(req)   # stdin is read only for `-` (app.inputs.read_stdin)
    for line in outcome.warnings:   # inputs that match no model file
        print(line, file=sys.stderr)
    if outcome.baseline_written is not None:
        print(f"md5lint: wrote {outcome.baseline_written:,} findings to baseline {args.write_baseline}",
              file=sys.stderr)
    fx = outcome.fixes
    if fx is None or not fx.diff_mode:   # --diff: only the diff; fixing stdin: the report on stderr
        emit(outcome, outputs, fmt=console_format(args.format), statistics=args.statistics, color=args.color,
             unsafe_fixes=args.unsafe_fixes, err=fx is not None and fx.stdin is not None)
    if fx is not None:   # the diff or the fixed stdin input, then the notes and the summary line
        out, notes = fx.console(outcome.report.summary, console_format(args.format) in ("text", "concise"))
        write_stdout(out)
        for line in notes:
            print(line, file=sys.stderr)
    if outcome.crashed:   # a check crashed: the run is an internal failure, never a success
        print(f"md5lint: internal error: a check failed on {', '.join(outcome.crashed)} (see MD902 above); "
              "please report this bug", file=sys.stderr)
    return outcome.exit_code


# ---- rules / rule / serve ----------------------------------------------------------------

def cmd_rules(args) -> int:
    from app import docs
    write_stdout(docs.render_catalogue(args.format))
    return 0


def cmd_rule(args) -> int:
    from app import docs
    write_stdout(docs.render_rule(args.name, args.format))
    return 0


def cmd_serve(args) -> int:
    from app.serve import serve
    serve(host=args.host, port=args.port, workers=args.workers)
    return 0


COMMANDS = {"check": cmd_check, "rules": cmd_rules, "rule": cmd_rule, "serve": cmd_serve}


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script; returns the exit code (also via SystemExit)."""
    if argv is None and sys.argv[1:2] == ["check"]:
        # a short-lived process: no cyclic garbage collection while the modules are imported
        # (tens of ms at start-up, the pre-commit case); app.jobs.run turns it back on.
        import gc
        gc.disable()
        # md5lint parallelises with processes (--jobs); BLAS threads only cost start-up time
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    code = _main(sys.argv[1:] if argv is None else list(argv))
    if argv is None:
        raise SystemExit(code)
    return code


def _main(argv: list[str]) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if not args.command:
            parser.print_help(sys.stderr)
            return 2
        return COMMANDS[args.command](args)
    except UsageError as e:
        print(f"md5lint: error: {e}", file=sys.stderr)
        return 2
    except SystemExit as e:   # --help / --version exit 0; anything else is not a success
        return 0 if e.code in (0, None) else 2
    except KeyboardInterrupt:
        print("md5lint: interrupted", file=sys.stderr)
        return 2
    except MemoryError:
        print("md5lint: error: out of memory (check fewer or smaller files at a time)", file=sys.stderr)
        return 2
    except Exception as e:   # an internal failure must never look like success
        import traceback
        print(f"md5lint: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        if os.environ.get("MD5LINT_DEBUG"):
            traceback.print_exc()
        else:
            print("md5lint: set MD5LINT_DEBUG=1 for the traceback; please report this bug",
                  file=sys.stderr)
        return 2


if __name__ == "__main__":
    main()
