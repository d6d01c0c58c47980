"""Checks the structure of an MCAP file the way the official `mcap doctor` CLI does, which no package registry
ships here: re-implemented from the MCAP specification (https://mcap.dev/spec) with its own record parser, so that
it does not trust the library that `check_mcap.py` reads the log with.

What it checks:
- the magic at both ends, a Header first, a Data End and a Footer last, and that every record parses (no field
  running past its record, no record past the end of the file);
- every chunk: its compression, its uncompressed size and CRC, that it holds only schemas, channels and messages,
  and that its message start and end times are those of its messages;
- the message indexes after every chunk: each entry points at a message of that channel with that log time, and
  every message of the chunk is indexed once;
- every schema and channel defined before use (a channel's schema before the channel, a message's channel before
  the message), no reserved schema id 0, and no id defined twice with different contents;
- the summary section: its schemas and channels are those of the data section, and every channel (and its schema)
  that an indexed chunk uses is repeated there; the chunk indexes match their chunks (offset, length, start and
  end times, compression, compressed and uncompressed sizes, where the chunk's message indexes are); the metadata
  and attachment indexes match their records; the statistics (message count, each channel's count, the schema,
  channel, chunk, metadata and attachment counts, the first and last log time) match the file;
- the summary offsets: each points at exactly the whole group of records of its opcode, and every group has one;
- the footer's summary start and summary offset start, and the CRCs of the data section, the summary section and
  every attachment where the writer set them;
- messages in log-time order (a warning, or an error with `--strict-message-order`, as in `mcap doctor`).

The file is streamed, record by record, through a bounded buffer: a chunk is held (and decompressed) alone,
and of the chunks examined only what their indexes are checked against is kept, so memory does not grow with the
file's bytes (`BENCHMARKS.md`, "review and the doctor stream").

Usage: python3 mcap_doctor.py [--strict-message-order] FILE.mcap
Exits 0 when the file is sound (warnings are printed), 1 with every error printed when it is not.
"""

from __future__ import annotations

import io
import struct
import sys
import zlib
from dataclasses import dataclass, field

MAGIC = b"\x89MCAP0\r\n"

HEADER, FOOTER, SCHEMA, CHANNEL, MESSAGE, CHUNK = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
MESSAGE_INDEX, CHUNK_INDEX, ATTACHMENT, ATTACHMENT_INDEX = 0x07, 0x08, 0x09, 0x0A
STATISTICS, METADATA, METADATA_INDEX, SUMMARY_OFFSET, DATA_END = 0x0B, 0x0C, 0x0D, 0x0E, 0x0F

NAMES = {
    HEADER: "Header", FOOTER: "Footer", SCHEMA: "Schema", CHANNEL: "Channel", MESSAGE: "Message",
    CHUNK: "Chunk", MESSAGE_INDEX: "Message Index", CHUNK_INDEX: "Chunk Index", ATTACHMENT: "Attachment",
    ATTACHMENT_INDEX: "Attachment Index", STATISTICS: "Statistics", METADATA: "Metadata",
    METADATA_INDEX: "Metadata Index", SUMMARY_OFFSET: "Summary Offset", DATA_END: "Data End",
}

# An opcode byte and a u64 content length open every record.
RECORD_PREFIX = 9
# Records a summary section may hold (besides its Summary Offsets, and the Footer after it).
SUMMARY_RECORDS = {SCHEMA, CHANNEL, CHUNK_INDEX, ATTACHMENT_INDEX, STATISTICS, METADATA_INDEX}
DATA_RECORDS = {SCHEMA, CHANNEL, MESSAGE, CHUNK, MESSAGE_INDEX, ATTACHMENT, METADATA}
# The fields of a chunk that its chunk index is checked against, kept once the chunk has been examined.
CHUNK_INDEXED = ("message_start_time", "message_end_time", "compression", "uncompressed_size")


def name(opcode: int) -> str:
    return NAMES.get(opcode, f"record 0x{opcode:02x}")


class Malformed(Exception):
    """A record whose fields do not fit in it."""


