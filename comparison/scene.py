"""Scene format v1: read a TOML scene, apply --set overrides, validate against the schema.

The same rules, in the same order, are implemented by reference_solver/src/io/scene.cpp
from the same scenes/schema.toml; tests/invalid_scenes/ holds the files both reject.
Order: TOML syntax, overrides, unknown tables/keys, types and bounds, required keys,
table groups, cross-key bounds, grains file, grain geometry.
"""
import hashlib
import math
import os
import stat
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import overrides as ov
from . import schema as sch
from .errors import SceneError, show
from .grain_checks import check_geometry, read_grains_csv

TYPE_NAMES = {"string": "a string", "number": "a number", "integer": "an integer",
              "boolean": "a boolean", "number-array": "an array of numbers"}


@dataclass
class Scene:
    path: Path
    sha256: str
    overrides: list
    values: dict                      # dotted path -> value, defaults applied; unset keys absent
    present_tables: set
    grains: dict                      # x, y, radius as float64 arrays
    grains_file: Path | None = None
    grains_sha256: str | None = None
    warnings: list = field(default_factory=list)

    def __getitem__(self, path):
        return self.values[path]

    def get(self, path, default=None):
        return self.values.get(path, default)

    def has(self, table):
        return table in self.present_tables

    @property
    def name(self):
        return self.values["name"]

    def snapshot_schedule(self):
        """The times of the run's snapshots: snapshot_times and k * snapshot_interval,
        k = 0..floor(duration/snapshot_interval), one per file name (%.6f), increasing
        (dem2d's run.cpp snapshot_schedule does the same)."""
        times = list(self.values.get("snapshot_times", []))
        iv = self.values.get("snapshot_interval")
        if iv:
            stems = {f"{t:.6f}" for t in times}
            for k in range(int(math.floor(self.values["duration"] / iv + 1e-9)) + 1):
                if f"{k * iv:.6f}" not in stems:
                    stems.add(f"{k * iv:.6f}")
                    times.append(k * iv)
        return sorted(times)


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite(v):
    try:
        return math.isfinite(v)
    except OverflowError:            # an integer beyond the double range
        return False


def _big_int(v):
    """An integer literal dem2d's TOML reader cannot hold (beyond 64 bits)."""
    return isinstance(v, int) and not isinstance(v, bool) and not -2**63 <= v < 2**63


def _check_type(key, value, err):
    t = key.type
    if _big_int(value) or isinstance(value, list) and any(_big_int(x) for x in value):
        raise err(key.path, f"expected integers between -2^63 and 2^63-1, got {value}")
    ok = {"string": isinstance(value, str),
          "boolean": isinstance(value, bool),
          "integer": isinstance(value, int) and not isinstance(value, bool),
          "number": _is_number(value),
          "number-array": isinstance(value, list) and all(_is_number(x) for x in value)}[t]
    if not ok:
        if t == "number-array" and isinstance(value, list):
            bad = next(x for x in value if not _is_number(x))
            raise err(key.path, f"expected an array of numbers, got an item {show(bad)}")
        raise err(key.path, f"expected {TYPE_NAMES[t]}, got {show(value)}")
    if t == "number" and not _finite(value):
        raise err(key.path, f"expected a finite number, got {show(value)}")
    if t == "number-array" and not all(_finite(x) for x in value):
        raise err(key.path, "expected finite numbers")


def _check_bounds(key, value, err):
    c = key.checks
    what = TYPE_NAMES[key.type]
    if "choices" in c and value not in c["choices"]:
        raise err(key.path, "expected one of " + ", ".join(show(x) for x in c["choices"])
                  + f", got {show(value)}")
    for name, op, ok in (("min", ">=", lambda v, b: v >= b), ("max", "<=", lambda v, b: v <= b),
                         ("greater_than", ">", lambda v, b: v > b),
                         ("less_than", "<", lambda v, b: v < b)):
        if name in c and not ok(value, c[name]):
            raise err(key.path, f"expected {what} {op} {show(c[name])}, got {show(value)}")
    if key.type != "number-array":
        return
    n = len(value)
    if "length" in c and n != c["length"]:
        raise err(key.path, f"expected an array of {c['length']} numbers, got {n}")
    if "min_length" in c and n < c["min_length"]:
        raise err(key.path, f"expected at least {c['min_length']} numbers, got {n}")
    for name, op, ok in (("each_min", ">=", lambda v, b: v >= b),
                         ("each_max", "<=", lambda v, b: v <= b),
                         ("each_greater_than", ">", lambda v, b: v > b)):
        if name in c:
            for i, x in enumerate(value):
                if not ok(x, c[name]):
                    raise err(key.path, f"item {i}: expected a number {op} {show(c[name])}, "
                                        f"got {show(x)}")
    if c.get("increasing"):
        for i in range(1, n):
            if not value[i] > value[i - 1]:
                raise err(key.path, f"item {i}: expected increasing values, got {show(value[i])} "
                                    f"after {show(value[i - 1])}")


