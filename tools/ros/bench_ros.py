#!/usr/bin/python3
"""`ugvmav bench ros`: the ROS bridge's throughput. Starts its own roscore on a free loopback
port and a listener subscribed to every topic the bridge advertises (raw messages, not
deserialized: what a recorder or a relay costs), runs the scene through the bridge at --max-rate
on one thread, then the same run with `ugvmav run`, and prints both real-time factors, their
ratio, and how many of the messages published the listener received. Both runs must give the
same trajectories (the bridge only reads the run).
Usage: bench_ros.py UGVMAV_ROS UGVMAV SCENE MAX_SIM_TIME [--json]"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from roscore import start_roscore, stop_roscore  # noqa: E402


def main():
    bridge, ugvmav, scene, sim = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    as_json = "--json" in sys.argv[5:]
    work = tempfile.mkdtemp(prefix="ugvmav-bench-ros-")
    env = dict(os.environ, ROS_IP="127.0.0.1", ROS_HOME=os.path.join(work, "ros_home"))
    env.pop("ROS_HOSTNAME", None)
    core = None
    try:
        core, uri = start_roscore(env)
        import rospy
        rospy.init_node("ugvmav_bench_listener", anonymous=True, disable_signals=True)
        received = {}
        subscribers = {}
        lock = threading.Lock()

        def count(topic):
            def on_message(_):
                with lock:
                    received[topic] = received.get(topic, 0) + 1
            return on_message

        stop = threading.Event()

        def subscribe_all():
            while not stop.is_set():
                for topic, _ in rospy.get_published_topics():
                    if topic not in subscribers and topic != "/rosout" and topic != "/rosout_agg":
                        subscribers[topic] = rospy.Subscriber(topic, rospy.AnyMsg, count(topic),
                                                              queue_size=1000)
                time.sleep(0.2)

        watcher = threading.Thread(target=subscribe_all, daemon=True)
        watcher.start()
        common = ["--max-sim-time", str(sim), "--threads", "1", "--quiet"]
        start = time.monotonic()
        through = subprocess.run([bridge, scene, "--max-rate"] + common +
                                 ["--out", os.path.join(work, "ros")], env=env,
                                 capture_output=True, text=True)
        wall_ros = time.monotonic() - start
        if through.returncode != 0:
            raise RuntimeError("ugvmav_ros: exit %d: %s" % (through.returncode, through.stderr))
        time.sleep(1.0)
        stop.set()
        start = time.monotonic()
        plain = subprocess.run([ugvmav, "run", scene] + common + ["--out", os.path.join(work, "run")],
                               env=env, capture_output=True, text=True)
        wall_run = time.monotonic() - start
        if plain.returncode != 0:
            raise RuntimeError("ugvmav run: exit %d: %s" % (plain.returncode, plain.stderr))
        summary = json.load(open(os.path.join(work, "ros", "summary.json")))
        simulated = summary["sim_time_s"]
        published = summary["ros"]["published"]
        same = open(os.path.join(work, "ros", "trajectories.csv")).read() == \
            open(os.path.join(work, "run", "trajectories.csv")).read()
        result = {
            "scene": os.path.basename(scene), "sim_time_s": simulated,
            "bridge_wall_s": wall_ros, "bridge_rtf": simulated / wall_ros,
            "run_wall_s": wall_run, "run_rtf": simulated / wall_run,
            "bridge_over_run": wall_run / wall_ros,
            "messages_published": sum(published.values()),
            "messages_received": sum(received.values()),
            "topics": len(published), "same_trajectories": same,
        }
        if as_json:
            print(json.dumps(result, indent=2))
        else:
            print("%s: %.0f s simulated: %.1fx real time through the ROS bridge (%.1f s, a listener "
                  "on every topic received %d of %d messages on %d topics), %.1fx as ugvmav run "
                  "(%.1f s): the bridge runs at %.2fx of ugvmav run's speed; trajectories %s" %
                  (result["scene"], simulated, result["bridge_rtf"], wall_ros,
                   result["messages_received"], result["messages_published"], result["topics"],
                   result["run_rtf"], wall_run, result["bridge_over_run"],
                   "identical" if same else "DIFFERENT"))
        rospy.signal_shutdown("done")
        return 0 if same else 1
    finally:
        if core is not None:
            stop_roscore(core)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
