#!/usr/bin/env python3
"""The HTML report, as a browser shows it: headless Chromium opens analysis/report.py's
index.html of a smoke sweep and checks that every image loaded and that the page needs no
horizontal scrolling at 1280 px; a full-page screenshot is kept as an artifact.

  report_check.py VSROBUST SOURCE_DIR OUT_DIR

OUT_DIR gets smoke.h5, report/ (index.html, its PNGs and check.html, the page with a probe
script that writes its measurements into the DOM) and screenshot.png. Exit 0 if the page
passes, 1 if not, 77 (ctest: skipped) if no Chromium is installed.
"""
import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

WIDTH = 1280              # px: the page must fit this viewport without horizontal scrolling
HEIGHT = 900              # px: the viewport height of the DOM probe
MAX_SCREENSHOT = 16000    # px: the screenshot covers the page up to this height
BUDGET_MS = 20000         # virtual time for the page (and its images) to load
TIMEOUT_S = 120           # wall clock for one Chromium run
PYTHON = sys.executable  # the interpreter CMake chose (it imports numpy, h5py, matplotlib)
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
# As the probe of the issue ran it: no sandbox (root in a container), no GPU, no network.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--hide-scrollbars", "--force-device-scale-factor=1"]

PROBE = """<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var r = {
    scrollWidth: document.documentElement.scrollWidth,
    clientWidth: document.documentElement.clientWidth,
    scrollHeight: document.documentElement.scrollHeight,
    images: imgs.map(function (i) {
      return {src: i.getAttribute('src'), complete: i.complete, naturalWidth: i.naturalWidth,
              width: i.getBoundingClientRect().width};
    }),
    tables: Array.prototype.slice.call(document.querySelectorAll('table')).map(function (t) {
      return t.getBoundingClientRect().right;
    })
  };
  var pre = document.createElement('pre');
  pre.id = 'report-check';
  pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
});
</script>"""


def browser():
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium(exe, args, profile):
    cmd = [exe] + FLAGS + [f"--user-data-dir={profile}"] + args
    return subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT_S)


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    vsrobust, source, out = sys.argv[1], sys.argv[2], os.path.abspath(sys.argv[3])
    exe = browser()
    if exe is None:
        print("report_check: skipped, no Chromium (Debian package chromium; scripts/setup.sh "
              "installs it)")
        return 77
    os.makedirs(out, exist_ok=True)
    results = os.path.join(out, "smoke.h5")
    report = os.path.join(out, "report")
    shutil.rmtree(report, ignore_errors=True)
    subprocess.run([vsrobust, "run", os.path.join(source, "experiments", "smoke.json"), "-o", results,
                    "--force", "--quiet", "--threads", "2"], check=True)
    # The program under test, not whatever report.py would find on PATH or in ../build.
    env = dict(os.environ, VSROBUST=os.path.abspath(vsrobust))
    subprocess.run([PYTHON, os.path.join(source, "analysis", "report.py"), results, "-o", report],
                   check=True, stdout=subprocess.DEVNULL, env=env)
    index = os.path.join(report, "index.html")
    with open(index, encoding="utf-8") as f:
        page = f.read()
    expected_images = len(re.findall(r"<img\b", page))
    check = os.path.join(report, "check.html")
    with open(check, "w", encoding="utf-8") as f:
        f.write(page.replace("</body>", PROBE + "\n</body>"))

    failures = []
    with tempfile.TemporaryDirectory(prefix="vsrobust-chromium-") as profile:
        dom = chromium(exe, [f"--window-size={WIDTH},{HEIGHT}", f"--virtual-time-budget={BUDGET_MS}",
                             "--dump-dom", "file://" + check], profile)
        found = re.search(r'<pre id="report-check">(.*?)</pre>', dom.stdout, re.S)
        if not found:
            print(dom.stderr[-2000:], file=sys.stderr)
            print("report_check: FAIL: the probe wrote nothing into the DOM (page did not load?)")
            return 1
        m = json.loads(html.unescape(found.group(1)))
        if m["scrollWidth"] > m["clientWidth"]:
            failures.append(f"horizontal scrolling at {WIDTH} px: scrollWidth {m['scrollWidth']} > "
                            f"clientWidth {m['clientWidth']}")
        if len(m["images"]) != expected_images:
            failures.append(f"{len(m['images'])} images in the DOM, {expected_images} in index.html")
        for img in m["images"]:
            if not img["complete"] or img["naturalWidth"] == 0:
                failures.append(f"image {img['src']} did not load")
            elif img["width"] > m["clientWidth"]:
                failures.append(f"image {img['src']} is wider than the page ({img['width']} px)")
        height = min(max(int(m["scrollHeight"]), HEIGHT), MAX_SCREENSHOT)
        shot = os.path.join(out, "screenshot.png")
        if os.path.exists(shot):
            os.remove(shot)
        chromium(exe, [f"--window-size={WIDTH},{height}", f"--virtual-time-budget={BUDGET_MS}",
                       f"--screenshot={shot}", "file://" + index], profile)
        if not os.path.exists(shot) or os.path.getsize(shot) == 0:
            failures.append("no screenshot written")
    print(f"report_check: {len(m['images'])} images, scrollWidth {m['scrollWidth']} / clientWidth "
          f"{m['clientWidth']} px, page height {m['scrollHeight']} px; screenshot {shot}")
    for f in failures:
        print("report_check: FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
