"""Fixing: apply the rules' fixes to a group of files, re-check, repeat until nothing changes.

The check pipeline (app/pipeline.py) runs with fixes collected: every diagnostic that survives
suppressions, per-file-ignores and the baseline may carry a ``Fix`` (rules/base.py) of byte edits.
``fix_group`` keeps the fixes the caller allows (safe ones; unsafe ones with ``unsafe``; only rules
selected by ``fixable`` and not by ``unfixable``), applies them together per file (a fix whose edits
overlap an earlier one waits for the next round, in file order, so the result does not depend on
rule order), reads the result again and repeats, at most ``MAX_ROUNDS`` times. A second run changes
nothing.

Rounds after the first re-read only the files the previous round changed: a file whose bytes did not
change keeps its Document and its single-file findings, the analyses that the pair rules share per
mesh (the bounds tree of bounds-do-not-contain-mesh) are kept while the mesh is unchanged, and the
pair findings of an anim whose bytes and mesh did not change are kept (``_Rounds``: the steps of
``pipeline.check``, in its order, with those caches; tests/fix compares the two). So fixing a mesh and
its anims costs one check plus one check of what changed. Rounds run without the per-file cap (the
cap would hide fixable findings); the final reports get it.

A file the reader could not read far enough to fix safely (grammar or lexical errors other than
the ones a fix repairs, another MD5 version, an LFS pointer) is left untouched, with the reason. A
round whose fixes would make a file unreadable is undone for that file (a rule's bug; it says so).

The CLI side (``md5lint check --fix``/``--diff``) is ``run_jobs``: one ``FixJob`` per pairing group
(app/jobs.py), in parallel like the check, each reading its files, fixing them and writing the
changed ones atomically (``write_atomic``); ``FixRun`` sums the results up for the CLI. The REST side
(``POST /fix``) is ``service_job``.
"""
from __future__ import annotations

import os
import stat
from collections import Counter
from dataclasses import dataclass, field, replace

from app.pipeline import (MESH_SIDE_RULES, InputFile, _File, _report, _suppress, finish_report,
                          mesh_side_pairing)
from app.plan import Plan
from rules import registry
from rules.base import Edit, Fix

MAX_ROUNDS = 10

# reader findings that leave the file unreadable for fixing (their own repair aside)
BLOCKING = ("unexpected-token", "unexpected-eof", "unterminated-string", "unterminated-comment",
            "invalid-number", "invalid-character", "unsupported-version", "lfs-pointer")


@dataclass
class Selection:
    """Which fixes may be applied."""

    unsafe: bool = False
    fixable: tuple[str, ...] = ("ALL",)      # rule selectors
    unfixable: tuple[str, ...] = ()

    def selects(self, code: str) -> bool:
        """The rule's fixes may be applied (whatever their safety)."""
        r = registry.get(code)
        return r is not None and any(registry.matches(s, r) for s in self.fixable) and \
            not any(registry.matches(s, r) for s in self.unfixable)

    def allows(self, code: str, fix: Fix) -> bool:
        return (fix.safe or self.unsafe) and self.selects(code)


@dataclass
class FixedFile:
    path: str
    original: bytes
    data: bytes
    applied: Counter = field(default_factory=Counter)     # rule code -> fixes applied
    unsafe: Counter = field(default_factory=Counter)      # rule code -> unsafe fixes among them
    rounds: int = 0
    refused: str | None = None                            # why the file was left untouched
    errors: list[str] = field(default_factory=list)       # fixes that failed (a rule's bug)

    @property
    def changed(self) -> bool:
        return self.data != self.original

    @property
    def fixed(self) -> int:
        return sum(self.applied.values())


