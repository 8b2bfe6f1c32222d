"""Read rosbag2 MCAP bags: deserialized messages, or one topic's fields as numpy arrays.

A finished file is read through the ``mcap`` library's indexed reader. A file whose writer died
(no summary, no footer, maybe a half-written last chunk) is read record by record from the start
instead, stopping at the first incomplete or corrupt record, so everything that reached the disk
whole is still readable.
"""

from dataclasses import dataclass
import importlib
from io import BytesIO
import os
from pathlib import Path
import struct
from typing import (Any, Callable, Dict, Iterable, Iterator, List, Optional, Sequence, Tuple,
                    Union)

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Header, McapRecord, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
import numpy as np
import yaml

__all__ = [
    'RawMessage',
    'bag_files',
    'get_message_type',
    'is_finished_mcap',
    'iter_complete_records',
    'read_bag',
    'read_raw_messages',
    'topic_arrays',
]

MCAP_MAGIC = b'\x89MCAP0\r\n'
_RECORD_HEADER = struct.Struct('<BQ')
# Footer: opcode, length, summary_start, summary_offset_start, summary_crc; then the magic.
_FOOTER_TAIL_SIZE = 9 + 8 + 8 + 4 + len(MCAP_MAGIC)

PathLike = Union[str, 'os.PathLike[str]']


@dataclass(frozen=True)
class RawMessage:
    """One message as stored: topic, type, CDR bytes and times.

    :param topic: topic name
    :param type_name: message type, ``pkg/msg/Type``
    :param data: the serialized message (CDR, as received)
    :param log_time_ns: receive time [ns]
    :param publish_time_ns: publish time [ns] as recorded
    :param sequence: sequence number as recorded
    """

    topic: str
    type_name: str
    data: bytes
    log_time_ns: int
    publish_time_ns: int
    sequence: int


def get_message_type(type_name: str) -> type:
    """Return the Python class of a message type.

    Uses ``rosidl_runtime_py.utilities.get_message`` when installed, else imports
    ``pkg.msg`` directly (the same lookup, for environments without rosidl_runtime_py).

    :param type_name: ``pkg/msg/Type`` or ``pkg/Type``
    :return: the message class
    :raises ValueError: if the type name is malformed or the type is not installed
    """
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        get_message = None
    if get_message is not None:
        return get_message(type_name)
    parts = type_name.split('/')
    if len(parts) == 2:
        parts.insert(1, 'msg')
    if len(parts) != 3 or not all(parts):
        raise ValueError(f'invalid message type name: {type_name!r}')
    package, namespace, name = parts
    try:
        module = importlib.import_module(f'{package}.{namespace}')
        return getattr(module, name)
    except (ImportError, AttributeError):
        raise ValueError(f'message type {type_name!r} is not installed') from None


def bag_files(path: PathLike) -> List[Path]:
    """Return the MCAP storage files of a bag.

    :param path: a bag directory (its ``metadata.yaml`` lists the files; without one, every
        ``*.mcap`` in it, sorted) or a single ``.mcap`` file
    :return: existing storage file paths, in recording order
    :raises FileNotFoundError: if the path holds no MCAP file
    """
    path = Path(path)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise FileNotFoundError(f'no bag at {path}')
    files: List[Path] = []
    metadata = path / 'metadata.yaml'
    if metadata.is_file():
        try:
            with open(metadata, encoding='utf-8') as stream:
                info = yaml.safe_load(stream)['rosbag2_bagfile_information']
            files = [path / name for name in info.get('relative_file_paths') or []]
            files = [f for f in files if f.is_file()]
        except (yaml.YAMLError, KeyError, TypeError):
            files = []
    if not files:
        files = sorted(p for p in path.glob('*.mcap') if p.is_file())
    if not files:
        raise FileNotFoundError(f'no MCAP file in bag directory {path}')
    return files


