"""The wire-level speed-ups of the lockstep loop, in one place: why each exists and what it saves.

The simulator and the controller are two Python processes handing a message to each other 1,000 times per
simulated second, and every other node of the mission listens to the same 1 kHz streams. What costs that loop is
per message: building genpy objects, handing a message to a writer thread, and every wake-up of a subscriber
thread blocked on its socket, which the kernel charges to the *publisher's* write. Each module below replaces a
rospy or genpy default on that path by something cheaper that keeps the wire compatible (same message types,
md5sums and bytes, so any ROS tool still reads the topics). Figures measured on this project's 2-core VM, whose
speed varies over the day (the first figure is the historical one, the second ``bench/bench_wire.py`` on a
loaded day); ``bench/bench_controller.py``, ``bench_simulator.py`` and ``bench_mission.py`` measure the loop.

``raw_odometry``: :class:`RawOdometry` keeps a nav_msgs/Odometry's bytes; :func:`odometry_state` reads the
    stamp, pose and twist straight from them. The controller's 1 kHz odometry to a RigidBodyState in 12 us
    instead of 41 us through genpy; the mission monitor keeps the bytes and decodes each batch with
    :func:`odometry_poses`.
``fast_trajectory``: :class:`FastTrajectory` decodes quad_control/Trajectory (17 float64 per point) with one
    ``frombuffer``: the mission's 21,665-point plan in about 1 ms (0.65 ms) instead of 120-350 ms (520 ms),
    during which the lockstep simulator waits for the controller. Its publishing counterpart,
    ``quad_control.ros.plan_msgs.PackedTrajectory``, builds and serialises the plan in 7 ms instead of about
    0.2 s (1.0 s) of genpy objects.
``publishers``: :func:`synchronous_publisher`, ``queue_size=None`` and TCP_NODELAY: the publishing thread writes
    the message itself instead of handing it to rospy's writer thread. An Odometry -> Wrench ping-pong between
    two processes makes 21,800 round trips/s, against 6,500 with ``queue_size=10``. It silences rospy's
    ``SyntaxWarning`` about the missing ``queue_size`` for that publisher only: here it is the intent.
``batching``: :class:`Batched` makes a subscriber's thread nap (10 ms) after a fresh message, so that rospy
    reads the pile in one go: one wake-up per nap instead of one per message, at the price of up to 10 ms of
    latency, which loggers and planners do not mind. A blocked reader costs a 700-byte loopback write 18 us
    instead of about 1 us (5.9 us against 1.7 us). Replacing ``rosbag record`` (woken for every message) by
    ``bag_recorder``, which reads in batches, took the recorded mission from 1.84x to 2.14x real time.
``clock``: rospy follows /clock with one subscriber woken at every tick; rospy offers no public way to change
    that, so this module uses private rospy (``rospy.impl.simtime._clock_sub``,
    ``_set_rostime_clock_wrapper``, ``rospy.rostime._set_rostime``, as ros_comm 1.15 names them): the package's
    only use of it besides the bag recorder reading ``rospy.AnyMsg``'s ``_buff`` and ``_connection_header``.
    :func:`drop_clock` + :func:`set_time` for the nodes whose time comes with their input (the simulator is the
    clock; the controller takes the odometry's stamp), :func:`read_clock_in_batches` for the others (planner,
    Manager, map server, mission monitor, bag recorder). With the simulator's /clock at 100 Hz instead of every
    step (main.launch's ``clock_rate``; rosout subscribes to /clock too), no node is woken by /clock at 1 kHz.

Together, and with the simulator applying each step in the thread that receives its wrench, these took the
whole mission graph with recording from 1.9x to 3.3x real time (``bench/bench_mission.py``). In the same
spirit, and kept next to their conversions: ``quad_control.ros.odometry.PackedOdometry`` (the simulator's two
odometry messages per step serialised with cached frame names and covariances: 1.2 us instead of 2.2 us each),
``quad_control.ros.plan_msgs``' ``PackedPath``, ``PackedPoseArray`` and ``FastPlanRequest``, and the bag
recorder's raw ``rospy.AnyMsg`` copies.
"""
