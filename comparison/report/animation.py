"""The force chains over time: one frame per snapshot time, the engines side by side, as
an animated GIF (matplotlib's PillowWriter) embedded in the report: it plays offline in
any browser, without a video codec. One fn scale for the whole animation, so frames
compare; y limits fixed at the tallest frame."""
import tempfile
from pathlib import Path

import numpy as np

from .figures import draw_snapshot, plt

FPS = 2


def force_chain_gif(runs, width, snapshots, dpi=60):
    """GIF bytes, or None with fewer than two snapshot times."""
    labels = list(runs)
    if len(snapshots) < 2 or not labels:
        return None
    from matplotlib.animation import FuncAnimation, PillowWriter
    fmax = max([float(np.nanmax(s[1]["fn"])) for r in runs.values() for s in r.snapshots.values()
                if len(s[1])] or [0.0])
    fig, axes = plt.subplots(1, len(labels), squeeze=False, figsize=(4.2 * len(labels), 5.0))
    ylim = [0.0]

    def frame(k):
        t_req = snapshots[k]
        for col, label in enumerate(labels):
            ax = axes[0][col]
            ax.clear()
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            for sp in ax.spines.values():
                sp.set_visible(False)
            snap = runs[label].snapshots.get(t_req)
            if snap is None:
                ax.text(0.5, 0.5, "no snapshot", ha="center", transform=ax.transAxes)
                ax.set_title(f"{label}, t = {1e3 * t_req:.3g} ms", fontsize=10)
                continue
            draw_snapshot(ax, runs[label], label, t_req, snap, width, fmax)
            ylim[0] = max(ylim[0], ax.get_ylim()[1])
            ax.set_ylim(-0.002, ylim[0])
        fig.suptitle(f"Force chains, frame {k + 1} of {len(snapshots)} (fn scale "
                     f"{fmax:.3g} N over the whole run)", fontsize=10)
        return []

    anim = FuncAnimation(fig, frame, frames=len(snapshots), blit=False)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "chains.gif"
        anim.save(path, writer=PillowWriter(fps=FPS), dpi=dpi)
        data = path.read_bytes()
    plt.close(fig)
    return data


def gif_tag(data, alt):
    import base64
    from .html import esc
    if data is None:
        return f'<p class="na">({esc(alt)}: needs two snapshot times or more)</p>'
    return (f'<img alt="{esc(alt)}" class="animation" '
            f'src="data:image/gif;base64,{base64.b64encode(data).decode()}">')

