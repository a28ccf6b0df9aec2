"""report.html in a real headless browser (Debian's chromium): the page renders, every image loads.

1. A copy of the page with a small script appended is loaded with --dump-dom: after the load event
   the script writes each <img>'s naturalWidth into the DOM; all of them must be > 0 (no broken
   image) and there must be as many as the page has <img> tags (at least `min_images`).
2. A screenshot of the page itself must not be blank: many non-white pixels, several colours.
Usage: check_report_html.py RUN_DIR MIN_IMAGES
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "support"))
from png_read import read_png  # noqa: E402

PROBE = """<script>window.addEventListener('load', function () {
  var r = []; for (var i = 0; i < document.images.length; i++) {
    var im = document.images[i]; r.push((im.complete && im.naturalWidth > 0 ? 'ok:' : 'broken:') + im.naturalWidth);
  }
  document.body.setAttribute('data-image-check', r.join(','));
});</script></body>"""


def chromium(*args):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        sys.exit("chromium is not installed (Debian package chromium; tools/suma installs it)")
    cmd = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run",
           "--user-data-dir=" + tempfile.mkdtemp(prefix="suma-chromium-"), *args]
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, timeout=120, check=True).stdout


def main():
    run, min_images = sys.argv[1], int(sys.argv[2])
    page = os.path.join(run, "report.html")
    html = open(page, encoding="utf-8").read()
    assert "src=\"http" not in html and "href=\"http" not in html, "the page refers to external files"
    tags = len(re.findall(r"<img ", html))
    assert tags >= min_images, "%d images in the page, expected at least %d" % (tags, min_images)
    tmp = tempfile.mkdtemp(prefix="suma-report-")
    probe = os.path.join(tmp, "probe.html")
    open(probe, "w", encoding="utf-8").write(html.replace("</body>", PROBE))
    dom = chromium("--virtual-time-budget=10000", "--dump-dom", "file://" + probe).decode("utf-8", "replace")
    m = re.search(r'data-image-check="([^"]*)"', dom)
    assert m, "the page did not finish loading in the browser"
    states = m.group(1).split(",") if m.group(1) else []
    print("images in the browser:", states)
    assert len(states) == tags, "%d images in the DOM, %d tags" % (len(states), tags)
    assert all(s.startswith("ok:") for s in states), "a broken image"

    shot = os.path.join(tmp, "report.png")
    chromium("--screenshot=" + shot, "--window-size=1280,1800", "file://" + os.path.abspath(page))
    w, h, ch, rows = read_png(shot)
    inked, colours = 0, set()
    for y in range(0, h, 4):
        row = rows[y]
        for x in range(0, w, 4):
            p = tuple(row[x * ch:x * ch + 3])
            if p != (255, 255, 255):
                inked += 1
                colours.add((p[0] >> 4, p[1] >> 4, p[2] >> 4))
    share = inked / ((h // 4 + 1) * (w // 4 + 1))
    print("screenshot %dx%d: %.1f %% not white, %d colours" % (w, h, 100 * share, len(colours)))
    assert share > 0.03 and len(colours) > 20, "the screenshot is blank"
    shutil.rmtree(tmp, ignore_errors=True)
    print("report-html-ok")


if __name__ == "__main__":
    main()
