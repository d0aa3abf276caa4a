"""quad_control.ros.graph: when an observer receives every topic it subscribes to; a hung node does not hold
the probe."""
import socket
import time
import xmlrpc.client

import pytest

from quad_control.ros.graph import _TimeoutTransport, missing_connections

ODOM, REF, CLOCK = '/hummingbird/odometryNED', '/hummingbird/reference', '/clock'
PUBLISHERS = {ODOM: ['/simulator'], REF: ['/controller'], CLOCK: ['/simulator'], '/mission/result': ['/monitor']}
URIS = {'/simulator': 'http://vm:1/', '/controller': 'http://vm:2/', '/monitor': 'http://vm:3/'}


def row(topic, uri, direction='i', connected=True):
    return (1, uri, direction, 'TCPROS', topic, connected, 'info')


def test_a_node_connected_to_every_publisher_is_ready():
    bus = [row(ODOM, URIS['/simulator']), row(REF, URIS['/controller']), row(CLOCK, URIS['/simulator'])]
    assert missing_connections('/monitor', [ODOM, REF, CLOCK], PUBLISHERS, URIS, bus, required=[ODOM]) == []


def test_a_subscription_still_connecting_is_named():
    bus = [row(ODOM, URIS['/simulator']), row(CLOCK, URIS['/simulator'])]
    assert missing_connections('/monitor', [ODOM, REF, CLOCK], PUBLISHERS, URIS, bus) == \
        ['/monitor is not connected to /controller on /hummingbird/reference']
    # A connection the node reports as down, or one in the other direction (it publishes), does not count.
    bus += [row(REF, URIS['/controller'], connected=False), row(REF, URIS['/controller'], direction='o')]
    assert len(missing_connections('/monitor', [ODOM, REF, CLOCK], PUBLISHERS, URIS, bus)) == 1


def test_the_required_topic_marks_a_node_that_has_subscribed_to_everything():
    # Connected on all it has subscribed to so far, but not yet on the odometry (subscribed last).
    bus = [row(REF, URIS['/controller'])]
    assert missing_connections('/monitor', [REF], PUBLISHERS, URIS, bus, required=[ODOM]) == \
        ['/monitor has not subscribed to /hummingbird/odometryNED yet']


def test_topics_without_publishers_own_topics_and_vanished_publishers_do_not_hold_it():
    publishers = dict(PUBLISHERS, **{'/debugPath': [], '/gone': ['/dead']})
    bus = [row(ODOM, URIS['/simulator'])]
    subscriptions = [ODOM, '/debugPath', '/mission/result', '/gone']
    # /mission/result is the node's own; /dead has no URI any more (it left without unregistering).
    assert missing_connections('/monitor', subscriptions, publishers, URIS, bus, required=[ODOM]) == []


def test_a_node_that_never_answers_times_out():
    server = socket.socket()
    server.bind(('127.0.0.1', 0))
    server.listen(1)  # accepts the connection (in the backlog) and never answers
    host, port = server.getsockname()
    proxy = xmlrpc.client.ServerProxy(f'http://{host}:{port}/', transport=_TimeoutTransport(0.2))
    start = time.monotonic()
    try:
        with pytest.raises(OSError):
            proxy.getBusInfo('/test')
    finally:
        server.close()
    assert time.monotonic() - start < 2.0
    assert socket.getdefaulttimeout() is None  # nothing process-wide was changed


def test_a_connection_the_publisher_does_not_write_to_yet_holds_the_node():
    # The node has the simulator's reply header (its bus info says connected), but the simulator has not yet
    # added the connection to those it writes to: measured 1.0 s apart in a live run, 615 ms of odometry lost.
    bus = [row(ODOM, URIS['/simulator']), row(CLOCK, URIS['/simulator'])]
    served = {ODOM: {'/controller'}, CLOCK: {'/monitor'}}
    assert missing_connections('/monitor', [ODOM, CLOCK], PUBLISHERS, URIS, bus, required=[ODOM], served=served) \
        == ['/monitor is connected on /hummingbird/odometryNED, but not yet written to by its publisher']
    served[ODOM].add('/monitor')
    assert missing_connections('/monitor', [ODOM, CLOCK], PUBLISHERS, URIS, bus, required=[ODOM], served=served) == []
    # A topic the node does not subscribe to does not hold it.
    served = {ODOM: set(), CLOCK: {'/monitor'}}
    assert missing_connections('/monitor', [CLOCK], PUBLISHERS, URIS, bus, served=served) == []
