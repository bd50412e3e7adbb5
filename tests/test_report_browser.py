"""The report in a real browser (headless Chromium): every image decodes, no script or
console error, the page is laid out with its sections (issue 14)."""
import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from comparison import verify
from comparison.report import build
from comparison.scene import load_scene
from test_report import results  # noqa: F401  (the synthetic runs fixture)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")

# Collected once the page has loaded, written into the DOM for --dump-dom to print.
PROBE_HEAD = """<script>
window.__errors = [];
window.addEventListener('error', e => window.__errors.push(String(e.message || e.type)), true);
const __ce = console.error; console.error = (...a) => { window.__errors.push(a.join(' ')); __ce(...a); };
</script>"""
PROBE_TAIL = """<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const out = {images: imgs.length,
               broken: imgs.filter(i => !i.complete || i.naturalWidth === 0).length,
               height: document.documentElement.scrollHeight,
               width: document.documentElement.scrollWidth,
               sections: [...document.querySelectorAll('h2')].map(h => h.textContent),
               errors: window.__errors};
  const pre = document.createElement('pre'); pre.id = 'probe';
  pre.textContent = JSON.stringify(out); document.body.appendChild(pre);
});
</script>"""


def _chromium(*args, tmp):
    return subprocess.run([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
                           f"--user-data-dir={tmp / 'profile'}", "--hide-scrollbars",
                           "--virtual-time-budget=10000", *args], capture_output=True,
                          text=True, timeout=120)


@pytest.fixture
def page(tmp_path, results):  # noqa: F811
    sc, res = results
    ver = tmp_path / "ver"
    verify.write([verify.Check("column", "contact force", "reference", 1.0, 1.0 + 1e-7, "N",
                               1e-7, 1e-5, True, "rigid")], ver)
    path, _, _ = build.build(load_scene(sc), res, tmp_path / "rep", ver_dir=ver)
    return path


def test_the_report_renders_in_chromium(page, tmp_path):
    text = page.read_text()
    probed = tmp_path / "probed.html"
    probed.write_text(text.replace("<head>", "<head>" + PROBE_HEAD, 1)
                      .replace("</body>", PROBE_TAIL + "</body>", 1))
    r = _chromium("--window-size=1400,1000", "--dump-dom", probed.as_uri(), tmp=tmp_path)
    m = re.search(r'<pre id="probe">(.*?)</pre>', r.stdout, re.S)
    assert m, r.stderr[-2000:]
    info = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert info["errors"] == []
    assert info["images"] == len(re.findall(r"<img ", text)) >= 4
    assert info["broken"] == 0
    for h in ("Stress history", "Force chains", "Breakage and mass", "Metrics", "Runs",
              "Solver health", "Verification"):
        assert h in info["sections"]
    assert info["height"] > 2000 and info["width"] <= 1400 + 20


def test_the_report_screenshot_is_not_blank(page, tmp_path):
    shot = tmp_path / "shot.png"
    r = _chromium(f"--screenshot={shot}", "--window-size=1400,4000", page.as_uri(), tmp=tmp_path)
    assert shot.is_file(), r.stderr[-2000:]
    import matplotlib.image as mpimg
    img = mpimg.imread(shot)
    assert img.shape[0] == 4000 and img.shape[1] == 1400
    rgb = img[..., :3]
    assert np.std(rgb) > 0.05                    # figures and text, not an empty page
    assert (rgb.reshape(-1, 3).std(axis=1) > 0.1).mean() > 0.005   # coloured plot lines


def test_the_force_chain_animation_decodes_and_loads_in_chromium(tmp_path):
    import base64
    import io

    from PIL import Image

    from conftest import REPO
    from robust_helpers import run
    res = tmp_path / "results" / "oedometer32"
    r = run("reference", res / "reference", ["duration=1e-3",
                                              "snapshot_times=[0.0,0.0005,0.001]"])
    assert r.returncode == 0, r.stderr
    scene = load_scene(REPO / "scenes" / "oedometer32.toml",
                       ["duration=1e-3", "snapshot_times=[0.0,0.0005,0.001]"])
    path, _, _ = build.build(scene, res, tmp_path / "rep", ver_dir=tmp_path / "ver")
    text = path.read_text()
    m = re.search(r'alt="force chains over time" class="animation" '
                  r'src="data:image/gif;base64,([^"]+)"', text)
    assert m, "no animation in the report"
    gif = Image.open(io.BytesIO(base64.b64decode(m.group(1))))
    assert gif.n_frames == 3 and gif.info.get("loop") == 0
    probed = tmp_path / "probed.html"
    probed.write_text(text.replace("<head>", "<head>" + PROBE_HEAD, 1)
                      .replace("</body>", PROBE_TAIL + "</body>", 1))
    out = _chromium("--window-size=1400,1000", "--dump-dom", probed.as_uri(), tmp=tmp_path)
    info = json.loads(re.search(r'<pre id="probe">(.*?)</pre>', out.stdout, re.S).group(1)
                      .replace("&quot;", '"').replace("&amp;", "&"))
    assert info["broken"] == 0 and info["errors"] == [] and info["images"] >= 4