def fix_group(plan: Plan, files: list[InputFile], mesh: str | None = None,
              selection: Selection | None = None, *, locked: dict[int, str] | None = None,
              disk=None) -> tuple[list[FixedFile], list]:
    """Fix ``files`` (checked together, as the pipeline pairs them). Returns the fixed files and the
    final reports (of the fixed data: what remains). ``locked``: file index -> why that file must
    not change (it is checked, and pairs, as it is; the reason becomes its ``refused`` when it had
    something to fix). ``disk``: the ``app.disk.Disk`` pairing reads through (default: a new one
    when the plan pairs on disk)."""
    selection = selection or Selection()
    locked = locked or {}
    out = [FixedFile(f.path, f.data, f.data) for f in files]
    current = list(files)
    rounds = _Rounds(plan, mesh, disk)
    last: dict[int, tuple[bytes, Counter, Counter]] = {}     # file -> (data before, applied, unsafe): last round
    for _ in range(MAX_ROUNDS):
        work, fixes = rounds.check(current)
        changed = False
        for i, w in enumerate(work):           # first: files this round cannot touch
            ff = out[i]
            blocked = _blocking(w.doc) if (ff.refused is None or i in last) and w.doc.kind != "def" else None
            if blocked is None:
                continue
            if i in last:          # the last round's fixes broke the file: undo them (a rule's bug)
                before, applied, unsafe = last[i]
                ff.data = before
                ff.applied, ff.unsafe = +(ff.applied - applied), +(ff.unsafe - unsafe)
                ff.errors.append(f"the fixes of {', '.join(sorted(applied))} made the file unreadable "
                                 f"({blocked}); they were undone: please report this bug")
                ff.refused = ff.refused or "not fixed: a fix failed (see the error)"
                current[i] = InputFile(current[i].path, before, current[i].kind)
                changed = True
            elif ff.refused is None:
                ff.refused = f"not fixed: {blocked}; the file cannot be read far enough to fix it safely"
        last = {}
        if changed:                # the others paired with a broken file this round: check again first
            continue
        for i, (w, ff) in enumerate(zip(work, out)):
            if ff.refused is not None:
                continue
            chosen = [(d.code, fix) for d in w.diagnostics
                      for fix in [fixes.get(id(d))] if fix is not None and selection.allows(d.code, fix)]
            if not chosen:
                continue
            if i in locked:
                ff.refused = locked[i]
                continue
            data, taken, failed = _apply(ff.data, chosen)
            ff.errors.extend(failed)
            if data != ff.data:
                applied = Counter(code for code, _ in taken)
                unsafe = Counter(code for code, fix in taken if not fix.safe)
                last[i] = (ff.data, applied, unsafe)
                ff.data = data
                ff.applied.update(applied)
                ff.unsafe.update(unsafe)
                ff.rounds += 1
                current[i] = InputFile(current[i].path, data, current[i].kind)
                changed = True
        if not changed:
            return out, rounds.finish(work)
    work, _ = rounds.check(current)
    return out, rounds.finish(work)


def _blocking(doc) -> str | None:
    for issue in getattr(doc, "issues", None) or ():
        if getattr(issue, "rule", None) in BLOCKING:
            source = getattr(doc, "source", None)
            line = source.line_col(issue.start)[0] if source is not None else 1
            r = registry.get(issue.rule)
            code = f"{r.code} " if r is not None else ""
            return f"line {line}: {issue.message} ({code}{issue.rule})"
    return None


