"""junit: JUnit XML, one <testsuite> per file and one failing <testcase> per diagnostic.

The failure's text is the concise line, then the structural path, the rule's help line and the
fix ``--fix`` would apply, one per line (what CI test-report views show when a case is opened)."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from app.formats import clean


def render(ctx) -> str:
    report = ctx.report
    root = ET.Element("testsuites", name="md5lint",
                      tests=str(sum(max(1, len(f.diagnostics)) for f in report.files)),
                      failures=str(sum(len(f.diagnostics) for f in report.files)), errors="0")
    for f in report.files:
        path = _clean(f.path)
        suite = ET.SubElement(root, "testsuite", name=path, tests=str(max(1, len(f.diagnostics))),
                              failures=str(len(f.diagnostics)), errors="0", skipped="0")
        if not f.diagnostics:
            ET.SubElement(suite, "testcase", name="md5lint", classname=path, file=path)
            continue
        for d in f.diagnostics:
            case = ET.SubElement(suite, "testcase", name=f"{d.code} {d.rule} at {d.line}:{d.column}",
                                 classname=path, file=path, line=str(d.line))
            fail = ET.SubElement(case, "failure", message=_clean(d.message), type=d.severity)
            lines = [f"{path}:{d.line}:{d.column}: {d.code} {d.severity}: {d.message}"
                     + (f" (at {d.path})" if d.path else "")]
            if d.help:
                lines.append(f"help: {d.help}")
            if d.fix is not None:
                how = "--fix" if d.fix.applicability == "safe" else "--fix --unsafe-fixes"
                lines.append(f"fix ({d.fix.applicability}, {how}): {d.fix.title}")
            fail.text = _clean("\n".join(lines))
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _clean(s: str) -> str:
    # characters XML 1.0 cannot hold at all
    s = clean(s)   # a non-UTF-8 byte of a file name
    return "".join(c if c in "\t\n\r" or ord(c) >= 0x20 else f"\\x{ord(c):02x}" for c in s)
