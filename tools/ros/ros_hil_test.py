#!/usr/bin/python3
"""Hardware-in-the-loop and lifecycle test of the ROS bridge, with its own roscore on a free
loopback port.

1. HIL: the test plays a "real" UGV (ugv1 of SCENE, run with --hil ugv1): it publishes odometry
   and laser scans cast against the scene's walls, follows the goals the planner sends it over a
   grid path of its own, sends bad messages the bridge must drop and count, goes silent for a few
   seconds (lost, then back) and then for good; the simulated pair must finish the map.
2. Master restart: roscore is stopped mid-run and started again on the same port; the bridge
   must go on and be heard again on its topics.
Usage: ros_hil_test.py UGVMAV_ROS SCENE WORK_DIR"""
import collections
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from roscore import free_port, report, start_roscore, stop_all, stop_roscore, wait_for  # noqa: E402,E501

# When the played robot talks (simulated s): from 1 s to 10 s, from 13.5 s to 18 s, then never.
TALKS = [(1.0, 10.0), (13.5, 18.0)]
SPEED = 0.4  # m/s
BEAMS = 181  # over [-pi/2, pi/2]
RANGE_MAX = 8.0


class Room:
    """The scene's floor rectangle and inner walls (boxes), for casting rays and planning."""

    def __init__(self, scene):
        world = scene["world"]
        self.width, self.height = world["size"]
        thickness = world.get("wall_thickness", 0.1)
        self.boxes = []
        for (x0, y0), (x1, y1) in world.get("walls", []):
            half = thickness / 2.0
            self.boxes.append((min(x0, x1) - half, min(y0, y1) - half,
                               max(x0, x1) + half, max(y0, y1) + half))

    def cast(self, x, y, angle):
        dx, dy = math.cos(angle), math.sin(angle)
        best = math.inf
        for d, o, low, high in ((dx, x, 0.0, self.width), (dy, y, 0.0, self.height)):
            if d > 1e-12:
                best = min(best, (high - o) / d)
            elif d < -1e-12:
                best = min(best, (low - o) / d)
        for x0, y0, x1, y1 in self.boxes:
            t_near, t_far = -math.inf, math.inf
            for d, o, low, high in ((dx, x, x0, x1), (dy, y, y0, y1)):
                if abs(d) < 1e-12:
                    if o < low or o > high:
                        t_near, t_far = math.inf, -math.inf
                    continue
                a, b = (low - o) / d, (high - o) / d
                t_near, t_far = max(t_near, min(a, b)), min(t_far, max(a, b))
            if t_near <= t_far and t_near > 0.0:
                best = min(best, t_near)
        return best

    def free(self, x, y, clearance=0.35):
        if not (clearance <= x <= self.width - clearance and clearance <= y <= self.height -
                clearance):
            return False
        return all(not (x0 - clearance <= x <= x1 + clearance and y0 - clearance <= y <= y1 +
                        clearance) for x0, y0, x1, y1 in self.boxes)

    def path(self, start, goal, step=0.1):
        """A shortest 8-connected grid path (cell centres) from start to goal, or []."""
        columns, rows = int(self.width / step), int(self.height / step)

        def cell(p):
            return (min(columns - 1, max(0, int(p[0] / step))),
                    min(rows - 1, max(0, int(p[1] / step))))

        def centre(c):
            return ((c[0] + 0.5) * step, (c[1] + 0.5) * step)

        begin, end = cell(start), cell(goal)
        came = {begin: None}
        queue = collections.deque([begin])
        while queue:
            c = queue.popleft()
            if c == end:
                break
            for du in (-1, 0, 1):
                for dv in (-1, 0, 1):
                    n = (c[0] + du, c[1] + dv)
                    if n in came or not (0 <= n[0] < columns and 0 <= n[1] < rows):
                        continue
                    if n != end and not self.free(*centre(n)):
                        continue
                    came[n] = c
                    queue.append(n)
        if end not in came:
            return []
        cells = []
        c = end
        while c is not None:
            cells.append(centre(c))
            c = came[c]
        return list(reversed(cells))[1:] + [tuple(goal)]


def advance(robot, travel, turn=True):
    """Moves `robot` (a dict with x, y, yaw and path, its waypoints) up to `travel` m along its
    path, dropping the waypoints it reaches, and turns it along its way when `turn`. Returns the
    distance moved, m."""
    moved = 0.0
    while robot["path"] and travel > 0.0:
        wx, wy = robot["path"][0]
        dx, dy = wx - robot["x"], wy - robot["y"]
        d = math.hypot(dx, dy)
        if d < 1e-9:
            robot["path"].pop(0)
            continue
        step = min(d, travel)
        robot["x"] += dx / d * step
        robot["y"] += dy / d * step
        if turn:
            robot["yaw"] = math.atan2(dy, dx)
        moved += step
        travel -= step
        if step == d:
            robot["path"].pop(0)
    return moved


