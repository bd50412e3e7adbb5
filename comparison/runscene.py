"""The scene a run was made from, as its run.json records it (path, overrides, SHA-256)."""
import functools
from pathlib import Path

from .errors import SceneError
from .paths import REPO
from .scene import load_scene


def _resolve(path):
    p = Path(path)
    if p.is_file():
        return p
    if not p.is_absolute() and (REPO / p).is_file():
        return REPO / p
    return None


@functools.lru_cache(maxsize=64)
def _load(path, overrides):
    return load_scene(path, list(overrides))


def scene_of(run):
    """(scene, note): the run's scene with its overrides, or (None, why not).

    note is "" when the scene file still has the SHA-256 recorded in run.json, else it says
    that the file changed since the run (values read from it may then not be the run's).
    """
    path = _resolve(run.meta["scene"])
    if path is None:
        return None, f"scene {run.meta['scene']} not found"
    try:
        scene = _load(str(path), tuple(run.meta.get("overrides") or ()))
    except SceneError as e:
        return None, f"scene no longer loads: {e}"
    note = ""
    if scene.sha256 != run.meta.get("scene_sha256"):
        note = f"{path} changed since the run (SHA-256 differs)"
    return scene, note


def piston_y0(run):
    """Initial piston height: the scene's piston.y0, else the first history row, else None."""
    scene, _ = scene_of(run)
    if scene is not None and scene.get("piston.y0") is not None:
        return float(scene["piston.y0"])
    col = run.history["piston_y"].dropna()
    return float(col.iloc[0]) if len(col) else None