def _walk_unknown(schema, node, table, err):
    """Every key and table in the file must be declared."""
    known_keys = schema.keys_in(table)
    known_tables = schema.subtables_of(table)
    for name, value in node.items():
        path = f"{table}.{name}" if table else name
        if name in known_tables:
            if not isinstance(value, dict):
                raise err(path, f"expected a table, got {show(value)}")
            _walk_unknown(schema, value, path, err)
        elif name in known_keys:
            if isinstance(value, dict):
                raise err(path, f"expected {TYPE_NAMES[known_keys[name].type]}, got a table")
        else:
            known = sorted(known_keys) + sorted(f"[{t}]" for t in known_tables)
            kind = "table" if isinstance(value, dict) else "key"
            raise err(path, f"unknown {kind} (known here: {', '.join(known)})")


def _lookup(raw, path):
    node = raw
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return None, False
        node = node[part]
    return node, True


def _table_present(schema, raw, table):
    return table == "" or _lookup(raw, table)[1]


def _resolve(schema, raw, path, seen=()):
    """Value of a key after defaults; None when unset or not applicable."""
    key = schema.keys[path]
    value, given = _lookup(raw, path)
    table = schema.tables[key.table]
    if not _table_present(schema, raw, key.table) and not table.defaults_when_absent:
        return None
    if key.when and not _applies(schema, raw, key, seen):
        return None
    return value if given else key.default


def _applies(schema, raw, key, seen=()):
    if not key.when or key.path in seen:
        return True
    cond = _resolve(schema, raw, key.when["key"], seen + (key.path,))
    if "in" in key.when:
        return cond in key.when["in"]
    return cond == key.when["equals"]


def when_text(when):
    """`piston.control = "velocity"` or `piston.control in ["velocity", "press"]`."""
    if "in" in when:
        return f"{when['key']} in [{', '.join(show(x) for x in when['in'])}]"
    return f"{when['key']} = {show(when['equals'])}"


def _check_limits(values, rules, err):
    """The scene's name is one safe file-name component; the history has a bounded size."""
    name, allowed = values.get("name"), set(rules["name_characters"])
    if isinstance(name, str) and (not name or name[0] == "." or not set(name) <= allowed
                                  or len(name) > rules["name_max_length"]):
        raise err("name", f"expected at most {rules['name_max_length']} letters, digits, "
                  f'".", "_" or "-", not starting with ".", got {show(name)}')
    snaps = values.get("snapshot_times") or []
    for i in range(1, len(snaps)):
        if f"{snaps[i]:.6f}" == f"{snaps[i - 1]:.6f}":
            raise err("snapshot_times", f"item {i}: expected a time whose file name (%.6f) "
                      f"differs from item {i - 1}'s, got {show(snaps[i])} (both "
                      f"{snaps[i]:.6f})")
    if "duration" in values and "snapshot_interval" in values:
        q = values["duration"] / values["snapshot_interval"]
        n = len(snaps) + (math.floor(q + 1e-9) + 1.0 if q < 1e300 else math.inf)
        if n > rules["max_snapshots"]:
            raise err("snapshot_interval", f"expected at most {rules['max_snapshots']} "
                      f"snapshots (len(snapshot_times) + floor(duration/snapshot_interval) "
                      f"+ 1), got {show(float(n))}")
    if "duration" in values and "output_interval" in values:
        rows = math.floor(values["duration"] / values["output_interval"] + 1e-9) + 1.0 \
            if values["duration"] / values["output_interval"] < 1e300 else math.inf
        if rows > rules["max_history_rows"]:
            raise err("output_interval", f"expected at most {rules['max_history_rows']} history "
                      f"rows (floor(duration/output_interval) + 1), got {show(float(rows))}")


def _grains_path(scene_path, text, err):
    """grains.file: a .csv, relative to the scene without '..' segments, or absolute."""
    if not text.endswith(".csv"):
        raise err("grains.file", f"expected a path ending in .csv, got {show(text)}")
    p = Path(text)
    if not p.is_absolute() and ".." in p.parts:
        raise err("grains.file", f"expected a path inside the scene's folder (no \"..\") or "
                  f"an absolute one, got {show(text)}")
    return scene_path.parent / p


def _read_scene_bytes(path):
    """The file's bytes; only a regular file (a FIFO would hang, /dev/zero never end)."""
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode) and not stat.S_ISDIR(st.st_mode):
            raise SceneError(path, None, "cannot read scene file (not a regular file)")
        return path.read_bytes()
    except OSError as e:
        raise SceneError(path, None, f"cannot read scene file ({e.strerror})")