class Fields:
    """Reads a record's fields in order, little-endian, refusing to run past its end."""

    def __init__(self, content: bytes, what: str):
        self.content = content
        self.at = 0
        self.what = what

    def take(self, size: int) -> bytes:
        if size < 0 or self.at + size > len(self.content):
            raise Malformed(f"{self.what}: a field runs past the record's end ({len(self.content)} bytes)")
        start = self.at
        self.at += size
        return self.content[start:self.at]

    def unpack(self, form: str) -> int:
        return struct.unpack(form, self.take(struct.calcsize(form)))[0]

    def u8(self) -> int:
        return self.unpack("<B")

    def u16(self) -> int:
        return self.unpack("<H")

    def u32(self) -> int:
        return self.unpack("<I")

    def u64(self) -> int:
        return self.unpack("<Q")

    def string(self) -> str:
        raw = self.take(self.u32())
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError as error:
            raise Malformed(f"{self.what}: a string is not UTF-8 ({error})") from None

    def bytes32(self) -> bytes:
        return self.take(self.u32())

    def bytes64(self) -> bytes:
        return self.take(self.u64())

    def rest(self) -> bytes:
        return self.take(len(self.content) - self.at)

    def string_map(self) -> dict[str, str]:
        inner = Fields(self.bytes32(), self.what)
        pairs = {}
        while inner.at < len(inner.content):
            key = inner.string()
            pairs[key] = inner.string()
        return pairs

    def id_map(self) -> dict[int, int]:
        inner = Fields(self.bytes32(), self.what)
        pairs = {}
        while inner.at < len(inner.content):
            key = inner.u16()
            pairs[key] = inner.u64()
        return pairs

    def index_entries(self) -> list[tuple[int, int]]:
        inner = Fields(self.bytes32(), self.what)
        entries = []
        while inner.at < len(inner.content):
            entries.append((inner.u64(), inner.u64()))
        return entries

    def left(self) -> int:
        return len(self.content) - self.at


def lex(data: bytes, start: int, end: int, where: str):
    """Yields (offset, opcode, content) for every record in data[start:end]; raises Malformed on a cut record."""
    at = start
    while at < end:
        if at + RECORD_PREFIX > end:
            raise Malformed(f"{where}: {end - at} bytes at offset {at} are too few for a record")
        opcode = data[at]
        (length,) = struct.unpack_from("<Q", data, at + 1)
        content_start = at + RECORD_PREFIX
        if content_start + length > end:
            raise Malformed(
                f"{where}: the {name(opcode)} record at offset {at} says {length} bytes, "
                f"but only {end - content_start} are left"
            )
        yield at, opcode, data[content_start:content_start + length]
        at = content_start + length


class Stream:
    """A seekable file read front to back: its records one at a time, and the CRC of every byte read so far."""

    def __init__(self, stream, length: int):
        self.stream = stream
        self.length = length
        self.crc = 0

    def read_at(self, start: int, size: int) -> bytes:
        """`size` bytes from `start` (fewer at the end of the file), outside the front-to-back reading."""
        self.stream.seek(start)
        return self.stream.read(max(0, size))

    def crc_of(self, start: int, stop: int) -> int:
        """The CRC of the bytes from `start` to `stop`, clamped to the file as a slice would be."""
        start, stop = max(0, start), min(stop, self.length)
        crc = 0
        self.stream.seek(start)
        while start < stop:
            block = self.stream.read(min(1 << 20, stop - start))
            if not block:
                break
            crc = zlib.crc32(block, crc)
            start += len(block)
        return crc

    def lex(self, start: int, end: int, where: str):
        """Yields (offset, opcode, content) for every record from `start` to `end`, as `lex` does for bytes, the
        CRC of the bytes before each record in `self.crc` as it is yielded; raises Malformed on a cut record."""
        self.stream.seek(0)
        self.crc = zlib.crc32(self.stream.read(start))
        at = start
        while at < end:
            if at + RECORD_PREFIX > end:
                raise Malformed(f"{where}: {end - at} bytes at offset {at} are too few for a record")
            head = self.stream.read(RECORD_PREFIX)
            opcode = head[0]
            (length,) = struct.unpack_from("<Q", head, 1)
            content_start = at + RECORD_PREFIX
            if content_start + length > end:
                raise Malformed(
                    f"{where}: the {name(opcode)} record at offset {at} says {length} bytes, "
                    f"but only {end - content_start} are left"
                )
            content = self.stream.read(length)
            yield at, opcode, content
            self.crc = zlib.crc32(content, zlib.crc32(head, self.crc))
            at = content_start + length


