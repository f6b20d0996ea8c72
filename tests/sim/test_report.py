"""``jsl report``: one self-contained HTML page whose images decode and whose numbers match."""

import base64
import html
import json
import os
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import cv2
import numpy as np
import pytest

from jsl.core.dataset import Dataset
from jsl.cli import main
from jsl.report import ReportError, build_report, example_panels

from .conftest import FAST

pytestmark = [pytest.mark.render, pytest.mark.slow]



class _Page(HTMLParser):
    """Every <img> (attributes) and the Table IV cells of a page."""

    def __init__(self):
        super().__init__()
        self.images, self.table_iv, self.tags = [], {}, set()
        self._row = self._cell = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == "img":
            self.images.append(a)
        if tag == "tr" and a.get("class") == "table-iv":
            self._row = self.table_iv.setdefault(a["data-method"], {})
        if tag == "td" and self._row is not None and a.get("class") in ("case1", "case2"):
            self._cell = a["class"]

    def handle_data(self, data):
        if self._cell is not None:
            self._row[self._cell] = data.strip()
            self._cell = None

    def handle_endtag(self, tag):
        if tag == "tr":
            self._row = None


@pytest.fixture(scope="module")
def results_dir(swept, tmp_path_factory):
    """The shared sweep's plot and JSON and, from its level-1 evaluation, a results.json as
    jsl evaluate writes it (for the dataset the evaluation used)."""
    root, runs, _ = swept
    out = tmp_path_factory.mktemp("report")
    for name in ("skeleton_noise.json", "skeleton_noise.png"):
        shutil.copy(root / "out" / name, out)
    point = root / "out" / "points" / f"{runs[1].eval_key(FAST)}.json"
    results = json.loads(point.read_text())["results"]
    (out / "results.json").write_text(json.dumps(results))
    return out, results


def _page(path):
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    page.close()
    return page


def test_report_is_self_contained_and_every_image_decodes(results_dir, capsys):
    out, _ = results_dir
    assert main(["report", str(out)]) == 0
    path = out / "report.html"
    assert capsys.readouterr().out.strip() == f"wrote {path}"
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"<(script|link)\b", text) and "http://" not in text \
        and "https://" not in text                       # nothing fetched from elsewhere
    page = _page(path)
    assert len(page.images) >= 10
    for img in page.images:
        src = img["src"]
        assert src.startswith("data:image/png;base64,"), img.get("alt")
        decoded = cv2.imdecode(np.frombuffer(base64.b64decode(src.split(",", 1)[1]), np.uint8),
                               cv2.IMREAD_UNCHANGED)
        assert decoded is not None and decoded.size > 0 and decoded.std() > 0, img.get("alt")
    alts = [img.get("alt", "") for img in page.images]
    # confusion matrices redrawn from the JSON (no plots/ here): 2 systems x 2 cases
    assert sum(a.startswith("confusion_") for a in alts) == 4
    assert "skeleton-noise sweep plot" in alts
    assert alts.count("depth with skeleton") == 2          # meet at 2000 and 3000 mm
    for hand in ("left", "right"):
        for kind in ("crop", "segmentation", "patch"):
            assert f"{hand}_{kind}" in alts


def test_table_iv_in_the_page_matches_the_results(results_dir):
    out, results = results_dir
    page = _page(build_report(out))
    assert set(page.table_iv) == {"proposed", "conventional"}
    for method, cells in page.table_iv.items():
        for case in ("case1", "case2"):
            assert cells[case] == f"{100 * results[method][case]:.1f}"


def test_example_panels_show_what_the_pipeline_sees(results_dir):
    _, results = results_dir
    ds = Dataset.open(results["settings"]["dataset"])
    row = ds.rows[0]
    rec = ds.load(row)
    panels = example_panels(rec, rec.n_frames // 2)
    depth = panels["depth"]
    assert depth.shape == (240, 320, 3)
    found = [k for k in panels if k.endswith("_segmentation")]
    assert found, "no hand cropped and segmented in the middle frame"
    for key in found:
        seg = panels[key]
        hand = np.all(seg == (60, 200, 255), axis=2)     # Otsu's hand class in colour
        assert 0 < hand.mean() < 0.9
        patch = panels[key.replace("segmentation", "patch")]
        assert patch.shape[0] == patch.shape[1] and patch.shape[0] % 32 == 0   # 32 x 32, upscaled
        assert 0 < np.mean(patch[..., 0] > 0) < 1         # hand pixels and background


def test_report_errors_are_one_line(tmp_path, capsys):
    (tmp_path / "results.json").write_text("{not json")
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("jsl: error: ") and "not valid JSON" in err and "\n" not in err
    assert not (tmp_path / "report.html").exists()
    (tmp_path / "results.json").unlink()
    with pytest.raises(ReportError, match="nothing to report"):
        build_report(tmp_path)


_CHECK_IMAGES = """<script>
addEventListener('load', () => {
  const imgs = [...document.images];
  const pre = document.createElement('pre'); pre.id = 'imgcheck';
  pre.textContent = JSON.stringify(imgs.map(i => [i.alt, i.complete, i.naturalWidth]));
  document.body.appendChild(pre);
});
</script>"""


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.skipif(_chromium() is None, reason="no headless Chromium here (Debian: apt-get "
                    "install chromium)")
def test_report_renders_in_headless_chromium(results_dir, tmp_path):
    out, _ = results_dir
    page = build_report(out).read_text(encoding="utf-8")
    probe = tmp_path / "probe.html"                      # the page plus a test-only check
    probe.write_text(page.replace("</body>", _CHECK_IMAGES + "</body>"), encoding="utf-8")
    proc = subprocess.run([_chromium(), "--headless", "--no-sandbox", "--disable-gpu",
                           "--virtual-time-budget=10000", "--dump-dom", probe.as_uri()],
                          capture_output=True, text=True, timeout=120, check=False)
    found = re.search(r'<pre id="imgcheck">(.*?)</pre>', proc.stdout, re.DOTALL)
    assert found, f"chromium printed no check (exit {proc.returncode}): {proc.stderr[-500:]}"
    images = json.loads(html.unescape(found.group(1)))
    assert len(images) == page.count("<img ")
    broken = [alt for alt, complete, width in images if not (complete and width > 0)]
    assert not broken, f"images that did not load: {broken}"


def test_a_sweep_alone_is_reported_with_frames_from_its_dataset(results_dir, tmp_path):
    out, _ = results_dir
    shutil.copy(out / "skeleton_noise.json", tmp_path)     # no results.json, no PNG
    page = _page(build_report(tmp_path))
    alts = [img.get("alt", "") for img in page.images]
    assert "skeleton-noise sweep plot" in alts             # redrawn from the JSON
    assert alts.count("depth with skeleton") == 2 and not page.table_iv


def test_results_with_a_relative_dataset_path_report_from_any_directory(results_dir, tmp_path,
                                                                        monkeypatch):
    """Results record absolute dataset paths; older ones with a path relative to where
    jsl evaluate ran (here: the results folder's parent) are found from anywhere too."""
    out, results = results_dir
    dataset = Path(results["settings"]["dataset"])
    assert dataset.is_absolute()
    mine = tmp_path / "results"
    mine.mkdir()
    relative = {**results, "settings": {**results["settings"],
                                        "dataset": os.path.relpath(dataset, tmp_path)}}
    (mine / "results.json").write_text(json.dumps(relative))
    monkeypatch.chdir("/")
    page = _page(build_report(mine))
    alts = [img.get("alt", "") for img in page.images]
    assert alts.count("depth with skeleton") >= 1
