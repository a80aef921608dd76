"""The ECMA-363 bit stream (clause 10): a 16-bit arithmetic coder, as numba kernels.

The state of a stream is a tuple ``s = (low, high, underflow, bit position)``, passed in and
returned by every kernel so that it lives in registers inside the face loop. Bits go into a
zero-initialised uint8 buffer, least-significant bit first; reads need 4 bytes of zero slack.

Contexts (clause 10.4):
- 0, and ``MAX_RANGE`` (0x43FF) and above: plain values;
- 1 .. ``STATIC_FULL`` (0x400): adaptive, one histogram per context (symbol 0 is the escape);
- ``STATIC_FULL`` + n for 0 < n < 0x3FFF: static, n equally likely symbols.

A compressed value v is the symbol v + 1. A plain byte is the symbol of a static 256-symbol model
with its bits reversed, which from the initial state (low 0, high 0xFFFF, no underflow) equals
the eight bits themselves, so a block of plain values is plain little-endian bytes.

Histograms are int32 arrays of ``HIST_SIZE``: counts of symbols 0..0xFFFF, then the total, then
one past the highest symbol ever counted. Counts are halved (the escape then gains 1) when the
total reaches ``RESCALE_AT`` before a symbol is added, as in the reference implementation.

These kernels are inlined into the face and update kernels of other modules; the kernel cache is
keyed on every u3d source (:mod:`u3d.cache`), so an edit here recompiles those too.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = [
    "STATIC_FULL", "MAX_RANGE", "RESCALE_AT", "HIST_SIZE", "INITIAL", "new_histograms",
    "put_plain", "put_compressed", "get_plain", "get_compressed", "flush", "capacity_bytes",
]

STATIC_FULL = 0x400
MAX_RANGE = STATIC_FULL + 0x3FFF
RESCALE_AT = 0x1FFF
_SYMBOLS = 0x10000  # symbols above 0xFFFF are never counted, so always escape
_TOTAL = _SYMBOLS
_NSYM = _SYMBOLS + 1
HIST_SIZE = _SYMBOLS + 2

INITIAL = (0, 0xFFFF, 0, 0)  # low, high, underflow, bit position


def _byte_tables() -> tuple[np.ndarray, np.ndarray]:
    """SWAP8[b]: byte b with its bits reversed; LEAD8[b]: leading zero bits of byte b (8 for 0).

    Byte tables stay in the L1 cache, which 16-bit ones would not.
    """
    b = np.arange(256, dtype=np.int64)
    swap = np.zeros_like(b)
    for i in range(8):
        swap |= ((b >> i) & 1) << (7 - i)
    lead = np.array([8 - int(v).bit_length() for v in range(256)], dtype=np.int64)
    return swap, lead


SWAP8, LEAD8 = _byte_tables()


@numba.njit(cache=True, nogil=True, inline="always")
def _rev16(x):
    """The 16 bits of x reversed."""
    return (SWAP8[x & 0xFF] << 8) | SWAP8[(x >> 8) & 0xFF]


@numba.njit(cache=True, nogil=True, inline="always")
def _lead16(x):
    """Leading zero bits of the 16-bit x."""
    hi = x >> 8
    return LEAD8[hi] if hi else 8 + LEAD8[x]


def new_histograms(k: int) -> np.ndarray:
    """(max(k, 1), HIST_SIZE) int32 fresh adaptive histograms: only the escape, counted once."""
    h = np.zeros((max(k, 1), HIST_SIZE), dtype=np.int32)
    h[:, 0] = 1
    h[:, _TOTAL] = 1
    h[:, _NSYM] = 1
    return h


def capacity_bytes(n_values: int) -> int:
    """A buffer size that holds ``n_values`` compressed U32 values, the flush and slack."""
    return 8 * n_values + 64


_jit = numba.njit(cache=True, nogil=True, inline="always")


@_jit
def _or_bits(buf, pos, value, n):
    """OR the low n (<= 16) bits of value into buf at bit pos."""
    v = (value & ((1 << n) - 1)) << (pos & 7)
    p = pos >> 3
    buf[p] |= v & 0xFF
    buf[p + 1] |= (v >> 8) & 0xFF
    buf[p + 2] |= (v >> 16) & 0xFF


@_jit
def _renormalise(buf, low, high, under, pos):
    """Emit the settled bits of the new interval [low, high] (clause 10.3 scalings).

    Branch-free on the common path: the n agreeing top bits (E1/E2 scalings, n may be 0) leave at
    once, and the m E3 scalings are counted from the bits of low and high instead of looped.
    """
    n = _lead16((high ^ low) & 0xFFFF)  # 0 when the top bits already differ
    if under and n:  # the first settled bit releases the pending underflow bits (its inverse)
        bit = low >> 15
        _or_bits(buf, pos, bit, 1)
        pos += 1
        if not bit:
            k = under
            q = pos
            while k > 0:
                c = min(k, 16)
                _or_bits(buf, q, 0xFFFF, c)
                q += c
                k -= c
        pos += under
        under = 0
        _or_bits(buf, pos, _rev16(low) >> 1, n - 1)
        pos += n - 1
    else:  # the top n bits of low, most significant first
        _or_bits(buf, pos, _rev16(low), n)
        pos += n
    low = (low << n) & 0xFFFF
    high = ((high << n) & 0xFFFF) | ((1 << n) - 1)
    # E3: the interval straddles the middle while low's next bit is 1 and high's is 0
    m = _lead16(~(low & ~high) & 0x7FFF) - 1
    low = (low << m) & 0x7FFF
    high = ((high << m) & 0x7FFF) | 0x8000 | ((1 << m) - 1)
    return low, high, under + m, pos


@_jit
def _interval(buf, s, cum, freq, total):
    """Narrow the interval to [cum, cum + freq) out of total; returns the new state."""
    low, high, under, pos = s
    rng = high + 1 - low
    return _renormalise(buf, low + (rng * cum) // total, low - 1 + (rng * (cum + freq)) // total, under, pos)


@_jit
def _put_u8(buf, s, value):
    low, high, under, pos = s
    if low == 0 and high == 0xFFFF and under == 0:  # initial state: the bits themselves
        _or_bits(buf, pos, value, 8)
        return low, high, under, pos + 8
    cum = SWAP8[value & 0xFF]
    rng = high + 1 - low  # total 256: the divisions are shifts
    return _renormalise(buf, low + ((rng * cum) >> 8), low - 1 + ((rng * (cum + 1)) >> 8), under, pos)


@_jit
def put_plain(buf, s, value, nbytes):
    """Write a plain unsigned value of nbytes (1, 2 or 4) bytes, little-endian."""
    for i in range(nbytes):
        s = _put_u8(buf, s, (value >> (8 * i)) & 0xFF)
    return s


@_jit
def _hist_cum(h, sym):
    top = min(sym, h[_NSYM])
    acc = 0
    for i in range(top):
        acc += h[i]
    return acc


@_jit
def _hist_add(h, sym):
    if sym >= _SYMBOLS:
        return
    if h[_TOTAL] >= RESCALE_AT:
        total = 0
        for i in range(h[_NSYM]):
            h[i] >>= 1
            total += h[i]
        h[0] += 1
        h[_TOTAL] = total + 1
    h[sym] += 1
    h[_TOTAL] += 1
    if sym + 1 > h[_NSYM]:
        h[_NSYM] = sym + 1


@_jit
def put_compressed(buf, s, h, context, value, nbytes):
    """Write a compressed value of nbytes bytes in context; h is that context's histogram.

    Returns (state, ok); ok is False when a static context is given a value at or past its
    symbol count (nothing is written then).
    """
    if context == 0 or context >= MAX_RANGE:
        return put_plain(buf, s, value, nbytes), True
    sym = value + 1
    if context > STATIC_FULL:
        total = context - STATIC_FULL
        if sym > total:
            return s, False
        return _interval(buf, s, value, 1, total), True
    freq = h[sym] if sym < _SYMBOLS else 0
    if freq == 0:  # escape, then the value plain, then it is known
        s = _interval(buf, s, 0, h[0], h[_TOTAL])
        _hist_add(h, 0)
        s = put_plain(buf, s, value, nbytes)
        _hist_add(h, sym)
    else:
        s = _interval(buf, s, _hist_cum(h, sym), freq, h[_TOTAL])
        _hist_add(h, sym)
    return s, True


@_jit
def flush(buf, s, used):
    """End a block (clause 10.3): a plain U32 0 if anything was compressed (used), then byte
    alignment. Returns (state, length of the block's bit stream in bytes)."""
    if used:
        s = put_plain(buf, s, 0, 4)
    return s, (s[3] + 7) >> 3


# ---- reading -------------------------------------------------------------------------------


@_jit
def _get_bits(data, pos, n):
    """n (<= 24) bits at bit pos, least-significant first."""
    p = pos >> 3
    w = data[p] | (data[p + 1] << 8) | (data[p + 2] << 16) | (data[p + 3] << 24)
    return (w >> (pos & 7)) & ((1 << n) - 1)


@_jit
def _target(data, s, total):
    """The cumulative frequency the code points at: the code is the pending bit, then the 15
    bits after the underflow bits, most significant first."""
    low, high, under, pos = s
    code = (_get_bits(data, pos, 1) << 15) | (_rev16(_get_bits(data, pos + 1 + under, 15)) >> 1)
    return (total * (1 + code - low) - 1) // (high + 1 - low)


@_jit
def _settle(s, cum, freq, total):
    """The decoder's half of _interval: the same state change; the position skips the bits."""
    low, high, under, pos = s
    rng = high + 1 - low
    high = low - 1 + (rng * (cum + freq)) // total
    low = low + (rng * cum) // total
    x = (high ^ low) & 0xFFFF
    if x < 0x8000:
        n = _lead16(x)
        pos += n + under
        under = 0
        low = (low << n) & 0xFFFF
        high = ((high << n) & 0xFFFF) | ((1 << n) - 1)
    while (low & 0x4000) and not (high & 0x4000):
        low = (low & 0x3FFF) << 1
        high = ((high & 0x3FFF) << 1) | 0x8001
        under += 1
    return low, high, under, pos


@_jit
def _get_u8(data, s):
    low, high, under, pos = s
    if low == 0 and high == 0xFFFF and under == 0:
        return (low, high, under, pos + 8), _get_bits(data, pos, 8)
    cum = _target(data, s, 256)
    return _settle(s, cum, 1, 256), SWAP8[cum]


@_jit
def get_plain(data, s, nbytes):
    """Read a plain unsigned value of nbytes bytes; returns (state, value)."""
    v = 0
    for i in range(nbytes):
        s, b = _get_u8(data, s)
        v |= b << (8 * i)
    return s, v


@_jit
def get_compressed(data, s, h, context, nbytes):
    """Read a compressed value; returns (state, value), value -1 if the stream is corrupt."""
    if context == 0 or context >= MAX_RANGE:
        return get_plain(data, s, nbytes)
    if context > STATIC_FULL:
        total = context - STATIC_FULL
        cum = _target(data, s, total)
        if cum < 0 or cum >= total:
            return s, -1
        return _settle(s, cum, 1, total), cum
    total = h[_TOTAL]
    target = _target(data, s, total)
    if target < 0 or target >= total:
        return s, -1
    sym = 0
    acc = 0
    while acc + h[sym] <= target:
        acc += h[sym]
        sym += 1
    s = _settle(s, acc, h[sym], total)
    _hist_add(h, sym)
    if sym == 0:
        s, v = get_plain(data, s, nbytes)
        _hist_add(h, v + 1)
        return s, v
    return s, sym - 1
