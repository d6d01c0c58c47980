"""Shows that `mcap_doctor.py` fails on damaged files: small files built here with one defect each, and damaged
copies of a real log (each damage alone: the CRCs that would catch it anyway are recomputed, so the check meant
for it is the one that must fail), and byte flips anywhere in it.

Usage: python3 test_mcap_doctor.py FILE.mcap   (a sound log, e.g. the CI learning's)
Exits 0 when every case came out as expected, 1 with the cases that did not.
"""

from __future__ import annotations

import random
import struct
import sys
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import mcap_doctor as doctor  # noqa: E402 (the path above makes the sibling importable)
from mcap_doctor import (  # noqa: E402
    CHANNEL, CHUNK, CHUNK_INDEX, DATA_END, FOOTER, HEADER, MAGIC, MESSAGE, MESSAGE_INDEX, RECORD_PREFIX, SCHEMA,
    STATISTICS, SUMMARY_OFFSET,
)

# -- a small MCAP writer, for files with a chosen defect ----------------------------------------------------------


def record(opcode: int, content: bytes) -> bytes:
    return struct.pack("<BQ", opcode, len(content)) + content


def string(text: str) -> bytes:
    raw = text.encode()
    return struct.pack("<I", len(raw)) + raw


def schema(ident: int) -> bytes:
    data = b'{"type":"object"}'
    return record(SCHEMA, struct.pack("<H", ident) + string(f"s{ident}") + string("jsonschema")
                  + struct.pack("<I", len(data)) + data)


def channel(ident: int, schema_id: int) -> bytes:
    return record(CHANNEL, struct.pack("<HH", ident, schema_id) + string(f"/t{ident}") + string("json")
                  + struct.pack("<I", 0))


def message(channel_id: int, time: int) -> bytes:
    return record(MESSAGE, struct.pack("<HIQQ", channel_id, 0, time, time) + b"{}")


def build(chunk_records: list[tuple[str, int, int]]) -> bytes:
    """A whole file whose one uncompressed chunk holds `chunk_records` in order: ("schema", id, 0),
    ("channel", id, schema id) or ("message", channel id, log time); everything else is consistent with them."""
    body = b""
    entries: dict[int, list[tuple[int, int]]] = {}
    schemas, channels = {}, {}
    for kind, a, b in chunk_records:
        if kind == "schema":
            schemas[a] = schema(a)
            body += schemas[a]
        elif kind == "channel":
            channels[a] = channel(a, b)
            body += channels[a]
        else:
            entries.setdefault(a, []).append((b, len(body)))
            body += message(a, b)
    times = [b for kind, _, b in chunk_records if kind == "message"]
    out = bytearray(MAGIC + record(HEADER, string("") + string("test")))
    chunk_at = len(out)
    out += record(CHUNK, struct.pack("<QQQI", min(times), max(times), len(body), zlib.crc32(body)) + string("")
                  + struct.pack("<Q", len(body)) + body)
    chunk_length = len(out) - chunk_at
    index_offsets = {}
    index_start = len(out)
    for channel_id, pairs in sorted(entries.items()):
        index_offsets[channel_id] = len(out)
        packed = b"".join(struct.pack("<QQ", t, o) for t, o in pairs)
        out += record(MESSAGE_INDEX, struct.pack("<HI", channel_id, len(packed)) + packed)
    index_length = len(out) - index_start
    out += record(DATA_END, struct.pack("<I", zlib.crc32(out)))
    summary_start = len(out)
    groups = []
    for opcode, records in [(SCHEMA, schemas), (CHANNEL, channels)]:
        groups.append((opcode, len(out)))
        out += b"".join(records[k] for k in sorted(records))
        groups[-1] += (len(out) - groups[-1][1],)
    offsets = b"".join(struct.pack("<HQ", k, v) for k, v in sorted(index_offsets.items()))
    groups.append((CHUNK_INDEX, len(out)))
    out += record(CHUNK_INDEX, struct.pack("<QQQQ", min(times), max(times), chunk_at, chunk_length)
                  + struct.pack("<I", len(offsets)) + offsets + struct.pack("<Q", index_length) + string("")
                  + struct.pack("<QQ", len(body), len(body)))
    groups[-1] += (len(out) - groups[-1][1],)
    counts = b"".join(struct.pack("<HQ", k, len(v)) for k, v in sorted(entries.items()))
    groups.append((STATISTICS, len(out)))
    out += record(STATISTICS, struct.pack("<QHIIIIQQ", len(times), len(schemas), len(channels), 0, 0, 1,
                                          min(times), max(times)) + struct.pack("<I", len(counts)) + counts)
    groups[-1] += (len(out) - groups[-1][1],)
    summary_offset_start = len(out)
    for opcode, start, length in groups:
        out += record(SUMMARY_OFFSET, struct.pack("<BQQ", opcode, start, length))
    # The summary's CRC runs through the Footer's opcode, length and first two fields.
    out += struct.pack("<BQQQ", FOOTER, 20, summary_start, summary_offset_start)
    out += struct.pack("<I", zlib.crc32(bytes(out[summary_start:])))
    return bytes(out + MAGIC)


# -- damaging a real log ------------------------------------------------------------------------------------------


def records_of(data: bytes) -> list[tuple[int, int, int]]:
    """(offset, opcode, content length) of every top-level record."""
    return [(at, op, len(content)) for at, op, content in doctor.lex(data, len(MAGIC), len(data) - len(MAGIC), "")]


