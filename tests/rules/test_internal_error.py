"""A crashing check loses only its own findings: MD902 is reported, the CLI exits 2, REST answers 200."""
from __future__ import annotations

import json

import pytest

from rules import registry
from rules.engine import lint, resolve
from schemas.reader import read
from tests.paths import EXAMPLES, ROOT
from tests.seeds import MESH_HEAD

pytestmark = pytest.mark.allow_md902       # these tests plant the crashes they check
BROKEN = EXAMPLES / "broken" / "crate.md5mesh"


@pytest.fixture
def crashing_rule():
    """weight-sum-not-one raises on every file (Rule is frozen: swap its check and restore it)."""
    rule = registry.get("weight-sum-not-one")
    original = rule.check

    def boom(ctx, options):
        raise IndexError("index 7 is out of bounds")
        yield  # pragma: no cover - makes this a generator like every check

    object.__setattr__(rule, "check", boom)
    yield rule
    object.__setattr__(rule, "check", original)


def test_other_rules_still_report(crashing_rule):
    diags = lint(read(BROKEN.read_bytes(), "md5mesh"), resolve())
    codes = [d.code for d in diags]
    assert "MD902" in codes and "MD405" not in codes
    assert {"MD401", "MD403", "MD406"} <= set(codes)       # the other checks ran
    crash = next(d for d in diags if d.code == "MD902")
    assert crash.severity == "error" and "weight-sum-not-one" in crash.message and "IndexError" in crash.message


def test_cli_exits_2(crashing_rule, capsys):
    from app.cli import main
    assert main(["check", "--jobs", "1", str(BROKEN)]) == 2
    assert "internal error" in capsys.readouterr().err


def test_rest_reports_it_in_a_200_body(crashing_rule):
    from app.api.work import plan_for, validate
    body = json.loads(validate([("crate.md5mesh", BROKEN.read_bytes(), None)], plan_for({}, "error"), None))
    assert body["verdict"] == "invalid"
    assert any(d["code"] == "MD902" for d in body["files"][0]["diagnostics"])


def test_without_a_crash_there_is_no_md902():
    assert not any(d.code == "MD902" for d in lint(read(BROKEN.read_bytes(), "md5mesh"), resolve()))


@pytest.mark.parametrize("kind", ["md5mesh", "md5anim", "md5camera", "def"])
def test_a_reader_crash_is_one_md902_and_the_other_files_are_checked(monkeypatch, kind):
    """The reader raising (a bug) still yields a report for that file, and the group's other files
    are read, linted and paired as usual."""
    from app import pipeline
    from app.config import Config
    real = pipeline.read

    def read(data, k=None):
        if data.startswith(b"CRASH"):
            raise ValueError("planted reader bug")
        return real(data, k)

    monkeypatch.setattr(pipeline, "read", read)
    files = [pipeline.InputFile("x." + ("def" if kind == "def" else kind), b"CRASH me"),
             pipeline.InputFile("crate.md5mesh", BROKEN.read_bytes())]
    crashed, other = pipeline.check(Config().plan(disk=False), files)
    assert crashed.kind == kind and [d.code for d in crashed.diagnostics] == ["MD902"]
    assert "Reading the file failed" in crashed.diagnostics[0].message and "planted" in crashed.diagnostics[0].message
    assert pipeline.crashed([crashed, other]) == ["x." + ("def" if kind == "def" else kind)]
    assert {"MD401", "MD403", "MD406"} <= {d.code for d in other.diagnostics}


def test_listed_diagnostics_are_capped_by_file_size():
    """However many findings, a file lists at most 1,000 + 1 per 200 bytes (errors first) and
    counts the rest exactly; a configured max-diagnostics-per-file below that still wins."""
    from app import pipeline
    from app.config import Config
    n, ne = 3000, 500   # verts 0..n-1 sum to 0.5 (warnings), the ne after them start past the weights (errors)
    verts = b"".join(b"\tvert %d ( 0 0 ) %d 1\n" % (i, i if i < n else 10 * n) for i in range(n + ne))
    weights = b"".join(b"\tweight %d 0 0.5 ( 0 0 0 )\n" % i for i in range(n))
    data = MESH_HEAD + (b'mesh {\n\tshader "s"\n\tnumverts %d\n%s\tnumtris 0\n\tnumweights %d\n%s}\n' % (n + ne, verts, n, weights))
    plan = Config().plan(disk=False)
    [fr] = pipeline.check(plan, [pipeline.InputFile("m.md5mesh", data)])
    cap = pipeline.listed_cap(len(data))
    total = len(fr.diagnostics) + sum(fr.omitted.values())
    assert total > cap and len(fr.diagnostics) == cap and fr.truncated
    assert fr.stats.bytes == len(data) and fr.stats.verts == n + ne and ne < cap
    listed = {d.severity for d in fr.diagnostics}
    assert "error" in listed and "warning" in fr.omitted and "error" not in fr.omitted   # errors first
    [small] = pipeline.check(Config(max_diagnostics_per_file=100).plan(disk=False), [pipeline.InputFile("m.md5mesh", data)])
    assert len(small.diagnostics) == 100 and len(small.diagnostics) + sum(small.omitted.values()) == total


PLANTED = '''
import pytest
from rules import registry

@pytest.fixture(autouse=True)
def planted_crash():
    rule = registry.get("weight-sum-not-one")
    original = rule.check
    def boom(ctx, options):
        raise IndexError("planted")
        yield
    object.__setattr__(rule, "check", boom)
    yield
    object.__setattr__(rule, "check", original)
'''


def test_a_planted_crash_fails_the_robustness_and_fixture_tests(tmp_path):
    """The guard in tests/conftest.py makes tests that never look for MD902 fail when a rule
    crashes: plant a crash in weight-sum-not-one and run the rule-fixture tests of that rule (which
    only check their own expectations) in a fresh pytest; they must fail, naming MD902."""
    import subprocess
    import sys
    plugin = tmp_path / "planted_crash.py"
    plugin.write_text(PLANTED)
    args = [sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-p", "planted_crash",
            str(ROOT / "tests" / "rules" / "test_rule_fixtures.py"), "-k", "unused-weight or unused_weight"]
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300,
                       env={**__import__("os").environ, "PYTHONPATH": str(tmp_path)})
    assert r.returncode == 1, r.stdout[-2000:]
    assert "MD902 internal-error during the test" in r.stdout and "planted" in r.stdout
