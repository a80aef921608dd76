"""The paper's Table 2 for every shared scan: bytes of each level as PLY, glTF and U3D, and of the PDF,
the HTML page, its folder and the e-mail zip; with the build's time by stage.

    .venv/bin/python benchmarks/deliverables.py [--quick] [--engine native|latex|auto] [--keep DIR]
    .venv/bin/python benchmarks/deliverables.py --levels DIR [DIR ...]   # the page levels of kept builds

Each scan is built by ``publisher build`` in a process of its own from a project file written here
(default levels 75/50/25/10/1 %, textures 2048 px, the PDF's automatic level under 10 MB; the church
point cloud at Poisson depth 9), with ``SOURCE_DATE_EPOCH`` set; the table printed is the build's own
``report/sizes.json``. ``--quick``: levels 25 and 5 %, 1024 px textures. The scans' licences are written
into the projects as the shared data's README gives them.

After each table, the levels as the page carries them (:func:`print_levels`): per level its faces, its
texture's edge (baked or the input's own; "none": per-vertex colour or none), ``lods/<level>.glb``, its
bytes in the page (``html/model.js``: the level's gzip'd GLB) and whether it is lighter than the
level before it; then the single file over the PLY of the largest level it carries. ``--levels`` prints
the same for builds kept earlier (``--keep``), e.g. by another version of the code.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# this folder holds html.py and u3d.py, which would shadow the standard library's html and our u3d package
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))

from publisher.builders.reports import SizeRow, format_sizes, human_size  # noqa: E402

SHARED = ROOT.parent / "shared" / "data"
# name, scan, up axis, licence, attribution, Poisson depth (clouds)
SCANS = [
    ("ankylosaurus", "ankylosaurus/ankylosaurus_mesh.ply", "z", "MIT", "Ankylosaurus figurine scan (MIT)", None),
    ("nefertiti", "nefertiti/nefertiti-lowres.obj", "y", "https://creativecommons.org/publicdomain/mark/1.0/",
     "Nefertiti bust, Al-Badri and Nelles 2016", None),
    ("demosthenes", "demosthenes/demosthenes-low-res.obj", "y", "CC-BY-4.0", "Demosthenes, Louvre, photoscan", None),
    ("bali_mask", "bali_mask/mask-gltf-2.0_separated-valid.gltf", "y", "CC-BY-SA-4.0",
     "Badisches Landesmuseum Karlsruhe", None),
    ("church (cloud)", "church_pointcloud/pc.ply", "z", "GPL-3.0-only", "3DHOP sample church", 9),
]

PROJECT = """units = "unknown"
up_axis = "{up}"
[object]
title = "{name}"
identifier = "{ident}"
licence = "{licence}"
attribution = "{attribution}"
[[inputs]]
path = "{path}"
[reconstruct]
depth = {depth}
threads = {threads}
[texture]
size = {texture}
[pdf]
engine = "{engine}"
{levels}"""


def project_text(name: str, path: Path, up: str, licence: str, attribution: str, depth: int | None,
                 engine: str, quick: bool) -> str:
    levels = "".join(f"[[lods.levels]]\nratio = {r}\n" for r in (0.25, 0.05)) if quick else ""
    ident = "".join(c if c.isalnum() else "-" for c in name).strip("-")
    return PROJECT.format(up=up, name=name, ident=ident, licence=licence, attribution=attribution,
                          path=path.as_posix(), depth=depth or 8, threads=os.cpu_count() or 1,
                          texture=1024 if quick else 2048, engine=engine, levels=levels)


def print_table(title: str, rows: list[SizeRow]) -> None:
    table = format_sizes(rows)
    widths = [max(len(r[i]) for r in table) for i in range(len(table[0]))]
    print(f"\n{title}")
    for row in table:
        print("  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths))))


def page_levels(out: Path) -> dict[str, int]:
    """Level name -> bytes of its payload in the page (the gzip'd GLB as ``html/model.js`` holds it)."""
    text = (out / "html" / "model.js").read_text()
    return {name: len(base64.b64decode(data))
            for name, data in re.findall(r'HP_MODELS\["([^"]+)"\] = "([^"]*)"', text)}


def texture_edge(out: Path, level: str) -> str:
    """The edge in pixels of a level's texture, from its PLY header's TextureFile, or "vertex"."""
    from PIL import Image

    head = (out / "lods" / f"{level}.ply").read_bytes()[:4096].split(b"end_header")[0].decode("ascii", "replace")
    found = re.search(r"comment TextureFile (\S+)", head)
    if not found:
        return "none"
    with Image.open(out / "lods" / found.group(1)) as image:
        return str(max(image.size))


def print_levels(title: str, out: Path) -> None:
    """The per-level table of one kept build (see the module docstring)."""
    sizes = json.loads((out / "report" / "sizes.json").read_text())["levels"]
    page = page_levels(out)
    print(f"\n{title}: levels in the page")
    print(f"{'level':6} {'faces':>9} {'texture':>8} {'glTF':>10} {'page':>10}  lighter than the one before")
    before = None
    for row in sizes:
        weight = page.get(row["level"])
        lighter = "" if weight is None else ("-" if before is None else ("yes" if weight < before else "NO"))
        print(f"{row['level']:6} {row['faces']:9,} {texture_edge(out, row['level']):>8} "
              f"{human_size(row['glb']):>10} {human_size(weight):>10}  {lighter}")
        before = weight if weight is not None else before
    carried = next((row for row in sizes if row.get("html")), None)
    if carried:
        print(f"page {human_size(carried['html'])} / PLY of {carried['level']} {human_size(carried['ply'])} = "
              f"{100 * carried['html'] / carried['ply']:.0f} %")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--engine", choices=["native", "latex", "auto"], default="auto")
    parser.add_argument("--keep", type=Path, default=None, help="keep the deliverables in this folder")
    parser.add_argument("--levels", type=Path, nargs="+", default=None,
                        help="only print the page levels of builds kept in these folders")
    args = parser.parse_args()
    if args.levels:
        for folder in args.levels:
            for sub in sorted(p for p in folder.iterdir() if p.is_dir()):
                out = sub / "out" if (sub / "out").is_dir() else sub  # --keep's layout, or one build per folder
                if (out / "report" / "sizes.json").exists():
                    print_levels(f"{folder} {sub.name}", out)
        return
    if not SHARED.is_dir():
        sys.exit(f"no shared scans at {SHARED}")
    env = {**os.environ, "SOURCE_DATE_EPOCH": os.environ.get("SOURCE_DATE_EPOCH", "1700000000")}
    with tempfile.TemporaryDirectory(prefix="hp-bench-") as tmp:
        work = args.keep or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for name, rel, up, licence, attribution, depth in SCANS:
            scan = SHARED / rel
            if not scan.exists():
                print(f"\n{name}: {rel} missing, skipped")
                continue
            folder = work / name.split()[0]
            folder.mkdir(exist_ok=True)
            project = folder / "publisher.toml"
            project.write_text(project_text(name, scan, up, licence, attribution, depth, args.engine, args.quick))
            start = time.monotonic()
            run = subprocess.run([sys.executable, "-m", "publisher", "build", str(project), "-o", str(folder / "out"),
                                  "--json", "--quiet"], capture_output=True, text=True, env=env, cwd=ROOT)
            seconds = time.monotonic() - start
            if run.returncode != 0:
                print(f"\n{name}: build failed ({run.returncode}): {run.stderr.strip().splitlines()[-1:]}")
                continue
            result = json.loads(run.stdout)
            sizes = json.loads((folder / "out" / "report" / "sizes.json").read_text())
            rows = [SizeRow(**row) for row in sizes["levels"]]
            manifest = json.loads((folder / "out" / "manifest.json").read_text())
            engine = manifest["software"].get("pdf engine", "")
            stages = ", ".join(f"{t['name']} {t['seconds']:.1f}" for t in result["timings"] if t["seconds"] >= 0.5)
            print_table(f"{name}: {result['input_faces']:,} faces in / {result['input_points']:,} points; "
                        f"PDF by {engine}; built in {seconds:.0f} s ({stages})", rows)
            for warning in [ln for ln in run.stderr.splitlines() if ln.startswith("publisher: warning")]:
                print(f"  {warning}")
            print_levels(name, folder / "out")


if __name__ == "__main__":
    main()
