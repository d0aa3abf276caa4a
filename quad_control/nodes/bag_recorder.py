"""bag_recorder: ``rosbag record -O PATH TOPIC...`` for the high-rate topics of a lockstep simulation.

Usage: rosrun quad_control bag_recorder -O PATH [--period SECONDS] TOPIC [TOPIC ...]

It subscribes to every topic as raw bytes and reads each connection in batches (quad_control.ros.wire.batching):
``rosbag record`` is woken by the kernel for every message, and in main.launch those wake-ups cost the
simulator's and the controller's writes more than a third of the lockstep loop's speed. Messages are copied
into the bag as they were published (same types, definitions and publisher connection headers), so rosbag,
rqt_bag and the rosbag Python API read the file like any other.

Bag time: a stamped message (its type starts with a std_msgs/Header) is stored at its header stamp, the
simulated time the data describes, and a recorded /clock tick at its time; any other message at the newest
simulated time the recorder knows (from /clock and the stamps) when its batch is read, which is at most one
batch period (``--period``, wall) late.

It subscribes to the topics in the order given: a simulator holding t = 0 until this node listens
(``~wait_for_nodes``) takes its odometry subscription as the sign that the others exist, so list that one last.

The bag is written as PATH.active and renamed to PATH when the node shuts down (roslaunch's SIGINT), so a
PATH that exists is complete; so is it when the master or the launcher disappears (``kill -9`` of roslaunch:
the watchdog of :mod:`quad_control.ros.node` shuts the node down and the bag is closed). PATH is checked before
any subscription: a folder that does not exist or a file that cannot be written ends the node at once with one
FATAL line and exit status 1 (main.launch marks it required, so the launch ends too).
"""
from __future__ import annotations

import argparse
import os
import struct
import threading

import genpy
import rosbag
import rospy

from quad_control.ros import topics as names
from quad_control.ros.wire.batching import DEFAULT_BUFF_SIZE, DEFAULT_PERIOD, Batched
from quad_control.ros.wire.clock import drop_clock, read_clock_in_batches
from quad_control.ros.node import NodeError

_STAMP = struct.Struct('<2I')
_FIRST_VALID_TIME = genpy.Time(0, 1)


