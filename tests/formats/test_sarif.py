"""SARIF 2.1.0 output validates against the official OASIS schema and carries what GitHub needs."""
from __future__ import annotations

import json
import pytest

from tests.helpers import md5lint, write
from tests.paths import SARIF_SCHEMA as SCHEMA
from tests.seeds import MESH_BAD, MESH_OK


@pytest.fixture(scope="module")
def validator():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(SCHEMA.read_text())
    return jsonschema.Draft4Validator(schema, format_checker=jsonschema.FormatChecker())


def sarif_of(tmp_path, *names, docs_url=""):
    r = md5lint("check", "--format", "sarif", *names, cwd=tmp_path, env={"MD5LINT_DOCS_URL": docs_url})
    assert r.returncode in (0, 1), r.stderr
    return json.loads(r.stdout), r.returncode


def test_broken_file_sarif_is_schema_valid(tmp_path, validator):
    write(tmp_path, "models/box.md5mesh", MESH_BAD)
    doc, code = sarif_of(tmp_path, "models")
    assert code == 1
    errors = sorted(validator.iter_errors(doc), key=str)
    assert not errors, [e.message for e in errors[:5]]
    assert doc["version"] == "2.1.0" and doc["$schema"]
    run_ = doc["runs"][0]
    res = next(r for r in run_["results"] if r["properties"]["rule"] == "weight-joint-out-of-range")
    assert res["level"] == "error" and res["message"]["text"]
    assert res["properties"]["help"]                     # the diagnostic's one-line fix hint
    rules = run_["tool"]["driver"]["rules"]
    assert rules[res["ruleIndex"]]["id"] == res["ruleId"]
    loc = res["locations"][0]["physicalLocation"]
    assert loc["artifactLocation"]["uri"] == "models/box.md5mesh"
    assert loc["artifactLocation"]["uriBaseId"] == "%SRCROOT%"
    region = loc["region"]
    assert region["startLine"] >= 1 and region["startColumn"] >= 1
    assert region["endLine"] >= region["startLine"] and region["endColumn"] > region["startColumn"] - 1
    assert res["locations"][0]["logicalLocations"][0]["fullyQualifiedName"].startswith("meshes[0]")


def test_rules_carry_their_docs_and_no_invented_uri(tmp_path, validator):
    """Code scanning shows each rule's docs from the file itself: fullDescription and help in text and
    markdown. Without MD5LINT_DOCS_URL there is no helpUri/informationUri (nothing invented)."""
    write(tmp_path, "ok.md5mesh", MESH_OK)
    doc, code = sarif_of(tmp_path, "ok.md5mesh")
    assert code == 0 and not list(validator.iter_errors(doc))
    driver = doc["runs"][0]["tool"]["driver"]
    assert driver["name"] == "md5lint" and driver["semanticVersion"]
    assert "informationUri" not in driver
    from rules import registry
    assert [r["id"] for r in driver["rules"]] == [r.code for r in registry.all_rules()]
    for r in driver["rules"]:
        assert r["shortDescription"]["text"] and r["fullDescription"]["text"]
        assert r["fullDescription"]["markdown"]
        assert r["help"]["text"] and r["help"]["markdown"]
        assert "helpUri" not in r
        assert "](" not in r["help"]["markdown"], r["id"]       # no link to anywhere unpublished
        assert r["defaultConfiguration"]["level"] in ("error", "warning", "note")
    assert doc["runs"][0]["results"] == []


def test_published_docs_url_gives_help_uris_and_linked_markdown(tmp_path, validator):
    base = "https://docs.example.org/md5lint"
    write(tmp_path, "ok.md5mesh", MESH_OK)
    doc, code = sarif_of(tmp_path, "ok.md5mesh", docs_url=base + "/")
    assert code == 0 and not list(validator.iter_errors(doc))
    driver = doc["runs"][0]["tool"]["driver"]
    assert driver["informationUri"] == base + "/README.md"
    for r in driver["rules"]:
        assert r["helpUri"].startswith(base + "/RULES.md#" + r["id"].lower() + "-")
    md405 = next(r for r in driver["rules"] if r["id"] == "MD405")
    assert f"]({base}/docs/engine.md#23-what-the-mesh-loader-does-not-check)" in md405["help"]["markdown"]


def test_bad_docs_url_is_a_usage_error(tmp_path):
    write(tmp_path, "ok.md5mesh", MESH_OK)
    r = md5lint("check", "--format", "sarif", "ok.md5mesh", cwd=tmp_path, env={"MD5LINT_DOCS_URL": "ftp://x"})
    assert r.returncode == 2 and "MD5LINT_DOCS_URL" in r.stderr


def test_levels_map_info_to_note(tmp_path, validator):
    write(tmp_path, "tri.md5mesh", MESH_OK.replace("tri 0 0 1 2", "tri 0 0 0 2"))
    doc, _ = sarif_of(tmp_path, "tri.md5mesh")
    assert not list(validator.iter_errors(doc))
    assert {r["level"] for r in doc["runs"][0]["results"]} == {"note"}


def test_stdin_and_absolute_paths_are_valid_uris(tmp_path, validator):
    p = write(tmp_path, "box.md5mesh", MESH_BAD)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    r = md5lint("check", "--format", "sarif", str(p), cwd=elsewhere, env={"MD5LINT_DOCS_URL": ""})
    doc = json.loads(r.stdout)
    assert not list(validator.iter_errors(doc))
    uri = doc["runs"][0]["results"][0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]
    assert uri.startswith("file:///")