def marker_in_base(body_position, body_orientation, base_x, base_y, base_yaw):
    """A MAV's marker pose (under its body, z down, x along the body's) in a UGV's base_link (on
    the floor at base_x, base_y, yawed by base_yaw): ((x, y, z), (w, x, y, z)). The body's pose
    is in the world: position (x, y, z), orientation a quaternion (w, x, y, z)."""
    w, x, y, z = body_orientation
    # The marker 0.05 m (half the body's height) below the body centre, turned by pi about the
    # body's x axis: rotate (0, 0, -0.05) by the body's orientation.
    down = (-0.05 * 2 * (x * z + w * y), -0.05 * 2 * (y * z - w * x),
            -0.05 * (1 - 2 * (x * x + y * y)))
    wx, wy, wz = (body_position[0] + down[0], body_position[1] + down[1],
                  body_position[2] + down[2])
    # Into the base_link.
    dx, dy = wx - base_x, wy - base_y
    c, s = math.cos(base_yaw), math.sin(base_yaw)
    # q_base^-1 * q_body * q_x(pi)
    hw, hz = math.cos(-base_yaw / 2.0), math.sin(-base_yaw / 2.0)
    bw, bx, by, bz = (hw * w - hz * z, hw * x - hz * y, hw * y + hz * x, hw * z + hz * w)
    return (c * dx + s * dy, -s * dx + c * dy, wz), (-bx, bw, bz, -by)


