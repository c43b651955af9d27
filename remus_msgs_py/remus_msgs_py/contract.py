"""The remus-sim topic contract as data: every topic's name, type, QoS, frame, units and signs.

Every node imports its topic names and QoS from here, and so can any replacement node: a foreign
autopilot or a real sonar driver only has to match this module and ``docs/contract.md``, which
is written from it (frames, units, signs, the handshake). Types are common_interfaces only.
Frames: ``map`` ENU, ``base_link`` and ``sonar`` FLU at the CG (identity by contract, no tf);
NED/FRD inside the cores (:mod:`remus_msgs_py.frames`). Every stamp is the simulation time
t_i = i * dt of the state it belongs to, in integer ns (:func:`stamp_ns`); answers carry the stamp
of the state they answer. No rclpy here: :mod:`remus_msgs_py.ros.qos` turns :class:`QosSpec`
into a profile.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple

__all__ = [
    'ACK', 'CLOCK', 'DEBUG', 'DEBUG3D_FIELDS', 'DEBUG_FIELDS', 'DebugValues', 'DebugValues3D',
    'DIAGNOSTICS', 'HEALTH_STATUS', 'HEALTH_ABORTED', 'LOST_PING_HEIGHT', 'FRAME_BASE', 'FRAME_MAP', 'FRAME_SONAR', 'OBSTACLES', 'PATH', 'POINTS', 'POINT_FIELDS',
    'POINT_FIELDS_3D', 'POSE', 'QosSpec', 'RUDDER', 'RUDDER_JOINT', 'SCAN', 'SPEED_COMMAND', 'STATE',
    'STATE_NED', 'STATE_NED3D_FIELDS', 'STATE_NED_FIELDS', 'STATUS', 'STATUS_KEYS', 'STERN_PLANE',
    'STERN_PLANE_JOINT', 'TOPICS', 'TOPICS3D', 'Topic', 'MISSION_ENDED', 'MISSION_STATES', 'NAV_STATE_NED', 'TOPICS_NAV', 'stamp_ns', 'topic_by_name',
]

FRAME_MAP = 'map'
FRAME_BASE = 'base_link'
FRAME_SONAR = 'sonar'
RUDDER_JOINT = 'rudder'
STERN_PLANE_JOINT = 'stern_plane'


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as plain data (the recorder and the docs read it without rclpy).

    ``depth`` bounds how far a subscriber may lag before samples are overwritten; lockstep keeps
    every lockstep participant within one step, far inside it.
    """

    reliability: Literal['reliable', 'best_effort'] = 'reliable'
    durability: Literal['volatile', 'transient_local'] = 'volatile'
    history: Literal['keep_last', 'keep_all'] = 'keep_last'
    depth: int = 100


STREAM = QosSpec('reliable', 'volatile', 'keep_last', 100)
"""Per-step data: reliable, volatile, 100 deep."""
LATCHED = QosSpec('reliable', 'transient_local', 'keep_last', 1)
"""Set once, late joiners get it: the mission path and the obstacles."""
STATUS_QOS = QosSpec('reliable', 'transient_local', 'keep_last', 10)
"""Mission status: late joiners get the last ten changes."""
CLOCK_QOS = QosSpec('reliable', 'volatile', 'keep_last', 100)
"""/clock: reliable writer, compatible with rclpy's best-effort depth-1 clock subscription; as
deep as the per-step data so a lagging recorder (:data:`MAX_LAG`) gets every tick."""
MAX_LAG = 64
"""The most steps a lagging lockstep participant may fall behind (``lockstep.lag``): well inside
the 100-deep per-step queues, which also hold the dynamics' re-sends of a stalled state."""


@dataclass(frozen=True)
class Topic:
    """One contract topic. ``type`` is the ROS type name, e.g. ``nav_msgs/msg/Odometry``."""

    name: str
    type: str
    qos: QosSpec
    frame: str
    publisher: str
    description: str