class _Rounds:
    """``pipeline.check`` for the rounds of one group, with what an unchanged file allows to keep
    (see the module docstring). ``check`` returns the files (pipeline ``_File``: document and
    diagnostics after suppressions, per-file-ignores, the baseline and sorting, without the cap)
    and the fixes of their diagnostics (id -> Fix); ``finish`` gives the final reports."""

    def __init__(self, plan: Plan, mesh: str | None, disk=None):
        from app.disk import Disk
        self.plan = plan
        self.uncapped = replace(plan, cap=0)
        self.mesh = mesh
        self.disk = disk if disk is not None else (Disk(whole_anims=plan.disk_bounds) if plan.disk else None)
        self.lints: dict[int, tuple] = {}        # file -> (data, doc, diagnostics, omitted, fixes)
        self.pairs: dict[int, tuple] = {}        # anim -> (anim doc, mesh doc, mesh path, how, found)
        self.sides: dict[int, tuple] = {}        # mesh -> (mesh doc, anim docs, found)
        self.mesh_caches: dict[int, tuple] = {}  # id(mesh doc) -> (mesh doc, cache)

    def check(self, files: list[InputFile]) -> tuple[list[_File], dict]:
        work = [self._lint(i, f) for i, f in enumerate(files)]
        fixes: dict[int, Fix] = {}
        for w in work:
            fixes.update(w.fixes)
        self._pair(work, fixes)
        for w in work:
            _suppress(self.plan, w)
            fr = _report(w)
            finish_report(self.uncapped, fr)       # the baseline, sorted; no cap
            w.diagnostics, w.omitted, w.report = fr.diagnostics, Counter(fr.omitted), fr
        return work, fixes

    def finish(self, work: list[_File]) -> list:
        final = replace(self.plan, baseline=None)  # the baseline is applied: only the cap is left
        reports = [w.report for w in work]
        for fr in reports:
            finish_report(final, fr)
        return reports

    def _lint(self, i: int, f: InputFile) -> _File:
        from app.pipeline import _lint
        hit = self.lints.get(i)
        if hit is None or hit[0] is not f.data:
            w = _lint(self.plan, f, True)
            fixes = {id(d): fix for d, fix in w.fixes.values()}
            hit = (f.data, w.doc, tuple(w.diagnostics), Counter(w.omitted), fixes)
            self.lints[i] = hit
        _, doc, diags, omitted, fixes = hit
        w = _File(f.path, doc, list(diags), Counter(omitted), fixes=dict(fixes))
        return w

    def _mesh_cache(self, mesh_doc) -> dict:
        got = self.mesh_caches.get(id(mesh_doc))
        if got is None or got[0] is not mesh_doc:
            got = (mesh_doc, {})
            self.mesh_caches[id(mesh_doc)] = got
        return got[1]

    def _run(self, ctx) -> tuple:
        from rules.engine import run_rules
        omitted: Counter = Counter()
        found: dict = {}
        diags = run_rules(ctx, self.plan.rc, "pair", omitted, found)
        return tuple(diags), omitted, {id(d): fix for d, fix in found.values()}

    def _add(self, w: _File, found: tuple, fixes: dict) -> None:
        diags, omitted, found_fixes = found
        w.diagnostics.extend(diags)
        w.omitted.update(omitted)
        fixes.update(found_fixes)

    def _pair(self, work: list[_File], fixes: dict) -> None:
        """``pipeline._pair``, keeping the pair findings of what did not change."""
        from app.pairing import Checked, pair
        from rules.context import LintContext
        from rules.engine import run_rules
        from rules.pair import MeshSideContext
        plan = self.plan
        mesh_side = any(plan.rc.enabled(code) for code in MESH_SIDE_RULES)
        pairings = pair([Checked(w.path, w.doc) for w in work], self.mesh, self.disk, pairs=plan.pairs,
                        root=plan.root, mesh_side=mesh_side)
        for i, p in pairings.anims.items():
            w = work[i]
            w.paired_mesh, w.pairing = p.mesh_path, p.how
            key = (w.doc, p.mesh, p.mesh_path, p.how)
            hit = self.pairs.get(i)
            if hit is None or any(a is not b for a, b in zip(hit[:2], key[:2])) or hit[2:4] != key[2:]:
                ctx = LintContext(w.doc, mesh=p.mesh, mesh_path=p.mesh_path, mesh_cache=self._mesh_cache(p.mesh))
                hit = (*key, self._run(ctx))
                self.pairs[i] = hit
            self._add(w, hit[4], fixes)
        for i, anims in pairings.meshes.items():
            w = work[i]
            w.pairing = mesh_side_pairing(anims)
            key = tuple((a.path, a.how, a.doc) for a in anims)
            hit = self.sides.get(i)
            same = hit is not None and hit[0] is w.doc and len(hit[1]) == len(key) and all(
                x[:2] == y[:2] and x[2] is y[2] for x, y in zip(hit[1], key))
            if not same:
                hit = (w.doc, key, self._run(MeshSideContext(w.doc, w.path, anims)))
                self.sides[i] = hit
            self._add(w, hit[2], fixes)
        for i, w in enumerate(work):
            if w.doc.kind == "def":
                ctx = LintContext(w.doc, missing_refs=pairings.missing.get(i, frozenset()))
                w.diagnostics.extend(run_rules(ctx, plan.rc, "def", w.omitted))


def apply(data: bytes, fixes: list[tuple[str, Fix]]) -> tuple[bytes, Counter]:
    """Apply the fixes whose edits do not overlap an earlier accepted fix (fixes in the order of
    their first edit; identical Fix objects once). Returns (new data, fixes applied per rule code)."""
    out, taken, _ = _apply(data, fixes)
    return out, Counter(code for code, _ in taken)


