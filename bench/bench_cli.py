#!/usr/bin/env python3
"""Benchmark the whole `md5lint check --format json FILE` process against two baselines.

    python bench/bench_cli.py [--runs-big 3] [--runs-small 10] [--only NAME,...]
                              [--json OUT] [--md5lint-cmd TEMPLATE] [--no-assimp]

Files are generated once with the project's generator (tests/generate.py, no
../shared needed) into bench/out/ (gitignored). For every file and every repetition, round-robin:
  md5lint   `md5lint check --format json FILE` (the console script next to
            this interpreter), stdout to /dev/null; exit 0 or 1 is success
  floor     `python bench/floor.py FILE` (the numpy floor, same interpreter)
  assimp    `assimp info FILE -r` (Debian assimp-utils, the C++ loader) when on PATH
Wall time is the whole process (interpreter start included); peak RSS is the
child's own ru_maxrss from os.wait4. Ratios use the best-of-N times.
See bench/README.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import common  # noqa: E402
from common import BENCH_DIR, OUT_DIR, SPECS, Series, child_env, ensure_file, loadavg, run_once  # noqa: E402

TARGET_FLOOR = 1.3
TARGET_ASSIMP = 2.5
TARGET_RSS = 4.0
TARGET_SMALL_S = 0.25


def md5lint_exe() -> str:
    return str(Path(sys.executable).parent / "md5lint")


def build_cmds(path: Path, args) -> dict[str, list[str]]:
    tmpl = args.md5lint_cmd or (shlex.quote(md5lint_exe()) + " check --format json {file}")
    cmds = {"md5lint": shlex.split(tmpl.replace("{file}", shlex.quote(str(path))))}
    cmds["floor"] = [sys.executable, str(BENCH_DIR / "floor.py"), str(path)]
    if not args.no_assimp and shutil.which("assimp"):
        # assimp 5.2's `info` wants the file before the flags (`info -r FILE` fails to open "-r")
        cmds["assimp"] = [shutil.which("assimp"), "info", str(path), "-r"]
    return cmds


def ok_code(tool: str, code: int) -> bool:
    if tool == "md5lint":
        return code in (0, 1)   # 1 = diagnostics at/above --fail-on: still a successful run
    return code == 0


def check_output(cmd: list[str]) -> dict:
    """One untimed run capturing stdout: is it the JSON report, and what does it say?"""
    with tempfile.TemporaryFile() as out:
        r = run_once(cmd, stdout=out)
        out.seek(0)
        raw = out.read()
    info = {"exit_code": r.code}
    try:
        doc = json.loads(raw)
        info["summary"] = doc.get("summary")
        rules: dict[str, int] = {}
        for f in doc.get("files", []):
            for d in f.get("diagnostics", []):
                rules[d.get("rule")] = rules.get(d.get("rule"), 0) + 1
        info["rules"] = rules
    except (ValueError, AttributeError) as e:
        info["json_error"] = f"{type(e).__name__}: {e}"[:200]
        info["stdout_head"] = raw[:300].decode("utf-8", "replace")
    if r.code not in (0, 1):
        info["stderr_tail"] = r.stderr[-1500:]
    return info


def bench_file(spec, path: Path, args) -> dict:
    cmds = build_cmds(path, args)
    n = args.runs if args.runs else (args.runs_big if spec.big else args.runs_small)
    series = {tool: Series() for tool in cmds}
    for tool, cmd in cmds.items():          # warm-up (page cache, .pyc), not timed
        r = run_once(cmd)
        if not ok_code(tool, r.code):
            series[tool].failed = f"exit {r.code}: {r.stderr.strip().splitlines()[-1:] or ''}"
    for _ in range(n):
        for tool, cmd in cmds.items():
            if series[tool].failed:
                continue
            r = run_once(cmd)
            if not ok_code(tool, r.code):
                series[tool].failed = f"exit {r.code}: {r.stderr.strip()[-300:]}"
                continue
            series[tool].runs.append(r)
    size = path.stat().st_size
    res = {"file": spec.name, "note": spec.note, "size_bytes": size, "size_mb": size / 1e6,
           "big": spec.big, "runs": n, "cmds": {k: v for k, v in cmds.items()},
           "tools": {k: s.as_dict() for k, s in series.items()}}
    if "assimp" not in cmds:
        res["tools"]["assimp"] = {"failed": "skipped: assimp not on PATH (apt-get install assimp-utils)"
                                  if not args.no_assimp else "skipped: --no-assimp"}
    if not series["md5lint"].failed and not args.md5lint_cmd:
        res["md5lint_output"] = check_output(cmds["md5lint"])
    return res


def _ratio(a, b):
    return a / b if a is not None and b else None


def evaluate(results: list[dict]) -> list[dict]:
    """The issue's targets. Speed ratios and RSS are judged on the ~100 MB files
    (where they mean something: at 0.2-10 MB interpreter start dominates);
    the 0.2 MB file on its wall time."""
    targets = []
    for r in results:
        t = r["tools"]
        lint = t["md5lint"]
        lb = lint.get("best_s")
        if r["file"].startswith("imp"):
            targets.append({"target": f"{r['file']}: md5lint < {TARGET_SMALL_S} s", "value": lb,
                            "pass": lb is not None and lb < TARGET_SMALL_S})
            continue
        if not r["big"]:
            continue
        rf = _ratio(lb, t["floor"].get("best_s"))
        targets.append({"target": f"{r['file']}: md5lint/floor <= {TARGET_FLOOR}", "value": rf,
                        "pass": rf is not None and rf <= TARGET_FLOOR})
        ra = _ratio(lb, t.get("assimp", {}).get("best_s"))
        targets.append({"target": f"{r['file']}: md5lint/assimp <= {TARGET_ASSIMP}", "value": ra,
                        "pass": None if t.get("assimp", {}).get("best_s") is None else
                        (ra is not None and ra <= TARGET_ASSIMP)})
        rss = lint.get("peak_rss_mb")
        rr = rss * 2**20 / r["size_bytes"] if rss else None
        targets.append({"target": f"{r['file']}: md5lint peak RSS <= {TARGET_RSS}x file size", "value": rr,
                        "pass": rr is not None and rr <= TARGET_RSS})
    return targets


def _f(x, fmt="{:.3f}"):
    return "-" if x is None else fmt.format(x)


def print_table(results, targets, out=sys.stdout):
    hdr = ["file", "MB", "md5lint s", "(median)", "floor s", "assimp s", "lint/floor", "lint/assimp",
           "RSS MB", "RSS/size", "floor RSS", "assimp RSS", "lint cpu", "floor cpu", "cpu ratio"]
    rows = []
    for r in results:
        t = r["tools"]
        lint, fl, asm = t["md5lint"], t["floor"], t.get("assimp", {})
        rss = lint.get("peak_rss_mb")
        rows.append([r["file"], f"{r['size_mb']:.1f}" if r["size_mb"] >= 1 else f"{r['size_mb']:.2f}",
                     _f(lint.get("best_s")), _f(lint.get("median_s")), _f(fl.get("best_s")),
                     _f(asm.get("best_s")),
                     _f(_ratio(lint.get("best_s"), fl.get("best_s")), "{:.2f}x"),
                     _f(_ratio(lint.get("best_s"), asm.get("best_s")), "{:.2f}x"),
                     _f(rss, "{:.0f}"),
                     _f(rss * 2**20 / r["size_bytes"] if rss else None, "{:.2f}x"),
                     _f(fl.get("peak_rss_mb"), "{:.0f}"), _f(asm.get("peak_rss_mb"), "{:.0f}"),
                     _f(lint.get("best_cpu_s")), _f(fl.get("best_cpu_s")),
                     _f(_ratio(lint.get("best_cpu_s"), fl.get("best_cpu_s")), "{:.2f}x")])
    w = [max(len(str(x)) for x in col) for col in zip(hdr, *rows)]
    line = lambda cells: "  ".join(str(c).rjust(n) if i else str(c).ljust(n)  # noqa: E731
                                   for i, (c, n) in enumerate(zip(cells, w)))
    print(line(hdr), file=out)
    print("  ".join("-" * n for n in w), file=out)
    for row in rows:
        print(line(row), file=out)
    print(file=out)
    print("times: best of N whole-process wall seconds (median in brackets); ratios from best times;",
          file=out)
    print("RSS: the md5lint child's peak resident set (MiB, wait4 ru_maxrss); RSS/size in MiB/MiB.",
          file=out)
    print("cpu: best user+sys CPU seconds of the child (informational; less sensitive to a busy machine).",
          file=out)
    for r in results:
        for tool, s in r["tools"].items():
            if s.get("failed"):
                print(f"  {r['file']}: {tool}: {s['failed']}", file=out)
        o = r.get("md5lint_output")
        if o and ("json_error" in o or "stderr_tail" in o):
            print(f"  {r['file']}: md5lint output problem: {o}", file=out)
        elif o:
            print(f"  {r['file']}: md5lint exit {o['exit_code']}, summary {o.get('summary')}"
                  + (f", rules {o['rules']}" if o.get("rules") else ""), file=out)
    print(file=out)
    print("targets (issue 2):", file=out)
    for t in targets:
        mark = "SKIP" if t["pass"] is None else ("PASS" if t["pass"] else "FAIL")
        print(f"  {mark}  {t['target']}  (measured {_f(t['value'], '{:.3f}')})", file=out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs-big", type=int, default=3, help="best-of-N for the ~100 MB files (default 3)")
    ap.add_argument("--runs-small", type=int, default=10, help="best-of-N for the small files (default 10)")
    ap.add_argument("--runs", type=int, help="override N for every file")
    ap.add_argument("--only", help="comma-separated file names or prefixes, e.g. imp,mesh100")
    ap.add_argument("--json", metavar="OUT", help="write the results as JSON")
    ap.add_argument("--md5lint-cmd", metavar="TEMPLATE",
                    help="stand-in for md5lint, with {file}; default: '<venv>/bin/md5lint check --format json {file}'")
    ap.add_argument("--no-assimp", action="store_true", help="skip the assimp baseline")
    ap.add_argument("--out-dir", type=Path, default=OUT_DIR, help="where generated files are cached")
    ap.add_argument("--no-pyc-cache", action="store_true",
                    help="run children with the inherited environment (PYTHONDONTWRITEBYTECODE kept)")
    args = ap.parse_args(argv)
    common.CHILD_ENV = child_env(not args.no_pyc_cache)
    load0 = loadavg()

    specs = SPECS
    if args.only:
        want = [w.strip() for w in args.only.split(",") if w.strip()]
        specs = [s for s in SPECS if any(s.name.startswith(w) for w in want)]
    if not args.md5lint_cmd and not Path(md5lint_exe()).exists():
        print(f"md5lint not found at {md5lint_exe()} (pip install -e . into this venv)", file=sys.stderr)
        return 2
    if not shutil.which("assimp") and not args.no_assimp:
        print("note: assimp not on PATH, skipping that baseline (apt-get install assimp-utils)",
              file=sys.stderr)

    results = []
    for spec in specs:
        path = ensure_file(spec, args.out_dir)
        print(f"benchmarking {spec.name} ...", file=sys.stderr, flush=True)
        results.append(bench_file(spec, path, args))
    targets = evaluate(results)
    load1 = loadavg()
    print_table(results, targets)
    if load0 and load1:
        print(f"load average (1/5/15 min) before {load0[0]:.2f}/{load0[1]:.2f}/{load0[2]:.2f}, "
              f"after {load1[0]:.2f}/{load1[1]:.2f}/{load1[2]:.2f} on {os.cpu_count()} CPUs"
              + ("  (busy machine: times are inflated, rerun when idle)" if max(load0[0], load1[0]) > 1.5
                 else ""))
    if args.json:
        doc = {"machine": {"python": sys.version.split()[0], "platform": platform.platform(),
                           "cpus": os.cpu_count(), "loadavg_before": load0, "loadavg_after": load1},
               "pyc_cache": not args.no_pyc_cache,
               "md5lint": args.md5lint_cmd or md5lint_exe(), "results": results, "targets": targets}
        try:
            doc["git"] = subprocess.run(["git", "-C", str(BENCH_DIR), "rev-parse", "--short", "HEAD"],
                                        capture_output=True, text=True).stdout.strip()
        except OSError:
            pass
        Path(args.json).write_text(json.dumps(doc, indent=2))
    failed = any(r["tools"]["md5lint"].get("failed") for r in results)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
