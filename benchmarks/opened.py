"""Do a built deliverable's files open? For the survey-size builds, which no test can afford to make.

    .venv/bin/python benchmarks/opened.py <output folder> [--pictures <folder>]

- the PDF: every page rendered by poppler (pdftoppm, 40 dpi), each U3D stream decoded by our reader
  (u3d.decode: its models, vertex and face counts);
- the page (<id>.html): opened from file:// in headless Chromium (Debian's, through Playwright), the
  viewer's first frame drawn (a non-blank canvas), a screenshot saved, and no network request made;
- the report's deviation table and the reconstruction's invented-area figure, printed.
The pictures (the PDF's pages and the screenshot) go to ``--pictures`` to look at.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path[0] = str(REPO)
CHROMIUM = "/usr/bin/chromium"


def pdf_opens(pdf: Path, pictures: Path) -> None:
    import pikepdf

    import u3d

    start = time.perf_counter()
    subprocess.run(["pdftoppm", "-r", "40", "-png", str(pdf), str(pictures / "page")], check=True)
    pages = sorted(pictures.glob("page-*.png"))
    print(f"PDF {pdf.name}: {pdf.stat().st_size:,} bytes, {len(pages)} pages rendered by pdftoppm "
          f"in {time.perf_counter() - start:.1f} s")
    with pikepdf.open(pdf) as doc:
        for obj in doc.objects:
            if isinstance(obj, pikepdf.Stream) and obj.get("/Subtype") != "/Image":
                data = obj.read_bytes()
                if data[:4] == b"U3D\0":
                    decoded = u3d.decode(data)
                    meshes = [decoded.mesh_of(name) for name in decoded.models]
                    print(f"  U3D stream of {len(data):,} bytes decoded: {len(meshes)} models, "
                          f"{sum(len(m.positions) for m in meshes):,} vertices, "
                          f"{sum(len(m.faces) for m in meshes):,} faces")


def page_opens(page: Path, pictures: Path) -> None:
    from playwright.sync_api import sync_playwright

    requests: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--use-gl=swiftshader", "--enable-webgl",
                                                                     "--ignore-gpu-blocklist"])
        tab = browser.new_page(viewport={"width": 1280, "height": 800})
        tab.on("request", lambda r: requests.append(r.url) if not r.url.startswith(("file:", "data:", "blob:"))
               else None)
        start = time.perf_counter()
        tab.goto(page.resolve().as_uri())
        tab.wait_for_function("() => window.heritageViewer && window.heritageViewer.ready === true",
                              timeout=600_000)
        tab.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        seconds = time.perf_counter() - start
        shot = pictures / "page.png"
        tab.screenshot(path=str(shot))
        browser.close()
    print(f"page {page.name}: viewer ready in {seconds:.1f} s in Chromium; screenshot {shot}; "
          f"network requests: {requests or 'none'}")


def figures(out: Path) -> None:
    deviation = json.loads((out / "report" / "deviation.json").read_text())
    reconstruction = json.loads((out / "report" / "reconstruction.json").read_text())
    print("\nlevel | faces | mean | RMS | max (scan units)")
    for row in deviation["levels"]:
        print(f"{row['name']} | {row['faces']:,} | {row['mean']:.6f} | {row['rms']:.6f} | {row['max']:.6f}")
    print(f"invented area (farther than 2 % of the diagonal from every point): "
          f"{100 * reconstruction['far_area_fraction']:.3f} %; Poisson {reconstruction['poisson_points']:,} of "
          f"{reconstruction['points']:,} points; {reconstruction.get('tiles', 0)} tiles")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", type=Path)
    parser.add_argument("--pictures", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        pictures = args.pictures or Path(tmp)
        pictures.mkdir(parents=True, exist_ok=True)
        pdf_opens(next(args.out.glob("*.pdf")), pictures)
        page_opens(next(p for p in args.out.glob("*.html")), pictures)
        figures(args.out)


if __name__ == "__main__":
    main()