def parse(opcode: int, content: bytes, offset: int) -> dict:
    """The fields of a record by their names in the specification (a Message's data is left out)."""
    f = Fields(content, f"{name(opcode)} at offset {offset}")
    if opcode == HEADER:
        record = {"profile": f.string(), "library": f.string()}
    elif opcode == FOOTER:
        record = {"summary_start": f.u64(), "summary_offset_start": f.u64(), "summary_crc": f.u32()}
    elif opcode == SCHEMA:
        record = {"id": f.u16(), "name": f.string(), "encoding": f.string(), "data": f.bytes32()}
    elif opcode == CHANNEL:
        record = {"id": f.u16(), "schema_id": f.u16(), "topic": f.string(), "message_encoding": f.string(),
                  "metadata": f.string_map()}
    elif opcode == MESSAGE:
        record = {"channel_id": f.u16(), "sequence": f.u32(), "log_time": f.u64(), "publish_time": f.u64()}
        f.rest()
    elif opcode == CHUNK:
        record = {"message_start_time": f.u64(), "message_end_time": f.u64(), "uncompressed_size": f.u64(),
                  "uncompressed_crc": f.u32(), "compression": f.string(), "records": f.bytes64()}
    elif opcode == MESSAGE_INDEX:
        record = {"channel_id": f.u16(), "records": f.index_entries()}
    elif opcode == CHUNK_INDEX:
        record = {"message_start_time": f.u64(), "message_end_time": f.u64(), "chunk_start_offset": f.u64(),
                  "chunk_length": f.u64(), "message_index_offsets": f.id_map(), "message_index_length": f.u64(),
                  "compression": f.string(), "compressed_size": f.u64(), "uncompressed_size": f.u64()}
    elif opcode == ATTACHMENT:
        record = {"log_time": f.u64(), "create_time": f.u64(), "name": f.string(), "media_type": f.string(),
                  "data": f.bytes64()}
        record["crc_covers"] = f.at
        record["crc"] = f.u32()
    elif opcode == ATTACHMENT_INDEX:
        record = {"offset": f.u64(), "length": f.u64(), "log_time": f.u64(), "create_time": f.u64(),
                  "data_size": f.u64(), "name": f.string(), "media_type": f.string()}
    elif opcode == STATISTICS:
        record = {"message_count": f.u64(), "schema_count": f.u16(), "channel_count": f.u32(),
                  "attachment_count": f.u32(), "metadata_count": f.u32(), "chunk_count": f.u32(),
                  "message_start_time": f.u64(), "message_end_time": f.u64(),
                  "channel_message_counts": f.id_map()}
    elif opcode == METADATA:
        record = {"name": f.string(), "metadata": f.string_map()}
    elif opcode == METADATA_INDEX:
        record = {"offset": f.u64(), "length": f.u64(), "name": f.string()}
    elif opcode == SUMMARY_OFFSET:
        record = {"group_opcode": f.u8(), "group_start": f.u64(), "group_length": f.u64()}
    elif opcode == DATA_END:
        record = {"data_section_crc": f.u32()}
    else:
        return {}
    # Later versions of the format may append fields to a record: allowed, and ignored here.
    record["extra_bytes"] = f.left()
    return record


@dataclass(slots=True)
class Chunk:
    """What the data section says of one chunk, to compare with its chunk index (its records and message index
    entries only until it has been examined)."""

    offset: int
    length: int
    fields: dict
    channels: set[int] | tuple[int, ...] = field(default_factory=set)
    message_index_offsets: dict[int, int] = field(default_factory=dict)
    message_index_length: int = 0
    message_indexes: dict[int, list[tuple[int, int]]] = field(default_factory=dict)


