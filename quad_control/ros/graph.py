"""Whether named nodes are listening yet, read from the ROS graph (the master and the nodes' getBusInfo).

A message published before a subscriber's connection is set up is lost to that subscriber. The mission's
observers (the mission monitor, the bag recorder) start with the rest of main.launch, and on a loaded machine a
node can take seconds to import and subscribe: an observer that connects after the flight began misses its first
messages, so two runs could evaluate different samples and a bag could lack the take-off. The simulator
therefore holds t = 0 until each node it is told to wait for receives every topic it subscribes to
(``~wait_for_nodes``), using only the public master and slave APIs, so any node qualifies (rospy, roscpp,
rosbag record).

A node subscribes to its topics one after another; a node connected on all the topics it has subscribed to so
far may not have subscribed to all of them yet. The simulator asks each node to subscribe to
``required`` (the odometry) and takes that subscription as the sign that the others exist: an observer
subscribes to the odometry last.

A subscriber reports its connection as up once it has the publisher's reply header, and the publisher adds
the connection to the list it writes to only after sending that header: measured in a live run with the GUI
and RViz, the simulator added the recorder's odometry connection 1.0 s after the recorder reported it, and the
bag lost the flight's first 615 ms. So the caller also names the topics it publishes itself (``served``: topic
-> the caller ids it writes to, read from its own publishers), and a node subscribed to one of them is ready
only once the caller writes to it.
"""
import xmlrpc.client


def missing_connections(node, subscriptions, publishers, uris, bus_info, required=(), served=None):
    """Why ``node`` is not yet receiving everything it subscribes to; an empty list when it is.

    Parameters
    ----------
    node : the node's resolved name, e.g. ``/mission_monitor``.
    subscriptions : topics the master lists the node as a subscriber of.
    publishers : {topic: [publisher node names]} from the master.
    uris : {node name: XML-RPC URI} of the publishers (a missing or None URI: the node is gone).
    bus_info : the node's getBusInfo rows ``(id, destination, direction, transport, topic, connected, ...)``; for
        a subscription the destination is the publisher's URI and the direction ``'i'``.
    required : topics the node must subscribe to before it counts as ready.
    served : {topic: caller ids the caller's own publisher of it writes to}, for the topics the caller
        publishes; the caller's own side of those connections must be up too.
    """
    subscriptions = set(subscriptions)
    reasons = [f'{node} has not subscribed to {topic} yet' for topic in required if topic not in subscriptions]
    connected = {(row[4], row[1]) for row in bus_info if len(row) >= 6 and row[2] == 'i' and row[5]}
    for topic in sorted(subscriptions):
        for publisher in publishers.get(topic, ()):
            if publisher == node:
                continue  # a node reading its own topic is served in-process
            uri = uris.get(publisher)
            if uri is not None and (topic, uri) not in connected:
                reasons.append(f'{node} is not connected to {publisher} on {topic}')
    for topic in sorted(subscriptions & set(served or {})):
        if node not in served[topic]:
            reasons.append(f'{node} is connected on {topic}, but not yet written to by its publisher')
    return reasons


class _TimeoutTransport(xmlrpc.client.Transport):
    """XML-RPC connections that time out after ``timeout`` s, so that a hung node cannot hold the caller: per
    connection, unlike socket.setdefaulttimeout, which would reach every socket that the caller's other threads
    (rospy's) create meanwhile."""

    def __init__(self, timeout):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host):
        connection = super().make_connection(host)
        connection.timeout = self.timeout
        return connection


class GraphProbe:
    """Asks the master and the nodes themselves whether ``nodes`` receive their topics (see the module)."""

    def __init__(self, caller_id, nodes, required=(), timeout=2.0, served=None):
        import rosgraph

        self.caller_id = caller_id
        self.nodes = list(nodes)
        self.required = tuple(required)
        self.served = served  # () -> {topic: caller ids written to}: the caller's own publishers (see the module)
        self.timeout = timeout
        self.master = rosgraph.Master(caller_id)

    def missing(self):
        """Reasons, over every node, why they are not all listening yet (empty: all are)."""
        import rosgraph

        try:
            publications, subscriptions, _ = self.master.getSystemState()
        except (OSError, rosgraph.MasterError) as err:
            return [f'the master does not answer ({err})']
        publishers = {topic: names for topic, names in publications}
        subscribed = {}
        for topic, names in subscriptions:
            for name in names:
                subscribed.setdefault(name, []).append(topic)
        uri_cache = {}
        served = self.served() if self.served is not None else None
        reasons = []
        for node in self.nodes:
            topics = subscribed.get(node, [])
            if not topics:
                reasons.append(f'{node} is not running or subscribes to nothing yet')
                continue
            uris = {}
            for name in {p for topic in topics for p in publishers.get(topic, ())}:
                if name not in uri_cache:
                    uri_cache[name] = self._lookup(name)
                uris[name] = uri_cache[name]
            node_uri = uri_cache.get(node) or self._lookup(node)
            if node_uri is None:
                reasons.append(f'{node} is not registered with the master')
                continue
            try:
                proxy = xmlrpc.client.ServerProxy(node_uri, transport=_TimeoutTransport(self.timeout))
                code, _, bus_info = proxy.getBusInfo(self.caller_id)
            except (OSError, xmlrpc.client.Error) as err:
                reasons.append(f'{node} does not answer getBusInfo ({err})')
                continue
            if code != 1:
                reasons.append(f'{node} refused getBusInfo')
                continue
            reasons += missing_connections(node, topics, publishers, uris, bus_info, self.required, served)
        return reasons

    def _lookup(self, name):
        import rosgraph

        try:
            return self.master.lookupNode(name)
        except (OSError, rosgraph.MasterError):
            return None
