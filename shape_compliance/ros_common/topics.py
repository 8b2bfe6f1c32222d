"""Taking every topic of a graph, as rosbag2 does: which topics, and with which QoS.

The recorder and the live view both subscribe to whatever has publishers (or the topics they
were given), as raw bytes, with a QoS that matches every publisher.
"""

from typing import Container, List, Optional, Set, Tuple

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

#: Queue of a taken topic: deep, so bursts are not dropped while the taker is busy.
SUBSCRIPTION_DEPTH = 1000


def subscription_qos(offered: List[QoSProfile]) -> QoSProfile:
    """Return a subscription QoS that matches every offering publisher, as rosbag2 does.

    Reliable only if all publishers are, transient-local only if all are; keep-last with a deep
    queue so bursts are not dropped while the writer is busy.

    :param offered: QoS profiles of the topic's publishers
    :return: the profile to subscribe with
    """
    reliable = bool(offered) and all(
        p.reliability == ReliabilityPolicy.RELIABLE for p in offered)
    latched = bool(offered) and all(
        p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in offered)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=SUBSCRIPTION_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def is_hidden(topic: str) -> bool:
    """Whether a topic is hidden (a name part starts with '_').

    :param topic: the topic name.
    :return: True for a hidden topic.
    """
    return any(part.startswith('_') for part in topic.split('/'))


def topics_to_take(node: Node, taken: Container[str], ignored: Set[str],
                   wanted: Optional[Set[str]], include_hidden: bool, doing: str
                   ) -> List[Tuple[str, str, list]]:
    """The topics with publishers that `node` has not taken yet.

    A topic with several types is logged once and added to `ignored`; one without a publisher
    is left for a later call, so that the subscription can match its publishers' QoS.

    :param node: the node that looks.
    :param taken: topics it has already.
    :param ignored: topics it will not take (updated).
    :param wanted: the topics to take, or None for every (not hidden) topic.
    :param include_hidden: with `wanted` None, take hidden topics too.
    :param doing: what taking is, for the log ('recording', 'serving').
    :return: (name, type, publishers' endpoint info) of each topic to take now.
    """
    out = []
    for name, types in node.get_topic_names_and_types():
        if name in taken or name in ignored:
            continue
        if wanted is not None:
            if name not in wanted:
                continue
        elif is_hidden(name) and not include_hidden:
            continue
        if len(types) != 1:
            node.get_logger().warning(f'not {doing} {name}: it has several types {types}')
            ignored.add(name)
            continue
        publishers = node.get_publishers_info_by_topic(name)
        if publishers:
            out.append((name, types[0], publishers))
    return out