def main():
    bridge, scene_path, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    scene = yaml.safe_load(open(scene_path))
    room = Room(scene)
    real = next(r for r in scene["robots"] if r["name"] == "ugv1")
    env = dict(os.environ)
    env["ROS_IP"] = "127.0.0.1"
    env["ROS_HOME"] = os.path.join(work, "ros_home")
    env.pop("ROS_HOSTNAME", None)
    failures = []
    children = []
    core = None

    def check(condition, what):
        if not condition:
            failures.append(what)

    try:
        port = free_port()
        core, _ = start_roscore(env, port)
        import rospy
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import OccupancyGrid, Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan
        rospy.init_node("ugvmav_hil_test", anonymous=True, disable_signals=True)

        clock = [0.0]
        rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()),
                         queue_size=10)
        goals = []
        rospy.Subscriber("/ugv1/goal", PoseStamped,
                         lambda m: goals.append((m.pose.position.x, m.pose.position.y)),
                         queue_size=10)
        maps = []
        rospy.Subscriber("/map", OccupancyGrid, maps.append, queue_size=1000)
        diagnostics = []
        rospy.Subscriber("/ugvmav/diagnostics", DiagnosticArray, diagnostics.append,
                         queue_size=1000)
        mav_truth = [None]
        rospy.Subscriber("/mav2/ground_truth/odom", Odometry,
                         lambda m: mav_truth.__setitem__(0, m.pose.pose), queue_size=10)
        marker_out = rospy.Publisher("/ugv1/marker_pose/mav2", PoseStamped, queue_size=100)
        odom_out = rospy.Publisher("/ugv1/odom", Odometry, queue_size=100)
        scan_out = rospy.Publisher("/ugv1/scan", LaserScan, queue_size=100)

        # The played robot: where it is, where it goes, what it drove.
        robot = {"x": float(real["pose"][0]), "y": float(real["pose"][1]),
                 "yaw": math.radians(real["pose"][2]), "path": [], "goal": None,
                 "driven": 0.0, "bad_sent": False}
        stop = threading.Event()

        def odometry(t, x=None, frame="ugv1/odom"):
            m = Odometry()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = frame
            m.child_frame_id = "ugv1/base_link"
            m.pose.pose.position.x = robot["x"] if x is None else x
            m.pose.pose.position.y = robot["y"]
            m.pose.pose.orientation.z = math.sin(robot["yaw"] / 2.0)
            m.pose.pose.orientation.w = math.cos(robot["yaw"] / 2.0)
            return m

        def scan(t, frame="ugv1/laser", beams=BEAMS):
            m = LaserScan()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = frame
            m.angle_min, m.angle_max = -math.pi / 2.0, math.pi / 2.0
            m.angle_increment = math.pi / (BEAMS - 1)
            m.range_min, m.range_max = 0.05, RANGE_MAX
            m.scan_time = 0.1
            ranges = []
            for k in range(beams):
                r = room.cast(robot["x"], robot["y"], robot["yaw"] + m.angle_min +
                              k * m.angle_increment)
                ranges.append(r if r <= RANGE_MAX else math.inf)
            m.ranges = ranges
            return m

        def marker(t, frame="ugv1/base_link"):
            """mav2's marker (under its body, z down, x along the body's) in ugv1's base_link."""
            m = PoseStamped()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = frame
            body = mav_truth[0]
            q = body.orientation
            (m.pose.position.x, m.pose.position.y, m.pose.position.z), \
                (m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y,
                 m.pose.orientation.z) = marker_in_base(
                    (body.position.x, body.position.y, body.position.z), (q.w, q.x, q.y, q.z),
                    robot["x"], robot["y"], robot["yaw"])
            return m

        def play():
            last, next_odom, next_scan, next_marker = None, 0.0, 0.0, 2.0
            while not stop.is_set():
                t = clock[0]
                if last is None or t <= last:
                    last = t if last is None else last
                    time.sleep(0.002)
                    continue
                dt, last = t - last, t
                talking = any(a <= t < b for a, b in TALKS)
                if not talking:
                    continue
                if goals and goals[-1] != robot["goal"]:
                    robot["goal"] = goals[-1]
                    robot["path"] = room.path((robot["x"], robot["y"]), robot["goal"])
                robot["driven"] += advance(robot, SPEED * dt)
                odom_now = t >= next_odom
                if odom_now:
                    next_odom = t + 0.05
                    odom_out.publish(odometry(t))
                if t >= next_scan:
                    next_scan = t + 0.1
                    scan_out.publish(scan(t))
                # A detection goes with an odometry message of its own stamp: the played robot
                # turns on the spot at once (a path's reversal flips its yaw between two odometry
                # messages), so the bridge's nearest odometry to another stamp could be the
                # flipped one and place mav2 mirrored.
                if (odom_now and t >= next_marker and t < 8.0 and
                        mav_truth[0] is not None):
                    next_marker = t + 0.2
                    marker_out.publish(marker(t))
                if t >= 5.0 and not robot["bad_sent"]:
                    # What the bridge must turn away, one of each.
                    robot["bad_sent"] = True
                    odom_out.publish(odometry(t, x=math.nan))
                    odom_out.publish(odometry(t, frame="elsewhere"))
                    odom_out.publish(odometry(t, x=500.0))
                    odom_out.publish(odometry(t - 3.0))
                    scan_out.publish(scan(t, beams=10))
                    scan_out.publish(scan(t, frame="base_scan"))
                    scan_out.publish(scan(t - 3.0))
                    if mav_truth[0] is not None:
                        marker_out.publish(marker(t, frame="ugv1/kinect_optical"))
                    negative = scan(t)
                    negative.ranges = [-1.0] + list(negative.ranges[1:])
                    scan_out.publish(negative)
                time.sleep(0.002)

        def connected():
            return odom_out.get_num_connections() > 0 and scan_out.get_num_connections() > 0

        out = os.path.join(work, "hil")
        player = threading.Thread(target=play, daemon=True)
        player.start()
        run = subprocess.Popen([bridge, scene_path, "--hil", "ugv1", "--rate", "1",
                                "--max-sim-time", "240", "--threads", "1", "--quiet", "--out",
                                out], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
        children.append(run)
        wait_for(connected, 60, "the bridge to subscribe to the played robot")
        _, stderr = run.communicate(timeout=400)
        stop.set()
        player.join(timeout=10)
        time.sleep(0.5)
        check(run.returncode == 0, "HIL run: exit %d, stderr %r" % (run.returncode, stderr))
        summary = json.load(open(os.path.join(out, "summary.json")))
        hil = summary["ros"]["hil"]["ugv1"]
        check(summary["stop_reason"] == "completed" and summary["coverage_F"] >= 0.99,
              "HIL run: %s with coverage of F %.3f" % (summary["stop_reason"],
                                                       summary["coverage_F"]))
        # Its detections place mav2 where it is (Eq. 12 through base_link): a fix put wrong would
        # show as an estimate off by up to the marker's distance.
        check(hil["marker_fixes"] >= 10 and summary["mav_pose_error_m"]["max"] < 0.3,
              "HIL: %d of ugv1's marker detections fixed mav2; MAV estimate error up to %.2f m"
              % (hil["marker_fixes"], summary["mav_pose_error_m"]["max"]))
        check(hil["odometry_messages"] > 200 and hil["scans_mapped"] > 100,
              "HIL: %d odometry messages taken, %d scans mapped" % (hil["odometry_messages"],
                                                                    hil["scans_mapped"]))
        lost = hil["lost"]
        check(len(lost) == 3 and lost[0]["from"] < 0.1 and 0.9 < lost[0]["to"] < 2.0 and
              10.5 < lost[1]["from"] < 12.0 and 13.4 < lost[1]["to"] < 15.0 and
              18.5 < lost[2]["from"] < 20.0 and lost[2]["to"] is None,
              "HIL: lost episodes %r" % lost)
        check(summary["sim_time_s"] > lost[2]["from"],
              "HIL: the run ended (%.1f s) before ugv1 was lost for good" % summary["sim_time_s"])
        check(len(goals) >= 1 and robot["driven"] > 1.0,
              "HIL: %d goals received, %.2f m driven" % (len(goals), robot["driven"]))
        dropped = summary["ros"]["dropped"]
        for topic, reason in (("/ugv1/odom", "invalid"), ("/ugv1/odom", "frame"),
                              ("/ugv1/odom", "outside"), ("/ugv1/odom", "stale"),
                              ("/ugv1/scan", "size"), ("/ugv1/scan", "frame"),
                              ("/ugv1/scan", "stale"), ("/ugv1/scan", "invalid"),
                              ("/ugv1/marker_pose/mav2", "frame")):
            check(dropped.get(topic, {}).get(reason, 0) >= 1,
                  "HIL: no %s message on %s dropped (%r)" % (reason, topic, dropped))
        # The played robot's scans are mapped: before the simulated pair could have seen them
        # (5 s: it starts in the first bay), cells of the last bay are free in /map.
        early = [m for m in maps if m.header.stamp.to_sec() <= 5.0]
        seen = 0
        if early:
            m = early[-1]
            res, ox = m.info.resolution, m.info.origin.position.x
            for row in range(m.info.height):
                for column in range(m.info.width):
                    if m.data[row * m.info.width + column] == 0 and \
                            ox + (column + 0.5) * res > 25.0:
                        seen += 1
        check(seen > 500, "HIL: %d free cells past x = 25 m in /map by 5 s" % seen)
        levels = {}
        for array in diagnostics:
            for status in array.status:
                levels.setdefault(status.name, set()).add(ord(status.level) if isinstance(
                    status.level, bytes) else status.level)
        check(DiagnosticStatus.ERROR in levels.get("ugvmav: ugv1", set()) and
              DiagnosticStatus.OK in levels.get("ugvmav: ugv1", set()),
              "diagnostics: ugv1's levels %r" % levels.get("ugvmav: ugv1"))
        keys = {v.key for array in diagnostics for s in array.status for v in s.values}
        check("dropped /ugv1/odom invalid" in keys and "received /ugv1/scan" in keys,
              "diagnostics: keys %r" % sorted(keys))

        # Master restart: the bridge goes on and is heard again once roscore is back, and a node
        # started afterwards reaches its subscription (ugv2's commands).
        out = os.path.join(work, "restart")
        run = subprocess.Popen([bridge, scene_path, "--rate", "1", "--max-sim-time", "600",
                                "--threads", "1", "--quiet", "--external", "ugv2", "--out", out],
                               env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        children.append(run)

        def echo(topic, seconds):
            try:
                return subprocess.run(["rostopic", "echo", "-n", "1", topic], env=env,
                                      capture_output=True, text=True,
                                      timeout=seconds).returncode == 0
            except subprocess.TimeoutExpired:
                return False

        check(echo("/clock", 60), "restart: no /clock before the restart")
        stop_roscore(core)
        time.sleep(3.0)
        core, _ = start_roscore(env, port)
        check(echo("/clock", 30), "restart: no /clock after the master came back")
        check(echo("/map", 30), "restart: no latched /map after the master came back")
        try:
            subprocess.run(["rostopic", "pub", "-r", "10", "/ugv2/cmd_vel", "geometry_msgs/Twist",
                            "{angular: {z: 0.3}}"], env=env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=6)
        except subprocess.TimeoutExpired:
            pass
        run.send_signal(signal.SIGINT)
        _, stderr = run.communicate(timeout=120)
        check(run.returncode == 0, "restart run: exit %d, stderr %r" % (run.returncode, stderr))
        if run.returncode == 0:
            ros = json.load(open(os.path.join(out, "summary.json")))["ros"]
            check(ros["master_lost"] >= 1 and ros["master_reconnections"] >= 1,
                  "restart: master lost %d, reconnections %d" % (ros["master_lost"],
                                                                 ros["master_reconnections"]))
            check(ros["external"]["ugv2"]["commands"] >= 10,
                  "restart: %d commands reached ugv2 from a node started after the restart"
                  % ros["external"]["ugv2"]["commands"])
        rospy.signal_shutdown("done")
    except Exception as error:  # a timeout above: reported, and everything stopped
        failures.append("%s: %s" % (type(error).__name__, error))
    finally:
        stop_all(children, core)
    report(failures, "ros hil")


if __name__ == "__main__":
    main()
