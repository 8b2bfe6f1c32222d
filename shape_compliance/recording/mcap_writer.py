"""A chunked MCAP writer that takes messages in batches.

The ``mcap`` library's ``Writer`` builds a ``Message`` object and makes a dozen calls per
message; a recorder at a few thousand messages per second spends more on that than on anything
else it does. This writer packs each message's record with one precompiled ``struct`` and keeps
the chunk's message index in an ``array``, so a batch costs little more than its loop. Every
other record (header, schemas, channels, chunks, metadata, the summary and the footer) is
written with the library's record classes, so the file is what ``mcap.writer.Writer`` writes:
chunked, indexed, with statistics, summary offsets and a summary CRC. Schema and channel
records go to the data section at once, outside any chunk, so a file cut off after them still
says how to read every chunk that follows.
"""

from array import array
import struct
import sys
from typing import BinaryIO, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple
import zlib

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (Channel, Chunk, ChunkIndex, DataEnd, Footer, Header, Metadata,
                          MetadataIndex, Schema, Statistics, SummaryOffset)

__all__ = ['COMPRESSIONS', 'McapWriter', 'MESSAGE_RECORD_OVERHEAD', 'MessageRecord']

MAGIC = b'\x89MCAP0\r\n'
# Opcode, record length, channel id, sequence, log time, publish time.
_MESSAGE_HEADER = struct.Struct('<BQHIQQ')
#: Bytes a message's record takes besides its data.
MESSAGE_RECORD_OVERHEAD = _MESSAGE_HEADER.size
_MESSAGE_FIELDS = MESSAGE_RECORD_OVERHEAD - 9  # what the record length counts besides data
_OPCODE_MESSAGE = int(Opcode.MESSAGE)
_MESSAGE_INDEX_HEADER = struct.Struct('<BQHI')
_FOOTER_HEAD = struct.Struct('<BQQQ')
_BIG_ENDIAN = sys.byteorder == 'big'
if array('Q').itemsize != 8:  # pragma: no cover - 8 on every platform CPython supports
    raise ImportError('array typecode Q is not 64-bit here; the message index needs it')

#: (channel id, log time [ns], publish time [ns], serialized data), as :meth:`add_messages`
#: takes them.
MessageRecord = Tuple[int, int, int, bytes]


def _compressor(name: str):
    if name == 'zstd':
        import zstandard
        return zstandard.ZstdCompressor().compress
    if name == 'lz4':
        import lz4.frame
        return lz4.frame.compress
    return None


#: Chunk compressions this writer knows.
COMPRESSIONS = ('', 'zstd', 'lz4')


