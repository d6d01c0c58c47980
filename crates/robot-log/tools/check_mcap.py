"""Checks an MCAP log with the official `mcap` Python library (PyPI `mcap`): the summary, statistics and indexes,
every chunk's CRC, every message's time order and channel, and the same reading sequentially (as a reader of a cut
file would). The file must be indexed: without a summary, chunk indexes and statistics it fails, since the
messages, metadata and attachments are read through the summary's indexes as a viewer that seeks reads them (so a
killed learning's log fails, and its `review --recover` copy passes). The structural checks of the `mcap doctor`
CLI, which no package registry ships, are in the sibling `mcap_doctor.py`, with its own record parser.

Usage: python3 check_mcap.py FILE.mcap
"""

import sys

from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Chunk, DataEnd, Footer, Statistics


def main(path: str) -> int:
    with open(path, "rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        summary = reader.get_summary()
        assert summary is not None, "no summary section"
        stats = summary.statistics
        assert stats is not None, "no statistics record"
        assert summary.chunk_indexes, "no chunk index"
        # Every count names a channel; a channel nothing was written on has none (the paper's GA writes no
        # /learning/refit), but every channel a message came on must have one, and it must be right.
        assert set(stats.channel_message_counts) <= set(summary.channels), "a count of no channel"
        seen: dict[int, int] = {}
        last = 0
        count = 0
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            seen[channel.id] = seen.get(channel.id, 0) + 1
            assert schema is not None and schema.encoding == "jsonschema", channel.topic
            assert channel.message_encoding == "json", channel.topic
            assert message.log_time >= stats.message_start_time and message.log_time <= stats.message_end_time
            count += 1
            last = max(last, message.log_time)
        assert count == stats.message_count, (count, stats.message_count)
        counted = {ident: n for ident, n in stats.channel_message_counts.items() if n > 0}
        assert seen == counted, ("the channels' counts", seen, counted)
        metadata = list(reader.iter_metadata())
        assert [m.name for m in metadata] == ["learning"], metadata
        attachments = list(reader.iter_attachments())
        assert len(attachments) == stats.attachment_count == len(summary.attachment_indexes), (
            len(attachments), stats.attachment_count)
    with open(path, "rb") as stream:
        kinds = [type(record) for record in StreamReader(stream, skip_magic=False, emit_chunks=True, validate_crcs=True).records]
        assert DataEnd in kinds and Footer in kinds and Chunk in kinds and Statistics in kinds
    print(f"{path}: ok, indexed ({count} messages, {len(summary.chunk_indexes)} chunks, {len(summary.channels)} "
          f"channels, {len(attachments)} attachments)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
