"""Recording: rosbag2-compatible MCAP bags written and read without rosbag2.

- :mod:`.schema`: complete ``ros2msg`` message definitions, as rosbag2 stores them.
- :mod:`.bag_writer`: :class:`~.bag_writer.BagWriter`, serialized messages to a bag directory.
- :mod:`.mcap_writer`: :class:`~.mcap_writer.McapWriter`, the chunked MCAP file under it, with a
  batch path.
- :mod:`.writer_thread`: :class:`~.writer_thread.BagWriterThread`, a bag written on a thread of
  its own from a lock-free queue (the recorder node's).
- :mod:`.bag_reader`: :func:`~.bag_reader.read_bag` and :func:`~.bag_reader.topic_arrays`.
- :mod:`.recovery`: :func:`~.recovery.recover`, completing a bag whose recorder was killed.
"""

from .bag_reader import read_bag, read_raw_messages, topic_arrays
from .bag_writer import BagWriter
from .recovery import recover
from .schema import message_definition, msg_definition_text

__all__ = ['BagWriter', 'message_definition', 'msg_definition_text', 'read_bag',
           'read_raw_messages', 'recover', 'topic_arrays']