STATE_NED_FIELDS = ('t', 'north', 'east', 'psi', 'v', 'r')
"""Layout of :data:`STATE_NED` ``data``: t [s], north, east [m], psi [rad, unwrapped, from north
towards east], v [m/s, + starboard], r [rad/s, + starboard turn]. The model's doubles, unchanged."""

STATE_NED3D_FIELDS = STATE_NED_FIELDS + ('z', 'theta', 'w', 'q', 'u', 'rudder_applied', 'stern_applied')
"""Layout of :data:`STATE_NED` ``data`` in a 3-D (``vertical``) run: the planar fields, then
depth z [m, + down], pitch theta [rad, + nose up], heave w [m/s, + down], pitch rate q [rad/s,
+ nose up], surge u [m/s], and the fin angles applied over the step that led to this state
[rad] (the fins' own state: 0 at the first state; rudder thesis sign, stern plane Prestero's:
+ trailing edge down, pitching the nose down). The model's doubles, unchanged."""

class DebugValues(NamedTuple):
    """One :data:`DEBUG` ``data`` vector by name, in its order (NED/thesis signs, radians, metres):
    ``waypoint`` the 0-based waypoint the command steered for, ``in_window`` contacts averaged
    into psi_oa, ``reached`` / ``complete`` 1.0 or 0.0, ``nearest_contact`` [m] the nearest
    return of the ping used (inf: none; NaN: the ping was lost, :data:`LOST_PING_HEIGHT`). A publisher builds it by keyword, so no value can land
    in another's place."""

    t: float
    rudder: float
    psi_oa: float
    psi_track: float
    cte: float
    heading_error: float
    sigma: float
    waypoint: float
    in_window: float
    reached: float
    complete: float
    nearest_contact: float


class DebugValues3D(NamedTuple):
    """One :data:`DEBUG` ``data`` vector of a 3-D run: :class:`DebugValues`'s fields first, in
    their order (a planar reader of the first twelve keeps working), then the vertical plane's:
    ``stern_plane`` [rad] commanded, ``depth_command`` [m] (guarded, z_oa included), ``z_oa``
    [m], ``sigma_depth`` the depth surface, ``decision`` (0 none, 1 around, 2 over), ``guarded``
    1.0 when the minimum-altitude guard cut the command, ``speed_command`` [m/s], ``altitude``
    [m] above the seabed and ``seabed_depth`` [m] under the vehicle (both NaN: unknown)."""

    t: float
    rudder: float
    psi_oa: float
    psi_track: float
    cte: float
    heading_error: float
    sigma: float
    waypoint: float
    in_window: float
    reached: float
    complete: float
    nearest_contact: float
    stern_plane: float
    depth_command: float
    z_oa: float
    sigma_depth: float
    decision: float
    guarded: float
    speed_command: float
    altitude: float
    seabed_depth: float


DEBUG_FIELDS: tuple[str, ...] = DebugValues._fields
"""Layout of :data:`DEBUG` ``data``: the fields of :class:`DebugValues`, in order (written once,
there; ``docs/contract.md`` lists them and a test holds the two together)."""
DEBUG3D_FIELDS: tuple[str, ...] = DebugValues3D._fields
"""Layout of :data:`DEBUG` ``data`` in a 3-D run (:class:`DebugValues3D`)."""

POINT_FIELDS = (('range', 'float64'), ('bearing', 'float64'),
                ('x', 'float32'), ('y', 'float32'), ('z', 'float32'))
"""PointCloud2 fields in order: ``range`` [m] and ``bearing`` [rad, REP-103: from the sonar's x
axis, positive to port] as float64 (exact, what an autopilot should use); ``x``, ``y``, ``z`` [m]
in the sonar frame as float32 for viewers. Points are in the sonar's return order (remus-sonar:
obstacle-point order)."""

POINT_FIELDS_3D = (('range', 'float64'), ('bearing', 'float64'), ('elevation', 'float64'),
                   ('x', 'float32'), ('y', 'float32'), ('z', 'float32'), ('seabed', 'uint8'))