@dataclass
class Doctor:
    """Examines one file, streamed; `errors` and `warnings` say what it found."""

    data: Stream
    strict_message_order: bool = False
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    schemas: dict[int, dict] = field(default_factory=dict)
    channels: dict[int, dict] = field(default_factory=dict)
    summary_schemas: set[int] = field(default_factory=set)
    summary_channels: set[int] = field(default_factory=set)
    chunks: dict[int, Chunk] = field(default_factory=dict)
    chunk_indexes: dict[int, dict] = field(default_factory=dict)
    # Every record but the data section's chunks (in `chunks`) and message indexes (counted), by offset.
    records_at: dict[int, tuple[int, int]] = field(default_factory=dict)
    message_index_records: int = 0
    # The contents of the metadata and attachment indexes, by offset.
    index_contents: dict[int, bytes] = field(default_factory=dict)
    data_section_crc: int = 0
    metadata_at: dict[int, dict] = field(default_factory=dict)
    attachments_at: dict[int, dict] = field(default_factory=dict)
    message_count: int = 0
    channel_counts: dict[int, int] = field(default_factory=dict)
    first_time: int | None = None
    last_time: int | None = None
    latest_time: int = 0
    statistics: dict | None = None
    in_summary: bool = False

    def error(self, text: str) -> None:
        self.errors.append(text)

    def warn(self, text: str) -> None:
        self.warnings.append(text)

    def examine(self) -> "Doctor":
        try:
            self.examine_file()
        except Malformed as problem:
            self.error(str(problem))
        return self

    # -- the file, record by record ------------------------------------------------------------------------------

    def examine_file(self) -> None:
        data = self.data
        length = data.length
        if length < 2 * len(MAGIC) or data.read_at(0, len(MAGIC)) != MAGIC:
            raise Malformed("the file does not start with the MCAP magic")
        end_magic = data.read_at(length - len(MAGIC), len(MAGIC)) == MAGIC
        if not end_magic:
            self.error("the file does not end with the MCAP magic (it was cut short, or damaged at its end)")
        end = length - len(MAGIC) if end_magic else length
        header = data_end = footer = None
        data_end_at = footer_at = None
        summary_offsets = []
        chunk = None
        messages_outside_chunks = False
        first_summary_record = None
        for offset, opcode, content in data.lex(len(MAGIC), end, "file"):
            if self.in_summary or opcode not in (CHUNK, MESSAGE_INDEX):
                self.records_at[offset] = (opcode, RECORD_PREFIX + len(content))
            else:
                self.message_index_records += opcode == MESSAGE_INDEX
            if opcode in (METADATA_INDEX, ATTACHMENT_INDEX):
                self.index_contents[offset] = content
            if footer is not None:
                self.error(f"a {name(opcode)} record at offset {offset} follows the Footer")
                continue
            if header is None and opcode != HEADER:
                self.error(f"the first record is a {name(opcode)} at offset {offset}, not a Header")
                header = {}
            if opcode != MESSAGE_INDEX and chunk is not None:
                self.examine_chunk(chunk)
                chunk = None
            record = parse(opcode, content, offset)
            if not record and opcode not in NAMES:
                self.warn(f"unknown record opcode 0x{opcode:02x} at offset {offset} (skipped)")
                continue
            if self.in_summary and opcode not in (FOOTER, SUMMARY_OFFSET) and first_summary_record is None:
                first_summary_record = offset
            if self.in_summary and opcode not in SUMMARY_RECORDS | {SUMMARY_OFFSET, FOOTER}:
                self.error(f"a {name(opcode)} record at offset {offset} is in the summary section")
            if not self.in_summary and opcode not in DATA_RECORDS | {HEADER, DATA_END, FOOTER}:
                self.error(f"a {name(opcode)} record at offset {offset} is in the data section")
            if summary_offsets and opcode not in (SUMMARY_OFFSET, FOOTER):
                self.error(f"a {name(opcode)} record at offset {offset} follows the Summary Offsets")
            if opcode == HEADER:
                if header:
                    self.error(f"a second Header at offset {offset}")
                header = record
                if not record["library"]:
                    self.warn("the Header's library is empty: name the software that wrote the file")
                if record["profile"] not in ("", "ros1", "ros2"):
                    self.warn(f"the Header's profile {record['profile']!r} is not a well-known profile")
            elif opcode == SCHEMA:
                self.examine_schema(record, offset)
            elif opcode == CHANNEL:
                self.examine_channel(record, offset)
            elif opcode == MESSAGE:
                messages_outside_chunks = True
                self.examine_message(record, f"the message at offset {offset}")
            elif opcode == CHUNK:
                chunk = Chunk(offset, RECORD_PREFIX + len(content), record)
                self.chunks[offset] = chunk
            elif opcode == MESSAGE_INDEX:
                if chunk is None:
                    self.error(f"the Message Index at offset {offset} follows no chunk")
                    continue
                channel = record["channel_id"]
                if channel in chunk.message_indexes:
                    self.error(f"the chunk at offset {chunk.offset} has two message indexes for channel {channel}")
                chunk.message_indexes[channel] = record["records"]
                chunk.message_index_offsets[channel] = offset
                chunk.message_index_length += RECORD_PREFIX + len(content)
            elif opcode == ATTACHMENT:
                crc = zlib.crc32(content[:record["crc_covers"]])
                if record["crc"] != 0 and record["crc"] != crc:
                    self.error(f"the attachment at offset {offset} has CRC {record['crc']:#x}, its data {crc:#x}")
                record["data_size"] = len(record.pop("data"))
                self.attachments_at[offset] = record
            elif opcode == METADATA:
                self.metadata_at[offset] = record
            elif opcode == DATA_END:
                if data_end is not None:
                    self.error(f"a second Data End at offset {offset}")
                data_end, data_end_at = record, offset
                self.data_section_crc = data.crc
                self.in_summary = True
            elif opcode == CHUNK_INDEX:
                start = record["chunk_start_offset"]
                if start in self.chunk_indexes:
                    self.error(f"two chunk indexes for the chunk at offset {start}")
                self.chunk_indexes[start] = record
            elif opcode == STATISTICS:
                if any(op == STATISTICS for at, (op, _) in self.records_at.items() if at < offset):
                    self.error("the file has more than one Statistics record")
                self.statistics = record
            elif opcode == SUMMARY_OFFSET:
                summary_offsets.append((offset, record))
            elif opcode == FOOTER:
                footer, footer_at = record, offset
            if opcode in (CHUNK_INDEX, MESSAGE_INDEX) and messages_outside_chunks:
                self.warn("messages outside chunks: indexed readers will miss them")
                messages_outside_chunks = False
        if chunk is not None:
            self.examine_chunk(chunk)
        if data_end is None:
            self.error("the file has no Data End record")
        if footer is None:
            self.error("the file has no Footer record")
            return
        if footer_at + self.records_at[footer_at][1] != end:
            self.error("bytes follow the Footer before the closing magic")
        self.check_crcs(data_end, data_end_at, footer, footer_at, first_summary_record)
        self.check_footer(footer, first_summary_record, summary_offsets)
        self.check_summary_offsets(summary_offsets, data_end_at, footer_at)
        self.check_chunk_indexes()
        self.check_other_indexes()
        self.check_statistics()

    def examine_schema(self, schema: dict, offset: int) -> None:
        ident = schema["id"]
        if ident == 0:
            self.error(f"the schema at offset {offset} has id 0, which is reserved")
        if not schema["encoding"] and schema["data"]:
            self.error(f"schema {ident} has data but no encoding")
        earlier = self.schemas.get(ident)
        if earlier is not None and {k: earlier[k] for k in ("name", "encoding", "data")} != {
            k: schema[k] for k in ("name", "encoding", "data")
        }:
            self.error(f"schema {ident} is defined twice with different contents (again at offset {offset})")
        if self.in_summary:
            if earlier is None:
                self.error(f"schema {ident} of the summary section is not in the data section")
            self.summary_schemas.add(ident)
        elif earlier is None:
            self.schemas[ident] = schema

    def examine_channel(self, channel: dict, offset: int) -> None:
        ident = channel["id"]
        keys = ("schema_id", "topic", "message_encoding", "metadata")
        earlier = self.channels.get(ident)
        if earlier is not None and {k: earlier[k] for k in keys} != {k: channel[k] for k in keys}:
            self.error(f"channel {ident} is defined twice with different contents (again at offset {offset})")
        if channel["schema_id"] != 0 and channel["schema_id"] not in self.schemas:
            self.error(
                f"channel {ident} ({channel['topic']!r}) uses schema {channel['schema_id']}, "
                "which is not defined before it"
            )
        if self.in_summary:
            if earlier is None:
                self.error(f"channel {ident} of the summary section is not in the data section")
            self.summary_channels.add(ident)
        elif earlier is None:
            self.channels[ident] = channel

    def examine_message(self, message: dict, where: str) -> None:
        channel = message["channel_id"]
        if channel not in self.channels:
            self.error(f"{where} is on channel {channel}, which is not defined before it")
        time = message["log_time"]
        if time < self.latest_time:
            topic = self.channels.get(channel, {}).get("topic", f"channel {channel}")
            text = f"{where} on {topic!r} has log time {time}, before the latest one so far, {self.latest_time}"
            (self.error if self.strict_message_order else self.warn)(text)
        self.latest_time = max(self.latest_time, time)
        self.first_time = time if self.first_time is None else min(self.first_time, time)
        self.last_time = time if self.last_time is None else max(self.last_time, time)
        self.message_count += 1
        self.channel_counts[channel] = self.channel_counts.get(channel, 0) + 1

    def examine_chunk(self, chunk: Chunk) -> None:
        try:
            self.examine_chunk_records(chunk)
        finally:
            # What the chunk index is checked against stays; the records and the message index entries go.
            fields = chunk.fields
            chunk.fields = {key: fields[key] for key in CHUNK_INDEXED}
            chunk.fields["compressed_size"] = len(fields["records"])
            chunk.channels = tuple(sorted(chunk.channels))
            chunk.message_indexes = {}

    def examine_chunk_records(self, chunk: Chunk) -> None:
        fields = chunk.fields
        where = f"the chunk at offset {chunk.offset}"
        compression = fields["compression"]
        try:
            if compression == "":
                records = fields["records"]
            elif compression == "zstd":
                import zstandard

                records = zstandard.ZstdDecompressor().decompress(
                    fields["records"], max_output_size=fields["uncompressed_size"]
                )
            elif compression == "lz4":
                import lz4.frame

                records = lz4.frame.decompress(fields["records"])
            else:
                self.error(f"{where} uses compression {compression!r}, which the specification does not define")
                return
        except Exception as failure:  # the decompressors raise their own error types
            self.error(f"{where} does not decompress ({compression}): {failure}")
            return
        if len(records) != fields["uncompressed_size"]:
            self.error(f"{where} decompresses to {len(records)} bytes, its uncompressed size says "
                       f"{fields['uncompressed_size']}")
            return
        crc = zlib.crc32(records)
        if fields["uncompressed_crc"] != 0 and crc != fields["uncompressed_crc"]:
            self.error(f"{where} has CRC {fields['uncompressed_crc']:#x}, its records {crc:#x}")
            return
        messages = {}
        try:
            for offset, opcode, content in lex(records, 0, len(records), where):
                record = parse(opcode, content, offset)
                if opcode == SCHEMA:
                    self.examine_schema(record, chunk.offset)
                elif opcode == CHANNEL:
                    self.examine_channel(record, chunk.offset)
                elif opcode == MESSAGE:
                    self.examine_message(record, f"the message at offset {offset} of {where}")
                    messages[offset] = (record["channel_id"], record["log_time"])
                    chunk.channels.add(record["channel_id"])
                else:
                    self.error(f"{where} holds a {name(opcode)} record, which a chunk may not")
        except Malformed as problem:
            self.error(str(problem))
            return
        if messages:
            times = [time for _, time in messages.values()]
            if min(times) != fields["message_start_time"]:
                self.error(f"{where} says its messages start at {fields['message_start_time']}, "
                           f"the earliest is at {min(times)}")
            if max(times) != fields["message_end_time"]:
                self.error(f"{where} says its messages end at {fields['message_end_time']}, "
                           f"the latest is at {max(times)}")
        indexed = set()
        for channel, entries in chunk.message_indexes.items():
            for time, offset in entries:
                found = messages.get(offset)
                if found is None:
                    self.error(f"the message index of channel {channel} after {where} points at offset {offset}, "
                               "where no message starts")
                elif found != (channel, time):
                    self.error(f"the message index of channel {channel} after {where} says offset {offset} is "
                               f"at {time}, but that message is on channel {found[0]} at {found[1]}")
                elif offset in indexed:
                    self.error(f"the message at offset {offset} of {where} is indexed twice")
                indexed.add(offset)
        for offset, (channel, time) in sorted(messages.items()):
            if offset not in indexed:
                self.error(f"the message at offset {offset} of {where} (channel {channel}, log time {time}) "
                           "is in no message index")

    # -- the summary ---------------------------------------------------------------------------------------------

    def check_crcs(self, data_end, data_end_at, footer, footer_at, first_summary_record) -> None:
        if data_end is not None and data_end["data_section_crc"] != 0:
            crc = self.data_section_crc
            if crc != data_end["data_section_crc"]:
                self.error(f"the data section's CRC is {data_end['data_section_crc']:#x} in the Data End, "
                           f"{crc:#x} in the file")
        if footer["summary_crc"] != 0 and footer["summary_start"] != 0:
            # From the summary's start through the Footer's summary offset start.
            crc = self.data.crc_of(footer["summary_start"], footer_at + RECORD_PREFIX + 16)
            if crc != footer["summary_crc"]:
                self.error(f"the summary section's CRC is {footer['summary_crc']:#x} in the Footer, "
                           f"{crc:#x} in the file")

    def check_footer(self, footer, first_summary_record, summary_offsets) -> None:
        expected = first_summary_record or (summary_offsets[0][0] if summary_offsets else 0)
        if footer["summary_start"] != expected:
            self.error(f"the Footer says the summary starts at {footer['summary_start']}, it starts at {expected}")
        expected = summary_offsets[0][0] if summary_offsets else 0
        if footer["summary_offset_start"] != expected:
            self.error(f"the Footer says the summary offsets start at {footer['summary_offset_start']}, "
                       f"they start at {expected}")

    def check_summary_offsets(self, summary_offsets, data_end_at, footer_at) -> None:
        groups: dict[int, list[int]] = {}
        for offset, (opcode, length) in sorted(self.records_at.items()):
            if data_end_at is not None and data_end_at < offset < footer_at and opcode != SUMMARY_OFFSET:
                groups.setdefault(opcode, []).append(offset)
        seen = set()
        for at, record in summary_offsets:
            opcode, start, length = record["group_opcode"], record["group_start"], record["group_length"]
            where = f"the Summary Offset at {at} ({name(opcode)} group at {start}, {length} bytes)"
            if opcode in seen:
                self.error(f"{where}: a second offset for that group")
            seen.add(opcode)
            members = groups.get(opcode)
            if not members:
                self.error(f"{where}: the summary has no {name(opcode)} records")
                continue
            first, last = members[0], members[-1]
            group_end = last + self.records_at[last][1]
            contiguous = all(
                self.records_at[a][0] == opcode
                for a in self.records_at if first <= a < group_end
            )
            if start != first or start + length != group_end or not contiguous:
                self.error(f"{where}: the group is at {first}, {group_end - first} bytes"
                           + ("" if contiguous else ", with other records in between"))
        if summary_offsets:
            for opcode in groups:
                if opcode not in seen:
                    self.error(f"the summary's {name(opcode)} records have no Summary Offset")

    def check_chunk_indexes(self) -> None:
        for start, index in sorted(self.chunk_indexes.items()):
            where = f"the chunk index of offset {start}"
            chunk = self.chunks.get(start)
            if chunk is None:
                found = self.records_at.get(start)
                self.error(f"{where} points at " + (f"a {name(found[0])} record" if found else "no record start"))
                continue
            fields = chunk.fields
            for key, actual in [
                ("chunk_length", chunk.length),
                ("message_start_time", fields["message_start_time"]),
                ("message_end_time", fields["message_end_time"]),
                ("compression", fields["compression"]),
                ("compressed_size", fields["compressed_size"]),
                ("uncompressed_size", fields["uncompressed_size"]),
                ("message_index_offsets", chunk.message_index_offsets),
                ("message_index_length", chunk.message_index_length),
            ]:
                if index[key] != actual:
                    self.error(f"{where} has {key} {index[key]!r}, the chunk {actual!r}")
            for channel in sorted(chunk.channels):
                if channel not in self.summary_channels:
                    self.error(f"the indexed chunk at offset {start} uses channel {channel}, "
                               "which the summary section does not repeat")
                schema = self.channels.get(channel, {}).get("schema_id", 0)
                if schema != 0 and schema not in self.summary_schemas:
                    self.error(f"the indexed chunk at offset {start} uses schema {schema}, "
                               "which the summary section does not repeat")
        if self.chunk_indexes:
            for start in sorted(set(self.chunks) - set(self.chunk_indexes)):
                self.error(f"the chunk at offset {start} has no chunk index")
        elif self.chunks:
            self.warn("the summary has no chunk indexes: readers must scan the whole file")

    def check_other_indexes(self) -> None:
        for at, (opcode, length) in sorted(self.records_at.items()):
            if opcode not in (METADATA_INDEX, ATTACHMENT_INDEX):
                continue
            content = self.index_contents.get(at)
            if content is None:
                continue
            index = parse(opcode, content, at)
            target = self.records_at.get(index["offset"])
            kind = METADATA if opcode == METADATA_INDEX else ATTACHMENT
            where = f"the {name(opcode)} at {at}"
            if target is None or target[0] != kind:
                self.error(f"{where} points at offset {index['offset']}, where there is no {name(kind)}")
                continue
            if index["length"] != target[1]:
                self.error(f"{where} says length {index['length']}, the record is {target[1]} bytes")
            record = (self.metadata_at if kind == METADATA else self.attachments_at)[index["offset"]]
            keys = ["name"] if kind == METADATA else ["name", "media_type", "log_time", "create_time"]
            for key in keys:
                if index[key] != record[key]:
                    self.error(f"{where} says {key} {index[key]!r}, the record {record[key]!r}")
            if kind == ATTACHMENT and index["data_size"] != record["data_size"]:
                self.error(f"{where} says data size {index['data_size']}, the attachment {record['data_size']}")

    def check_statistics(self) -> None:
        stats = self.statistics
        if stats is None:
            self.warn("the summary has no Statistics record")
            return
        actual = {
            "message_count": self.message_count,
            "schema_count": len(self.schemas),
            "channel_count": len(self.channels),
            "attachment_count": len(self.attachments_at),
            "metadata_count": len(self.metadata_at),
            "chunk_count": len(self.chunks),
        }
        if self.message_count:
            actual["message_start_time"] = self.first_time
            actual["message_end_time"] = self.last_time
        for key, value in actual.items():
            if stats[key] != value:
                self.error(f"the Statistics say {key} {stats[key]}, the file has {value}")
        counts = stats["channel_message_counts"]
        for channel in sorted(set(counts) | set(self.channel_counts)):
            said, found = counts.get(channel, 0), self.channel_counts.get(channel, 0)
            if said != found:
                self.error(f"the Statistics say channel {channel} has {said} messages, the file has {found}")


