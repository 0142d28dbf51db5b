#!/usr/bin/python3
"""Hardware-in-the-loop test of the ROS bridge with a real MAV, with its own roscore on a free
loopback port.

The test plays a real pair of SCENE (tests/scenes/hil_room.yaml, run with --hil ugv1,mav2): ugv1
as in ros_hil_test.py (odometry, laser scans cast against the hall's walls, goals followed) and
its detections of mav2's marker (each MARKER_LATENCY late); mav2 flying the goals it is sent
(the point behind its UGV while passive), its odometry from where it took off (its start pose)
and drifting (x off by DRIFT per metre flown), its sonar ring cast against the walls, and its
downward depth frames, which see a table top that only it can see (a
"shelf" at 0.7 m that the laser passes under). The bridge must place mav2 with its odometry and
move map -> mav2/odom with ugv1's marker fixes, so that the shelf's marks in the run's map lie
where the shelf is, not where the drifted odometry would put them; it must map mav2's sonar
readings and depth frames, and turn away and count bad ones.
Usage: ros_hil_mav_test.py UGVMAV_ROS SCENE WORK_DIR"""
import json
import math
import os
import struct
import subprocess
import sys
import threading
import time

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from roscore import free_port, report, start_roscore, stop_all, wait_for  # noqa: E402
from ros_hil_test import BEAMS, RANGE_MAX, SPEED, Room, advance, marker_in_base  # noqa: E402

RUN_TIME = 40.0  # simulated s
MAV_SPEED = 0.5  # m/s, horizontal and vertical
MARKER_LATENCY = 0.1  # s from a marker detection's stamp to its message (< the stale limit)
DRIFT = 0.1  # m of odometry error along x per m flown horizontally
SHELF = (26.5, 2.05, 27.5, 2.85, 0.7)  # x0, y0, x1, y1, top (m): seen by mav2's depth only
TRANSDUCERS, SONAR_MIN, SONAR_MAX = 8, 0.2, 5.0  # the scene's sonar (its defaults)
FAN, BEAM_WIDTH = 7, math.radians(30.0)
DEPTH_COLUMNS, DEPTH_ROWS = 20, 15
FOV_H, FOV_V, DEPTH_MIN, DEPTH_MAX = math.radians(58.0), math.radians(45.0), 0.5, 4.0


def quaternion(yaw):
    return (math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0))


