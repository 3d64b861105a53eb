"""The EXT_meshopt_compression bitstreams (the extension's Appendix A), numpy only.

`encode_attributes` / `decode_attributes`: mode ATTRIBUTES, version 0, filter NONE: per block of
elements, each byte position delta-coded against the previous element, zigzagged, and stored in
groups of 16 with 0, 2, 4 or 8 bits a delta (a sentinel escapes to a full byte).
`encode_indices` / `decode_indices`: mode INDICES: each index a LEB128 varint of its zigzagged delta
from a baseline (the encoder uses one baseline; the decoder reads both).
Mode TRIANGLES and the filters are not implemented (the writer never uses them; reading them is an error).
"""

from __future__ import annotations

import numpy as np

EXTENSION = "EXT_meshopt_compression"
ATTRIBUTES_HEADER = 0xA0
INDICES_HEADER = 0xD1
_TAIL = 32  # the attribute stream ends in the baseline element, padded to at least this many bytes
_GROUP = 16


class MeshoptError(ValueError):
    """Data that is not a valid stream of the modes implemented here."""


def block_elements(stride: int) -> int:
    """Elements per attribute block: min((8192 / byteStride) & ~15, 256)."""
    return min((8192 // stride) & ~15, 256)


def _zigzag8(d: np.ndarray) -> np.ndarray:
    d = d.astype(np.uint8)
    return np.where(d & 0x80, ~(d << 1), d << 1).astype(np.uint8)


def _unzigzag8(z: np.ndarray) -> np.ndarray:
    z = z.astype(np.uint8)
    return np.where(z & 1, ~(z >> 1), z >> 1).astype(np.uint8)


def _pack(values: np.ndarray, bits: int) -> np.ndarray:
    """(n, 16) deltas -> (n, 16 * bits / 8) bytes, first delta in the most significant bits."""
    per = 8 // bits
    top = (1 << bits) - 1
    v = np.minimum(values, top).astype(np.uint16).reshape(len(values), _GROUP // per, per)
    shifts = (bits * np.arange(per - 1, -1, -1)).astype(np.uint16)
    return (v << shifts).sum(axis=2).astype(np.uint8)


def _groups(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per group of 16 deltas (rows of z): header bits (0..3), encoded bytes (padded rows) and lengths."""
    n = len(z)
    nonzero = z.any(axis=1)
    esc2, esc4 = (z >= 3).sum(axis=1), (z >= 15).sum(axis=1)
    sizes = np.stack([4 + esc2, 8 + esc4, np.full(n, 16)], axis=1)
    bits = np.where(nonzero, 1 + np.argmin(sizes, axis=1), 0)  # the smallest; all zero needs no bytes
    rows = np.zeros((n, 24), np.uint8)
    lengths = np.zeros(n, np.int64)
    for mode, width, top in ((1, 2, 3), (2, 4, 15)):
        sel = np.flatnonzero(bits == mode)
        g = z[sel]
        fixed = _GROUP * width // 8
        rows[sel, :fixed] = _pack(g, width)
        escape = g >= top  # the sentinel, then the byte itself after the packed ones
        col = fixed + np.cumsum(escape, axis=1) - 1
        r, c = np.nonzero(escape)
        rows[sel[r], col[r, c]] = g[r, c]
        lengths[sel] = fixed + escape.sum(axis=1)
    raw = np.flatnonzero(bits == 3)
    rows[raw, :_GROUP] = z[raw]
    lengths[raw] = _GROUP
    return bits, rows, lengths


def encode_attributes(elements: np.ndarray) -> bytes:
    """(count, byteStride) uint8 elements (byteStride a multiple of 4, at most 256) -> the stream."""
    data = np.ascontiguousarray(elements, dtype=np.uint8)
    count, stride = data.shape
    if stride % 4 or not 0 < stride <= 256:
        raise MeshoptError(f"ATTRIBUTES needs a byteStride that is a multiple of 4 up to 256, not {stride}")
    baseline = data[0] if count else np.zeros(stride, np.uint8)
    previous = np.vstack([baseline[None], data[:-1]]) if count else data
    z = _zigzag8(data - previous)  # uint8 arithmetic wraps, as the codec's deltas do
    out = [bytes([ATTRIBUTES_HEADER])]
    step = block_elements(stride)
    for start in range(0, count, step):
        block = z[start:start + step]
        groups = -(-len(block) // _GROUP)
        padded = np.zeros((groups * _GROUP, stride), np.uint8)
        padded[:len(block)] = block
        # One data block per byte position: its header bits (2 a group, 4 groups a byte, low bits
        # first), then its groups' bytes. Built as rows (header row, group rows, per byte position).
        bits, rows, lengths = _groups(padded.T.reshape(stride * groups, _GROUP))
        hbytes = -(-groups // 4)
        header = np.zeros((stride, hbytes * 4), np.uint8)
        header[:, :groups] = bits.reshape(stride, groups)
        header = (header.reshape(stride, hbytes, 4) << np.array([0, 2, 4, 6], np.uint8)).sum(axis=2)
        all_rows = np.zeros((stride, groups + 1, 24), np.uint8)
        all_rows[:, 0, :hbytes] = header
        all_rows[:, 1:] = rows.reshape(stride, groups, 24)
        all_lengths = np.concatenate([np.full((stride, 1), hbytes), lengths.reshape(stride, groups)], axis=1)
        keep = np.arange(24)[None, None, :] < all_lengths[:, :, None]
        out.append(all_rows[keep].tobytes())
    out.append(bytes(max(_TAIL - stride, 0)) + baseline.tobytes())
    return b"".join(out)


# Escapes in a packed byte: how many 2-bit (resp. 4-bit) fields of it hold the sentinel.
_ESC2 = np.array([sum(((b >> s) & 3) == 3 for s in (0, 2, 4, 6)) for b in range(256)])
_ESC4 = np.array([sum(((b >> s) & 15) == 15 for s in (0, 4)) for b in range(256)])


def _unpack(stream: bytes, pos: int, bits: int) -> tuple[np.ndarray, int]:
    """One group's 16 deltas from position `pos`; returns them and the position after the group."""
    if bits == 0:
        return np.zeros(_GROUP, np.uint8), pos
    if bits == 3:
        return np.frombuffer(stream, np.uint8, _GROUP, pos), pos + _GROUP
    width, top = (2, 3) if bits == 1 else (4, 15)
    fixed = _GROUP * width // 8
    packed = np.frombuffer(stream, np.uint8, fixed, pos)
    shifts = width * np.arange(8 // width - 1, -1, -1)
    values = ((packed[:, None] >> shifts) & top).ravel().astype(np.uint8)
    escape = np.flatnonzero(values == top)
    values[escape] = np.frombuffer(stream, np.uint8, len(escape), pos + fixed)
    return values, pos + fixed + len(escape)


def decode_attributes(stream: bytes, count: int, stride: int) -> np.ndarray:
    """The stream -> (count, stride) uint8 elements."""
    if not stream or stream[0] != ATTRIBUTES_HEADER:
        raise MeshoptError("not an ATTRIBUTES stream of version 0 (header byte 0xa0)")
    tail = max(_TAIL, stride)
    if len(stream) < 1 + tail:
        raise MeshoptError("the ATTRIBUTES stream is shorter than its tail")
    end = len(stream) - tail
    last = np.frombuffer(stream, np.uint8, stride, len(stream) - stride)
    out = np.zeros((count, stride), np.uint8)
    pos = 1
    step = block_elements(stride)
    try:
        for start in range(0, count, step):
            n = min(step, count - start)
            groups = -(-n // _GROUP)
            z = np.zeros((stride, groups * _GROUP), np.uint8)
            for k in range(stride):
                header = stream[pos:pos + -(-groups // 4)]
                pos += len(header)
                for g in range(groups):
                    bits = (header[g // 4] >> (2 * (g % 4))) & 3
                    z[k, g * _GROUP:(g + 1) * _GROUP], pos = _unpack(stream, pos, bits)
                if pos > end:
                    raise MeshoptError("the ATTRIBUTES stream runs into its tail")
            deltas = _unzigzag8(z[:, :n].T)
            block = np.cumsum(np.vstack([last[None], deltas]).astype(np.uint64), axis=0)[1:] % 256
            out[start:start + n] = block.astype(np.uint8)
            last = out[start + n - 1]
    except (IndexError, ValueError) as e:
        raise MeshoptError(f"the ATTRIBUTES stream is cut short ({e})") from None
    if pos != end:
        raise MeshoptError(f"the ATTRIBUTES stream has {end - pos} bytes too many")
    return out


def encode_indices(indices: np.ndarray) -> bytes:
    """Indices (any unsigned ints below 2^32) -> an INDICES stream (one baseline)."""
    v = np.asarray(indices, dtype=np.int64).ravel()
    delta = np.diff(v, prepend=0)
    if len(delta) and (delta.min() < -(1 << 30) or delta.max() >= 1 << 30):
        raise MeshoptError("INDICES cannot code a jump of 2^30 or more between indices")
    code = ((delta << 1) ^ (delta >> 63)) << 1  # zigzag, then baseline bit 0
    return bytes([INDICES_HEADER]) + _leb128(code) + bytes(4)


def _leb128(values: np.ndarray) -> bytes:
    v = values.astype(np.uint64)
    nbytes = 1 + sum((v >= np.uint64(1 << (7 * k))).astype(np.int64) for k in (1, 2, 3, 4))
    k = np.arange(5, dtype=np.uint64)
    chunks = ((v[:, None] >> (7 * k)) & 0x7F).astype(np.uint8)
    more = k[None, :] < (nbytes[:, None] - 1).astype(np.uint64)
    chunks = np.where(more, chunks | 0x80, chunks)
    keep = k[None, :] < nbytes[:, None].astype(np.uint64)
    return chunks[keep].tobytes()


def decode_indices(stream: bytes, count: int) -> np.ndarray:
    """An INDICES stream -> (count,) uint32 indices (both baselines honoured)."""
    if not stream or stream[0] != INDICES_HEADER:
        raise MeshoptError("not an INDICES stream (header byte 0xd1)")
    body = np.frombuffer(stream, np.uint8, len(stream) - 5, 1) if len(stream) >= 5 else None
    if body is None:
        raise MeshoptError("the INDICES stream is shorter than its tail")
    ends = np.flatnonzero(body < 0x80)
    if len(ends) < count:
        raise MeshoptError(f"the INDICES stream holds {len(ends)} indices, not {count}")
    if count and ends[count - 1] != len(body) - 1:
        raise MeshoptError("the INDICES stream has bytes after its last index")
    if not count:
        return np.zeros(0, np.uint32)
    starts = np.concatenate([[0], ends[:count - 1] + 1])
    index_of = np.repeat(np.arange(count), ends[:count] - starts + 1)
    shift = (7 * (np.arange(len(body)) - starts[index_of])).astype(np.uint64)
    if shift.max() > 28:
        raise MeshoptError("the INDICES stream has an index longer than 5 bytes")
    code = np.zeros(count, np.uint64)
    np.add.at(code, index_of, (body & 0x7F).astype(np.uint64) << shift)
    baseline = (code & 1).astype(bool)
    z = code >> 1
    delta = np.where(z & 1, -((z >> 1).astype(np.int64)) - 1, (z >> 1).astype(np.int64))
    out = np.zeros(count, np.int64)
    for b in (False, True):
        sel = baseline == b
        out[sel] = np.cumsum(delta[sel])
    return (out & 0xFFFFFFFF).astype(np.uint32)
