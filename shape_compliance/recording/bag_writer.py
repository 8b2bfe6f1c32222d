"""Write rosbag2-compatible MCAP bags from already-serialized messages.

A bag is a directory ``<dir>`` holding ``<dir>/<name>_0.mcap`` (``<name>`` is the directory's
name) and ``<dir>/metadata.yaml``, as ``ros2 bag record -s mcap`` on ROS 2 Jazzy writes it:
metadata version 9, MCAP profile ``ros2``, channels with message encoding ``cdr`` and the
publishers' offered QoS, schemas with the complete ``ros2msg`` definition of each type. Messages
are stored as the bytes that were received; nothing is decoded or re-encoded.

Crash safety: messages are grouped in MCAP chunks that are closed and handed to the operating
system when they reach ``chunk_size`` bytes or when the oldest message in them is
``chunk_interval`` seconds old, so a writer killed without warning loses at most the last
interval. :func:`shape_compliance.recording.recovery.recover` turns such a file back into a
complete bag. ``metadata.yaml`` is written when the bag is opened (no messages yet) and rewritten
on :meth:`BagWriter.close`.
"""

import errno
import os
from pathlib import Path
import shutil
import tempfile
import time
from types import TracebackType
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Type, Union

import yaml

from .mcap_writer import McapWriter
from .qos import normalize_qos_profiles, QosProfiles, serialize_qos_profiles
from .schema import message_definition, normalize_type_name
from .schema import type_description_hash as _installed_type_hash

__all__ = [
    'BagWriter',
    'ChannelRecord',
    'DEFAULT_CHUNK_INTERVAL',
    'DEFAULT_CHUNK_SIZE',
    'DEFAULT_MIN_FREE_SPACE',
    'METADATA_VERSION',
    'check_output_path',
    'write_metadata_file',
]

# rosbag2_storage's BagMetadata::version on Jazzy (0.26.x): 9 writes offered_qos_profiles as a
# YAML list with policy names instead of a string of rmw enum integers.
METADATA_VERSION = 9
DEFAULT_CHUNK_SIZE = 1024 * 1024
DEFAULT_CHUNK_INTERVAL = 1.0
DEFAULT_MIN_FREE_SPACE = 64 * 1024 * 1024
LIBRARY = 'shape_compliance.recording'

_COMPRESSION = {None: '', '': '', 'none': '', 'zstd': 'zstd', 'lz4': 'lz4'}

#: One message for :meth:`BagWriter.write_records`: (channel id as :meth:`BagWriter.add_topic`
#: returned it, log time [ns], publish time [ns], serialized data).
ChannelRecord = Tuple[int, int, int, bytes]

PathLike = Union[str, 'os.PathLike[str]']


def _current_umask() -> int:
    # os.umask can only be read by setting it; done once, at import, before any threads.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def _existing_ancestor(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path('/')


def check_output_path(path: PathLike, min_free_space: int = DEFAULT_MIN_FREE_SPACE) -> Path:
    """Check that a new bag can be written at ``path``, before anything is created.

    :param path: the bag directory to be
    :param min_free_space: bytes that must be free on the file system that will hold it
    :return: the path, absolute
    :raises FileExistsError: if the path exists and is a file or a non-empty directory
    :raises NotADirectoryError: if an existing ancestor of the path is not a directory
    :raises PermissionError: if the nearest existing ancestor is not writable
    :raises OSError: (``ENOSPC``) if less than ``min_free_space`` bytes are free
    """
    path = Path(path).absolute()
    if path.exists() or path.is_symlink():
        if not path.is_dir():
            raise FileExistsError(errno.EEXIST, 'bag path exists and is not a directory',
                                  str(path))
        if any(path.iterdir()):
            raise FileExistsError(errno.EEXIST, 'bag directory exists and is not empty',
                                  str(path))
    ancestor = _existing_ancestor(path if path.exists() else path.parent)
    if not ancestor.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, f'{ancestor} is not a directory', str(path))
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise PermissionError(errno.EACCES, f'{ancestor} is not writable', str(path))
    free = shutil.disk_usage(ancestor).free
    if free < min_free_space:
        raise OSError(errno.ENOSPC, f'only {free / 2**20:.1f} MiB free on the file system, '
                      f'{min_free_space / 2**20:.1f} MiB required', str(path))
    return path


