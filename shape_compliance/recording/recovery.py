"""Turn a bag whose recorder died (SIGKILL, power cut, full disk) back into a complete bag.

An MCAP file that was never closed has no summary and no footer, and may end in a half-written
chunk. :func:`recover` reads it record by record (see
:func:`~shape_compliance.recording.bag_reader.iter_complete_records`), keeps every complete
record, and writes a finished file with the same schemas, channels and messages (bytes and
timestamps unchanged), then rebuilds ``metadata.yaml`` from the files' summaries. The unfinished
original is kept beside it as ``<name>.mcap.unfinished`` unless asked otherwise.

Command line: ``python -m shape_compliance.recording.recovery BAG_DIR [--discard-original]``.
"""

import argparse
from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import sys
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from mcap.reader import make_reader
from mcap.records import Channel, Message, Metadata, Schema
import yaml

from .bag_reader import bag_files, is_finished_mcap, iter_complete_records
from .bag_writer import BagWriter, METADATA_VERSION, write_metadata_file
from .qos import normalize_qos_profiles

__all__ = ['RecoveryResult', 'bag_metadata_from_files', 'main', 'recover']

PathLike = Union[str, 'os.PathLike[str]']


@dataclass(frozen=True)
class RecoveryResult:
    """What :func:`recover` did.

    :param bag_path: the bag directory
    :param files: its storage files, all finished now
    :param message_count: messages in the bag after recovery
    :param recovered_files: files that were unfinished and have been rewritten
    :param dropped_bytes: bytes of cut-off or corrupt records left out, summed over files
    :param originals: where the unfinished originals were kept (empty if discarded)
    """

    bag_path: Path
    files: List[Path]
    message_count: int
    recovered_files: List[Path]
    dropped_bytes: int
    originals: List[Path]


def _old_metadata(bag_path: Path) -> Dict[str, Any]:
    try:
        with open(bag_path / 'metadata.yaml', encoding='utf-8') as stream:
            info = yaml.safe_load(stream)['rosbag2_bagfile_information']
        return info if isinstance(info, dict) else {}
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}


def bag_metadata_from_files(files: Sequence[Path], ros_distro: str = 'jazzy',
                            custom_data: Optional[Dict[str, str]] = None) -> Dict[str, Any]:
    """Build ``rosbag2_bagfile_information`` from the summaries of finished MCAP files.

    :param files: finished storage files of one bag, in recording order
    :param ros_distro: value of ``ros_distro``
    :param custom_data: value of ``custom_data``
    :return: the metadata mapping
    :raises ValueError: if a file has no summary
    """
    topics: Dict[str, Dict[str, Any]] = {}
    entries = []
    start_all: Optional[int] = None
    end_all = 0
    total = 0
    for file in files:
        with open(file, 'rb') as stream:
            summary = make_reader(stream).get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError(f'{file} has no summary; recover it first')
        statistics = summary.statistics
        count = statistics.message_count
        start = statistics.message_start_time if count else 0
        end = statistics.message_end_time if count else 0
        entries.append({'path': file.name,
                        'starting_time': {'nanoseconds_since_epoch': start},
                        'duration': {'nanoseconds': end - start},
                        'message_count': count})
        if count:
            start_all = start if start_all is None else min(start_all, start)
            end_all = max(end_all, end)
        total += count
        for channel_id, channel in summary.channels.items():
            schema = summary.schemas.get(channel.schema_id)
            topic = topics.setdefault(channel.topic, {
                'topic_metadata': {
                    'name': channel.topic,
                    'type': schema.name if schema else '',
                    'serialization_format': channel.message_encoding,
                    'offered_qos_profiles': normalize_qos_profiles(
                        channel.metadata.get('offered_qos_profiles', '')),
                    'type_description_hash': channel.metadata.get('topic_type_hash', ''),
                },
                'message_count': 0,
            })
            topic['message_count'] += statistics.channel_message_counts.get(channel_id, 0)
    start_all = start_all or 0
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': end_all - start_all if total else 0},
        'starting_time': {'nanoseconds_since_epoch': start_all},
        'message_count': total,
        'topics_with_message_count': list(topics.values()),
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file.name for file in files],
        'files': entries,
        'custom_data': dict(custom_data or {}),
        'ros_distro': ros_distro,
    }


