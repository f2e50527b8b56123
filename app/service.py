"""The one "bytes in, report out" path shared by the CLI and the REST service."""
from __future__ import annotations

from dataclasses import dataclass

from app import __version__
from rules.config import LintConfig
from rules.engine import ResolvedConfig, finish, lint, resolve
from schemas.document import Document, UnknownDocument
from schemas.source import SourceMap
from schemas.reader import kind_from_name, read
from schemas.report import FileReport, Report, Tool


@dataclass
class InputFile:
    path: str                 # as shown in the report (never used to open anything in the service)
    data: bytes
    kind: str | None = None   # forced kind; else by extension, else sniffed


@dataclass
class Checked:
    file: InputFile
    doc: Document
    report: FileReport


def check_one(f: InputFile, rc: ResolvedConfig) -> Checked:
    kind = f.kind or kind_from_name(f.path)
    if kind == "def":   # .def model decls are read and checked by app.pairing
        doc = UnknownDocument(source=SourceMap(f.data))
        return Checked(f, doc, FileReport(path=f.path, kind="def"))
    doc = read(f.data, kind)
    omitted: dict[str, int] = {}
    diags = lint(doc, rc, omitted=omitted)
    return Checked(f, doc, FileReport(path=f.path, kind=doc.kind, diagnostics=diags,
                                      truncated=bool(omitted), omitted=omitted))


def check_files(files: list[InputFile], config: LintConfig | ResolvedConfig | None = None,
                *, mesh: str | None = None, disk: bool | None = None,
                inline_suppressions: bool = True) -> list[FileReport]:
    """Check files together: each alone, then every anim against the mesh it pairs with.

    ``mesh`` names (by path) the md5mesh every anim is checked against; otherwise pairing is
    automatic (see app.pairing). ``disk`` says the paths are real files whose folders may be
    searched for .def files and referenced models (the CLI passes True; the REST service passes
    False and never reads the disk; None lets pairing decide from the inputs).
    ``inline_suppressions`` applies each file's ``// md5lint: ignore[...]`` comments (and reports
    unused ones as MD901), the same way for the CLI and the REST service.
    """
    rc = config if isinstance(config, ResolvedConfig) else resolve(config)
    checked = [check_one(f, rc) for f in files]
    from app import pairing

    pairing.apply(checked, rc, explicit_mesh=mesh, disk=disk)
    for c in checked:
        diags = c.report.diagnostics
        if inline_suppressions:
            from app import suppressions

            diags, n = suppressions.apply(list(diags), c.file.data, rc=rc, source=c.doc.source,
                                          offsets=c.doc.directive_offsets)
            c.report.suppressed += n
        c.report.diagnostics[:] = finish(diags, rc.max_diagnostics)
    return [c.report for c in checked]


def make_report(file_reports: list[FileReport]) -> Report:
    return Report(tool=Tool(version=__version__), files=file_reports,
                  summary=Report.summarise(file_reports))
