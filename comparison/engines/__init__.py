"""Engine registry: adding an engine is one module here and one line below."""
from .reference import ReferenceEngine
from .yade import YadeEngine

REGISTRY = {e.name: e for e in (ReferenceEngine(), YadeEngine())}


def get(name):
    try:
        return REGISTRY[name]
    except KeyError:
        raise SystemExit(f"unknown engine {name!r} (known: {', '.join(REGISTRY)})") from None
