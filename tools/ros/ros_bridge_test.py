#!/usr/bin/python3
"""Integration test of the ROS bridge: starts its own roscore on a free loopback port, runs
ugvmav_ros on a scene for a few simulated seconds, and checks what arrives on the topics
(types, frames, rates in simulation time, the final /map against the run's map.pgm).
Usage: ros_bridge_test.py UGVMAV_ROS SCENE WORK_DIR"""
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from roscore import free_port, report, start_roscore, stop_all, wait_for  # noqa: E402


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    # P5, optional comments, width height, maxval
    tokens = []
    i = 0
    while len(tokens) < 4:
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            while data[i:i + 1] != b"\n":
                i += 1
            continue
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        tokens.append(data[i:j])
        i = j
    width, height = int(tokens[1]), int(tokens[2])
    return width, height, data[i + 1:i + 1 + width * height]


def cast_max(sense):
    import json
    return json.loads(sense.stdout)["range_max"]


def main():
    bridge, scene, work = sys.argv[1], sys.argv[2], sys.argv[3]
    os.makedirs(work, exist_ok=True)
    env = dict(os.environ)
    env["ROS_IP"] = "127.0.0.1"
    env["ROS_HOME"] = os.path.join(work, "ros_home")
    env.pop("ROS_HOSTNAME", None)
    failures = []

    # No master: one clear message, exit 2, nothing written.
    env_none = dict(env, ROS_MASTER_URI="http://127.0.0.1:%d" % free_port())
    out_none = os.path.join(work, "no_master")
    result = subprocess.run([bridge, scene, "--max-rate", "--out", out_none], env=env_none,
                            capture_output=True, text=True, timeout=60)
    if result.returncode != 2 or "no ROS master" not in result.stderr or os.path.exists(out_none):
        failures.append("no master: exit %d, stderr %r" % (result.returncode, result.stderr))

    # Bad options: one message naming the option, exit 2, nothing written (checked before the
    # master is looked for: none is needed).
    for arguments, message in ((["--hil", "nobody"], "--hil: 'nobody' is not a robot"),
                               (["--hil", "ugv1", "--max-rate"], "--max-rate: a run with real"),
                               (["--hil", "ugv1", "--external", "ugv1"],
                                "--hil and --external: ugv1"),
                               (["--hil", "ugv1,ugv1"], "--hil: ugv1 is named twice"),
                               (["--external", "nobody"], "--external: 'nobody' is not a robot"),
                               (["--data-timeout", "0"], "--data-timeout: must lie in"),
                               (["--rate", "0"], "--rate: must lie in")):
        out_bad = os.path.join(work, "bad_option")
        result = subprocess.run([bridge, scene, "--out", out_bad] + arguments, env=env_none,
                                capture_output=True, text=True, timeout=60)
        if result.returncode != 2 or message not in result.stderr or os.path.exists(out_bad):
            failures.append("%r: exit %d, stderr %r" % (arguments, result.returncode,
                                                         result.stderr))

    children = []  # every bridge started, killed at the end if still running

    def start(arguments):
        child = subprocess.Popen([bridge, scene] + arguments, env=env, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        children.append(child)
        return child

    # --wait-master: the bridge waits for a master that comes up a second after it started.
    port = free_port()
    env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % port
    waiting = start(["--wait-master", "60", "--max-rate", "--max-sim-time", "2", "--threads",
                     "1", "--quiet", "--out", os.path.join(work, "waited")])
    time.sleep(1.0)
    core = None
    try:
        core, uri = start_roscore(env, port)
        import rospy
        from rosgraph_msgs.msg import Clock
        rospy.init_node("ugvmav_test", anonymous=True, disable_signals=True)
        latest_clock = [0.0]

        def on_clock(message):
            latest_clock[0] = message.clock.to_sec()

        rospy.Subscriber("/clock", Clock, on_clock, queue_size=1000)

        _, stderr = waiting.communicate(timeout=120)
        if waiting.returncode != 0:
            failures.append("--wait-master: exit %d, %r" % (waiting.returncode, stderr))
        # Ctrl-C: the run ends with its outputs written, marked interrupted.
        out_stopped = os.path.join(work, "stopped")
        latest_clock[0] = 0.0
        stopped = start(["--rate", "1", "--max-sim-time", "600", "--threads", "1", "--quiet",
                         "--out", out_stopped])
        wait_for(lambda: latest_clock[0] > 1.0, 120, "the interrupted run's clock")
        stopped.send_signal(signal.SIGINT)
        _, stderr = stopped.communicate(timeout=120)
        import json
        summary_path = os.path.join(out_stopped, "summary.json")
        if stopped.returncode != 0 or not os.path.exists(summary_path) or \
                json.load(open(summary_path))["stop_reason"] != "interrupted":
            failures.append("SIGINT: exit %d, %r" % (stopped.returncode, stderr))

        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import OccupancyGrid, Odometry
        from sensor_msgs.msg import LaserScan, PointCloud2, Range
        from std_msgs.msg import String
        from tf2_msgs.msg import TFMessage
        from visualization_msgs.msg import Marker, MarkerArray

        received = {}

        def keep(topic):
            received[topic] = []
            return lambda message: received[topic].append(message)

        topics = [("/clock", Clock), ("/ugv1/scan", LaserScan), ("/ugv1/odom", Odometry),
                  ("/mav1/odom", Odometry), ("/mav1/ground_truth/odom", Odometry),
                  ("/mav1/sonar/0", Range), ("/mav1/depth/points", PointCloud2),
                  ("/mav1/role", String), ("/map", OccupancyGrid), ("/tf", TFMessage),
                  ("/tf_static", TFMessage), ("/frontiers", MarkerArray),
                  ("/allocation", MarkerArray), ("/aerial_cloud", PointCloud2),
                  ("/ugv1/marker_pose/mav1", PoseStamped)]
        for topic, kind in topics:
            rospy.Subscriber(topic, kind, keep(topic), queue_size=100000)
        out = os.path.join(work, "run")
        sim = 6.0
        result = subprocess.run([bridge, scene, "--rate", "2", "--max-sim-time", str(sim),
                                 "--threads", "1", "--quiet", "--wait-subscribers", "60",
                                 "--out", out], env=env,
                                capture_output=True, text=True, timeout=300)
        if result.returncode != 0:
            failures.append("bridge run: exit %d, stderr %r" % (result.returncode, result.stderr))
        time.sleep(1.0)  # the last messages in flight

        def check(condition, what):
            if not condition:
                failures.append(what)

        clock = [m.clock.to_sec() for m in received["/clock"]]
        check(len(clock) > 0 and max(clock) >= sim - 0.01, "clock: %d messages, up to %s" %
              (len(clock), max(clock) if clock else None))
        check(all(b >= a for a, b in zip(clock, clock[1:])), "clock goes backwards")
        scans = received["/ugv1/scan"]
        # 10 Hz in simulation time; those published before the subscription connected are lost.
        check(len(scans) >= 0.6 * sim * 10, "scan: %d messages in %g s" % (len(scans), sim))
        for scan in scans[:5]:
            check(scan.header.frame_id == "ugv1/laser", "scan frame %s" % scan.header.frame_id)
            check(len(scan.ranges) == 361, "scan beams %d" % len(scan.ranges))
            check(abs(scan.range_max - 8.0) < 1e-6, "scan range_max %g" % scan.range_max)
            check(all(r == float("inf") or scan.range_min <= r < scan.range_max
                      for r in scan.ranges), "scan range outside its limits (no return: +Inf)")
            stamp = scan.header.stamp.to_sec()
            check(abs(stamp * 10 - round(stamp * 10)) < 1e-6, "scan stamp %r off 10 Hz" % stamp)
        stamps = [s.header.stamp.to_sec() for s in scans]
        check(all(abs(b - a - 0.1) < 1e-6 for a, b in zip(stamps, stamps[1:])),
              "scan stamps not 0.1 s apart: %r" % stamps[:10])
        # The scan is the simulation's: against an independent noise-free cast (`ugvmav sense`)
        # from ugv1's pose at the first scan's stamp (its odom, published a step of 5 ms later,
        # when the UGV moves 3 mm at most), the ranges differ by the LRF's noise.
        import math
        odoms = [(m.header.stamp.to_sec(), m.pose.pose) for m in received["/ugv1/odom"]]
        picked = [(m, min(odoms, key=lambda o: abs(o[0] - m.header.stamp.to_sec())))
                  for m in scans] if odoms else []
        picked = [(m, o[1]) for m, o in picked if abs(o[0] - m.header.stamp.to_sec()) <= 0.006]
        check(len(picked) >= 1, "scan: no ugv1 odom within a step of any scan's stamp")
        if picked:
            scan, pose = picked[0]  # the other robots still by their starts, where sense has them
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            sense = subprocess.run(
                [os.path.join(os.path.dirname(bridge), "ugvmav"), "sense", scene, "--robot", "ugv1",
                 "--sensor", "lrf", "--noise", "off", "--pose",
                 "%.6f,%.6f,%.6f" % (pose.position.x, pose.position.y, math.degrees(yaw))],
                capture_output=True, text=True, timeout=60)
            import json
            cast = json.loads(sense.stdout)["ranges"] if sense.returncode == 0 else []
            pairs = [(a, b) for a, b in zip(scan.ranges, cast)
                     if math.isfinite(a) and b < cast_max(sense)] if cast else []
            errors = sorted(abs(a - b) for a, b in pairs)
            check(len(cast) == len(scan.ranges) and len(errors) > 100 and
                  errors[len(errors) // 2] < 0.02 and errors[int(0.9 * len(errors))] < 0.05,
                  "scan at %.1f s against a noise-free cast: %d beams, median error %s" % (
                      scan.header.stamp.to_sec(), len(errors),
                      errors[len(errors) // 2] if errors else None) +
                  " (80/90/99 %%: %r)" % ([errors[int(q * len(errors))] for q in (0.8, 0.9, 0.99)]
                                           if errors else None,))
        sonar = received["/mav1/sonar/0"]
        check(len(sonar) >= 0.6 * sim * 10, "sonar: %d messages" % len(sonar))
        check(all(m.radiation_type == Range.ULTRASOUND and m.header.frame_id == "mav1/sonar_0"
                  for m in sonar), "sonar type or frame")
        check(all(m.range == float("inf") or m.min_range <= m.range <= m.max_range
                  for m in sonar), "sonar range outside its limits")
        depth = received["/mav1/depth/points"]
        check(len(depth) >= 1 and all(m.header.frame_id == "mav1/depth_optical" and
                                      [f.name for f in m.fields] == ["x", "y", "z"] and
                                      m.height == 1 and m.width * m.point_step == len(m.data)
                                      for m in depth),
              "depth points: %d messages %r" % (len(depth), [
                  (m.header.frame_id, [f.name for f in m.fields], m.point_step, m.width)
                  for m in depth[:1]]))
        check([m.data for m in received["/mav1/role"]][:1] == ["passive"],
              "role: %r" % [m.data for m in received["/mav1/role"]])
        for topic in ("/ugv1/odom", "/mav1/odom", "/mav1/ground_truth/odom"):
            odom = received[topic]
            check(len(odom) >= 0.6 * sim * 50, "%s: %d messages" % (topic, len(odom)))
        check(all(m.header.frame_id == "ugv1/odom" and m.child_frame_id == "ugv1/base_link"
                  for m in received["/ugv1/odom"]), "ugv1 odom frames")
        # tf: one tree from map down to every sensor frame.
        def tf_chain(frame):
            """The frames from `frame` up its parents on /tf_static and /tf so far."""
            parents = {}
            for message in received["/tf_static"] + received["/tf"]:
                for t in message.transforms:
                    parents[t.child_frame_id] = t.header.frame_id
            chain, f = [frame], frame
            while f in parents and len(chain) < 10:
                f = parents[f]
                chain.append(f)
            return chain

        for frame in ("ugv1/laser", "mav1/sonar_0", "mav1/depth_optical", "mav3/base_link",
                      "ugv1/kinect_optical_mav1"):
            chain = tf_chain(frame)
            check(chain[-1] == "map", "tf: %s does not lead to map (%r)" % (frame, chain))
        # One transform per frame and stamp (tf2 drops a repeat with TF_REPEATED_DATA).
        seen, repeats = set(), []
        for message in received["/tf"]:
            for t in message.transforms:
                key = (t.child_frame_id, t.header.stamp.to_nsec())
                if key in seen:
                    repeats.append(key)
                seen.add(key)
        check(not repeats, "tf: %d transforms repeat a frame's stamp (%r)" % (len(repeats),
                                                                              repeats[:3]))
        # The planner's view: frontier arrows (the UGV ones red) and the allocation's arrows.
        frontiers = received["/frontiers"]
        check(len(frontiers) >= 1, "no /frontiers")
        if frontiers:
            arrows = [m for m in frontiers[0].markers if m.action == Marker.ADD]
            check(frontiers[0].markers[0].action == Marker.DELETEALL, "frontiers not replaced")
            check(any(m.type == Marker.ARROW and m.color.r == 1.0 and m.header.frame_id == "map"
                      for m in arrows), "no red UGV frontier arrow")
        allocation = received["/allocation"]
        check(len(allocation) >= 1 and any(m.type == Marker.ARROW for m in allocation[0].markers),
              "no allocation arrow")
        clouds = received["/aerial_cloud"]
        check(len(clouds) >= 1 and clouds[-1].header.frame_id == "map", "no /aerial_cloud")
        markers = received["/ugv1/marker_pose/mav1"]
        check(len(markers) >= 1 and markers[0].header.frame_id == "ugv1/kinect_optical_mav1",
              "ugv1's tracker: %d poses of mav1's marker" % len(markers))
        # /map: latched, the last one is the run's final map.pgm.
        maps = received["/map"]
        check(len(maps) >= 1, "no /map")
        if maps:
            grid = maps[-1]
            width, height, pixels = read_pgm(os.path.join(out, "map.pgm"))
            check((grid.info.width, grid.info.height) == (width, height), "map size")
            value = {-1: 205, 0: 254, 100: 0}
            same = all(value[grid.data[r * width + c]] == pixels[(height - 1 - r) * width + c]
                       for r in range(height) for c in range(width))
            check(same, "/map differs from map.pgm")
            check(grid.header.frame_id == "map", "map frame")

        # --external ugv1: the test drives it. A NaN and an oversized command are turned away
        # (counted), then it is asked to turn on the spot; the planner's goal comes out.
        from geometry_msgs.msg import PoseStamped, Twist
        import json
        goals, odom = [], []
        rospy.Subscriber("/ugv1/goal", PoseStamped, goals.append, queue_size=1000)
        rospy.Subscriber("/ugv1/odom", Odometry, odom.append, queue_size=100000)

        def drive_external(name, out, twist_for):
            """A bridge run of 8 s with --external `name`, sent twist_for(k) as its k-th command
            every 50 ms while it runs; returns its exit code and stderr."""
            command = rospy.Publisher("/%s/cmd_vel" % name, Twist, queue_size=10)
            run = start(["--rate", "2", "--max-sim-time", "8", "--threads", "1", "--quiet",
                         "--external", name, "--out", out])
            wait_for(lambda: command.get_num_connections() > 0 or run.poll() is not None, 120,
                     "the bridge to listen on /%s/cmd_vel" % name)
            sent = 0
            deadline = time.time() + 120
            while run.poll() is None and time.time() < deadline:
                command.publish(twist_for(sent))
                sent += 1
                time.sleep(0.05)
            _, stderr = run.communicate(timeout=60)
            return run.returncode, stderr

        def ugv_twist(sent):
            twist = Twist()
            if sent == 10:
                twist.linear.x = float("nan")
            elif sent == 11:
                twist.linear.x = 5.0  # beyond a UGV's 0.6 m/s
            else:
                twist.angular.z = 0.8
            return twist

        out_external = os.path.join(work, "external")
        returncode, stderr = drive_external("ugv1", out_external, ugv_twist)
        check(returncode == 0, "external run: exit %s, %r" % (returncode, stderr))
        time.sleep(0.5)
        summary = json.load(open(os.path.join(out_external, "summary.json")))
        counts = summary["ros"]["external"].get("ugv1", {})
        check(counts.get("rejected_invalid", 0) >= 1 and counts.get("rejected_oversized", 0) >= 1,
              "rejected commands not counted: %r" % counts)
        check(counts.get("commands", 0) >= 20, "commands taken: %r" % counts)
        check(len(goals) >= 1 and goals[0].header.frame_id == "map", "no goal on /ugv1/goal")
        import math
        turned, last = 0.0, None
        for message in odom:
            q = message.pose.pose.orientation
            yaw = 2.0 * math.atan2(q.z, q.w)
            if last is not None:
                turned += math.remainder(yaw - last, 2.0 * math.pi)
            last = yaw
        check(turned > 1.5, "the external UGV turned %.2f rad, asked 0.8 rad/s" % turned)

        # An external MAV: asked to climb, then to fly forward; an oversized command is refused.
        flown = []
        truth = rospy.Subscriber("/mav1/ground_truth/odom", Odometry, flown.append,
                                 queue_size=100000)

        def mav_twist(sent):
            twist = Twist()
            if sent == 5:
                twist.linear.x = 3.0  # beyond a MAV's 1 m/s
            elif latest_clock[0] < 3.0:
                twist.linear.z = 0.5
            else:
                twist.linear.x = 0.4
            return twist

        out_flight = os.path.join(work, "external_mav")
        latest_clock[0] = 0.0
        returncode, _ = drive_external("mav1", out_flight, mav_twist)
        check(returncode == 0, "external MAV run: exit %s" % returncode)
        time.sleep(0.5)
        truth.unregister()
        counts = json.load(open(os.path.join(out_flight, "summary.json")))["ros"]["external"]
        check(counts.get("mav1", {}).get("rejected_oversized", 0) >= 1 and
              counts.get("mav1", {}).get("commands", 0) >= 20, "external MAV: %r" % counts)
        heights = [m.pose.pose.position.z for m in flown]
        ground = [(m.pose.pose.position.x, m.pose.pose.position.y) for m in flown]
        check(heights and max(heights) > 0.6 and
              math.hypot(ground[-1][0] - ground[0][0], ground[-1][1] - ground[0][1]) > 0.5,
              "external MAV: climbed to %s, flew %s" % (
                  max(heights) if heights else None,
                  math.hypot(ground[-1][0] - ground[0][0], ground[-1][1] - ground[0][1])
                  if ground else None))

        # rosbag: a short run recorded and played back gives the same scans (stamps and ranges)
        # as a live subscriber saw.
        import rosbag
        live = []
        scan_live = rospy.Subscriber("/ugv1/scan", LaserScan, live.append, queue_size=100000)
        bag_path = os.path.join(work, "run.bag")
        recorder = subprocess.Popen(["rosbag", "record", "-O", bag_path, "/ugv1/scan", "/map",
                                     "/mav1/depth/points", "/tf"], env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True)
        children.append(recorder)
        import rosgraph

        def recording():
            _, subscribers, _ = rosgraph.Master("/ugvmav_test").getSystemState()
            return any(topic == "/ugv1/scan" and any(n.startswith("/record") for n in nodes)
                       for topic, nodes in subscribers)

        wait_for(recording, 60, "rosbag record to subscribe")
        # --wait-subscribers: the run starts once the recorder and the live subscriber are
        # connected, so that neither misses its first scans however slow the machine.
        recorded = start(["--rate", "2", "--max-sim-time", "4", "--threads", "1", "--quiet",
                          "--wait-subscribers", "60", "--out", os.path.join(work, "recorded")])
        _, recorded_errors = recorded.communicate(timeout=180)
        check(recorded.returncode == 0 and "--wait-subscribers" not in recorded_errors,
              "the recorded run: exit %d, %r" % (recorded.returncode, recorded_errors[-2000:]))
        time.sleep(1.0)
        os.killpg(recorder.pid, signal.SIGINT)  # rosbag's recorder is a child of the script
        recorder.wait(timeout=30)
        wait_for(lambda: os.path.exists(bag_path), 30, "the bag to be closed")
        bag = rosbag.Bag(bag_path)
        bagged = [m for _, m, _ in bag.read_messages(topics=["/ugv1/scan"])]
        kinds = bag.get_type_and_topic_info().topics
        bag.close()
        check(len(bagged) >= 20, "rosbag: %d scans recorded" % len(bagged))
        check("/map" in kinds and "/mav1/depth/points" in kinds, "rosbag: topics %r" % list(kinds))
        by_stamp = {m.header.stamp.to_nsec(): list(m.ranges) for m in live}
        check(all(by_stamp.get(m.header.stamp.to_nsec()) == list(m.ranges) for m in bagged
                  if m.header.stamp.to_nsec() in by_stamp) and
              sum(m.header.stamp.to_nsec() in by_stamp for m in bagged) >= 20,
              "rosbag: recorded scans differ from the live ones")
        # The live scans all taken (none for a second) before the bag is played.
        settled = [len(live), time.time()]

        def quiet():
            if len(live) != settled[0]:
                settled[:] = [len(live), time.time()]
            return time.time() - settled[1] > 1.0

        wait_for(quiet, 60, "the live scans to stop")
        scan_live.unregister()
        played = []
        scan_played = rospy.Subscriber("/ugv1/scan", LaserScan, played.append, queue_size=100000)
        time.sleep(0.5)
        player = subprocess.run(["rosbag", "play", "-q", bag_path], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
        time.sleep(1.0)
        scan_played.unregister()
        check(player.returncode == 0, "rosbag play: exit %d" % player.returncode)
        # The bag's scans come back with the same ranges. (Under load this process may still be
        # taking the recorded run's last live scans when the playing starts: scans with a stamp
        # the bag lacks are not the bag's, and are not counted.)
        bagged_by_stamp = {m.header.stamp.to_nsec(): list(m.ranges) for m in bagged}
        from_bag = [m for m in played if m.header.stamp.to_nsec() in bagged_by_stamp]
        came_back = {m.header.stamp.to_nsec() for m in from_bag}
        check(all(bagged_by_stamp[m.header.stamp.to_nsec()] == list(m.ranges) for m in from_bag)
              and len(came_back) >= 0.8 * len(bagged),
              "rosbag play: %d scans (%d distinct) of %d came back, or they differ"
              % (len(played), len(came_back), len(bagged)))
        # --wait-subscribers gives up on a subscriber that never connects (registered at the
        # master with a dead address): one line naming its topic, and the run goes on.
        master = rosgraph.Master("/ugvmav_test_ghost")
        ghost = "http://127.0.0.1:%d/" % free_port()
        master.registerSubscriber("/ugv1/scan", "sensor_msgs/LaserScan", ghost)
        ghosted = subprocess.run([bridge, scene, "--max-rate", "--max-sim-time", "1", "--threads",
                                  "1", "--quiet", "--wait-subscribers", "1", "--out",
                                  os.path.join(work, "ghosted")], env=env, capture_output=True,
                                 text=True, timeout=180)
        master.unregisterSubscriber("/ugv1/scan", ghost)
        check(ghosted.returncode == 0 and "--wait-subscribers" in ghosted.stderr and
              "/ugv1/scan" in ghosted.stderr and
              os.path.exists(os.path.join(work, "ghosted", "summary.json")),
              "--wait-subscribers with a dead subscriber: exit %d, %r" % (ghosted.returncode,
                                                                         ghosted.stderr))
        # --record-camera: each recorded frame also goes out as an image with its camera_info,
        # the same pixels as the PNG the run wrote, its optical frame on /tf.
        from sensor_msgs.msg import CameraInfo, Image
        images, infos = [], []
        rospy.Subscriber("/mav1/camera/image_raw", Image, images.append, queue_size=1000)
        rospy.Subscriber("/mav1/camera/camera_info", CameraInfo, infos.append, queue_size=1000)
        time.sleep(0.5)
        out_camera = os.path.join(work, "camera")
        camera_run = subprocess.run([bridge, scene, "--rate", "1", "--max-sim-time", "2",
                                     "--threads", "1", "--quiet", "--record-camera", "mav1",
                                     "--wait-subscribers", "60",
                                     "--out", out_camera], env=env, capture_output=True,
                                    text=True, timeout=300)
        check(camera_run.returncode == 0, "camera run: exit %d, %r" % (camera_run.returncode,
                                                                        camera_run.stderr))
        time.sleep(1.0)
        check(len(images) >= 12 and len(infos) >= 12,
              "camera: %d images, %d camera_info in 2 s at 10 Hz" % (len(images), len(infos)))
        from PIL import Image as Picture
        written = {}
        for name in sorted(os.listdir(os.path.join(out_camera, "camera"))):
            if name.startswith("camera_info_"):
                info = json.load(open(os.path.join(out_camera, "camera", name)))
                written[round(info["stamp_s"], 3)] = (name[len("camera_info_"):-len(".json")],
                                                      info)
        matched = 0
        for image in images:
            entry = written.get(round(image.header.stamp.to_sec(), 3))
            if entry is None:
                continue
            number, info = entry
            picture = Picture.open(os.path.join(out_camera, "camera", "rgb_%s.png" % number))
            check(image.encoding == "rgb8" and image.width == info["width"] and
                  image.height == info["height"] and image.step == 3 * image.width and
                  image.header.frame_id == "mav1/camera_optical",
                  "camera: image %s %dx%d step %d in %s" % (image.encoding, image.width,
                                                           image.height, image.step,
                                                           image.header.frame_id))
            check(bytes(image.data) == picture.convert("RGB").tobytes(),
                  "camera: image at %.1f s differs from rgb_%s.png" % (
                      image.header.stamp.to_sec(), number))
            matched += 1
        check(matched >= 12, "camera: %d images matched a written frame" % matched)
        if infos:
            first = infos[0]
            entry = written.get(round(first.header.stamp.to_sec(), 3))
            check(entry is not None and list(first.K) == entry[1]["K"] and
                  list(first.P) == entry[1]["P"] and first.distortion_model == "plumb_bob",
                  "camera_info: K %r against %r" % (list(first.K), entry and entry[1]["K"]))
        chain = tf_chain("mav1/camera_optical")
        check(chain[-1] == "map", "tf: the camera frame does not lead to map (%r)" % chain)
        rospy.signal_shutdown("done")
    except Exception as error:  # a timeout above: reported, and everything stopped
        failures.append("%s: %s" % (type(error).__name__, error))
    finally:
        stop_all(children, core)
    report(failures, "ros bridge")


if __name__ == "__main__":
    main()
