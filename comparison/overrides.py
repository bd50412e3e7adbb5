"""`--set key.path=value`: the value is read as a TOML value, else taken as a bare string."""
import tomllib

from .errors import SceneError


def parse(item):
    """'engine.yade.young=1e10' -> ('engine.yade.young', 1e10)."""
    path, eq, text = item.partition("=")
    path = path.strip()
    if not eq or not path or any(not p for p in path.split(".")):
        raise SceneError("--set", None, f'expected key.path=value, got "{item}"')
    try:
        value = tomllib.loads("v = " + text.strip())["v"]
    except tomllib.TOMLDecodeError:
        value = text.strip()  # bare words: --set piston.control=pressure
    return path, value


def apply(raw, items, file):
    """Applies overrides to a parsed scene (in place); returns {path: item} for messages."""
    origins = {}
    for item in items:
        path, value = parse(item)
        node = raw
        parts = path.split(".")
        for i, part in enumerate(parts[:-1]):
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise SceneError(file, ".".join(parts[:i + 1]), "is not a table", origin=item)
        node[parts[-1]] = value
        origins[path] = item
    return origins
