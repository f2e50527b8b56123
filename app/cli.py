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
from pathlib import Path

RANK = {"info": 1, "warning": 2, "error": 3, "never": 99}
FORMAT_NAMES = ("text", "concise", "json", "json-lines", "sarif", "github", "junit", "gitlab")


class UsageError(Exception):
    """A problem with the command line, a path or a configuration: exit code 2."""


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
    c.add_argument("--force-exclude", action="store_true",
                   help="apply the configuration's exclude globs to files named on the command line too "
                        "(as pre-commit passes them)")
    c.add_argument("--fail-on", choices=("error", "warning", "info", "never"),
                   help="lowest severity that makes the exit code 1 (default: error)")
    c.add_argument("--select", action="append", metavar="RULES",
                   help="only these rules (codes, prefixes or names, comma separated)")
    c.add_argument("--extend-select", action="append", metavar="RULES", help="add to the selection")
    c.add_argument("--ignore", action="append", metavar="RULES", help="rules to disable")
    c.add_argument("--severity", action="append", metavar="RULE=LEVEL",
                   help="override a rule's severity (repeatable)")
    c.add_argument("--max-diagnostics-per-file", type=int, metavar="N",
                   help="list at most N diagnostics per file, errors first (0 = no cap)")
    c.add_argument("--jobs", "-j", type=int, metavar="N", help="parallel workers (default: cores)")
    c.add_argument("--config", metavar="PATH", help="use this md5lint.toml or pyproject.toml for all files")
    c.add_argument("--isolated", action="store_true", help="ignore all configuration files")
    c.add_argument("--show-settings", action="store_true",
                   help="print the resolved configuration and its source, then exit")
    c.add_argument("--baseline", metavar="FILE", help="report only findings not recorded in FILE")
    c.add_argument("--write-baseline", metavar="FILE", help="record the current findings in FILE")
    c.add_argument("--no-inline-suppressions", action="store_true",
                   help="ignore `// md5lint: ignore[...]` comments")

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

def _collect(args) -> list:
    from app.jobs import Item, sniff_file, walk
    items: list[Item] = []
    seen: set[str] = set()

    def add(path: str, kind=None, explicit: bool = True):
        key = os.path.realpath(path)
        if key in seen:
            return
        seen.add(key)
        try:
            size = os.path.getsize(path)
        except OSError:
            size = 0
        items.append(Item(index=len(items), path=path, disk=path, kind=kind, size=size, explicit=explicit))

    paths = list(args.paths)
    if args.mesh:
        if not os.path.isfile(args.mesh):
            raise UsageError(f"--mesh: no such file: {args.mesh}")
        if not paths:
            raise UsageError("--mesh needs the md5anim files to check against it")
        add(args.mesh, "md5mesh")
    for raw in paths or ["."]:
        if raw == "-":
            data = sys.stdin.buffer.read()
            name = args.stdin_filename or "-"
            from app.jobs import _kind_of
            items.append(Item(index=len(items), path=name, data=data,
                              kind=_kind_of(name, data[:65536]), size=len(data)))
            continue
        if os.path.isdir(raw):
            for f in walk(raw):
                add(os.path.normpath(f), explicit=False)
        elif os.path.isfile(raw):
            add(raw if not raw.startswith("./") else os.path.normpath(raw), sniff_file(raw))
        else:
            raise UsageError(f"no such file or folder: {raw}")
    return items


def _settings(args):
    from app.settings_file import Discovery, SettingsError, validate_selectors, validate_severity
    try:
        disc = Discovery(config=Path(args.config) if args.config else None, isolated=args.isolated)
        cli = {
            "select": validate_selectors(_split(args.select), "--select") if args.select else None,
            "extend_select": validate_selectors(_split(args.extend_select), "--extend-select"),
            "ignore": validate_selectors(_split(args.ignore), "--ignore"),
            "fail_on": args.fail_on,
        }
        sev = {}
        for item in _split(args.severity):
            if "=" not in item:
                raise SettingsError(f"--severity expects RULE=LEVEL, got {item!r}")
            k, v = item.split("=", 1)
            sev[k.strip()] = v.strip()
        cli["severity"] = validate_severity(sev, "--severity") if sev else ()
    except SettingsError as e:
        raise UsageError(str(e)) from None
    if args.max_diagnostics_per_file is not None and args.max_diagnostics_per_file < 0:
        raise UsageError("--max-diagnostics-per-file must be >= 0")
    return disc, cli