def _write_atomically(path: Path, text: str) -> None:
    # Readers never see a half-written metadata.yaml: write aside, fsync, rename over.
    descriptor, temporary = tempfile.mkstemp(prefix='.metadata.', dir=path.parent)
    try:
        # mkstemp makes the file private; give it the mode a plain open() would.
        os.fchmod(descriptor, 0o666 & ~_UMASK)
        with os.fdopen(descriptor, 'w', encoding='utf-8') as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise


def write_metadata_file(bag_path: PathLike, metadata: Mapping[str, Any]) -> None:
    """Write ``metadata.yaml`` of a bag atomically.

    :param bag_path: the bag directory
    :param metadata: the contents of ``rosbag2_bagfile_information``
    """
    text = yaml.safe_dump({'rosbag2_bagfile_information': dict(metadata)}, sort_keys=False,
                          default_flow_style=False)
    _write_atomically(Path(bag_path) / 'metadata.yaml', text)


class _Topic:
    __slots__ = ('name', 'type_name', 'channel_id', 'qos_profiles', 'type_hash')

    def __init__(self, name: str, type_name: str, channel_id: int,
                 qos_profiles: List[Dict[str, Any]], type_hash: str) -> None:
        self.name = name
        self.type_name = type_name
        self.channel_id = channel_id
        self.qos_profiles = qos_profiles
        self.type_hash = type_hash


