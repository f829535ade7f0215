#!/usr/bin/env python3
"""Open each report in headless Chromium, save a screenshot, and fail on a blank page, a broken
image or any network request. Run by hand (not collected by pytest, not in CI):

    pip install playwright          # the Python package only: no browser download
    apt-get install -y chromium     # Debian's Chromium at /usr/bin/chromium
    python tests/browser/check_reports.py reports/ -o /tmp/report-shots

Each page is loaded from a file:// URL. Every request the page makes is recorded; any request
that is not the page itself or a data: URI is a failure (a report must fetch nothing). Images
must have decoded (``naturalWidth > 0``), and the page must show text and at least one
non-white pixel region (a blank page fails). Screenshots (full page) go to ``-o``. Prints one
line per report and, last, one JSON object ``{"reports", "failures"}``; exit code 1 on failure.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def check_page(context, page_path: Path, shot: Path) -> list:
    """The problems found on one report (empty: fine)."""
    problems, requests = [], []
    page = context.new_page()
    page.on("request", lambda req: requests.append(req.url))
    page.on("requestfailed", lambda req: problems.append(f"request failed: {req.url[:80]}"))
    url = page_path.resolve().as_uri()
    page.goto(url, wait_until="load")
    page.wait_for_timeout(300)
    for r in requests:
        if r != url and not r.startswith("data:"):
            problems.append(f"network request: {r[:120]}")
    images = page.evaluate("""() => Array.from(document.images).map(i => ({
        src: i.src.slice(0, 40), ok: i.complete && i.naturalWidth > 0,
        w: i.naturalWidth, h: i.naturalHeight}))""")
    for i, img in enumerate(images):
        if not img["ok"]:
            problems.append(f"broken image #{i} ({img['src']}...)")
    text = page.evaluate("() => document.body ? document.body.innerText.trim().length : 0")
    height = page.evaluate("() => document.body ? document.body.scrollHeight : 0")
    if text < 50 or height < 200:
        problems.append(f"blank page (text {text} characters, height {height} px)")
    maths = page.evaluate("() => document.getElementsByTagName('math').length")
    page.screenshot(path=str(shot), full_page=True)
    from PIL import Image
    with Image.open(shot) as im:
        lo, hi = im.convert("L").getextrema()
    if hi - lo < 50:
        problems.append("blank screenshot (no contrast)")
    page.close()
    print(f"{page_path.name}: {len(images)} images, {maths} MathML, {len(requests)} requests, "
          f"{height} px -> {shot}" + ("" if not problems else f"  FAIL: {problems}"))
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", nargs="?", default="reports", help="folder of .html reports")
    parser.add_argument("-o", "--output", default=None, help="screenshot folder")
    parser.add_argument("--chromium", default=CHROMIUM)
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright
    pages = sorted(Path(args.folder).glob("*.html"))
    if not pages:
        print(f"no .html files in {args.folder}", file=sys.stderr)
        return 1
    shots = Path(args.output or tempfile.mkdtemp(prefix="report_shots_"))
    shots.mkdir(parents=True, exist_ok=True)
    failures = {}
    with tempfile.TemporaryDirectory(prefix="chromium_profile_") as profile, sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=args.chromium, headless=True, args=FLAGS,
            viewport={"width": 1200, "height": 900})
        # any request other than the page's own file is routed here and refused
        context.route("**/*", lambda route: route.continue_()
                      if route.request.url.startswith(("file:", "data:")) else route.abort())
        for path in pages:
            problems = check_page(context, path, shots / f"{path.stem}.png")
            if problems:
                failures[path.name] = problems
        context.close()
    print(json.dumps({"reports": len(pages), "failures": failures}))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