def examine(data: bytes, strict_message_order: bool = False) -> Doctor:
    """Examines the bytes of an MCAP file held in memory."""
    return examine_stream(io.BytesIO(data), len(data), strict_message_order)


def examine_stream(stream, length: int, strict_message_order: bool = False) -> Doctor:
    """Examines an MCAP file of `length` bytes, streamed out of the seekable binary `stream`."""
    return Doctor(Stream(stream, length), strict_message_order).examine()


def main(arguments: list[str]) -> int:
    strict = "--strict-message-order" in arguments
    paths = [a for a in arguments if a != "--strict-message-order"]
    if len(paths) != 1 or paths[0].startswith("-"):
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    with open(paths[0], "rb", buffering=1 << 20) as stream:
        stream.seek(0, io.SEEK_END)
        doctor = examine_stream(stream, stream.tell(), strict)
    for warning in doctor.warnings:
        print(f"{paths[0]}: warning: {warning}")
    for error in doctor.errors:
        print(f"{paths[0]}: error: {error}")
    if doctor.errors:
        print(f"{paths[0]}: {len(doctor.errors)} errors")
        return 1
    print(f"{paths[0]}: doctor ok ({doctor.message_count} messages, {len(doctor.chunks)} chunks, "
          f"{len(doctor.channels)} channels, {len(doctor.warnings)} warnings)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