"""PointCloud2 fields of a 3-D ping (a ``vertical`` run): as :data:`POINT_FIELDS`, plus
``elevation`` [rad, float64, positive up, in the sonar frame, which pitches with the vehicle]
and ``seabed`` (uint8, 1 for a seabed return, 0 for an obstacle point). Obstacle points first
(point order), then the seabed (beam order); x, y, z in the (pitched) sonar frame."""

MISSION_STATES = ('waiting', 'running', 'complete', 'aborted')
MISSION_ENDED = frozenset(MISSION_STATES[2:])
"""The :data:`MISSION_STATES` that end a mission (the dynamics stops stepping on them)."""
STATUS_KEYS = ('state', 'waypoint', 'waypoints', 't', 'reason', 'degraded')
"""DiagnosticStatus ``values`` keys: ``state`` one of :data:`MISSION_STATES`; ``waypoint`` the
active 0-based waypoint; ``waypoints`` N; ``t`` [s] of the state that caused the status;
``reason`` free text (why it aborted); ``degraded`` why the autopilot runs degraded
(``sonar_lost``: it holds a lost ping, :data:`LOST_PING_HEIGHT`), '' when it does not."""

LOST_PING_HEIGHT = 0
"""The ``height`` of a :data:`POINTS` cloud that marks a lost ping (issue 13, a sonar fault):
width 0, no data, stamped with the state pinged. In lockstep remus-sonar answers a lost ping
with it so the autopilot, which waits for the contacts of a due ping, is not stalled; it then
holds no contacts until the next ping and reports ``nearest_contact`` NaN in :data:`DEBUG`. An
ordinary ping, empty or not, has height 1. In realtime a lost ping publishes nothing."""

CLOCK = Topic('/clock', 'rosgraph_msgs/msg/Clock', CLOCK_QOS, '', 'remus-dynamics',
              'Simulation time, published before a state: every state, or once per the dynamics\' '
              'clock_period of simulated time; every other node runs use_sim_time.')
STATE = Topic('/remus/state', 'nav_msgs/msg/Odometry', STREAM, FRAME_MAP, 'remus-dynamics',
              'Vehicle state, REP-105: pose of base_link in map (ENU position [m], yaw from east, '
              'counter-clockwise); twist in base_link (FLU, over ground [m/s, rad/s]). '
              'child_frame_id base_link. Stamp = simulation time of the state.')
STATE_NED = Topic('/remus/state/ned', 'std_msgs/msg/Float64MultiArray', STREAM, 'NED', 'remus-dynamics',
                  'The same state as the model holds it, losslessly (layout STATE_NED_FIELDS); '
                  'the lockstep hot path: remus-sonar, remus-autopilot and remus-mission use it '
                  'because heading psi -> quaternion -> psi does not round-trip bit for bit.')
NAV_STATE_NED = Topic('/remus/nav/state/ned', 'std_msgs/msg/Float64MultiArray', STREAM, 'NED',
                      'remus-dynamics',
                      'What the vehicle believes (issue 12: navigation: enabled): STATE_NED_FIELDS '
                      'with north and east the navigation estimate (dead reckoning between position '
                      'fixes, remus_dynamics.navigation) and psi, v, r true; same stamp as the true '
                      'state. An onboard autopilot reads this, not /remus/state/ned (remus-autopilot: '
                      'state_input:=estimate); the sonar, the mission and the metrics keep the truth.')
POSE = Topic('/remus/pose', 'geometry_msgs/msg/PoseStamped', STREAM, FRAME_MAP, 'remus-dynamics',
             'Vehicle pose in map for viewers (Foxglove 3-D does not draw Odometry).')
PATH = Topic('/remus/mission/path', 'nav_msgs/msg/Path', LATCHED, FRAME_MAP, 'remus-mission',
             'The mission: poses[0] is the start position (origin of leg 0), poses[1:] the '
             'waypoints, ENU [m], orientation = track heading of the leg ending there.')
