"""Scene format v1 as declared in scenes/schema.toml: keys, tables, rules, output columns."""
import functools
import tomllib
from dataclasses import dataclass, field
from fractions import Fraction

from .paths import SCHEMA


@dataclass(frozen=True)
class Key:
    path: str
    type: str
    doc: str
    unit: str = ""
    required: bool = False
    default: object = None
    when: dict | None = None
    checks: dict = field(default_factory=dict)

    @property
    def table(self):
        return self.path.rpartition(".")[0]

    @property
    def leaf(self):
        return self.path.rpartition(".")[2]


@dataclass(frozen=True)
class Table:
    path: str
    doc: str
    required: bool = False
    one_of: tuple = ()
    same_length: tuple = ()
    defaults_when_absent: bool = False


CHECKS = ("choices", "min", "max", "greater_than", "less_than", "max_key", "length",
          "min_length", "each_min", "each_max", "each_greater_than", "each_max_key", "increasing")


@dataclass(frozen=True)
class Schema:
    keys: dict
    tables: dict
    rules: dict
    patterns: dict
    output: dict

    def keys_in(self, table):
        return {k.leaf: k for k in self.keys.values() if k.table == table}

    def subtables_of(self, table):
        prefix = table + "." if table else ""
        return {t.path[len(prefix):]: t for t in self.tables.values()
                if t.path != table and t.path.startswith(prefix)
                and "." not in t.path[len(prefix):]}

    def pattern(self, name):
        """[(r, x, y), ...] as floats, relative to the parent radius."""
        return [tuple(float(Fraction(*f[c])) for c in ("r", "x", "y"))
                for f in self.patterns[name]["fragments"]]


@functools.cache
def load(path=SCHEMA):
    with open(path, "rb") as f:
        raw = tomllib.load(f)
    keys = {}
    for k in raw["key"]:
        checks = {c: k[c] for c in CHECKS if c in k}
        keys[k["path"]] = Key(k["path"], k["type"], k["doc"], k.get("unit", ""),
                              k.get("required", False), k.get("default"), k.get("when"), checks)
    tables = {"": Table("", "top level", True)}
    for t in raw["table"]:
        tables[t["path"]] = Table(t["path"], t["doc"], t.get("required", False),
                                  tuple(tuple(g) for g in t.get("one_of", ())),
                                  tuple(t.get("same_length", ())),
                                  t.get("defaults_when_absent", False))
    return Schema(keys, tables, raw["rules"], raw["pattern"], raw["output"])
