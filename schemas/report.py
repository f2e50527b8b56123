"""Report models: the one schema behind the CLI's JSON output and the REST response."""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

Severity = Literal["error", "warning", "info"]
SEVERITIES: tuple[str, ...] = ("error", "warning", "info")
SEVERITY_RANK: dict[str, int] = {"info": 1, "warning": 2, "error": 3}
# the lowest severity that makes a file fail (exit code 1, REST verdict "invalid"); never: none does
FailOn = Literal["error", "warning", "info", "never"]
FAIL_ON: tuple[str, ...] = ("error", "warning", "info", "never")
Kind = Literal["md5mesh", "md5anim", "md5camera", "def", "unknown"]


class FixInfo(BaseModel):
    """That md5lint can repair a diagnostic (``md5lint check --fix``), and how safely."""

    model_config = ConfigDict(frozen=True)

    applicability: Literal["safe", "unsafe"] = Field(
        description="safe: applied by --fix; unsafe: changes what the engine does, applied with --unsafe-fixes")
    title: str = Field(description="What the fix does, e.g. 'Set numverts to 4'")


class Diagnostic(BaseModel):
    """One finding, located in the source and in the file's structure."""

    model_config = ConfigDict(frozen=True)

    code: str = Field(description="Stable rule code, e.g. MD403")
    rule: str = Field(description="Kebab-case rule name, e.g. weight-joint-out-of-range")
    severity: Severity
    message: str
    line: int = Field(ge=1, description="1-based line of the first character")
    column: int = Field(ge=1, description="1-based column of the first character")
    end_line: int = Field(ge=1)
    end_column: int = Field(ge=1, description="1-based column just after the last character")
    path: str = Field(description="Structural path such as meshes[1].weights[57].joint")
    help: str | None = Field(default=None, description="How to fix it, in one line")
    fix: FixInfo | None = Field(default=None, description="Present when md5lint can repair it")


class FileStats(BaseModel):
    """What the file holds (records read, as the engine would use them)."""

    joints: int | None = None
    meshes: int | None = None
    verts: int | None = None
    tris: int | None = None
    weights: int | None = None
    frames: int | None = None
    frame_rate: int | None = None
    duration: float | None = Field(default=None, description="Seconds: (frames - 1) / frameRate")
    animated_components: int | None = None
    cuts: int | None = None
    bytes: int | None = Field(default=None, description="Size of the file in bytes")


class FileReport(BaseModel):
    path: str
    kind: Kind
    stats: FileStats | None = Field(default=None, description="What the file holds")
    diagnostics: list[Diagnostic] = Field(default_factory=list)
    paired_mesh: str | None = Field(
        default=None, description="For an md5anim: the md5mesh it was checked against, if any")
    pairing: str | None = Field(default=None, description="How the mesh was chosen (explicit, def, heuristic)")
    truncated: bool = Field(
        default=False, description="True when a cap kept diagnostics out of the list: max-diagnostics-per-file, "
                                   "or a safety cap (10,000 per rule; 2,000 plus one per 100 bytes "
                                   "of the file per file)")
    omitted: dict[str, int] = Field(
        default_factory=dict, description="Exact number of diagnostics counted but not listed, per severity")
    suppressed: int = Field(
        default=0, description="Diagnostics hidden by inline suppressions, per-file-ignores or the baseline")


class Summary(BaseModel):
    files: int = 0
    errors: int = 0
    warnings: int = 0
    infos: int = 0


class Tool(BaseModel):
    name: str = "md5lint"
    version: str


class Report(BaseModel):
    tool: Tool
    files: list[FileReport] = Field(default_factory=list)
    summary: Summary = Field(default_factory=Summary)

    @staticmethod
    def summarise(files: list[FileReport]) -> Summary:
        counts = {"error": 0, "warning": 0, "info": 0}
        for f in files:
            for d in f.diagnostics:
                counts[d.severity] += 1
            for level, n in f.omitted.items():   # counted but not listed: the totals stay exact
                counts[level] = counts.get(level, 0) + n
        return Summary(files=len(files), errors=counts["error"], warnings=counts["warning"],
                       infos=counts["info"])
