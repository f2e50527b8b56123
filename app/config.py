"""Configuration files: discovery, parsing and validation.

``[tool.md5lint]`` in ``pyproject.toml``, or the top level of ``md5lint.toml`` / ``.md5lint.toml``.
For each checked file the closest such file walking up from the file's folder wins (no merging,
as in ruff); in one folder ``md5lint.toml`` beats ``.md5lint.toml`` beats ``pyproject.toml`` (a
pyproject without a ``[tool.md5lint]`` table is skipped). ``--config PATH`` uses one file for
every input; ``--isolated`` uses none.

Every key, rule selector and value is validated: a mistake raises ``ConfigError`` with the file
name, and the CLI exits with code 2. A ``Config`` is one configuration layer; ``Config.plan()`` turns
it into the check pipeline's ``Plan`` (app/plan.py). (Service settings, from ``MD5LINT_*``
environment variables, are another thing: ``app.settings.Settings``.)
"""
from __future__ import annotations

import difflib
import fnmatch
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from app.plan import relative
from rules.engine import ConfigError
from schemas.report import FAIL_ON, SEVERITIES

CONFIG_NAMES = ("md5lint.toml", ".md5lint.toml", "pyproject.toml")
KEYS = ("select", "extend-select", "ignore", "per-file-ignores", "severity", "fail-on",
        "max-diagnostics-per-file", "rules", "exclude", "disk-pairing", "disk-bounds", "pairs",
        "fixable", "unfixable", "respect-gitignore")


@dataclass(frozen=True)
class Config:
    """One configuration layer: a file's configuration (``source``) or the defaults (``source=None``)."""

    source: Path | None = None
    select: tuple[str, ...] | None = None
    extend_select: tuple[str, ...] = ()
    ignore: tuple[str, ...] = ()
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()
    exclude: tuple[str, ...] = ()   # globs of files or folders not to check (relative to root)
    severity: tuple[tuple[str, str], ...] = ()
    fail_on: str | None = None
    max_diagnostics_per_file: int | None = None
    rules: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()   # rule -> options (hashable)
    disk_pairing: bool | None = None   # pairing may read the disk (None: yes)
    disk_bounds: bool | None = None    # the mesh-side bounds check reads anims on disk whole (None: no)
    pairs: tuple[tuple[str, tuple[str, ...]], ...] = ()   # mesh path or glob -> anim globs (relative to root)
    fixable: tuple[str, ...] | None = None   # rules --fix may fix (None: all)
    unfixable: tuple[str, ...] = ()          # rules --fix never fixes
    respect_gitignore: bool | None = None    # folder walks skip what .gitignore/.ignore ignore (None: yes)

    @property
    def root(self) -> Path:
        """The folder per-file-ignores globs are relative to."""
        return self.source.parent if self.source else Path.cwd()

    def with_cli(self, *, select=None, extend_select=(), ignore=(), fail_on=None,
                 severity=(), cap: int | None = None, disk_pairing: bool | None = None,
                 disk_bounds: bool | None = None, fixable=None, unfixable=(),
                 respect_gitignore: bool | None = None) -> "Config":
        """CLI options over this layer: --select replaces, --extend-select/--ignore/--severity add,
        --no-disk-pairing, --disk-bounds and --[no-]respect-gitignore replace; --fixable replaces,
        --unfixable adds."""
        return replace(
            self,
            select=tuple(select) if select is not None else self.select,
            extend_select=(*self.extend_select, *extend_select) if select is None else tuple(extend_select),
            ignore=(*self.ignore, *ignore),
            severity=(*self.severity, *severity),
            fail_on=fail_on or self.fail_on,
            max_diagnostics_per_file=cap if cap is not None else self.max_diagnostics_per_file,
            disk_pairing=disk_pairing if disk_pairing is not None else self.disk_pairing,
            disk_bounds=disk_bounds if disk_bounds is not None else self.disk_bounds,
            fixable=tuple(fixable) if fixable is not None else self.fixable,
            unfixable=(*self.unfixable, *unfixable),
            respect_gitignore=respect_gitignore if respect_gitignore is not None else self.respect_gitignore)

    # ---- to the engine -------------------------------------------------------------------
    def lint_config(self):
        from rules.config import LintConfig
        return LintConfig(
            select=self.select if self.select is not None else ("ALL",),
            extend_select=self.extend_select,
            ignore=self.ignore,
            severity=dict(self.severity),
            options={name: dict(opts) for name, opts in self.rules})

    @property
    def effective_fail_on(self) -> str:
        return self.fail_on or "error"

    @property
    def cap(self) -> int:
        return self.max_diagnostics_per_file or 0

    def plan(self, *, disk: bool, inline_suppressions: bool = True, baseline=None):
        """The check pipeline's Plan for the files this layer applies to (raises ConfigError)."""
        from app.plan import Plan
        from rules.engine import resolve
        try:
            rc = resolve(self.lint_config())
        except ConfigError as e:
            raise ConfigError(f"{self.source or 'command line'}: {e}") from None
        return Plan(rc=rc, fail_on=self.effective_fail_on, cap=self.cap,
                    inline_suppressions=inline_suppressions, per_file_ignores=self.per_file_ignores,
                    root=str(self.root), disk=disk and self.disk_pairing is not False, baseline=baseline,
                    pairs=self.pairs, disk_bounds=bool(self.disk_bounds))

    def excludes(self, file_path: str) -> bool:
        """True when an ``exclude`` glob matches the file, its name, or one of its folders."""
        if not self.exclude:
            return False
        parts = relative(file_path, self.root).split("/")
        candidates = ["/".join(parts[:i]) for i in range(1, len(parts) + 1)] + [parts[-1]]
        for pattern in self.exclude:
            pat = pattern[2:] if pattern.startswith("./") else pattern.rstrip("/")
            if any(fnmatch.fnmatchcase(c, pat) for c in candidates):
                return True
        return False

    @property
    def respects_gitignore(self) -> bool:
        """Folder walks leave out what .gitignore, .ignore and .git/info/exclude ignore (app/inputs.py)."""
        return self.respect_gitignore is not False

    def describe(self) -> dict[str, Any]:
        return {
            "source": str(self.source) if self.source else None,
            "select": list(self.select) if self.select is not None else ["ALL"],
            "extend-select": list(self.extend_select),
            "ignore": list(self.ignore),
            "per-file-ignores": {p: list(s) for p, s in self.per_file_ignores},
            "exclude": list(self.exclude),
            "respect-gitignore": self.respects_gitignore,
            "severity": dict(self.severity),
            "fail-on": self.effective_fail_on,
            "max-diagnostics-per-file": self.cap,
            "rules": {name: dict(opts) for name, opts in self.rules},
            "disk-pairing": self.disk_pairing is not False,
            "disk-bounds": bool(self.disk_bounds),
            "pairs": {mesh: list(anims) for mesh, anims in self.pairs},
            "fixable": list(self.fixable) if self.fixable is not None else ["ALL"],
            "unfixable": list(self.unfixable),
        }