class McapWriter:
    """Writes an MCAP file to a binary stream; messages go into chunks, in batches.

    Not thread-safe: one thread at a time. A chunk is closed only by :meth:`flush` (and
    :meth:`finish`); the caller decides when, from :attr:`chunk_bytes` or the chunk's age.

    :param stream: where the file goes, positioned at its start
    :param compression: ``''``, ``'zstd'`` or ``'lz4'``
    :raises ValueError: on another compression
    :raises ImportError: if the compression's module is not installed
    """

    def __init__(self, stream: BinaryIO, compression: str = '') -> None:
        if compression not in COMPRESSIONS:
            raise ValueError(f'unknown compression {compression!r} (use one of {COMPRESSIONS})')
        self._stream = stream
        self._compression = compression
        self._compress = _compressor(compression)
        self._schemas: Dict[int, Schema] = {}
        self._channels: Dict[int, Channel] = {}
        self._metadata_indexes: List[MetadataIndex] = []
        self._chunk_indexes: List[ChunkIndex] = []
        self._counts: Dict[int, int] = {}  # messages per channel in closed chunks
        self._message_count = 0  # in closed chunks
        self._start = 0
        self._end = 0
        # The open chunk: its records, their length, first and last log times, and per
        # channel the flat (log time, offset) pairs of its message index.
        self._parts: List[bytes] = []
        self._chunk_bytes = 0
        self._chunk_start = 0
        self._chunk_end = 0
        self._index: Dict[int, array] = {}

    @property
    def chunk_bytes(self) -> int:
        """Return the uncompressed size of the open chunk [bytes]; 0 when none is open."""
        return self._chunk_bytes

    @property
    def message_count(self) -> int:
        """Return the number of messages added, the open chunk's included."""
        return self._message_count + sum(len(i) for i in self._index.values()) // 2

    def channel_message_counts(self) -> Dict[int, int]:
        """Return the number of messages added per channel id, the open chunk's included.

        :return: mapping of channel id to count (channels without messages left out)
        """
        counts = dict(self._counts)
        for channel_id, index in self._index.items():
            counts[channel_id] = counts.get(channel_id, 0) + len(index) // 2
        return counts

    def time_range(self) -> Tuple[int, int]:
        """Return the earliest and the latest log time added [ns]; (0, 0) before any message.

        :return: (start, end)
        """
        if self._chunk_bytes == 0:
            return self._start, self._end
        if self._message_count == 0:
            return self._chunk_start, self._chunk_end
        return min(self._start, self._chunk_start), max(self._end, self._chunk_end)

    def _write(self, record) -> None:
        builder = RecordBuilder()
        record.write(builder)
        self._stream.write(builder.end())

    def start(self, profile: str, library: str) -> None:
        """Write the magic and the header record.

        :param profile: the MCAP profile, e.g. ``ros2``
        :param library: who wrote the file
        """
        self._stream.write(MAGIC)
        self._write(Header(profile=profile, library=library))

    def register_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Write a schema record.

        :param name: the schema's name (a type name)
        :param encoding: e.g. ``ros2msg``; empty for none
        :param data: the schema text
        :return: the schema id, from 1
        """
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas[schema.id] = schema
        self._write(schema)
        return schema.id

    def register_channel(self, topic: str, message_encoding: str, schema_id: int,
                         metadata: Mapping[str, str]) -> int:
        """Write a channel record.

        :param topic: the channel's topic
        :param message_encoding: e.g. ``cdr``
        :param schema_id: a registered schema's id (0: none)
        :param metadata: string pairs stored with the channel
        :return: the channel id, from 1
        """
        channel = Channel(id=len(self._channels) + 1, topic=topic,
                          message_encoding=message_encoding, schema_id=schema_id,
                          metadata=dict(metadata))
        self._channels[channel.id] = channel
        self._write(channel)
        return channel.id

    def add_messages(self, messages: Sequence[MessageRecord], start: int = 0,
                     chunk_limit: Optional[int] = None) -> int:
        """Append messages to the open chunk (opening one if none is), sequence number 0.

        :param messages: (channel id, log time, publish time, data) of each, in order
        :param start: index of the first message to take
        :param chunk_limit: stop once the chunk holds at least this many bytes, so the caller
            can close it; None takes them all
        :return: index of the first message not taken (``len(messages)`` when all were)
        :raises KeyError: on a channel id that was not registered; the messages before it
            are in the chunk
        :raises struct.error: on a time or channel id out of range (the same holds)
        """
        pack = _MESSAGE_HEADER.pack
        append = self._parts.append
        index = self._index
        offset = self._chunk_bytes
        first, last = (self._chunk_start, self._chunk_end) if offset else (None, 0)
        limit = chunk_limit if chunk_limit is not None and chunk_limit > 0 else -1
        position = start
        count = len(messages)
        unknown = None
        try:
            while position < count:
                channel_id, log_time, publish_time, data = messages[position]
                entries = index.get(channel_id)
                if entries is None:
                    # The first message of a channel in this chunk: the only place to check it.
                    if channel_id not in self._channels:
                        unknown = channel_id
                        break
                    entries = index[channel_id] = array('Q')
                size = len(data)
                # Packed first: a time that does not fit raises before anything is added.
                header = pack(_OPCODE_MESSAGE, _MESSAGE_FIELDS + size, channel_id, 0, log_time,
                              publish_time)
                position += 1
                entries.append(log_time)
                entries.append(offset)
                append(header)
                append(data)
                offset += MESSAGE_RECORD_OVERHEAD + size
                if first is None or log_time < first:
                    first = log_time
                if log_time > last:
                    last = log_time
                if offset >= limit > 0:
                    break
        finally:
            # Also on an error: the chunk holds exactly the messages before it.
            if first is not None:
                self._chunk_start, self._chunk_end = first, last
            self._chunk_bytes = offset
        if unknown is not None:
            raise KeyError(f'channel {unknown} was not registered')
        return position

    def add_message(self, channel_id: int, log_time: int, data: bytes, publish_time: int,
                    sequence: int = 0) -> None:
        """Append one message to the open chunk.

        :param channel_id: a registered channel's id
        :param log_time: receive time [ns]
        :param data: the serialized message
        :param publish_time: publish time [ns]
        :param sequence: the publisher's sequence number, stored as it is
        :raises KeyError: on a channel id that was not registered
        """
        self.add_messages(((channel_id, log_time, publish_time, data),))
        if sequence:
            # Rare (a recovered bag keeps its numbers): patch the record just packed.
            header = self._parts[-2]
            self._parts[-2] = header[:11] + struct.pack('<I', sequence) + header[15:]

    def _close_chunk(self) -> None:
        if self._chunk_bytes == 0:
            return
        data = b''.join(self._parts)
        compressed = self._compress(data) if self._compress is not None else data
        chunk = Chunk(compression=self._compression, data=compressed,
                      message_start_time=self._chunk_start, message_end_time=self._chunk_end,
                      uncompressed_crc=zlib.crc32(data), uncompressed_size=len(data))
        builder = RecordBuilder()
        chunk.write(builder)
        chunk_record = builder.end()
        chunk_offset = self._stream.tell()
        # Message indexes follow their chunk, as the mcap library writes them.
        index_offsets = {}
        index_records = []
        position = chunk_offset + len(chunk_record)
        for channel_id, entries in self._index.items():
            if _BIG_ENDIAN:  # MCAP is little-endian
                entries = array('Q', entries)
                entries.byteswap()
            body = entries.tobytes()
            record = _MESSAGE_INDEX_HEADER.pack(int(Opcode.MESSAGE_INDEX), 2 + 4 + len(body),
                                                channel_id, len(body)) + body
            index_offsets[channel_id] = position
            index_records.append(record)
            position += len(record)
            self._counts[channel_id] = self._counts.get(channel_id, 0) + len(entries) // 2
            self._message_count += len(entries) // 2
        self._stream.write(chunk_record)
        self._stream.write(b''.join(index_records))
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._chunk_start, message_end_time=self._chunk_end,
            chunk_start_offset=chunk_offset, chunk_length=len(chunk_record),
            message_index_offsets=index_offsets,
            message_index_length=position - chunk_offset - len(chunk_record),
            compression=self._compression, compressed_size=len(compressed),
            uncompressed_size=len(data)))
        if len(self._chunk_indexes) == 1:
            self._start, self._end = self._chunk_start, self._chunk_end
        else:
            self._start = min(self._start, self._chunk_start)
            self._end = max(self._end, self._chunk_end)
        self._parts = []
        self._index = {}
        self._chunk_bytes = 0

    def flush(self) -> None:
        """Close the open chunk, if any, and flush the stream (no fsync)."""
        self._close_chunk()
        self._stream.flush()

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write a metadata record (outside any chunk) and remember it for the summary.

        :param name: the record's name
        :param data: string pairs
        """
        builder = RecordBuilder()
        Metadata(name=name, metadata=dict(data)).write(builder)
        record = builder.end()
        self._metadata_indexes.append(
            MetadataIndex(offset=self._stream.tell(), length=len(record), name=name))
        self._stream.write(record)

    def finish(self) -> None:
        """Close the open chunk and write the data end, the summary and the footer.

        The stream is flushed, not closed.
        """
        self._close_chunk()
        self._write(DataEnd(data_section_crc=0))
        summary_start = self._stream.tell()
        builder = RecordBuilder()
        offsets: List[SummaryOffset] = []

        def group(opcode: Opcode, records: Iterable) -> None:
            begin = builder.count
            for record in records:
                record.write(builder)
            if builder.count > begin:
                offsets.append(SummaryOffset(group_opcode=opcode,
                                             group_start=summary_start + begin,
                                             group_length=builder.count - begin))

        start, end = self.time_range()
        statistics = Statistics(
            message_count=self._message_count, schema_count=len(self._schemas),
            channel_count=len(self._channels), attachment_count=0,
            metadata_count=len(self._metadata_indexes), chunk_count=len(self._chunk_indexes),
            message_start_time=start, message_end_time=end,
            channel_message_counts=dict(self._counts))
        group(Opcode.SCHEMA, self._schemas.values())
        group(Opcode.CHANNEL, self._channels.values())
        group(Opcode.STATISTICS, [statistics])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        summary_offset_start = summary_start + builder.count
        for offset in offsets:
            offset.write(builder)
        summary = builder.end()
        crc = zlib.crc32(_FOOTER_HEAD.pack(int(Opcode.FOOTER), 8 + 8 + 4, summary_start,
                                           summary_offset_start), zlib.crc32(summary))
        self._stream.write(summary)
        self._write(Footer(summary_start=summary_start,
                           summary_offset_start=summary_offset_start, summary_crc=crc))
        self._stream.write(MAGIC)
        self._stream.flush()