def _apply(data: bytes, fixes: list[tuple[str, Fix]]) -> tuple[bytes, list[tuple[str, Fix]], list[str]]:
    """(new data, the (code, Fix) applied, messages of fixes that failed)."""
    seen: set[int] = set()
    resolved = []
    failed: list[str] = []
    for code, fix in fixes:
        if id(fix) in seen:
            continue
        seen.add(id(fix))
        try:
            edits = sorted(fix.resolve(), key=lambda e: (e.start, e.end))
        except MemoryError:
            raise
        except Exception as e:    # noqa: BLE001 - a bug in one rule's fix must not stop the others
            failed.append(f"the fix of {code} failed ({type(e).__name__}: {str(e)[:200]}): please report this bug")
            continue
        if any(not (0 <= e.start <= e.end <= len(data)) or not isinstance(e.text, bytes) for e in edits):
            failed.append(f"the fix of {code} gave an edit outside the file: please report this bug")
            continue
        if edits:
            resolved.append((edits[0].start, code, edits, fix))
    resolved.sort(key=lambda t: (t[0], t[1]))
    taken: list[Edit] = []
    applied: list[tuple[str, Fix]] = []
    for _, code, edits, fix in resolved:
        if any(_overlaps(e, t) for e in edits for t in taken) or _self_overlap(edits):
            continue
        taken.extend(edits)
        applied.append((code, fix))
    if not taken:
        return data, applied, failed
    parts = []
    pos = 0
    for e in sorted(taken, key=lambda e: (e.start, e.end)):
        parts.append(data[pos:e.start])
        parts.append(e.text)
        pos = e.end
    parts.append(data[pos:])
    return b"".join(parts), applied, failed


def _overlaps(a: Edit, b: Edit) -> bool:
    if a.start == a.end or b.start == b.end:      # an insertion conflicts only at the same point inside
        return a.start == b.start or b.start < a.start < b.end or a.start < b.start < a.end
    return a.start < b.end and b.start < a.end


def _self_overlap(edits: list[Edit]) -> bool:
    return any(_overlaps(x, y) for x, y in zip(edits, edits[1:]))


# ---- diffs ------------------------------------------------------------------------------------

NO_NEWLINE = b"\\ No newline at end of file\n"


def unified_diff_bytes(path: str, before: bytes, after: bytes, context: int = 3) -> bytes:
    """A unified diff of one file, byte-exact (``patch -p1`` applies it): lines split at LF, CRLF or
    CR, kept with their endings; a last line without one is marked as diff(1) marks it."""
    import difflib
    if before == after:
        return b""
    a = before.splitlines(keepends=True)
    b = after.splitlines(keepends=True)
    name = path.replace("\\", "/").lstrip("/").encode("utf-8", "surrogateescape")
    out = []
    for line in difflib.diff_bytes(difflib.unified_diff, a, b, fromfile=b"a/" + name, tofile=b"b/" + name,
                                   n=context):
        if line.startswith((b"---", b"+++")) and not line.endswith(b"\n"):
            line += b"\n"
        out.append(line)
        if not line.endswith((b"\n", b"\r")):
            out.append(b"\n" + NO_NEWLINE)
    return b"".join(out)


def unified_diff(path: str, before: bytes, after: bytes) -> str:
    """``unified_diff_bytes`` as text (UTF-8; a byte that is not is shown as U+FFFD)."""
    return unified_diff_bytes(path, before, after).decode("utf-8", "replace")


# ---- writing ----------------------------------------------------------------------------------

def identity(st: os.stat_result) -> tuple:
    """What must not have changed between reading a file and writing its fixed version."""
    return (st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns)


