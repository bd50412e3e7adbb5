"""Run output format v1: one folder per run, identical for every engine.

The names below load on first use (PEP 562): an engine that only writes runs, or only
needs `runio.interrupt`, does not pay for pandas, which only the reader uses."""
import importlib

_HOME = {"Run": "reader", "RunFormatError": "reader", "read_run": "reader",
         "RunWriter": "writer", "snapshot_name": "writer"}

__all__ = list(_HOME)


def __getattr__(name):
    if name in _HOME:
        return getattr(importlib.import_module(f".{_HOME[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
