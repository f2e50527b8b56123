"""``MD5Version`` and ``commandline``, shared by the three formats, and the trailing-content check."""
from __future__ import annotations

import numpy as np

from schemas.blocks import Scalar
from schemas.document import ReaderIssue
from schemas.issues import R
from schemas.lexer import EOF, ISSUE_CAP, NAME, STR, locate_token
from schemas.reader.base import VERSION_NAMES, Reader

V6_MARKERS = {"numbones", "numchannels", "nummeshes", "bone", "channel"}


def read_header(r: Reader, known: set[str]) -> tuple[bool, dict]:
    """Read the version and commandline: (whether the body may be read, the document fields read).
    The body must not be read for another MD5 version: one precise diagnostic instead of a cascade."""
    f: dict = {}
    return _header(r, known, f), f


def _header(r: Reader, known: set[str], doc: dict) -> bool:
    if r.at_eof():
        r.unexpected("'MD5Version'", "MD5Version")
        return False
    if not r.is_kw("MD5Version"):
        # a file that does not start with MD5Version: report once, look a little further for it
        r.unexpected("'MD5Version'", "MD5Version")
        for _ in range(16):
            if r.at_eof() or r.is_kw("MD5Version") or (r.tok.kind in (NAME, STR) and r.tok.text in known):
                break
            r.advance()
        if not (r.is_kw("MD5Version") or (r.tok.kind in (NAME, STR) and r.tok.text in known)):
            return False    # nothing MD5-like at the start: one diagnostic, not a cascade
    if r.is_kw("MD5Version"):
        kw = r.advance()
        version = doc["version"] = r.scalar_int(kw.start, "MD5Version")
        v = version.value
        if isinstance(v, (int, float)) and v == v and int(v) != 10:
            iv = int(v)
            doc["variant"] = {6: "v6", 11: "v11", 12: "v12"}.get(iv)
            what = VERSION_NAMES.get(iv, f"MD5Version {iv} is not a known variant")
            r.issue(R.UNSUPPORTED_VERSION, f"{what}; Doom 3 loads only MD5Version 10 (it fails with "
                    f"'Invalid version {iv}.  Should be version 10')", version.offset, version.end,
                    "MD5Version")
            return False
    # commandline <token>
    if r.is_kw("commandline"):
        kw = r.advance()
        t = r.tok
        if t.kind == EOF or (t.kind in (NAME, STR) and t.text in known and t.kind == NAME):
            r.issue(R.MISSING_COMMANDLINE, "'commandline' has no value (the engine would take the next keyword "
                    "as the value and fail)", kw.start, kw.end, "commandline")
            doc["commandline"] = Scalar(value=None, offset=kw.start, end=kw.end, keyword_offset=kw.start)
        else:
            doc["commandline"] = r.any_token_scalar(kw.start)
    else:
        t = r.tok
        r.issue(R.MISSING_COMMANDLINE, f"expected 'commandline' after the version, found {r.describe(t)} "
                "(the engine requires it)", t.start if t.kind != EOF else max(0, len(r.data) - 1),
                t.end if t.kind != EOF else len(r.data), "commandline")
    # the Doom 3 alpha body under a v10 header
    if r.tok.kind in (NAME, STR) and r.tok.text in V6_MARKERS:
        doc["variant"] = "v6-body"
        r.issue(R.UNSUPPORTED_VERSION, f"the header says MD5Version 10 but the body is the MD5Version 6 "
                f"(Doom 3 alpha) layout ('{r.tok.text}'); Doom 3 fails to load it", r.tok.start, r.tok.end,
                "MD5Version")
        return False
    return True


def end_of_file(r: Reader, body_read: bool = True) -> dict:
    """The document fields known at the end of reading: its issues (NUL bytes classified, the
    lexer's issues merged), where ignored trailing content starts, the suppression comments seen, and
    how many bytes each path read."""
    out: dict = {"read_path": dict(r.read_path)}
    if not body_read:   # another version: the header diagnostic says it all
        out["issues"] = r.issues + [ReaderIssue(rule=a, message=b, start=c, end=d) for a, b, c, d in r.lx.issues
                                    if c < r.required_end]
        return out
    if not r.at_eof():
        out["tail_offset"] = r.tok.start
        t = r.tok
        r.issue(R.TRAILING_CONTENT, f"content after the last block is never read by the engine (starts with "
                f"{r.describe(t)})", t.start, t.end, "")
    # lex the rest so that lexical problems in it are still seen, but the engine never reads it
    while not r.at_eof():
        r.tok = r.lx.next()
    for pos in r.lx.nuls:
        if pos < r.required_end:
            r.issue(R.INVALID_CHARACTER, "NUL byte: the engine stops reading the file here, so everything "
                    "after it is lost", pos, pos + 1, "")
        else:
            r.issue(R.TRAILING_CONTENT, "NUL byte after the last block (ignored by the engine)", pos, pos + 1, "")
            break
    for rule, msg, s, e in r.lx.issues:
        r.issue(rule, msg, s, e, "")
    for rule, n in r.lx.counts.items():     # the lexer's own overflow, merged into the reader's
        if n > ISSUE_CAP:
            r.counts[rule] = r.counts.get(rule, 0) - min(n, ISSUE_CAP) + n
            r.last_over[rule] = r.lx.last_over[rule]
    r.add_overflow(r.counts, r.last_over)
    out["directive_offsets"] = sorted(set(r.lx.directives))   # numpy-read row sections hold no comments
    if any(i.rule == R.UNTERMINATED_COMMENT for i in r.issues):
        # the comment ate the rest of the file: the end-of-file diagnostic is its consequence
        r.issues = [i for i in r.issues if i.rule != R.UNEXPECTED_EOF]
    out["issues"] = r.issues
    return out


def check_int_fields(r: Reader, block) -> None:
    """A negative non-integer where the engine expects an integer is a load error (ParseInt takes
    the '-' path and fails with 'expected integer'); positive ones are truncated (a rule warns)."""
    for f in block.INT_FIELDS:
        v = block.col(f)
        neg = v < 0
        if not neg.any():      # the common case: only parent -1 and friends are negative
            continue
        bad = np.flatnonzero(neg & (v != np.trunc(v)))
        for i in bad[:1000]:
            s, e = locate_token(r.data, int(block.offsets[i]), block.TOKENS[f])
            r.issue(R.INVALID_NUMBER, f"{v[i]:g} is a negative non-integer where the engine expects an integer "
                    "(it fails with 'expected integer')", s, e, block.row_path(int(i), f))