def is_finished_mcap(path: PathLike) -> bool:
    """Tell whether an MCAP file was closed properly (footer and closing magic present).

    :param path: MCAP file
    :return: True if the file ends in a footer and the magic
    """
    with open(path, 'rb') as stream:
        size = os.fstat(stream.fileno()).st_size
        if size < len(MCAP_MAGIC) + _FOOTER_TAIL_SIZE:
            return False
        if stream.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            return False
        stream.seek(size - _FOOTER_TAIL_SIZE)
        tail = stream.read(_FOOTER_TAIL_SIZE)
    opcode, length = _RECORD_HEADER.unpack_from(tail)
    return opcode == Opcode.FOOTER and length == 20 and tail.endswith(MCAP_MAGIC)


def _parse_record(opcode: int, body: bytes) -> Optional[McapRecord]:
    stream = ReadDataStream(BytesIO(body))
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(body))
    if opcode == Opcode.SCHEMA:
        return Schema.read(stream)
    if opcode == Opcode.CHANNEL:
        return Channel.read(stream)
    if opcode == Opcode.METADATA:
        return Metadata.read(stream)
    if opcode == Opcode.HEADER:
        return Header.read(stream)
    if opcode == Opcode.CHUNK:
        return Chunk.read(stream)
    return None


def iter_complete_records(path: PathLike, stats: Optional[Dict[str, int]] = None
                          ) -> Iterator[McapRecord]:
    """Yield the data-section records of an MCAP file that were written completely.

    Reads sequentially and needs no summary or footer, so it works on files whose writer was
    killed. Chunks are opened (their CRC checked when present) and their schemas, channels and
    messages yielded in order. Stops at the data section's end, or at the first record that is
    cut off or does not parse: all records before it are intact, nothing after it is trusted.

    :param path: MCAP file
    :param stats: if given, filled with ``good_bytes`` (end of the last intact record),
        ``file_bytes``, ``complete`` (1 if the data section ended normally) and, once a chunk
        is read, ``compression`` (the first chunk's)
    :return: iterator of ``Header``, ``Schema``, ``Channel``, ``Message`` and ``Metadata`` records
    :raises McapError: if the file does not start with the MCAP magic (naming the file, and
        whether it is empty or cut off inside the magic)
    """
    stats = {} if stats is None else stats
    with open(path, 'rb') as stream:
        size = os.fstat(stream.fileno()).st_size
        stats.update(good_bytes=0, file_bytes=size, complete=0)
        start = stream.read(len(MCAP_MAGIC))
        if start != MCAP_MAGIC:
            if not size:
                raise McapError(f'{path} is empty (its writer died before the first record)')
            if MCAP_MAGIC.startswith(start):
                raise McapError(f'{path} is cut off inside the MCAP magic ({size} bytes)')
            raise McapError(f'{path} is not an MCAP file (bad magic)')
        position = len(MCAP_MAGIC)
        stats['good_bytes'] = position
        while position + _RECORD_HEADER.size <= size:
            opcode, length = _RECORD_HEADER.unpack(stream.read(_RECORD_HEADER.size))
            end = position + _RECORD_HEADER.size + length
            # Opcode 0 is invalid: a zero-filled tail left by a crash, not a record.
            if opcode == 0 or end > size:
                return
            body = stream.read(length)
            if opcode in (Opcode.DATA_END, Opcode.FOOTER):
                stats['good_bytes'] = end
                stats['complete'] = 1
                return
            try:
                record = _parse_record(opcode, body)
                if isinstance(record, Chunk):
                    stats.setdefault('compression', record.compression)
                    records: Sequence[McapRecord] = breakup_chunk(record, validate_crc=True)
                else:
                    records = [] if record is None else [record]
            except Exception:
                # A torn or corrupt record: whatever came before it is all that can be trusted.
                return
            yield from records
            position = end
            stats['good_bytes'] = end