class BagWriter:
    """Writes serialized ROS 2 messages to a new rosbag2 MCAP bag directory.

    Usable as a context manager; leaving the block closes the bag, also on an exception.
    Not thread-safe: call it from one thread.

    :param path: the bag directory; must not exist or be empty; missing parents are created
    :param chunk_size: close a chunk once it holds this many bytes
    :param compression: chunk compression, None/``'none'``, ``'zstd'`` or ``'lz4'``
    :param chunk_interval: close a chunk once its first message is this many seconds old, so a
        crash loses at most this much; None for size-bound chunks only
    :param min_free_space: refuse to open if fewer bytes are free on the target file system
    :param file_name: storage file name; default ``<dirname>_0.mcap`` as rosbag2
    :param ros_distro: recorded in the metadata; default ``$ROS_DISTRO`` or ``jazzy``
    :param custom_data: string key/value pairs for the metadata's ``custom_data``
    :raises FileExistsError: if ``path`` exists and is a file or a non-empty directory
    :raises PermissionError: if ``path`` cannot be created or written
    :raises OSError: on too little free space or any other failure to create the bag
    :raises ValueError: on an unknown compression or a bad chunk size
    """

    def __init__(self, path: PathLike, chunk_size: int = DEFAULT_CHUNK_SIZE,
                 compression: Optional[str] = None, *,
                 chunk_interval: Optional[float] = DEFAULT_CHUNK_INTERVAL,
                 min_free_space: int = DEFAULT_MIN_FREE_SPACE,
                 file_name: Optional[str] = None, ros_distro: Optional[str] = None,
                 custom_data: Optional[Mapping[str, str]] = None) -> None:
        key = compression.lower() if isinstance(compression, str) else compression
        if key not in _COMPRESSION:
            raise ValueError(f"unknown compression {compression!r} (use 'none', 'zstd', 'lz4')")
        if int(chunk_size) <= 0:
            raise ValueError(f'chunk_size must be positive, got {chunk_size}')
        self._path = check_output_path(path, min_free_space)
        self._chunk_size = int(chunk_size)
        self._chunk_interval = chunk_interval
        self._ros_distro = ros_distro or os.environ.get('ROS_DISTRO') or 'jazzy'
        self._custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._file_name = file_name or f'{self._path.name}_0.mcap'
        self._topics: Dict[str, _Topic] = {}
        self._schemas: Dict[str, int] = {}
        self._chunk_opened = 0.0
        self._closed = False
        self._stream = None
        try:
            self._path.mkdir(parents=True, exist_ok=True)
            self._stream = open(self._path / self._file_name, 'xb')
            # The writer closes chunks only when told: the size and the age bound are this
            # class's, which knows when a chunk was opened.
            self._writer = McapWriter(self._stream, compression=_COMPRESSION[key])
            self._writer.start(profile='ros2', library=LIBRARY)
            self._stream.flush()
            self._write_metadata()
        except OSError as exc:
            if self._stream is not None:
                self._stream.close()
            raise type(exc)(exc.errno, f'cannot create bag: {exc.strerror or exc}',
                            str(self._path)) from exc

    @property
    def path(self) -> Path:
        """Return the bag directory (absolute)."""
        return self._path

    @property
    def mcap_path(self) -> Path:
        """Return the path of the MCAP storage file."""
        return self._path / self._file_name

    @property
    def message_count(self) -> int:
        """Return the number of messages written so far."""
        return self._writer.message_count

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` has run."""
        return self._closed

    def topic_message_counts(self) -> Dict[str, int]:
        """Return the number of messages written per topic.

        :return: mapping of topic name to count
        """
        counts = self._writer.channel_message_counts()
        return {name: counts.get(topic.channel_id, 0) for name, topic in self._topics.items()}

    def has_topic(self, name: str) -> bool:
        """Tell whether a topic was added.

        :param name: topic name
        :return: True if :meth:`add_topic` registered it
        """
        return name in self._topics

    def add_topic(self, name: str, type_name: str, qos_profiles: QosProfiles = '', *,
                  type_description_hash: Optional[str] = None,
                  schema_text: Optional[Union[str, bytes]] = None,
                  schema_encoding: str = 'ros2msg') -> int:
        """Register a topic, its type's schema and its offered QoS, before writing to it.

        Adding the same topic again with the same type is a no-op.

        :param name: topic name
        :param type_name: message type, ``pkg/msg/Type`` (``pkg/Type`` accepted)
        :param qos_profiles: the publishers' offered QoS: YAML text (metadata.yaml or MCAP
            channel form), or a list of ``rclpy.qos.QoSProfile`` or mappings
        :param type_description_hash: RIHS01 hash of the type; default looked up from the
            installed type description
        :param schema_text: the complete message definition; default built from the installed
            ``.msg`` files (see :mod:`.schema`)
        :param schema_encoding: encoding of ``schema_text``
        :return: the MCAP channel id
        :raises ValueError: if the topic was added with another type, or is written to a closed
            bag
        :raises LookupError: if no definition is installed for the type and none is given
        """
        self._check_open()
        type_name = normalize_type_name(type_name)
        existing = self._topics.get(name)
        if existing is not None:
            if existing.type_name != type_name:
                raise ValueError(f'topic {name} already added with type {existing.type_name}, '
                                 f'not {type_name}')
            return existing.channel_id
        profiles = normalize_qos_profiles(qos_profiles)
        if type_description_hash is None:
            type_description_hash = _installed_type_hash(type_name) or ''
        schema_id = self._schemas.get(type_name)
        if schema_id is None:
            if schema_text is None:
                definition = message_definition(type_name)
                data, schema_encoding = definition.data, definition.encoding
            else:
                data = schema_text.encode('utf-8') if isinstance(schema_text, str) \
                    else bytes(schema_text)
            schema_id = self._writer.register_schema(type_name, schema_encoding, data)
            self._schemas[type_name] = schema_id
        channel_id = self._writer.register_channel(
            name, 'cdr', schema_id,
            {'offered_qos_profiles': serialize_qos_profiles(profiles),
             'topic_type_hash': type_description_hash})
        self._topics[name] = _Topic(name, type_name, channel_id, profiles, type_description_hash)
        return channel_id

    def write(self, topic: str, serialized: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None, sequence: int = 0) -> None:
        """Append one serialized message.

        :param topic: a topic registered with :meth:`add_topic`
        :param serialized: the message's CDR bytes, stored as they are
        :param log_time_ns: receive time [ns]; rosbag2's ``recv_timestamp``
        :param publish_time_ns: publish time [ns]; default ``log_time_ns``
        :param sequence: sequence number to store
        :raises KeyError: if the topic was not added
        :raises ValueError: if the bag is closed
        :raises OSError: if the file cannot be written (e.g. the disk is full)
        """
        if self._closed:
            raise ValueError(f'bag {self._path} is closed')
        entry = self._topics.get(topic)
        if entry is None:
            raise KeyError(f'topic {topic!r} was not added to bag {self._path}')
        log_time_ns = int(log_time_ns)
        if self._writer.chunk_bytes == 0:
            self._chunk_opened = time.monotonic()
        self._writer.add_message(
            entry.channel_id, log_time_ns, serialized,
            log_time_ns if publish_time_ns is None else int(publish_time_ns), int(sequence))
        self._bound_chunk()

    def write_records(self, records: Sequence[ChannelRecord]) -> None:
        """Append many serialized messages at once: the fast path, for a recorder's batches.

        The chunk bounds hold as for :meth:`write`: the size bound per message, the age bound
        per call.

        :param records: (channel id from :meth:`add_topic`, log time [ns], publish time [ns],
            CDR bytes) of each message, in order; times are ints
        :raises KeyError: on a channel id that was not added; the records before it are written
        :raises ValueError: if the bag is closed
        :raises OSError: if the file cannot be written (e.g. the disk is full)
        """
        self._check_open()
        writer = self._writer
        position, count = 0, len(records)
        while position < count:
            if writer.chunk_bytes == 0:
                self._chunk_opened = time.monotonic()
            position = writer.add_messages(records, position, self._chunk_size)
            if writer.chunk_bytes >= self._chunk_size:
                self.flush()
        self._bound_chunk()

    def _bound_chunk(self) -> None:
        chunk_bytes = self._writer.chunk_bytes
        if chunk_bytes >= self._chunk_size:
            self.flush()
        elif (self._chunk_interval is not None and chunk_bytes
              and time.monotonic() - self._chunk_opened >= self._chunk_interval):
            self.flush()

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write an MCAP metadata record (string key/value pairs).

        :param name: record name; ``rosbag2`` is reserved for the bag's own metadata
        :param data: key/value pairs
        """
        self._check_open()
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def flush(self) -> None:
        """Close the open chunk, if any, and hand everything written to the operating system.

        After this a killed process loses nothing written so far (a power cut still can: the
        file is fsynced only on close).
        """
        self._check_open()
        self._writer.flush()

    def flush_if_due(self) -> bool:
        """Flush if the open chunk is older than ``chunk_interval``; call this periodically.

        :return: True if a chunk was closed
        """
        if (self._closed or self._writer.chunk_bytes == 0 or self._chunk_interval is None
                or time.monotonic() - self._chunk_opened < self._chunk_interval):
            return False
        self.flush()
        return True

    def metadata(self) -> Dict[str, Any]:
        """Return the bag's ``rosbag2_bagfile_information`` as it stands now.

        :return: the mapping written to ``metadata.yaml``
        """
        count = self._writer.message_count
        start, end = self._writer.time_range()
        duration = end - start if count else 0
        counts = self._writer.channel_message_counts()
        return {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': count,
            'topics_with_message_count': [
                {
                    'topic_metadata': {
                        'name': topic.name,
                        'type': topic.type_name,
                        'serialization_format': 'cdr',
                        'offered_qos_profiles': topic.qos_profiles,
                        'type_description_hash': topic.type_hash,
                    },
                    'message_count': counts.get(topic.channel_id, 0),
                }
                for topic in self._topics.values()
            ],
            # rosbag2's own file/message compression; MCAP chunk compression is not it.
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self._file_name],
            'files': [{
                'path': self._file_name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration},
                'message_count': count,
            }],
            'custom_data': dict(self._custom_data),
            'ros_distro': self._ros_distro,
        }

    def _write_metadata(self) -> None:
        write_metadata_file(self._path, self.metadata())

    def close(self) -> None:
        """Finish the MCAP file (summary, indexes, footer), fsync it and write metadata.yaml.

        Safe to call more than once.
        """
        if self._closed:
            return
        self._closed = True
        try:
            metadata = self.metadata()
            # rosbag2 (update_metadata) keeps a copy of the metadata inside the MCAP file, so a
            # lone .mcap still says which metadata version its QoS strings follow.
            self._writer.add_metadata('rosbag2', {
                'serialized_metadata': yaml.safe_dump(metadata, sort_keys=False,
                                                      default_flow_style=False)})
            self._writer.finish()
            self._stream.flush()
            os.fsync(self._stream.fileno())
        finally:
            self._stream.close()
        self._write_metadata()

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f'bag {self._path} is closed')

    def __enter__(self) -> 'BagWriter':
        """Return the writer itself."""
        return self

    def __exit__(self, exc_type: Optional[Type[BaseException]],
                 exc: Optional[BaseException], traceback: Optional[TracebackType]) -> None:
        """Close the bag, keeping everything written, also when leaving on an exception."""
        self.close()
