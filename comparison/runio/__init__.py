"""Run output format v1: one folder per run, identical for every engine."""
from .reader import Run, RunFormatError, read_run
from .writer import RunWriter, snapshot_name

__all__ = ["Run", "RunFormatError", "read_run", "RunWriter", "snapshot_name"]
