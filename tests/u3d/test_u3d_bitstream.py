"""The arithmetic-coded bit stream: round trips of random interleavings, and bytes by hand."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from u3d import coder
from u3d.bitstream import BitReader, BitWriter

SIZES = {1: 0xFF, 2: 0xFFFF, 4: 0xFFFFFFFF}


@st.composite
def operation(draw):
    """(kind, context, value, nbytes): a plain value, or a compressed one in any context kind."""
    nbytes = draw(st.sampled_from([1, 2, 4]))
    kind = draw(st.sampled_from(["plain", "adaptive", "static", "plain_context"]))
    if kind == "plain":
        return ("plain", 0, draw(st.integers(0, SIZES[nbytes])), nbytes)
    if kind == "plain_context":  # context 0 and context >= 0x43FF code plain values
        ctx = draw(st.sampled_from([0, coder.MAX_RANGE, coder.MAX_RANGE + 7, 0xFFFFFFF]))
        return ("compressed", ctx, draw(st.integers(0, SIZES[nbytes])), nbytes)
    if kind == "adaptive":  # few contexts and few values, so symbols repeat; big ones always escape
        ctx = draw(st.sampled_from([1, 2, 0x3FF, 0x400]))
        value = draw(st.one_of(st.integers(0, 5), st.integers(0, SIZES[nbytes])))
        return ("compressed", ctx, value, nbytes)
    count = draw(st.integers(1, 0x3FFE))
    value = draw(st.integers(0, min(count - 1, SIZES[nbytes])))
    return ("compressed", coder.STATIC_FULL + count, value, nbytes)


def write(ops, **kw) -> bytes:
    w = BitWriter(**kw)
    for kind, ctx, value, nbytes in ops:
        if kind == "plain":
            w.plain(value, nbytes)
        else:
            w.compressed(ctx, value, nbytes)
    return w.getvalue()


def read(data, ops, **kw) -> list[int]:
    r = BitReader(data, **kw)
    return [r.plain(n) if kind == "plain" else r.compressed(ctx, n) for kind, ctx, _, n in ops]


@settings(max_examples=150, deadline=None)
@given(st.lists(operation(), min_size=1, max_size=80))
def test_random_interleavings_round_trip(ops):
    data = write(ops)
    assert read(data, ops) == [v for _, _, v, _ in ops]


@settings(max_examples=30, deadline=None)
@given(st.lists(operation(), min_size=1, max_size=40))
def test_no_compression_is_plain_little_endian(ops):
    data = write(ops, no_compression=True)
    assert data == b"".join(v.to_bytes(n, "little") for _, _, v, n in ops)
    assert read(data, ops, no_compression=True) == [v for _, _, v, _ in ops]


def test_rescaling_path_round_trips():
    """More than 0x1FFF symbols in one adaptive context: the counts are halved several times."""
    rng = np.random.default_rng(3)
    values = rng.choice([0, 1, 2, 3, 7, 100], size=20000, p=[0.5, 0.2, 0.1, 0.1, 0.05, 0.05]).tolist()
    ops = [("compressed", 5, v, 4) for v in values]
    data = write(ops)
    assert read(data, ops) == values
    assert len(data) < 20000  # a skewed source must cost well under a byte per value


def test_rescaled_histogram_keeps_escape_and_halves():
    h = coder.new_histograms(1)[0]
    for _ in range(coder.RESCALE_AT - 1):  # total reaches 0x1FFF: escape 1 + 0x1FFE counts of 1
        coder._hist_add(h, 1)
    assert h[0x10000] == coder.RESCALE_AT
    coder._hist_add(h, 2)  # rescale first: 1 -> 0 (+1 escape bonus), 0x1FFE -> 0xFFF; then add
    assert (h[0], h[1], h[2]) == (1, 0xFFF, 1)
    assert h[0x10000] == 1 + 0xFFF + 1


def test_plain_bytes_from_initial_state_are_the_bytes():
    w = BitWriter()
    w.u8(0xA5)
    w.u16(0x0102)
    w.u32(0x0A0B0C0D)
    w.string("ab")
    assert w.getvalue() == bytes([0xA5, 0x02, 0x01, 0x0D, 0x0C, 0x0B, 0x0A, 0x02, 0x00, 0x61, 0x62])


def test_first_adaptive_value_is_an_escape_of_probability_one():
    # The escape is the only symbol (frequency 1 of 1): it costs no bits; the value follows plain
    # from the initial state (its four bytes); the flush is a plain U32 0 (four zero bytes).
    w = BitWriter()
    w.compressed(1, 0x12345678)
    assert w.getvalue() == bytes.fromhex("78563412" "00000000")


def test_static_power_of_two_context_writes_the_bits_msb_first():
    # 16 equally likely symbols from the initial state: value 5 = 0b0101 is emitted most
    # significant bit first (0, 1, 0, 1) into the least significant bits: 0b1010; then the flush's
    # 32 zero bits, so 36 bits, 5 bytes.
    w = BitWriter()
    w.compressed(coder.STATIC_FULL + 16, 5)
    assert w.getvalue() == bytes.fromhex("0a00000000")
    # Two symbols: values 0 then 1 are the bits 0, 1.
    w = BitWriter()
    w.compressed(coder.STATIC_FULL + 2, 0)
    w.compressed(coder.STATIC_FULL + 2, 1)
    assert w.getvalue() == bytes.fromhex("0200000000")


def test_static_value_past_count_is_refused():
    import pytest

    with pytest.raises(ValueError, match="does not fit static context 0x403"):
        BitWriter().compressed(coder.STATIC_FULL + 3, 3)


def test_face_kernel_matches_value_at_a_time_writer():
    """The numba face loop writes the same bits as the same values written one at a time."""
    from u3d.faces import encode_faces

    rng = np.random.default_rng(1)
    m, n = 300, 40
    pos = rng.integers(0, n, (m, 3))
    dif = rng.integers(0, 7, (m, 3))
    tex = rng.integers(0, 20000, (m, 1, 3))  # past 0x3FFF: plain U32 through the coder
    shading = rng.integers(0, 3, m)
    absent = np.full((m, 3), -1, np.int64)
    buf = np.zeros(coder.capacity_bytes(m * 13), np.uint8)
    s, bad = encode_faces(buf, coder.INITIAL, coder.new_histograms(1)[0], False, shading, pos, pos,
                          dif, absent, tex, np.array([n, n, 7, 0, 20000]))
    assert bad == -1
    _, size = coder.flush(buf, s, True)
    w = BitWriter()
    for f in range(m):
        w.compressed(1, int(shading[f]))
        for c in range(3):
            w.compressed(coder.STATIC_FULL + n, int(pos[f, c]))
            w.compressed(coder.STATIC_FULL + n, int(pos[f, c]))
            w.compressed(coder.STATIC_FULL + 7, int(dif[f, c]))
            w.compressed(coder.STATIC_FULL + 20000, int(tex[f, 0, c]))
    assert buf[:size].tobytes() == w.getvalue()