# ---- parsing and validation ------------------------------------------------------------------

def _suggest(word: str, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _selectors(value: Any, where: str, origin: str) -> tuple[str, ...]:
    from rules import registry
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{origin}: {where} must be a list of rule codes, code prefixes or names")
    for v in value:
        if not registry.is_valid_selector(v):
            names = [r.name for r in registry.all_rules()] + [r.code for r in registry.all_rules()]
            raise ConfigError(f"{origin}: {where}: unknown rule or code {v!r}{_suggest(v, names)}")
    return tuple(v.strip() for v in value)


def validate_selectors(values, where: str, origin: str = "command line") -> tuple[str, ...]:
    return _selectors(list(values), where, origin)


def cli_overrides(*, select, extend_select, ignore, fail_on, severity, cap, disk_pairing, disk_bounds,
                  fixable=None, unfixable=(), respect_gitignore=None) -> dict:
    """``Config.with_cli`` keywords from the command line's values (raises ConfigError). ``severity``
    is a list of RULE=LEVEL."""
    if cap is not None and cap < 0:
        raise ConfigError("--max-diagnostics-per-file must be >= 0")
    levels = {}
    for item in severity:
        if "=" not in item:
            raise ConfigError(f"--severity expects RULE=LEVEL, got {item!r}")
        k, v = item.split("=", 1)
        levels[k.strip()] = v.strip()
    return {
        "select": validate_selectors(select, "--select") if select is not None else None,
        "extend_select": validate_selectors(extend_select, "--extend-select"),
        "ignore": validate_selectors(ignore, "--ignore"),
        "fail_on": fail_on,
        "severity": validate_severity(levels, "--severity") if levels else (),
        "cap": cap, "disk_pairing": disk_pairing, "disk_bounds": disk_bounds,
        "fixable": validate_selectors(fixable, "--fixable") if fixable is not None else None,
        "unfixable": validate_selectors(unfixable, "--unfixable"),
        "respect_gitignore": respect_gitignore,
    }


def validate_severity(mapping: Any, origin: str) -> tuple[tuple[str, str], ...]:
    if not isinstance(mapping, dict):
        raise ConfigError(f"{origin}: severity must be a table of rule = level")
    out = []
    for sel, level in mapping.items():
        _selectors([sel], f"severity.{sel}", origin)
        if level not in SEVERITIES:
            raise ConfigError(f"{origin}: severity.{sel}: {level!r} is not one of {', '.join(SEVERITIES)}")
        out.append((sel, level))
    return tuple(out)


def _exclude(v: Any, origin: str) -> tuple[str, ...]:
    if not isinstance(v, list) or not all(isinstance(g, str) and g for g in v):
        raise ConfigError(f"{origin}: exclude must be a list of glob strings")
    return tuple(v)


def _per_file_ignores(v: Any, origin: str):
    if not isinstance(v, dict):
        raise ConfigError(f"{origin}: per-file-ignores must be a table of glob = [rules]")
    return tuple((glob, _selectors(sels, f"per-file-ignores.{glob!r}", origin)) for glob, sels in v.items())


def _fail_on(v: Any, origin: str) -> str:
    if v not in FAIL_ON:
        raise ConfigError(f"{origin}: fail-on: {v!r} is not one of {', '.join(FAIL_ON)}")
    return v


def _cap(v: Any, origin: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or v < 0:
        raise ConfigError(f"{origin}: max-diagnostics-per-file must be an integer >= 0 (0 = no cap)")
    return v


def _flag(key: str):
    def check(v: Any, origin: str) -> bool:
        if not isinstance(v, bool):
            raise ConfigError(f"{origin}: {key} must be true or false")
        return v
    return check


def _selector_key(key: str):
    return lambda v, origin: _selectors(v, key, origin)


# key -> (Config field, validator(value, origin))
_PARSERS = {
    "select": ("select", _selector_key("select")),
    "extend-select": ("extend_select", _selector_key("extend-select")),
    "ignore": ("ignore", _selector_key("ignore")),
    "exclude": ("exclude", _exclude),
    "per-file-ignores": ("per_file_ignores", _per_file_ignores),
    "severity": ("severity", lambda v, origin: validate_severity(v, origin)),
    "fail-on": ("fail_on", _fail_on),
    "max-diagnostics-per-file": ("max_diagnostics_per_file", _cap),
    "rules": ("rules", lambda v, origin: _rule_options(v, origin)),
    "disk-pairing": ("disk_pairing", _flag("disk-pairing")),
    "disk-bounds": ("disk_bounds", _flag("disk-bounds")),
    "pairs": ("pairs", lambda v, origin: _pairs(v, origin)),
    "fixable": ("fixable", _selector_key("fixable")),
    "unfixable": ("unfixable", _selector_key("unfixable")),
    "respect-gitignore": ("respect_gitignore", _flag("respect-gitignore")),
}


def parse_table(table: dict[str, Any], source: Path | None, origin: str | None = None) -> Config:
    """Validate one ``[tool.md5lint]`` table into a Config."""
    origin = origin or str(source)
    if not isinstance(table, dict):
        raise ConfigError(f"{origin}: [tool.md5lint] must be a table")
    for key in table:
        if key not in KEYS:
            hint = _suggest(key, KEYS)
            if "_" in key and key.replace("_", "-") in KEYS:
                hint = f" (use {key.replace('_', '-')!r})"
            raise ConfigError(f"{origin}: unknown key {key!r}{hint}; known keys: {', '.join(KEYS)}")
    kw: dict[str, Any] = {"source": source}
    for key in KEYS:              # in this order, so the first error is the same every time
        if key in table:
            name, parse = _PARSERS[key]
            kw[name] = parse(table[key], origin)
    config = Config(**kw)
    _check_engine(config, origin)
    return config


def _pair_paths(mesh: Any, anims: Any) -> tuple[str, ...] | None:
    if isinstance(anims, str):
        anims = [anims]
    if not mesh or not isinstance(anims, list) or not anims or not all(isinstance(a, str) and a for a in anims):
        return None
    return tuple(anims)


def _pairs(table: Any, origin: str) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """[tool.md5lint.pairs]: mesh path or glob = [anim globs], relative to the configuration file."""
    shape = "pairs must be a table of \"mesh path or glob\" = [\"anim glob\", ...]"
    if not isinstance(table, dict):
        raise ConfigError(f"{origin}: {shape}")
    out = []
    for mesh, anims in table.items():
        globs = _pair_paths(mesh, anims)
        if globs is None:
            raise ConfigError(f"{origin}: pairs.{mesh!r}: {shape}")
        if any(".." in p.replace("\\", "/").split("/") for p in (mesh, *globs)):
            raise ConfigError(f"{origin}: pairs.{mesh!r}: paths must stay below the configuration's folder (no '..')")
        out.append((mesh, globs))
    return tuple(out)


def _rule_options(rules_table: Any, origin: str):
    from rules import registry
    if not isinstance(rules_table, dict):
        raise ConfigError(f"{origin}: rules must be a table of [rules.<rule-name>] tables")
    out = []
    for name, opts in rules_table.items():
        r = registry.get(name)
        if r is None:
            names = [x.name for x in registry.all_rules()]
            raise ConfigError(f"{origin}: rules.{name}: unknown rule{_suggest(name, names)}")
        if not isinstance(opts, dict):
            raise ConfigError(f"{origin}: rules.{name} must be a table of options")
        fields = set(r.options.model_fields)
        conv = []
        for k, v in opts.items():
            key = k.replace("-", "_")
            if key not in fields:
                known = ", ".join(sorted(f.replace("_", "-") for f in fields)) or "none"
                raise ConfigError(f"{origin}: rules.{name}: unknown option {k!r} (options: {known})")
            conv.append((key, v))
        out.append((r.name, tuple(conv)))
    return tuple(out)


def _check_engine(config: Config, origin: str) -> None:
    """Let the engine validate option values (types, ranges) now, with the file named."""
    from rules.engine import resolve
    try:
        resolve(config.lint_config())
    except ConfigError as e:
        raise ConfigError(f"{origin}: {e}") from None


def load_file(path: Path) -> Config:
    """Read a config file given explicitly (``--config``) or found by discovery."""
    import tomllib
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"config file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ConfigError(f"cannot read config file {path}: {e}") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: invalid TOML: {e}") from None
    if path.name == "pyproject.toml":
        table = data.get("tool", {}).get("md5lint")
        if table is None:
            if "md5lint" in data:
                raise ConfigError(f"{path}: use a [tool.md5lint] table in pyproject.toml")
            return Config(source=path)
        return parse_table(table, path)
    return parse_table(data, path)


def _has_md5lint_table(path: Path) -> bool:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return False
    if "md5lint" not in text:   # cheap pre-check; tomllib decides below
        return False
    import tomllib
    try:
        return "md5lint" in tomllib.loads(text).get("tool", {})
    except tomllib.TOMLDecodeError:
        return True   # let load_file report the syntax error


class Discovery:
    """Finds and caches the closest configuration for each folder."""

    def __init__(self, *, config: Path | None = None, isolated: bool = False):
        self._defaults: Config | None = None
        self.fixed: Config | None = None
        if isolated:
            self.fixed = Config()
        elif config is not None:
            self.fixed = load_file(config)
        self._by_dir: dict[str, Path | None] = {}
        self._loaded: dict[Path, Config] = {}

    def config_path_for_dir(self, folder: Path) -> Path | None:
        key = str(folder)
        if key in self._by_dir:
            return self._by_dir[key]
        found: Path | None = None
        for name in CONFIG_NAMES:
            cand = folder / name
            if os.path.isfile(cand) and (name != "pyproject.toml" or _has_md5lint_table(cand)):
                found = cand
                break
        if found is None:
            parent = folder.parent
            found = self.config_path_for_dir(parent) if parent != folder else None
        self._by_dir[key] = found
        return found

    def for_path(self, path: str | os.PathLike | None) -> Config:
        """The configuration of a file (or, for stdin/None, of the current folder)."""
        if self.fixed is not None:
            return self.fixed
        start = Path(path).absolute().parent if path else Path.cwd()
        cfg = self.config_path_for_dir(start)
        if cfg is None:
            # one shared defaults object, so files without a configuration are checked (and paired) together
            if self._defaults is None:
                self._defaults = Config()
            return self._defaults
        if cfg not in self._loaded:
            self._loaded[cfg] = load_file(cfg)
        return self._loaded[cfg]

