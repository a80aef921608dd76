"""E57 (ASTM E2807) laser scans with pye57: every scan of the file, each moved by its pose into the file's
common frame (float64), concatenated. Colours are scaled by the file's declared colour limits
(``colorRedMaximum``, 255 or 65535 usually); intensity is kept as a vertex scalar when every scan has it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ._common import MeshArrays, warn

__all__ = ["read_e57", "READERS", "FORMAT"]

FORMAT = "e57"


def _colour_max(header, data: dict) -> float:
    """The declared maximum of the colour fields, or 255 / 65535 from the values."""
    from pye57 import libe57

    try:
        node = libe57.StructureNode(header.points.prototype()).get("colorRed")
        return float(libe57.IntegerNode(node).maximum())
    except Exception:  # noqa: BLE001 - pye57/libE57 raise their own types; fall back on the data
        top = max(float(np.max(data[c])) for c in ("colorRed", "colorGreen", "colorBlue"))
        return 255.0 if top <= 255 else 65535.0


def read_e57(path: Path) -> MeshArrays:
    """Read all scans of an E57 file: vertices (n, 3) float64, colours (n, 4) uint8 when every scan
    has them, ``intensity`` (n,) float32 when every scan has it."""
    import pye57

    try:
        e57 = pye57.E57(str(path))
    except Exception as exc:  # noqa: BLE001 - libE57 raises its own exception type
        raise InputError(f"cannot be read as E57 ({exc})", path=path) from None
    xyz, rgb, intensity = [], [], []
    try:
        if not e57.scan_count:
            raise InputError("contains no scans", path=path)
        for index in range(e57.scan_count):
            header = e57.get_header(index)
            data = e57.read_scan(index, colors=True, intensity=True, ignore_missing_fields=True, transform=True)
            xyz.append(np.stack([data[f"cartesian{a}"] for a in "XYZ"], axis=1).astype(np.float64))
            if all(c in data for c in ("colorRed", "colorGreen", "colorBlue")):
                scale = 255.0 / _colour_max(header, data)
                chans = [np.rint(np.asarray(data[c], np.float64) * scale)
                         for c in ("colorRed", "colorGreen", "colorBlue")]
                rgb.append(np.clip(np.stack(chans, axis=1), 0, 255).astype(np.uint8))
            if "intensity" in data:
                intensity.append(np.asarray(data["intensity"], np.float32))
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"cannot be read as E57 ({exc})", path=path, where=f"scan {len(xyz)}") from None
    finally:
        e57.close()
    out = MeshArrays(vertices=np.concatenate(xyz))
    if rgb and len(rgb) == len(xyz):
        out.colors = np.concatenate([np.concatenate(rgb), np.full((len(out.vertices), 1), 255, np.uint8)], axis=1)
    elif rgb:
        warn(f"{path}: colours ignored: only {len(rgb)} of {len(xyz)} scans have them")
    if intensity and len(intensity) == len(xyz):
        out.vertex_scalars["intensity"] = np.concatenate(intensity)
    return out


READERS = {"e57": read_e57}
