"""Errors with the file, the key and what was expected, as every engine prints them."""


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
