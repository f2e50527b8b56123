"""A longer fuzzing campaign of the whole check pipeline (the engine: tests/fuzz/harness.py).

    python bench/fuzz.py --minutes 10 [--seed 0] [--out bench/out/fuzz] [--no-corpus]
                         [--timeout 5] [--minimize 20] [--keep 3] [--no-huge] [--tracebacks]
    python bench/fuzz.py --replay bench/out/fuzz/<signature>/case123     # re-run one saved input

Prints the inputs tried (and per minute), the crashes (exceptions escaping ``pipeline.check``),
the MD902 internal errors by rule, timeouts, and the root causes (exception type + innermost
repository frame). Each failing input is saved, with its pair partners and configuration
(``case.json``), under ``--out/<signature>/case<N>/``; with ``--minimize S`` the first input of
each signature is also shrunk for up to S seconds into ``--out/<signature>/minimal/``.

Deterministic for a given ``--seed`` (and the same seed pool: the shared corpus is used when it is
present, ``--no-corpus`` leaves it out). Exit code 1 when anything failed.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from tests.fuzz import harness  # noqa: E402


def _progress(res: harness.Result) -> None:
    print(f"  {res.seconds:6.0f} s  {res.tried} inputs ({res.rate():.0f}/min)  crashes {len(res.crashes)}  "
          f"md902 {len(res.md902)}  timeouts {len(res.timeouts)}", file=sys.stderr, flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=5.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=REPO / "bench" / "out" / "fuzz")
    ap.add_argument("--no-corpus", action="store_true", help="leave ../shared/corpus out of the seed pool")
    ap.add_argument("--corpus", type=Path, default=harness.DEFAULT_CORPUS)
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds per input before it counts as a timeout")
    ap.add_argument("--minimize", type=float, default=20.0, metavar="S",
                    help="shrink the first input of each failure signature for up to S seconds (0: off)")
    ap.add_argument("--keep", type=int, default=3, help="inputs saved per failure signature")
    ap.add_argument("--no-huge", action="store_true",
                    help="no numbers beyond int64/float64 range (get past the crashes they cause)")
    ap.add_argument("--tracebacks", action="store_true", help="print each signature's traceback")
    ap.add_argument("--json", type=Path, help="also write the summary as JSON")
    ap.add_argument("--replay", type=Path, metavar="DIR", help="run one saved case and print what happens")
    a = ap.parse_args(argv)

    if a.replay:
        case = harness.load_case(a.replay)
        failures, secs, rejected = harness.run_case(case, a.timeout)
        print(f"{a.replay}: {len(case.files)} files, {case.size()} bytes, {secs:.3f} s"
              f"{' (configuration rejected: default used)' if rejected else ''}")
        for f in failures:
            print(f"[{f.kind}] {f.signature}\n{f.tb}")
        return 1 if failures else 0

    corpus = None if a.no_corpus else a.corpus
    pool = harness.seed_pool(str(corpus) if corpus else None)
    print(f"fuzzing {a.minutes:g} min, seed {a.seed}, {len(pool)} seeds "
          f"({'with' if corpus and Path(corpus).is_dir() else 'without'} the corpus), saving to {a.out}",
          file=sys.stderr)
    res = harness.campaign(a.minutes * 60, a.seed, corpus=corpus, out=a.out, keep=a.keep, timeout=a.timeout,
                           minimize_budget=a.minimize, progress=_progress, huge=not a.no_huge)
    print(res.summary(limit=200, tracebacks=a.tracebacks))
    if a.json:
        a.json.write_text(json.dumps({
            "seed": res.seed, "tried": res.tried, "seconds": res.seconds, "per_minute": res.rate(),
            "failures": [{"signature": s, "kind": res.first[s][0].kind, "rule": res.first[s][0].rule,
                          "exception": res.first[s][0].exc_type, "message": res.first[s][0].message,
                          "where": res.first[s][0].where, "inputs": n, "saved": res.saved.get(s, [])}
                         for s, n in res.counts.most_common()],
            "md902_by_rule": dict(res.md902_by_rule()),
        }, indent=1))
    return 1 if res.counts else 0


if __name__ == "__main__":
    raise SystemExit(main())
