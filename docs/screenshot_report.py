"""The README's picture of a report: ``report.html`` of the demo's ride (or of ``--report PATH``)
opened in the system's headless Chromium (Playwright, the page tests' browser, network cut off) and
its top saved as ``docs/images/report.png``.

    python docs/screenshot_report.py [--report out/demo/analysis/report.html] \
        [--out docs/images/report.png]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--report", type=Path, help="A report.html (default: run the demo for one).")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images" / "report.png")
    ap.add_argument("--height", type=int, default=1500, help="Pixels of the page's top to keep.")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from tests.browser import chromium_path

    exe = chromium_path()
    if exe is None:
        raise SystemExit("no Chromium installed (apt-get install chromium, or set CURVEGUARD_CHROMIUM)")
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        report = args.report
        if report is None:
            out = Path(tmp) / "demo"
            command = Path(sys.executable).parent / "curveguard"
            subprocess.run([str(command), "demo", "--out", str(out)], check=True)
            report = out / "analysis" / "report.html"
        args.out.parent.mkdir(parents=True, exist_ok=True)
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=exe, headless=True, args=["--no-sandbox"])
            view = {"width": 1150, "height": args.height}
            page = browser.new_context(offline=True, viewport=view).new_page()
            page.goto(report.resolve().as_uri())
            page.wait_for_load_state("load")
            part = args.out.with_suffix(".part.png")
            page.screenshot(path=str(part), full_page=False)
            part.replace(args.out)
            browser.close()
    print("wrote", args.out)


if __name__ == "__main__":
    main()