def write_atomic(path: str, data: bytes, read_as: tuple | None = None) -> None:
    """Replace the file at ``path`` (its real path: a symlink keeps pointing at it) with ``data``:
    written to a temporary file in the same folder, given the file's permissions (and owner, when
    allowed), then renamed over it (``os.replace``: readers see the old or the new file, never a
    part). Raises ``OSError`` (``app.disk.Unreadable`` with the reason) when the file is not a
    regular file any more or, given ``read_as`` (``identity`` of the file when it was read), has
    changed since. A hard link elsewhere keeps the old content."""
    import tempfile
    from app.disk import Unreadable, refusal
    real = os.path.realpath(path)
    st = os.stat(real)
    why = refusal(st, real)
    if why is not None:
        raise Unreadable(f"it is {why} now")
    if not os.access(real, os.W_OK):
        raise Unreadable("it is read-only (no write permission)")
    if read_as is not None and identity(st) != read_as:
        raise Unreadable("it changed on disk while md5lint fixed it")
    folder, name = os.path.split(real)
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".md5lint-fix", dir=folder)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            os.fchmod(fh.fileno(), stat.S_IMODE(st.st_mode))
            if hasattr(os, "fchown"):
                try:
                    os.fchown(fh.fileno(), st.st_uid, st.st_gid)
                except OSError:
                    pass            # not ours to give away: the file stays with us, same mode
        os.replace(tmp, real)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def outside_roots(path: str, roots) -> str | None:
    """Why ``path`` must not be written (its real path leaves ``roots``, the real paths of the checked
    folders and of the folders of the checked files: a symlink leading out of them), or None."""
    from app.disk import inside
    if inside(path, roots):
        return None
    return (f"not fixed: a symlink to a file outside the checked folders ({os.path.realpath(path)}); "
            "md5lint does not write there")


# ---- the CLI's jobs ---------------------------------------------------------------------------

@dataclass
class FixJob:
    """One pairing group to fix (picklable: it crosses to a worker process)."""

    group: object                      # app.jobs.Group
    selection: Selection
    write: bool = True                 # False: --diff (nothing is written)
    locked: dict[int, str] = field(default_factory=dict)   # item index -> why it may not be written

    @property
    def size(self) -> int:
        return sum(it.size for it in self.group.items)


@dataclass
class FileResult:
    """What fixing did to one input (small: it crosses back from a worker)."""

    index: int
    path: str
    report: object                     # schemas.report.FileReport: what remains
    applied: dict[str, int] = field(default_factory=dict)
    unsafe: int = 0                    # fixes applied that were unsafe
    changed: bool = False
    written: bool = False
    refused: str | None = None
    errors: list[str] = field(default_factory=list)
    diff: bytes | None = None          # --diff
    data: bytes | None = None          # the fixed bytes of an input given as data (stdin)
    unsafe_fixable: int = 0            # remaining findings an unsafe fix would repair

    @property
    def fixed(self) -> int:
        return sum(self.applied.values())


def _read(path: str) -> tuple[bytes, tuple]:
    from app.disk import open_regular
    with open_regular(path) as fh:
        st = os.fstat(fh.fileno())
        data = fh.read()
    return data, identity(st)


def run_job(job: FixJob) -> list[FileResult]:
    """Fix one group (in a worker or in-process): read its files, fix them, write the changed ones
    (or diff them). A file that cannot be read gets an MD903 report; one that cannot be written is
    checked as it is on disk and says why."""
    group = job.group
    items, inputs, seen, results = _read_group(group)
    if not inputs:
        return results
    locked = {k: job.locked[it.index] for k, it in enumerate(items) if it.index in job.locked}
    fixed, reports = fix_group(group.plan, inputs, group.mesh, job.selection, locked=locked)
    failed_writes = False
    mine = []
    for it, ff, fr in zip(items, fixed, reports):
        r, write_failed = _deliver(job, it, ff, fr, seen[it.index])
        failed_writes = failed_writes or write_failed
        mine.append(r)
    if failed_writes:     # the report must be of what is on disk: check the group as it is now
        _recheck_as_on_disk(group, items, fixed, mine)
    for r in mine:
        r.unsafe_fixable = unsafe_fixable(r.report, job.selection)
    return results + mine


def _read_group(group) -> tuple[list, list[InputFile], dict, list[FileResult]]:
    """(the items read, their InputFiles, item index -> identity of the file read (None for data),
    an MD903 FileResult for each item that could not be read)."""
    from app.inputs import unreadable_report
    items, inputs, seen, results = [], [], {}, []
    for it in group.items:
        try:
            if it.data is not None:
                data, seen[it.index] = it.data, None
            else:
                data, seen[it.index] = _read(it.read_from)
        except OSError as e:
            results.append(FileResult(it.index, it.path, unreadable_report(group.plan, it.path, it.kind, e)))
            continue
        items.append(it)
        inputs.append(InputFile(path=it.path, data=data, kind=it.kind))
    return items, inputs, seen, results