def _layer(disc, cli, path, cache: dict, args):
    from dataclasses import replace

    from app.settings_file import SettingsError
    try:
        base = disc.for_path(path)
    except SettingsError as e:
        raise UsageError(str(e)) from None
    key = id(base)
    if key not in cache:
        s = base.with_cli(**cli)
        if args.max_diagnostics_per_file is not None:
            s = replace(s, max_diagnostics_per_file=args.max_diagnostics_per_file)
        try:
            from rules.engine import ConfigError, resolve
            rc = resolve(s.lint_config())
        except ConfigError as e:
            raise UsageError(f"{s.source or 'command line'}: {e}") from None
        cache[key] = (len(cache), s, rc)
    return cache[key][:2]


def _show_settings(args, disc, cli) -> int:
    import json

    from rules.engine import resolve
    target = next((p for p in args.paths if p != "-"), None) or args.stdin_filename
    probe = target
    if target and os.path.isdir(target):
        probe = os.path.join(target, "_")
    _, s = _layer(disc, cli, probe, {}, args)
    rc = resolve(s.lint_config())
    desc = s.describe()
    print(f"Settings for {target or os.getcwd()}")
    print(f"  source: {desc.pop('source') or '(defaults: no configuration file found)'}")
    for k, v in desc.items():
        print(f"  {k}: {json.dumps(v)}")
    print(f"  enabled rules ({len(rc.rules)}): {', '.join(r.code + ' ' + r.name for r in rc.rules)}")
    return 0


def _cap(fr, cap: int) -> None:
    if not cap or len(fr.diagnostics) <= cap:
        return
    from rules.engine import finish
    before: dict[str, int] = {}
    for d in fr.diagnostics:
        before[d.severity] = before.get(d.severity, 0) + 1
    kept = finish(fr.diagnostics, cap)
    for d in kept:
        before[d.severity] -= 1
    fr.diagnostics[:] = kept
    fr.truncated = True
    for k, v in before.items():   # on top of what the engine's per-rule cap already counted
        if v:
            fr.omitted[k] = fr.omitted.get(k, 0) + v


def _parse_outputs(specs) -> list[tuple[str, str]]:
    out = []
    for spec in specs:
        fmt, sep, path = spec.partition(":")
        if not sep or not path:
            raise UsageError(f"--output expects FORMAT:PATH, got {spec!r}")
        if fmt not in FORMAT_NAMES:
            raise UsageError(f"--output: unknown format {fmt!r}; choose from {', '.join(FORMAT_NAMES)}")
        out.append((fmt, path))
    return out


def cmd_check(args) -> int:
    outputs = _parse_outputs(args.output)
    if args.jobs is not None and args.jobs < 1:
        raise UsageError("--jobs must be >= 1")
    disc, cli = _settings(args)
    if args.show_settings:
        return _show_settings(args, disc, cli)
    items = _collect(args)
    cache: dict = {}
    kept = []
    for it in items:
        it.settings_key, s = _layer(disc, cli, it.path if it.disk or it.path != "-" else None, cache, args)
        # `exclude` skips files found in folders; named files too with --force-exclude (pre-commit)
        if it.disk and s.excludes(it.path) and (not it.explicit or args.force_exclude):
            continue
        it.index = len(kept)
        kept.append(it)
    items = kept
    ordered = sorted(cache.values(), key=lambda t: t[0])
    settings_list = [s for _, s, _ in ordered]
    resolved = {i: rc for i, _, rc in ordered}
    baseline = None
    if args.baseline:
        from app.baseline import Baseline, BaselineError
        try:
            baseline = Baseline(Path(args.baseline))
        except BaselineError as e:
            raise UsageError(str(e)) from None

    from app import jobs
    groups = jobs.make_groups(items, mesh=items[0].path if args.mesh and items else None)
    reports = jobs.run(groups, settings_list, args.jobs or jobs.default_jobs(),
                       inline=not args.no_inline_suppressions, resolved=resolved)

    if args.write_baseline:
        from app import baseline as bl
        try:
            n = bl.write(Path(args.write_baseline), reports)
        except bl.BaselineError as e:
            raise UsageError(str(e)) from None
        print(f"md5lint: wrote {n:,} findings to baseline {args.write_baseline}", file=sys.stderr)
    if baseline is not None:
        for fr in reports:
            fr.suppressed += baseline.filter(fr)
    for it, fr in zip(items, reports):
        _cap(fr, settings_list[it.settings_key].cap)

    from app.service import make_report
    report = make_report(reports)
    _emit(args, report, items, outputs)

    crashed = [fr.path for fr in reports if any(d.code == "MD902" for d in fr.diagnostics)]
    if crashed:   # a check crashed: the run is an internal failure, never a success
        print(f"md5lint: internal error: a check failed on {', '.join(crashed)} (see MD902 above); "
              "please report this bug", file=sys.stderr)
        return 2
    failed = False
    for it, fr in zip(items, reports):
        threshold = RANK[settings_list[it.settings_key].effective_fail_on]
        sevs = [d.severity for d in fr.diagnostics] + [k for k, v in fr.omitted.items() if v]
        if any(RANK[s] >= threshold for s in sevs):
            failed = True
    return 1 if failed else 0


