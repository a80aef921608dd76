"""Plain little-endian fields (clause 9.2): what every block is made of before its first
compressed value. From the coder's initial state a plain value is exactly its bytes (see
:mod:`u3d.coder`), so these are written and read with ``struct`` and numpy, not the coder.
"""

from __future__ import annotations

import struct

import numpy as np

from .errors import DecodeError

__all__ = ["PlainWriter", "PlainReader", "pad4"]

_U8, _U16, _U32, _U64 = struct.Struct("<B"), struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_F32, _F64 = struct.Struct("<f"), struct.Struct("<d")


def pad4(n: int) -> int:
    """Zero bytes that bring n up to a multiple of 4 (clause 9.2.1)."""
    return -n & 3


class PlainWriter:
    """Collects the plain fields of one block."""

    def __init__(self) -> None:
        self._parts: list[bytes] = []

    def u8(self, v: int) -> None:
        self._parts.append(_U8.pack(v))

    def u16(self, v: int) -> None:
        self._parts.append(_U16.pack(v))

    def u32(self, v: int) -> None:
        self._parts.append(_U32.pack(v))

    def u64(self, v: int) -> None:
        self._parts.append(_U64.pack(v))

    def f32(self, v: float) -> None:
        self._parts.append(_F32.pack(v))

    def f64(self, v: float) -> None:
        self._parts.append(_F64.pack(v))

    def f32s(self, values) -> None:
        """Any array-like of floats, written flat in C order as F32."""
        self._parts.append(np.ascontiguousarray(values, dtype="<f4").tobytes())

    def string(self, text: str) -> None:
        """Clause 9.2.3: U16 byte count, then the UTF-8 bytes, no terminator."""
        raw = text.encode("utf-8")
        self.u16(len(raw))
        self._parts.append(raw)

    def raw(self, data: bytes) -> None:
        self._parts.append(bytes(data))

    def __len__(self) -> int:
        return sum(len(p) for p in self._parts)

    def getvalue(self) -> bytes:
        return b"".join(self._parts)


class PlainReader:
    """A cursor over one block's data; errors give the file offset and what was being read."""

    def __init__(self, data: bytes, base: int = 0, where: str = "") -> None:
        self.data = data
        self.pos = 0
        self.base = base
        self.where = where

    def _take(self, n: int, what: str) -> int:
        p = self.pos
        if p + n > len(self.data):
            raise DecodeError(self.base + p, self.where, f"{what}: needs {n} bytes, {len(self.data) - p} left")
        self.pos = p + n
        return p

    def _unpack(self, s: struct.Struct, what: str):
        return s.unpack_from(self.data, self._take(s.size, what))[0]

    def u8(self, what: str = "U8") -> int:
        return self._unpack(_U8, what)

    def u16(self, what: str = "U16") -> int:
        return self._unpack(_U16, what)

    def u32(self, what: str = "U32") -> int:
        return self._unpack(_U32, what)

    def u64(self, what: str = "U64") -> int:
        return self._unpack(_U64, what)

    def f32(self, what: str = "F32") -> float:
        return self._unpack(_F32, what)

    def f64(self, what: str = "F64") -> float:
        return self._unpack(_F64, what)

    def f32s(self, count: int, width: int, what: str) -> np.ndarray:
        """(count, width) float32."""
        p = self._take(4 * count * width, what)
        values = np.frombuffer(self.data, dtype="<f4", count=count * width, offset=p)
        return values.reshape(count, width).astype(np.float32)

    def string(self, what: str = "String") -> str:
        n = self.u16(what)
        p = self._take(n, what)
        try:
            return bytes(self.data[p : p + n]).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise DecodeError(self.base + p, self.where, f"{what}: not UTF-8 ({exc.reason})") from None

    def raw(self, n: int, what: str) -> bytes:
        p = self._take(n, what)
        return bytes(self.data[p : p + n])

    def rest(self) -> bytes:
        return bytes(self.data[self.pos :])

    @property
    def offset(self) -> int:
        return self.base + self.pos

    def error(self, message: str) -> DecodeError:
        return DecodeError(self.offset, self.where, message)