def main():
    bridge, scene_path, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    scene = yaml.safe_load(open(scene_path))
    room = Room(scene)
    start_ugv = next(r for r in scene["robots"] if r["name"] == "ugv1")["pose"]
    start_mav = next(r for r in scene["robots"] if r["name"] == "mav2")["pose"]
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
        core, _ = start_roscore(env, free_port())
        import rospy
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan, PointCloud2, PointField, Range
        from std_msgs.msg import String
        from tf2_msgs.msg import TFMessage
        rospy.init_node("ugvmav_hil_mav_test", anonymous=True, disable_signals=True)

        clock = [0.0]
        rospy.Subscriber("/clock", Clock, lambda m: clock.__setitem__(0, m.clock.to_sec()),
                         queue_size=10)
        ugv_goals, mav_goals, roles = [], [], []
        rospy.Subscriber("/ugv1/goal", PoseStamped,
                         lambda m: ugv_goals.append((m.pose.position.x, m.pose.position.y)),
                         queue_size=10)
        rospy.Subscriber("/mav2/goal", PoseStamped,
                         lambda m: mav_goals.append((m.pose.position.x, m.pose.position.y,
                                                     m.pose.position.z)), queue_size=100)
        rospy.Subscriber("/mav2/role", String, lambda m: roles.append(m.data), queue_size=10)
        corrections = []  # (stamp, x, y) of map -> mav2/odom

        def on_tf(message):
            for t in message.transforms:
                if t.header.frame_id == "map" and t.child_frame_id == "mav2/odom":
                    corrections.append((t.header.stamp.to_sec(), t.transform.translation.x,
                                        t.transform.translation.y, t.transform.translation.z))
        rospy.Subscriber("/tf", TFMessage, on_tf, queue_size=1000)
        ugv_odom = rospy.Publisher("/ugv1/odom", Odometry, queue_size=100)
        ugv_scan = rospy.Publisher("/ugv1/scan", LaserScan, queue_size=100)
        ugv_marker = rospy.Publisher("/ugv1/marker_pose/mav2", PoseStamped, queue_size=100)
        mav_odom = rospy.Publisher("/mav2/odom", Odometry, queue_size=100)
        mav_sonar = [rospy.Publisher("/mav2/sonar/%d" % k, Range, queue_size=100)
                     for k in range(TRANSDUCERS)]
        mav_depth = rospy.Publisher("/mav2/depth/points", PointCloud2, queue_size=20)

        ugv = {"x": float(start_ugv[0]), "y": float(start_ugv[1]),
               "yaw": math.radians(start_ugv[2]), "path": [], "goal": None}
        mav = {"x": float(start_mav[0]), "y": float(start_mav[1]), "z": 0.05,
               "yaw": math.radians(start_mav[2]), "path": [], "goal": None, "flown": 0.0,
               "drift": 0.0, "drift_at_fix": 0.0, "bad_sent": False, "airborne": False}
        stop = threading.Event()

        def odometry(t, name, x, y, z, yaw):
            m = Odometry()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = name + "/odom"
            m.child_frame_id = name + "/base_link"
            m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z = x, y, z
            q = quaternion(yaw)
            m.pose.pose.orientation.w, m.pose.pose.orientation.z = q[0], q[3]
            return m

        def mav_odometry(t, z=None):
            """mav2's drifted pose in its odom frame, whose origin is its start pose."""
            x0, y0, yaw0 = float(start_mav[0]), float(start_mav[1]), math.radians(start_mav[2])
            dx, dy = mav["x"] + mav["drift"] - x0, mav["y"] - y0
            c, s = math.cos(yaw0), math.sin(yaw0)
            return odometry(t, "mav2", c * dx + s * dy, -s * dx + c * dy,
                            mav["z"] if z is None else z, mav["yaw"] - yaw0)

        def scan(t):
            m = LaserScan()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = "ugv1/laser"
            m.angle_min, m.angle_max = -math.pi / 2.0, math.pi / 2.0
            m.angle_increment = math.pi / (BEAMS - 1)
            m.range_min, m.range_max = 0.05, RANGE_MAX
            ranges = []
            for k in range(BEAMS):
                r = room.cast(ugv["x"], ugv["y"], ugv["yaw"] + m.angle_min + k * m.angle_increment)
                ranges.append(r if r <= RANGE_MAX else math.inf)
            m.ranges = ranges
            return m

        def marker(t):
            m = PoseStamped()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = "ugv1/base_link"
            (m.pose.position.x, m.pose.position.y, m.pose.position.z), \
                (m.pose.orientation.w, m.pose.orientation.x, m.pose.orientation.y,
                 m.pose.orientation.z) = marker_in_base(
                    (mav["x"], mav["y"], mav["z"]), quaternion(mav["yaw"]), ugv["x"], ugv["y"],
                    ugv["yaw"])
            return m

        def sonar(t, k, frame=None, value=None):
            """Transducer k: the nearest wall over its beam's fan of rays, +Inf past its range."""
            m = Range()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = frame or "mav2/sonar_%d" % k
            m.radiation_type = Range.ULTRASOUND
            m.field_of_view = BEAM_WIDTH
            m.min_range, m.max_range = SONAR_MIN, SONAR_MAX
            axis = mav["yaw"] + 2.0 * math.pi * k / TRANSDUCERS
            nearest = min(room.cast(mav["x"], mav["y"], axis + BEAM_WIDTH * (j / (FAN - 1) - 0.5))
                          for j in range(FAN))
            m.range = value if value is not None else (
                nearest if nearest <= SONAR_MAX else math.inf)
            return m

        def depth(t, frame="mav2/depth_optical", fields="xyz", short=False):
            """An organized frame looking down: the floor, and the shelf's top under it (NaN for
            no return). Optical frame: x = body -y, y = body -x, z = body -z (down)."""
            m = PointCloud2()
            m.header.stamp = rospy.Time.from_sec(t)
            m.header.frame_id = frame
            m.height, m.width = DEPTH_ROWS, DEPTH_COLUMNS
            m.fields = [PointField(name, 4 * i, PointField.FLOAT32, 1)
                        for i, name in enumerate(fields)]
            m.is_bigendian, m.point_step = False, 12
            m.row_step = m.point_step * m.width
            c, s = math.cos(mav["yaw"]), math.sin(mav["yaw"])
            data = bytearray()
            for v in range(DEPTH_ROWS):
                b = math.tan(FOV_V / 2.0) * (2.0 * (v + 0.5) / DEPTH_ROWS - 1.0)
                for u in range(DEPTH_COLUMNS):
                    a = math.tan(FOV_H / 2.0) * (2.0 * (u + 0.5) / DEPTH_COLUMNS - 1.0)
                    # The ray in the body frame per unit of depth: (-b, -a, -1).
                    point = (math.nan,) * 3
                    for top in (SHELF[4], 0.0):
                        z = mav["z"] - top
                        if z <= 0.0:
                            continue
                        wx = mav["x"] + c * (-b * z) - s * (-a * z)
                        wy = mav["y"] + s * (-b * z) + c * (-a * z)
                        on_shelf = SHELF[0] <= wx <= SHELF[2] and SHELF[1] <= wy <= SHELF[3]
                        if top > 0.0 and not on_shelf:
                            continue
                        # The floor beyond a wall is not seen (the wall's face is: no return
                        # kept here).
                        if DEPTH_MIN <= z <= DEPTH_MAX and room.free(wx, wy, 0.0):
                            point = (a * z, b * z, z)
                        break
                    data += struct.pack("<fff", *point)
            m.data = bytes(data[:-12] if short else data)
            m.is_dense = False
            return m

        def move_ugv(dt):
            if ugv_goals and ugv_goals[-1] != ugv["goal"]:
                ugv["goal"] = ugv_goals[-1]
                ugv["path"] = room.path((ugv["x"], ugv["y"]), ugv["goal"])
            advance(ugv, SPEED * dt)

        def move_mav(dt):
            """Takes off straight up to the goal's height (over the shelf, which its depth frames
            then see whole, whatever the first goals are); then flies to the goal over a grid path
            of its own (a new path when the goal moved by more than 0.3 m), at MAV_SPEED."""
            if not mav_goals:
                return
            goal = mav_goals[-1]
            step = MAV_SPEED * dt
            mav["z"] += max(-step, min(step, goal[2] - mav["z"]))
            if not mav["airborne"]:
                mav["airborne"] = abs(goal[2] - mav["z"]) < 0.01
                return
            if mav["goal"] is None or math.hypot(goal[0] - mav["goal"][0],
                                                 goal[1] - mav["goal"][1]) > 0.3:
                mav["path"] = room.path((mav["x"], mav["y"]), goal[:2])
            elif mav["path"]:
                mav["path"][-1] = goal[:2]
            mav["goal"] = goal
            moved = advance(mav, step, turn=False)  # it keeps its heading
            mav["flown"] += moved
            mav["drift"] += DRIFT * moved

        def play():
            last = None
            late_markers = []  # (when to publish, detection, mav2's drift at its stamp)
            next_ugv, next_scan, next_marker, next_sonar, next_depth = 1.0, 1.0, 1.0, 1.0, 1.0
            while not stop.is_set():
                t = clock[0]
                if last is None or t <= last:
                    last = t if last is None else last
                    time.sleep(0.002)
                    continue
                dt, last = t - last, t
                if t < 1.0:
                    continue
                move_ugv(dt)
                move_mav(dt)
                if t >= next_ugv:
                    next_ugv = t + 0.05
                    ugv_odom.publish(odometry(t, "ugv1", ugv["x"], ugv["y"], 0.0, ugv["yaw"]))
                    mav_odom.publish(mav_odometry(t))
                if t >= next_scan:
                    next_scan = t + 0.1
                    ugv_scan.publish(scan(t))
                if t >= next_marker:
                    next_marker = t + 0.2
                    if math.hypot(mav["x"] - ugv["x"], mav["y"] - ugv["y"]) < 3.0:
                        # A tracker's latency: each detection comes MARKER_LATENCY after its
                        # stamp (the poses at the stamp), while mav2 climbs or descends.
                        late_markers.append((t + MARKER_LATENCY, marker(t), mav["drift"]))
                while late_markers and late_markers[0][0] <= t:
                    _, message, drift = late_markers.pop(0)
                    ugv_marker.publish(message)
                    mav["drift_at_fix"] = drift
                if t >= next_sonar and mav["z"] > 0.5:
                    next_sonar = t + 0.1
                    for k in range(TRANSDUCERS):
                        mav_sonar[k].publish(sonar(t, k))
                if t >= next_depth:
                    next_depth = t + 0.25
                    mav_depth.publish(depth(t))
                if t >= 5.0 and not mav["bad_sent"]:
                    # What the bridge must turn away, one of each.
                    mav["bad_sent"] = True
                    mav_odom.publish(mav_odometry(t, z=40.0))
                    mav_sonar[0].publish(sonar(t, 0, value=math.nan))
                    mav_sonar[1].publish(sonar(t, 1, frame="mav2/sonar_0"))
                    mav_sonar[2].publish(sonar(t - 3.0, 2))
                    mav_depth.publish(depth(t, frame="mav2/base_link"))
                    mav_depth.publish(depth(t, fields="xy"))
                    mav_depth.publish(depth(t, short=True))
                    mav_depth.publish(depth(t))  # faster than the depth sensor's rate
                time.sleep(0.002)

        def connected():
            return all(p.get_num_connections() > 0 for p in
                       [ugv_odom, ugv_scan, ugv_marker, mav_odom, mav_depth] + mav_sonar)

        out = os.path.join(work, "hil_mav")
        player = threading.Thread(target=play, daemon=True)
        player.start()
        run = subprocess.Popen([bridge, scene_path, "--hil", "ugv1,mav2", "--rate", "1",
                                "--max-sim-time", str(RUN_TIME), "--threads", "1", "--quiet",
                                "--out", out], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        children.append(run)
        wait_for(connected, 60, "the bridge to subscribe to the played robots")
        _, stderr = run.communicate(timeout=300)
        stop.set()
        player.join(timeout=10)
        check(run.returncode == 0, "HIL MAV run: exit %d, stderr %r" % (run.returncode, stderr))
        summary = json.load(open(os.path.join(out, "summary.json")))
        hil = summary["ros"]["hil"]
        real = hil.get("mav2", {})
        check(real.get("odometry_messages", 0) > 300 and real.get("sonar_mapped", 0) > 100 and
              real.get("depth_mapped", 0) > 40,
              "HIL MAV: taken %r" % real)
        check(hil.get("ugv1", {}).get("marker_fixes", 0) > 50,
              "HIL MAV: %r of ugv1's marker detections taken" % hil.get("ugv1"))
        check(len(mav_goals) >= 5 and mav["flown"] > 2.0 and roles[:1] == ["passive"],
              "HIL MAV: %d goals received, %.2f m flown, roles %r" % (len(mav_goals),
                                                                     mav["flown"], roles))
        dropped = summary["ros"]["dropped"]
        for topic, reason in (("/mav2/odom", "outside"), ("/mav2/sonar/0", "invalid"),
                              ("/mav2/sonar/1", "frame"), ("/mav2/sonar/2", "stale"),
                              ("/mav2/depth/points", "frame"), ("/mav2/depth/points", "invalid"),
                              ("/mav2/depth/points", "size"), ("/mav2/depth/points", "rate")):
            check(dropped.get(topic, {}).get(reason, 0) >= 1,
                  "HIL MAV: no %s message on %s dropped (%r)" % (reason, topic, dropped))
        # mav2's odom frame starts at its start pose, and the fixes moved it by the drift: map ->
        # mav2/odom's x is the start's minus the drift (within what the fix's pose pairing
        # leaves).
        check(mav["drift_at_fix"] > 0.2 and corrections and
              abs(corrections[-1][1] - (float(start_mav[0]) - mav["drift_at_fix"])) < 0.1 and
              abs(corrections[-1][2] - float(start_mav[1])) < 0.1,
              "HIL MAV: drift %.2f m at the last fix, last map -> mav2/odom %r" % (
                  mav["drift_at_fix"], corrections[-1:] if corrections else None))
        # A fix moves mav2's odom frame in x, y and yaw only: its height stays its odometry's
        # (a late detection, taken while mav2 climbed, must not lift the frame).
        check(corrections and max(abs(c[3]) for c in corrections) < 0.05,
              "HIL MAV: map -> mav2/odom's height reached %.3f m" % (
                  max(abs(c[3]) for c in corrections) if corrections else math.nan))
        # The shelf's marks: the elevated region (the summary's count; the picture's robots and
        # frontier arrows hide some of its cells) is at least 40 cells, and final.png's visible
        # marks (the region, and cloud tops above 0.4 m: the shelf is the only elevated thing in
        # the hall) lie on the shelf, as mav2's frames saw it: the hall's free floor has few
        # elsewhere (cells on or beside walls are issue 19's elevated-map question, not where the
        # bridge put the data).
        from PIL import Image
        info = yaml.safe_load(open(os.path.join(out, "map.yaml")))
        resolution, origin = info["resolution"], info["origin"]
        image = Image.open(os.path.join(out, "final.png")).convert("RGB")
        width, height = image.size
        pixels = image.load()
        on, off = 0, 0
        for py in range(height):
            for px in range(width):
                r, g, b = pixels[px, py]
                elevated = (r, g, b) == (250, 190, 80)
                # A cloud top's colour: (150 - 30 t, 200 - 170 t, 235 - 60 t), t = (top - 0.1)
                # / 1.1; above 0.4 m: t >= 0.27.
                top = 120 <= r <= 150 and 30 <= g <= 154 and 175 <= b <= 235
                if not (elevated or top):
                    continue
                x = origin[0] + (px + 0.5) * resolution
                y = origin[1] + (height - 1 - py + 0.5) * resolution
                near = SHELF[0] - 0.3 <= x <= SHELF[2] + 0.3 and SHELF[1] - 0.3 <= y <= SHELF[3] + 0.3
                on += near
                off += not near and room.free(x, y, 0.1)
        cells = summary["elevated_cells"]
        print("HIL MAV: elevated region %d cells; in final.png %d marks on the shelf, %d elsewhere;"
              " taken %r" % (cells, on, off, real), flush=True)
        check(cells >= 40 and on >= 1 and off <= 0.1 * cells,
              "HIL MAV: elevated region %d cells; in final.png %d marks on the shelf, %d "
              "elsewhere" % (cells, on, off))
        rospy.signal_shutdown("done")
    except Exception as error:  # a timeout above: reported, and everything stopped
        failures.append("%s: %s" % (type(error).__name__, error))
    finally:
        stop_all(children, core)
    report(failures, "ros hil mav")


if __name__ == "__main__":
    main()