def _deliver(job: FixJob, it, ff: FixedFile, fr, read_as: tuple | None) -> tuple[FileResult, bool]:
    """One file's result, its fixed bytes delivered: as a diff (``--diff``), as data (an input
    given as data), or written over the file when it changed; and whether that write failed."""
    r = FileResult(it.index, it.path, fr, dict(ff.applied), sum(ff.unsafe.values()), ff.changed,
                   refused=ff.refused, errors=list(ff.errors))
    if ff.changed and not job.write:
        r.diff = unified_diff_bytes(it.path, ff.original, ff.data)
    elif it.data is not None:
        r.data = ff.data
    elif ff.changed:
        try:
            write_atomic(it.read_from, ff.data, read_as)
            r.written = True
        except OSError as e:
            from app.disk import describe_error
            why = e.reason if hasattr(e, "reason") else describe_error(e)
            r.errors.append(f"could not write the fixed file: {why}")
            return r, True
    return r, False


def _recheck_as_on_disk(group, items: list, fixed: list[FixedFile], mine: list[FileResult]) -> None:
    """After a failed write: the reports of the group as it is on disk (a file that could not be
    written keeps its original bytes, and its fixes are no longer counted as applied)."""
    from app.pipeline import check
    now = [InputFile(i.path, ff.data if (r.written or not r.changed) else ff.original, i.kind)
           for i, ff, r in zip(items, fixed, mine)]
    for r, fr in zip(mine, check(group.plan, now, group.mesh)):
        if r.changed and not r.written:
            r.applied, r.unsafe, r.changed = {}, 0, False
        r.report = fr


def unsafe_fixable(fr, selection: Selection) -> int:
    """Findings of a report that an unsafe fix would repair (when unsafe fixes are not applied)."""
    if selection.unsafe:
        return 0
    return sum(1 for d in fr.diagnostics
               if d.fix is not None and d.fix.applicability == "unsafe" and selection.selects(d.code))