class BatchRecorder:
    """Writes every message of ``topics`` into the bag at ``path`` (see the module docstring)."""

    def __init__(self, path, topics, period=DEFAULT_PERIOD):
        self.path = path
        self.active_path = path + '.active'
        self.bag = rosbag.Bag(self.active_path, 'w')
        self.lock = threading.Lock()
        self.newest = genpy.Time(0)
        self.counts = dict.fromkeys(topics, 0)
        self._types = {}
        self._closed = False
        self._subs = [rospy.Subscriber(topic, rospy.AnyMsg, Batched(self._recorder(topic), period),
                                       queue_size=None, buff_size=DEFAULT_BUFF_SIZE) for topic in topics]
        rospy.loginfo('bag_recorder: recording %d topics to %s', len(topics), path)

    def _message_type(self, topic, header):
        """(type name, md5sum, message class, stamped) of the first message on ``topic``."""
        kind = self._types.get(topic)
        if kind is None:
            name = header['type']
            pytype = genpy.message.get_message_class(name)
            if pytype is None:
                raise LookupError(f'unknown message type {name!r} on {topic}')
            # Where the message's own time is, if anywhere: the header stamp, or all of a rosgraph_msgs/Clock.
            offset = 4 if pytype._has_header else 0 if name == 'rosgraph_msgs/Clock' else None
            kind = (name, header['md5sum'], pytype, offset)
            self._types[topic] = kind
        return kind

    def _recorder(self, topic):
        def record(msg):
            header = msg._connection_header
            try:
                name, md5sum, pytype, offset = self._message_type(topic, header)
            except LookupError as err:
                rospy.logerr_throttle(10.0, f'bag_recorder: {err}: not recorded')
                return
            data = msg._buff
            with self.lock:
                if self._closed:
                    return
                own = offset is not None and len(data) >= offset + _STAMP.size
                t = genpy.Time(*_STAMP.unpack_from(data, offset)) if own else None
                if t is None or t.is_zero():
                    # Never at 0: rosbag play drops index entries before ros::TIME_MIN (1 ns) as invalid.
                    t = max(self.newest, rospy.get_rostime(), _FIRST_VALID_TIME)
                elif t > self.newest:
                    self.newest = t
                try:
                    self.bag.write(topic, (name, data, md5sum, pytype), t, raw=True,
                                   connection_header=self._connection_header(topic, header))
                except (OSError, ValueError, rosbag.ROSBagException) as err:
                    # A full disk, say: keep what is written, say so once, record nothing more.
                    self._closed = True
                    rospy.logerr('bag_recorder: writing %s failed (%s): recording stopped; the messages up to '
                                 'here stay in %s', self.active_path, err, self.active_path)
                    return
                self.counts[topic] += 1
        return record

    @staticmethod
    def _connection_header(topic, header):
        # As rosbag record stores it: the publisher's header, whose 'latching' lets rosbag play re-latch.
        return {'topic': topic, 'type': header['type'], 'md5sum': header['md5sum'],
                'message_definition': header.get('message_definition', ''),
                'callerid': header.get('callerid', ''), 'latching': header.get('latching', '0')}

    def close(self):
        """Stop recording, close the bag and give it its final name (kept as .active if it cannot be closed)."""
        with self.lock:
            if self.bag is None:
                return
            self._closed = True
            bag, self.bag = self.bag, None
            try:
                bag.close()
            except (OSError, ValueError, rosbag.ROSBagException) as err:
                rospy.logerr('bag_recorder: closing %s failed (%s): its index is incomplete; '
                             '`rosbag reindex` can recover the messages', self.active_path, err)
                return
        os.replace(self.active_path, self.path)
        total = sum(self.counts.values())
        rospy.loginfo('bag_recorder: %s closed, %d messages (%s)', self.path, total,
                      ', '.join(f'{t} {n}' for t, n in self.counts.items() if n))


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('-O', '--output', required=True, help='bag file to write (.bag appended if missing)')
    parser.add_argument('--period', type=float, default=DEFAULT_PERIOD,
                        help=f'batch period [s, wall] (default {DEFAULT_PERIOD})')
    parser.add_argument('topics', nargs='+')


def bag_path(output: str) -> str:
    """The absolute bag path of ``-O output`` (``.bag`` appended as rosbag record does)."""
    return os.path.abspath(os.path.expanduser(output if output.endswith('.bag') else output + '.bag'))


def check_writable(path: str) -> None:
    """Raise NodeError unless the bag ``path`` can be created: its folder exists and is writable."""
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        problem = 'is not a folder' if os.path.exists(folder) else 'does not exist'
        raise NodeError(f'cannot record to {path}: folder {folder} {problem}')
    if not os.access(folder, os.W_OK | os.X_OK):
        raise NodeError(f'cannot record to {path}: folder {folder} is not writable')


class BagRecorderNode:
    """The node: checks the path, opens the bag, then subscribes; closes the bag at shutdown."""

    def __init__(self, options: argparse.Namespace):
        if not options.period >= 0:
            raise NodeError(f'--period must be >= 0 s, got {options.period}')
        path = bag_path(options.output)
        check_writable(path)
        topics = list(dict.fromkeys(rospy.resolve_name(t) for t in options.topics))
        if names.CLOCK in topics:
            drop_clock()  # recorded raw like the rest (one connection per topic and process): its ticks give time
        else:
            # rospy's own /clock subscription would be woken at every simulated step: read it in batches too.
            read_clock_in_batches(options.period)
        try:
            self.recorder = BatchRecorder(path, topics, options.period)
        except (OSError, ValueError, rosbag.ROSBagException) as err:
            raise NodeError(f'cannot record to {path}: {err}') from None

    def shutdown(self) -> None:
        self.recorder.close()
