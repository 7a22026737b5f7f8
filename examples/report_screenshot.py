"""Plan the UR5's elbow exit with ``feasplan plan --report`` and photograph its page.

The README's picture of a problem page (docs/report-page.png) is made by this script:
it runs ``feasplan plan problems/ur5-elbow.yaml --report`` into a temporary folder, opens
``ur5-elbow-exit.html#frame=K`` (mid-motion by default) in headless Chromium and saves a
screenshot of the top of the page — the header, the arm in 3-D at that instant and the
first plot.

Run:  python examples/report_screenshot.py [--out DIR] [--frame K] [--size WxH]
Writes DIR/report-page.png (default DIR: docs/). Needs ``chromium`` on PATH (Debian:
``apt-get install chromium``).
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from feasplan.cli import main as feasplan

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PROBLEM = os.path.join("problems", "ur5-elbow.yaml")  # from ROOT: the page shows this relative source
PAGE = "ur5-elbow-exit.html"


def screenshot(chromium: str, url: str, path: str, width: int, height: int) -> None:
    """``path`` ← a PNG of ``url`` in a ``width`` × ``height`` [px] headless window, after
    the page's scripts have run (5 s of virtual time)."""
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
                        "--hide-scrollbars", "--force-device-scale-factor=1", f"--user-data-dir={profile}",
                        f"--window-size={width},{height}", "--virtual-time-budget=5000", f"--screenshot={path}", url],
                       check=True, capture_output=True, timeout=120)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "docs"), help="folder for report-page.png")
    parser.add_argument("--frame", type=int, default=30, help="animation frame shown (0 … 59; default 30)")
    parser.add_argument("--size", default="1000x1180", help="window size WxH [px]")
    args = parser.parse_args()
    chromium = shutil.which("chromium")
    if chromium is None:
        print("report_screenshot.py: chromium is not on PATH (apt-get install chromium)", file=sys.stderr)
        return 2
    width, height = (int(v) for v in args.size.lower().split("x"))
    args.out = os.path.abspath(args.out)
    os.chdir(ROOT)
    with tempfile.TemporaryDirectory() as results:
        code = feasplan(["plan", PROBLEM, "--report", "--out", results, "--quiet"])
        if code != 0:
            print(f"report_screenshot.py: feasplan plan exited {code}", file=sys.stderr)
            return 1
        page = os.path.join(results, PAGE)
        os.makedirs(args.out, exist_ok=True)
        target = os.path.join(args.out, "report-page.png")
        screenshot(chromium, f"{Path(page).as_uri()}#frame={args.frame}", target, width, height)
    from PIL import Image  # pillow comes with matplotlib

    Image.open(target).save(target, optimize=True)  # smaller, the same pixels
    print(f"wrote {target} ({os.path.getsize(target) // 1024} kB): {PAGE} at frame {args.frame}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