OBSTACLES = Topic('/remus/mission/obstacles', 'visualization_msgs/msg/MarkerArray', LATCHED, FRAME_MAP,
                  'remus-mission', 'Obstacle points for viewers: one CUBE_LIST marker per obstacle '
                  '(ns "obstacles", id = obstacle index, text-free), points ENU [m]; re-published '
                  'once a second of simulation time while obstacles move, each where it is then.')
STATUS = Topic('/remus/mission/status', 'diagnostic_msgs/msg/DiagnosticStatus', STATUS_QOS, '',
               'remus-mission', 'Mission progress: published on every change; values STATUS_KEYS; '
               'level OK while running/complete, ERROR when aborted. The dynamics stops stepping '
               'on complete or aborted; the launcher stops the run.')
HEALTH_STATUS = 'remus_dynamics: realtime'
"""The name of the realtime health's DiagnosticStatus on :data:`DIAGNOSTICS`."""
HEALTH_ABORTED = 'watchdog.aborted_t'
"""The :data:`HEALTH_STATUS` value key that the dynamics' command watchdog sets, to the simulated
time [s] of its abort (empty until then). That status's level is then ERROR and its message the
reason; remus-mission ends the mission ``aborted`` with that reason (issue 13)."""
DIAGNOSTICS = Topic('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', STREAM, '', 'remus-dynamics',
                    'Realtime runs only (the ROS convention for health): about once a wall second, '
                    "one DiagnosticStatus named 'remus_dynamics: realtime' whose values are the "
                    'flattened realtime summary (lateness_ms.p50/p99/max, command_age_ms.*, '
                    'command_age_steps.*, held_steps, late_steps, late_commands, dropped_commands, '
                    'steps); level WARN past 1 % late or 10 % held steps. Stamp = simulation time. A '
                    'command-watchdog abort sets HEALTH_ABORTED (level ERROR, message the reason); '
                    'remus-mission then ends the mission aborted.')
POINTS = Topic('/remus/sonar/points', 'sensor_msgs/msg/PointCloud2', STREAM, FRAME_SONAR, 'remus-sonar',
               'Detected points of one ping (fields POINT_FIELDS), height 1, dense; stamp = the state pinged. '
               'Height LOST_PING_HEIGHT (0), width 0: the ping was lost (a sonar fault).')
SCAN = Topic('/remus/sonar/scan', 'sensor_msgs/msg/LaserScan', STREAM, FRAME_SONAR, 'remus-sonar',
             'The same ping as one beam per bearing step (1 deg), nearest return, +inf where none '
             '(REP-117); angles REP-103 (positive to port), over the field of view (full circle '
             'when the sonar applies none).')
RUDDER = Topic('/remus/rudder', 'sensor_msgs/msg/JointState', STREAM, FRAME_BASE, 'remus-autopilot',
               "Rudder command: name ['rudder'], position [delta] [rad], thesis sign: positive "
               'yaws the vehicle to port (positive ENU yaw rate). Stamp = the state it answers.')
DEBUG = Topic('/remus/autopilot/debug', 'std_msgs/msg/Float64MultiArray', STREAM, 'NED', 'remus-autopilot',
              'Autopilot internals for the state it answered (layout DEBUG_FIELDS).')
ACK = Topic('/remus/lockstep/ack', 'std_msgs/msg/Header', STREAM, '', 'lockstep participants',
            'Lockstep acknowledgement: stamp = the state taken, frame_id = participant name. The '
            'dynamics publishes state i+1 only after every name in its lockstep.participants '
            'parameter has acknowledged state i.')

STERN_PLANE = Topic('/remus/stern_plane', 'sensor_msgs/msg/JointState', STREAM, FRAME_BASE,
                    'remus-autopilot',
                    "Stern-plane command (3-D runs only): name ['stern_plane'], position [delta_s] "
                    "[rad], Prestero's sign: positive is trailing edge down, which pitches the nose "
                    'down. Stamp = the state it answers.')
