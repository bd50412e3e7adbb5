"""Errors with the file, the key and what was expected; `location`: the part of a
message every engine prints alike."""
import re

from .schema import load as load_schema


class SceneError(Exception):
    """Bad input: `file: [table] key: message`; engines exit with status 2."""

    def __init__(self, file, key, message, origin=None):
        self.file, self.key, self.message, self.origin = str(file), key, message, origin
        super().__init__(str(self))

    def __str__(self):
        where = f"{self.file}: "
        if self.key:
            table, _, leaf = self.key.rpartition(".")
            where += f"[{table}] {leaf}: " if table else f"{leaf}: "
        text = where + self.message
        return text + (f" (from --set {self.origin})" if self.origin else "")


def show(value):
    """A value as TOML writes it, for messages ("fast", 3, true, an array, a table)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value + '"'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


# Where a message points, the part every engine must print alike (the rest is each
# language's own words): the file, then the key ([table] key, or a top-level key), the
# grain, the CSV line and the array item it names. "f.toml: [piston] control: expected
# one of ..." -> "f.toml: [piston] control".
_PLACE = re.compile(r"\[[\w.]+\]( \w+)?( \d+)?|(line|grain|item) \d+")


def location(text):
    """The file and the places a one-line message names (see _PLACE), without its words."""
    names = {k.rpartition(".")[2] for k in load_schema().keys}
    head, *parts = text.removeprefix("warning: ").split(": ")
    out = [head]
    for p in parts:
        if not (_PLACE.fullmatch(p) or p in names):
            break
        out.append(p)
    return ": ".join(out)