def run_jobs(fix_jobs: list[FixJob], workers: int) -> list[FileResult]:
    """Every group's results, in input order; in parallel as ``app.jobs.run`` decides for a check."""
    import gc

    from app import jobs
    gc.freeze()
    gc.enable()
    nfiles = sum(len(j.group.items) for j in fix_jobs)
    nbytes = sum(j.size for j in fix_jobs)
    results: list[FileResult] = []
    if workers > 1 and len(fix_jobs) > 1 and (nfiles >= jobs.PARALLEL_MIN_FILES or nbytes >= jobs.PARALLEL_MIN_BYTES):
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        registry.all_rules()
        methods = mp.get_all_start_methods()
        ctx = mp.get_context("fork" if "fork" in methods else None)
        order = sorted(fix_jobs, key=lambda j: -j.size)
        chunk = max(1, min(64, len(order) // (workers * 8)))
        with ProcessPoolExecutor(max_workers=min(workers, len(order)), mp_context=ctx) as ex:
            for part in ex.map(run_job, order, chunksize=chunk):
                results.extend(part)
    else:
        for j in fix_jobs:
            results.extend(run_job(j))
    results.sort(key=lambda r: r.index)
    return results


@dataclass
class FixRun:
    """The fixing part of an ``md5lint check --fix``/``--diff`` run, for the CLI to print."""

    results: list[FileResult]
    diff_mode: bool = False
    unsafe: bool = False

    @property
    def fixed(self) -> int:
        return sum(r.fixed for r in self.results if r.changed)

    @property
    def unsafe_fixed(self) -> int:
        return sum(r.unsafe for r in self.results if r.changed)

    @property
    def changed(self) -> list[FileResult]:
        return [r for r in self.results if r.changed]

    @property
    def failed(self) -> bool:
        """A fix or a write failed: the run is not a success."""
        return any(r.errors for r in self.results)

    @property
    def stdin(self) -> FileResult | None:
        return next((r for r in self.results if r.data is not None), None)

    def stdout(self) -> bytes | None:
        """What goes to stdout instead of the report: the diff (--diff), the fixed stdin input."""
        if self.diff_mode:
            return b"".join(r.diff for r in self.results if r.diff)
        s = self.stdin
        return s.data if s is not None else None

    def console(self, summary, text_report: bool) -> tuple[bytes, list[str]]:
        """(stdout, stderr lines) after the report: the diff or the fixed stdin input, else the
        summary line after a text report (``text_report``); the notes, and the summary elsewhere."""
        out, notes = self.stdout(), self.notes()
        line = self.summary(summary.errors + summary.warnings + summary.infos)
        if out is None and text_report:
            return (line + "\n").encode(), notes
        return out or b"", notes + [line]

    def notes(self) -> list[str]:
        """The files left untouched and the failures (stderr)."""
        out = []
        for r in self.results:
            if r.refused:
                out.append(f"md5lint: {r.path}: {r.refused}")
            out.extend(f"md5lint: error: {r.path}: {e}" for e in r.errors)
        return out

    def summary(self, remaining: int) -> str:
        """E.g. ``Fixed 12 findings (8 safe, 4 unsafe) in 3 files; 5 remain (2 fixable with
        --unsafe-fixes).``"""
        from app.formats import plural
        n, unsafe, files = self.fixed, self.unsafe_fixed, len(self.changed)
        hidden = sum(r.unsafe_fixable for r in self.results)
        verb = "Would fix" if self.diff_mode else "Fixed"
        if n:
            head = f"{verb} {plural(n, 'finding')} ({n - unsafe:,} safe, {unsafe:,} unsafe) in {plural(files, 'file')}"
        else:
            head = "No fixes available" if self.diff_mode else "No fixes applied"
        rest = "would remain" if self.diff_mode else ("remains" if remaining == 1 else "remain")
        tail = f"; {remaining:,} {rest}" if n else f"; {plural(remaining, 'finding')} {rest}"
        if hidden:
            tail += f" ({hidden:,} fixable with --unsafe-fixes)"
        return head + tail + "."


# ---- the service's job ------------------------------------------------------------------------

MAX_DIFF_CHARS = 4 << 20        # a /fix response's diff of one file (beyond: cut, diff_truncated)


def service_job(files: list, plan: Plan, mesh: str | None, unsafe: bool, raw: bool):
    """``POST /fix`` in a pool worker: ``files`` as ``POST /validate`` gets them (name, data or
    ``app.api.work.OnDisk``, forced kind). ``raw``: (fixed bytes, counts) of the one file; else the
    JSON body (app/api/fixes.py documents both)."""
    import base64
    import json

    from app.api.work import load
    from app.pipeline import make_report, verdict

    inputs = [InputFile(path=name, data=load(data), kind=kind) for name, data, kind in files]
    del files
    selection = Selection(unsafe=unsafe)
    fixed, reports = fix_group(plan, inputs, mesh, selection)
    del inputs
    report = make_report(reports).model_dump(mode="json")
    report["verdict"] = verdict((fr, plan.fail_on) for fr in reports)
    remaining = sum(len(fr.diagnostics) + sum(fr.omitted.values()) for fr in reports)
    if raw:
        ff = fixed[0]
        counts = {"fixed": ff.fixed if ff.changed else 0, "unsafe": sum(ff.unsafe.values()) if ff.changed else 0,
                  "remaining": remaining, "verdict": report["verdict"], "changed": ff.changed,
                  "refused": ff.refused, "errors": ff.errors,
                  "unsafe_fixable": unsafe_fixable(reports[0], selection)}
        return ff.data, counts
    out = []
    for ff in fixed:
        diff = unified_diff(ff.path, ff.original, ff.data) if ff.changed else ""
        cut = len(diff) > MAX_DIFF_CHARS
        out.append({"path": ff.path, "changed": ff.changed,
                    "fixed": dict(sorted(ff.applied.items())) if ff.changed else {},
                    "unsafe": sum(ff.unsafe.values()) if ff.changed else 0,
                    "diff": diff[:MAX_DIFF_CHARS] if cut else diff, "diff_truncated": cut,
                    "content": base64.b64encode(ff.data).decode("ascii") if ff.changed else None,
                    "refused": ff.refused, "errors": ff.errors})
    return json.dumps({"files": out, "report": report}, ensure_ascii=False, separators=(",", ":")).encode()