def first(data: bytes, opcode: int, nth: int = 0) -> int:
    """Where the content of the nth record of `opcode` starts."""
    return [at for at, op, _ in records_of(data) if op == opcode][nth] + RECORD_PREFIX


def fix_crcs(data: bytearray) -> bytearray:
    """Recomputes the data section's and the summary's CRCs, so that only the damage itself can be found."""
    listed = records_of(bytes(data))
    end = next(at for at, op, _ in listed if op == DATA_END)
    struct.pack_into("<I", data, end + RECORD_PREFIX, zlib.crc32(bytes(data[:end])))
    footer = next(at for at, op, _ in listed if op == FOOTER)
    (summary_start,) = struct.unpack_from("<Q", data, footer + RECORD_PREFIX)
    crc = zlib.crc32(bytes(data[summary_start:footer + RECORD_PREFIX + 16]))
    struct.pack_into("<I", data, footer + RECORD_PREFIX + 16, crc)
    return data


def add_u64(data: bytearray, at: int, amount: int) -> bytearray:
    struct.pack_into("<Q", data, at, struct.unpack_from("<Q", data, at)[0] + amount)
    return data


def damaged_copies(good: bytes):
    """(what was done, the bytes, a phrase the doctor's errors must contain)."""
    yield "the first byte of the magic", b"\x00" + good[1:], "magic"
    yield "the last 1000 bytes cut off", good[:-1000], "magic"
    stats = first(good, STATISTICS)
    yield ("the statistics' message count +1", fix_crcs(add_u64(bytearray(good), stats, 1)),
           "message_count")
    # The first channel count: after 42 bytes of fixed fields, the map's byte length and a channel id.
    yield ("a channel's count in the statistics +1", fix_crcs(add_u64(bytearray(good), stats + 42 + 4 + 2, 1)),
           "messages, the file has")
    yield ("the statistics' end time +1", fix_crcs(add_u64(bytearray(good), stats + 34, 1)), "message_end_time")
    index = first(good, CHUNK_INDEX, 1)
    yield ("a chunk index's end time +1", fix_crcs(add_u64(bytearray(good), index + 8, 1)), "message_end_time")
    yield ("a chunk index's chunk offset +1", fix_crcs(add_u64(bytearray(good), index + 16, 1)), "points at")
    yield ("a chunk index's chunk length +1", fix_crcs(add_u64(bytearray(good), index + 24, 1)), "chunk_length")
    entry = first(good, MESSAGE_INDEX, 2) + 2 + 4
    yield ("a message index entry's log time +1", fix_crcs(add_u64(bytearray(good), entry, 1)), "message index")
    yield ("a message index entry's offset +1", fix_crcs(add_u64(bytearray(good), entry + 8, 1)),
           "no message starts")
    offset = first(good, SUMMARY_OFFSET, 1)
    yield ("a summary offset's group start +1", fix_crcs(add_u64(bytearray(good), offset + 1, 1)),
           "Summary Offset")
    footer = first(good, FOOTER)
    yield "the footer's summary start +1", add_u64(bytearray(good), footer, 1), "summary starts"
    chunk = first(good, CHUNK, 3)
    # Inside the compressed records: past the fixed fields and the compression's name ("zstd").
    flipped = bytearray(good)
    flipped[chunk + 28 + 4 + 4 + 8 + 100] ^= 0x40
    yield "a byte of a chunk's compressed records flipped", flipped, "chunk at offset"
    flipped = bytearray(good)
    flipped[entry + 3] ^= 0x01
    yield "a byte of a message index flipped, CRCs left", flipped, "CRC"


def main(arguments: list[str]) -> int:
    if len(arguments) != 1:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    failures = []

    def expect(what: str, data: bytes, phrase: str | None) -> None:
        result = doctor.examine(data, strict_message_order=True)
        if phrase is None and result.errors:
            failures.append(f"{what}: expected no error, got {result.errors[:3]}")
        elif phrase is not None and not any(phrase in error for error in result.errors):
            failures.append(f"{what}: expected an error about {phrase!r}, got {result.errors[:3] or 'none'}")

    expect("a small sound file", build([("schema", 1, 0), ("channel", 1, 1), ("message", 1, 5),
                                        ("message", 1, 7)]), None)
    expect("a message before its channel", build([("schema", 1, 0), ("message", 1, 5), ("channel", 1, 1)]),
           "not defined before it")
    expect("a channel before its schema", build([("channel", 1, 1), ("schema", 1, 0), ("message", 1, 5)]),
           "not defined before it")
    expect("schema id 0", build([("schema", 0, 0), ("channel", 1, 0), ("message", 1, 5)]), "reserved")
    expect("messages out of log-time order", build([("schema", 1, 0), ("channel", 1, 1), ("message", 1, 7),
                                                    ("message", 1, 5)]), "before the latest")

    good = Path(arguments[0]).read_bytes()
    expect("the log as written", good, None)
    for what, data, phrase in damaged_copies(good):
        expect(what, bytes(data), phrase)
    # Any one byte flipped anywhere is found (by a CRC if by nothing else).
    rng = random.Random(6)
    for _ in range(40):
        at = rng.randrange(len(good))
        flipped = bytearray(good)
        flipped[at] ^= 1 << rng.randrange(8)
        if not doctor.examine(bytes(flipped)).errors:
            failures.append(f"a bit flipped at offset {at} went unnoticed")
    for failure in failures:
        print(f"FAILED: {failure}")
    print(f"test_mcap_doctor: {'ok' if not failures else f'{len(failures)} failures'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