def _rewrite(file: Path, ros_distro: str, custom_data: Dict[str, str]) -> Tuple[int, Path]:
    """Write the complete records of an unfinished file into a finished copy beside it.

    :return: bytes of the original that were dropped, and the directory holding the copy
    """
    work = file.parent / f'.recover-{os.getpid()}-{file.stem}'
    if work.exists():
        shutil.rmtree(work)
    stats: Dict[str, Any] = {}
    writer: Optional[BagWriter] = None
    schemas: Dict[int, Schema] = {}
    channels: Dict[int, str] = {}

    def open_writer() -> BagWriter:
        return BagWriter(work, compression=stats.get('compression') or None,
                         chunk_interval=None, min_free_space=0, file_name=file.name,
                         ros_distro=ros_distro, custom_data=custom_data)

    try:
        for record in iter_complete_records(file, stats):
            if writer is None and isinstance(record, (Schema, Channel, Message, Metadata)):
                writer = open_writer()
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                schema = schemas.get(record.schema_id)
                if schema is None or record.topic in channels.values():
                    continue  # not a rosbag2 channel, or one seen already
                writer.add_topic(record.topic, schema.name,
                                 record.metadata.get('offered_qos_profiles', ''),
                                 type_description_hash=record.metadata.get('topic_type_hash', ''),
                                 schema_text=schema.data, schema_encoding=schema.encoding)
                channels[record.id] = record.topic
            elif isinstance(record, Message):
                topic = channels.get(record.channel_id)
                if topic is not None:
                    writer.write(topic, record.data, record.log_time, record.publish_time,
                                 record.sequence)
            elif isinstance(record, Metadata) and record.name != 'rosbag2':
                writer.add_metadata(record.name, record.metadata)
        if writer is None:
            writer = open_writer()
        writer.close()
    except BaseException:
        if writer is not None and not writer.closed:
            writer.close()
        shutil.rmtree(work, ignore_errors=True)
        raise
    return stats['file_bytes'] - stats['good_bytes'], work


def recover(path: PathLike, *, keep_original: bool = True) -> RecoveryResult:
    """Make a bag complete again after its writer died.

    Unfinished MCAP files are rewritten with all their complete records; finished ones are left
    as they are. ``metadata.yaml`` is rebuilt from the files in every case, so this also repairs
    a bag whose metadata is missing or stale.

    :param path: the bag directory, or one of its ``.mcap`` files
    :param keep_original: keep each unfinished file as ``<name>.mcap.unfinished``
    :return: what was recovered
    :raises FileNotFoundError: if there is no MCAP file at ``path``
    :raises mcap.exceptions.McapError: if a file is not MCAP at all
    """
    path = Path(path).absolute()
    bag_path = path.parent if path.is_file() else path
    files = bag_files(bag_path)
    old = _old_metadata(bag_path)
    ros_distro = str(old.get('ros_distro') or os.environ.get('ROS_DISTRO') or 'jazzy')
    custom_data = old.get('custom_data') if isinstance(old.get('custom_data'), dict) else {}
    recovered: List[Path] = []
    originals: List[Path] = []
    dropped = 0
    for file in files:
        if is_finished_mcap(file):
            continue
        lost, work = _rewrite(file, ros_distro, custom_data)
        dropped += lost
        if keep_original:
            original = file.with_name(file.name + '.unfinished')
            os.replace(file, original)
            originals.append(original)
        else:
            file.unlink()
        os.replace(work / file.name, file)
        shutil.rmtree(work, ignore_errors=True)
        recovered.append(file)
    metadata = bag_metadata_from_files(files, ros_distro, custom_data)
    write_metadata_file(bag_path, metadata)
    return RecoveryResult(bag_path, files, metadata['message_count'], recovered, dropped,
                          originals)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Recover bags from the command line.

    :param argv: arguments, default ``sys.argv[1:]``
    :return: exit code, 0 on success
    """
    parser = argparse.ArgumentParser(description='Complete bags whose recorder was killed.')
    parser.add_argument('bags', nargs='+', help='bag directories or .mcap files')
    parser.add_argument('--discard-original', action='store_true',
                        help='delete unfinished files instead of keeping *.mcap.unfinished')
    options = parser.parse_args(argv)
    status = 0
    for bag in options.bags:
        try:
            result = recover(bag, keep_original=not options.discard_original)
        except (OSError, ValueError) as exc:
            print(f'{bag}: {exc}', file=sys.stderr)
            status = 1
            continue
        print(f'{result.bag_path}: {result.message_count} messages, '
              f'{len(result.recovered_files)} file(s) rewritten, '
              f'{result.dropped_bytes} bytes dropped')
    return status


if __name__ == '__main__':
    sys.exit(main())