def _emit(args, report, items, outputs) -> None:
    from app.formats import RenderContext, render
    stdin_data = {it.path: it.data for it in items if it.data is not None}

    def source(path: str):
        if path in stdin_data:
            return stdin_data[path]
        try:
            with open(path, "rb") as fh:
                return fh.read()
        except OSError:
            return None

    ctx = RenderContext(report=report, source=source, statistics=args.statistics)
    for fmt, path in outputs:
        file_ctx = RenderContext(report=report, source=source)
        text = render(fmt, file_ctx)
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            with open(path, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
        except OSError as e:
            raise UsageError(f"--output: cannot write {path}: {e}") from None
    _write_stdout(render(console_format(args.format), ctx))


def console_format(chosen: str | None) -> str:
    """The console format: the one asked for, else workflow annotations inside GitHub Actions
    (as yamllint does), else text."""
    if chosen:
        return chosen
    return "github" if os.environ.get("GITHUB_ACTIONS") == "true" else "text"


def _write_stdout(text: str) -> None:
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:   # `md5lint check | head`
        try:
            sys.stdout = open(os.devnull, "w")
        except OSError:
            pass


# ---- rules / rule / serve ----------------------------------------------------------------

def cmd_rules(args) -> int:
    from rules import registry
    rules = registry.all_rules()
    if args.format == "json":
        import json

        from app import docs
        _write_stdout(json.dumps([docs.rule_json(r) for r in rules], indent=2) + "\n")
    elif args.format == "markdown":
        from app import docs
        _write_stdout(docs.catalogue_table())
    else:
        w = max((len(r.name) for r in rules), default=4)
        lines = [f"{r.code}  {r.name:<{w}}  {r.severity:<7}  {r.summary}" for r in rules]
        _write_stdout("\n".join(lines) + "\n")
    return 0


def cmd_rule(args) -> int:
    import difflib

    from app import docs
    from rules import registry
    r = registry.get(args.name.strip())
    if r is None:
        names = [x.name for x in registry.all_rules()] + [x.code for x in registry.all_rules()]
        close = difflib.get_close_matches(args.name, names, n=3)
        hint = f"; did you mean {', '.join(close)}?" if close else "; see `md5lint rules`"
        raise UsageError(f"unknown rule {args.name!r}{hint}")
    if args.format == "json":
        import json
        _write_stdout(json.dumps(docs.rule_json(r), indent=2) + "\n")
    elif args.format == "markdown":
        _write_stdout(docs.rule_markdown(r, heading_level=1))
    else:
        _write_stdout(docs.rule_text(r))
    return 0


def cmd_serve(args) -> int:
    try:
        import uvicorn
    except ImportError:
        raise UsageError("`md5lint serve` needs uvicorn (pip install uvicorn)") from None
    from app.settings import get_settings
    settings = get_settings()
    uvicorn.run("app.main:app", host=args.host or settings.host, port=args.port or settings.port,
                workers=args.workers or settings.workers)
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
