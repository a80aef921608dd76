"""The Draco decoder a page with Draco levels carries (:mod:`.draco_glb` writes them): three's Emscripten
wrapper and its WebAssembly, read from the templates folder where ``npm run build`` puts them."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from ...errors import StageError
from ...resources import resource_dir

__all__ = ["DracoDecoder", "decoder_files"]


@dataclass(frozen=True)
class DracoDecoder:
    """What a page with Draco levels carries: three's Emscripten wrapper (``wrapper``, JavaScript that
    defines ``DracoDecoderModule``) and the WebAssembly it instantiates (``wasm``)."""

    wrapper: str
    wasm: bytes


DECODER = ("html/dist/draco_wasm_wrapper.js", "html/dist/draco_decoder.wasm")
"""Where ``npm run build`` copies the decoder (from node_modules/three/examples/jsm/libs/draco/gltf)."""


@lru_cache(maxsize=4)
def _read(wrapper: Path, wasm: Path, mtimes: tuple[int, int]) -> DracoDecoder:
    return DracoDecoder(wrapper.read_text(encoding="utf-8"), wasm.read_bytes())


def decoder_files() -> DracoDecoder:
    """The Draco decoder from the templates folder, or a :class:`StageError` telling how to get it."""
    paths = [resource_dir("templates") / name for name in DECODER]
    missing = [str(path) for path in paths if not path.is_file()]
    if missing:
        raise StageError(f"the Draco decoder {', '.join(missing)} is missing: build it with `npm ci && npm run "
                         "build` in the source checkout (installed wheels carry it)", where="html")
    return _read(paths[0], paths[1], tuple(path.stat().st_mtime_ns for path in paths))