SPEED_COMMAND = Topic('/remus/speed_command', 'geometry_msgs/msg/TwistStamped', STREAM, FRAME_BASE,
                      'remus-autopilot',
                      'Commanded surge speed through the water (3-D runs only): twist.linear.x '
                      '[m/s] in base_link, every other field 0; the dynamics turns it into '
                      'propeller thrust (feed-forward). Stamp = the state it answers.')

IMAGE_ENCODINGS = ('mono8', '8UC1', 'mono16', '16UC1', '32FC1', '64FC1')
"""``sensor_msgs/Image`` encodings a :data:`SONAR_IMAGE` reader takes (one channel each;
remus-sonar writes ``mono8`` by default, or ``32FC1``)."""
IMAGE_LAYOUT = ('beam', 'bin')
"""Layout of a :data:`SONAR_IMAGE`: row = beam, column = range bin. Row k is the beam at the
REP-103 bearing (side - k) * bearing step [rad, positive to port], so row 0 is the port-most
beam and row ``side`` is dead ahead (side = (height - 1) / 2); column j is the range bin centred
at j * range step [m], column 0 at the sonar. Bearing and range steps are the sonar's
``bearing_resolution_deg`` and ``range_resolution``; height = 2 side + 1 beams over the field of
view (side = the field of view's half in steps, rounded half up; the full circle when the sonar
applies none), width = max_range / range step + 1 bins (rounded half up). remus-sonar's pixel is
the number of returns in the cell (``mono8`` saturates at 255): 0 where the ping saw nothing."""
LOST_IMAGE_HEIGHT = 0
"""A :data:`SONAR_IMAGE` of height 0 and width 0 (no data) marks a lost ping, as
:data:`LOST_PING_HEIGHT` does for the cloud: the detector answers it with the lost-ping cloud."""
SONAR_IMAGE = Topic('/remus/sonar/image', 'sensor_msgs/msg/Image', STREAM, FRAME_SONAR, 'remus-sonar',
                    'One ping as a polar intensity image (layout IMAGE_LAYOUT, encodings '
                    'IMAGE_ENCODINGS), stamp = the state pinged; only with the sonar\'s '
                    'image.publish. remus-sonar-detector turns it (or a real FLS driver\'s image, '
                    'remapped) into the POINTS and SCAN contacts. Height LOST_IMAGE_HEIGHT (0), '
                    'width 0: the ping was lost.')

TOPICS: tuple[Topic, ...] = (CLOCK, STATE, STATE_NED, POSE, PATH, OBSTACLES, STATUS, POINTS, SCAN,
                             RUDDER, DEBUG, ACK, DIAGNOSTICS)
"""Every contract topic of a planar run (what a recorder records)."""
TOPICS3D: tuple[Topic, ...] = (STERN_PLANE, SPEED_COMMAND)
"""The topics only a 3-D (``vertical``) run adds to :data:`TOPICS`; a planar run has none of them."""
TOPICS_IMAGE: tuple[Topic, ...] = (SONAR_IMAGE,)
"""The topic only a sonar-image run (``remus-sim run --sonar-image``) adds to :data:`TOPICS`."""
TOPICS_NAV: tuple[Topic, ...] = (NAV_STATE_NED,)
"""The topic only a run with the navigation estimate (``navigation: enabled``) adds."""


def topic_by_name(name: str) -> Topic:
    """The contract entry for ``name``; raises KeyError naming the known topics."""
    for topic in TOPICS + TOPICS3D + TOPICS_IMAGE + TOPICS_NAV:
        if topic.name == name:
            return topic
    known = ', '.join(t.name for t in TOPICS + TOPICS3D + TOPICS_IMAGE + TOPICS_NAV)
    raise KeyError(f'{name!r} is not a contract topic (known: {known})')


def stamp_ns(t: float) -> int:
    """Simulation time ``t`` [s] as the integer nanoseconds every stamp of that state carries.

    All nodes compute stamps with this one function, so matching compares integers, never floats.
    """
    return int(round(t * 1e9))