def validate_raw(raw, file, origins=(), schema=None):
    """Validates a parsed scene dict; returns (values, present_tables, warnings)."""
    schema = schema or sch.load()
    origins = dict(origins)

    def err(path, message):
        return SceneError(file, path, message, origins.get(path))

    _walk_unknown(schema, raw, "", err)

    present = {t for t in schema.tables if _table_present(schema, raw, t)}
    for t in schema.tables.values():
        if t.required and t.path not in present:
            raise SceneError(file, None, f"[{t.path}]: missing table (required: {t.doc})")

    for key in schema.keys.values():
        value, given = _lookup(raw, key.path)
        if given:
            _check_type(key, value, err)
            _check_bounds(key, value, err)

    values, warnings = {}, []
    for key in schema.keys.values():
        value, given = _lookup(raw, key.path)
        table_on = key.table in present or schema.tables[key.table].defaults_when_absent
        if not table_on:
            continue
        if key.when and not _applies(schema, raw, key):
            if given:
                warnings.append(f"{SceneError(file, key.path, '')}ignored: applies only when "
                                f"{when_text(key.when)}")
            continue
        if given:
            values[key.path] = value
        elif key.default is not None:
            values[key.path] = key.default
        elif key.required and key.table in present and not any(
                key.path.rsplit(".", 1)[-1] in g for g in schema.tables[key.table].one_of):
            unit = f", {key.unit}" if key.unit else ""
            raise err(key.path, f"missing (required{unit}: {key.doc})")

    for t in schema.tables.values():
        if t.path not in present:
            continue
        node, _ = _lookup(raw, t.path) if t.path else (raw, True)
        if t.one_of:
            given = [g for g in t.one_of if any(k in node for k in g)]
            groups = " or ".join("(" + ", ".join(g) + ")" for g in t.one_of)
            if len(given) != 1:
                raise SceneError(file, None, f"[{t.path}]: expected exactly one of {groups}")
            missing = [k for k in given[0] if k not in node]
            if missing:
                raise err(f"{t.path}.{missing[0]}", "missing (given with "
                          + ", ".join(k for k in given[0] if k in node) + ")")
        lengths = {k: len(node[k]) for k in t.same_length if k in node}
        if len(set(lengths.values())) > 1:
            first = t.same_length[0]
            other = next(k for k in lengths if lengths[k] != lengths[first])
            raise err(f"{t.path}.{other}", f"expected {lengths[first]} numbers like "
                      f"{first}, got {lengths[other]}")

    _check_limits(values, schema.rules, err)
    for key in schema.keys.values():
        if key.path not in values:
            continue
        v, c = values[key.path], key.checks
        if "max_key" in c and c["max_key"] in values and v > values[c["max_key"]]:
            raise err(key.path, f"expected a number <= {c['max_key']} "
                      f"({show(values[c['max_key']])}), got {show(v)}")
        if "each_max_key" in c and c["each_max_key"] in values:
            bound = values[c["each_max_key"]]
            for i, x in enumerate(v):
                if x > bound:
                    raise err(key.path, f"item {i}: expected a number <= {c['each_max_key']} "
                              f"({show(bound)}), got {show(x)}")
    return values, present, warnings


def sha256_file(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def load_scene(path, sets=(), schema=None):
    """Reads, overrides and validates a scene; raises SceneError on bad input."""
    path = Path(path)
    schema = schema or sch.load()
    data = _read_scene_bytes(path)
    try:
        raw = tomllib.loads(data.decode("utf-8-sig"))     # a leading BOM, as dem2d's reader
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise SceneError(path, None, f"invalid TOML: {e}")
    except RecursionError:
        raise SceneError(path, None, "invalid TOML: nested too deeply") from None
    origins = ov.apply(raw, sets, path)
    values, present, warnings = validate_raw(raw, path, origins, schema)

    grains_file = grains_sha = None
    if "grains.file" in values:
        grains_file = _grains_path(path, values["grains.file"],
                                   lambda k, m: SceneError(path, k, m, origins.get(k)))
        if not grains_file.is_file():
            raise SceneError(path, "grains.file", f"no such file {show(str(grains_file))}",
                             origins.get("grains.file"))
        grains = read_grains_csv(grains_file)
        grains_sha = sha256_file(grains_file)
        where = grains_file
    else:
        grains = {k: np.asarray(values[f"grains.{k}"], dtype=float) for k in ("x", "y", "radius")}
        where = path
    if "piston.gap" in values and len(grains["radius"]):
        # the piston starts `gap` above the packing's top: its y0, as if given
        values["piston.y0"] = float(np.max(grains["y"] + grains["radius"])) + values["piston.gap"]
    check_geometry(grains, values, schema.rules, where, inline=grains_file is None)
    return Scene(path, hashlib.sha256(data).hexdigest(), list(sets), values, present, grains,
                 grains_file, grains_sha, warnings)