def _read_raw_from_file(path: Path, topics: Optional[Iterable[str]]) -> Iterator[RawMessage]:
    wanted = None if topics is None else set(topics)
    if is_finished_mcap(path):
        with open(path, 'rb') as stream:
            reader = make_reader(stream)
            for schema, channel, message in reader.iter_messages(topics=wanted,
                                                                 log_time_order=False):
                yield RawMessage(channel.topic, schema.name if schema else '', message.data,
                                 message.log_time, message.publish_time, message.sequence)
        return
    schemas: Dict[int, Schema] = {}
    channels: Dict[int, Tuple[str, str]] = {}
    for record in iter_complete_records(path):
        if isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            schema = schemas.get(record.schema_id)
            channels[record.id] = (record.topic, schema.name if schema else '')
        elif isinstance(record, Message):
            topic, type_name = channels.get(record.channel_id, ('', ''))
            if wanted is None or topic in wanted:
                yield RawMessage(topic, type_name, record.data, record.log_time,
                                 record.publish_time, record.sequence)


def read_raw_messages(path: PathLike, topics: Optional[Iterable[str]] = None
                      ) -> Iterator[RawMessage]:
    """Yield the stored messages of a bag without deserializing them, in file order.

    :param path: bag directory or ``.mcap`` file; an unfinished file is read up to its last
        complete record
    :param topics: topic names to keep; None keeps all
    :return: iterator of :class:`RawMessage`
    """
    topics = None if topics is None else list(topics)
    for file in bag_files(path):
        yield from _read_raw_from_file(file, topics)


def read_bag(path: PathLike, topics: Optional[Iterable[str]] = None
             ) -> Iterator[Tuple[str, Any, int]]:
    """Yield a bag's messages, deserialized, in file order.

    :param path: bag directory or ``.mcap`` file; an unfinished file is read up to its last
        complete record
    :param topics: topic names to keep; None keeps all
    :return: iterator of ``(topic, message, log_time_ns)``
    :raises ValueError: if a message type is not installed
    """
    from rclpy.serialization import deserialize_message
    classes: Dict[str, type] = {}
    for raw in read_raw_messages(path, topics):
        cls = classes.get(raw.type_name)
        if cls is None:
            cls = classes[raw.type_name] = get_message_type(raw.type_name)
        yield raw.topic, deserialize_message(raw.data, cls), raw.log_time_ns


def _field_getter(field: str) -> Callable[[Any], Any]:
    names = field.split('.')

    def get(message: Any) -> Any:
        value = message
        for name in names:
            value = getattr(value, name)
        # builtin_interfaces Time/Duration become integer nanoseconds.
        if hasattr(value, 'sec') and hasattr(value, 'nanosec'):
            return value.sec * 1_000_000_000 + value.nanosec
        return value

    return get


def _stack(values: List[Any]) -> np.ndarray:
    if not values:
        return np.empty((0,))
    first = values[0]
    if isinstance(first, (str, bytes)) or not hasattr(first, '__len__'):
        return np.asarray(values)
    lengths = {len(v) for v in values}
    if len(lengths) == 1:
        return np.asarray([np.asarray(v) for v in values])
    ragged = np.empty(len(values), dtype=object)
    for index, value in enumerate(values):
        ragged[index] = np.asarray(value)
    return ragged


def topic_arrays(path: PathLike, topic: str, fields: Sequence[str]) -> Dict[str, np.ndarray]:
    """Load fields of one topic's messages into numpy arrays, one row per message.

    Scalar fields give 1-D arrays, fixed-length arrays 2-D ``(messages, n)`` arrays, arrays whose
    length changes an object array of 1-D arrays. Time and Duration fields become integer
    nanoseconds.

    :param path: bag directory or ``.mcap`` file
    :param topic: topic name
    :param fields: attribute paths such as ``'position'`` or ``'header.stamp'``
    :return: mapping of each field to its array, plus ``'log_time_ns'`` (int64 receive times)
    """
    getters = {field: _field_getter(field) for field in fields}
    columns: Dict[str, List[Any]] = {field: [] for field in fields}
    times: List[int] = []
    for _, message, log_time in read_bag(path, topics=[topic]):
        times.append(log_time)
        for field, get in getters.items():
            columns[field].append(get(message))
    result = {field: _stack(values) for field, values in columns.items()}
    result['log_time_ns'] = np.asarray(times, dtype=np.int64)
    return result
