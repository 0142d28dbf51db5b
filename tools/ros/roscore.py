"""A roscore of one's own for tests and benchmarks: on a free loopback port, ready when returned,
stopped with SIGINT and then its session (rosmaster and rosout run in sessions of their own);
and the steps the ROS tests share (waiting with a deadline, stopping what they started, their
report). Runs on Debian's /usr/bin/python3."""
import os
import signal
import socket
import subprocess
import sys
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_roscore(env, port=None):
    """roscore on `port` (default: a free one, retried on another if it does not answer), ready
    (or raises); returns (process, uri)."""
    import rosgraph
    for attempt in range(1 if port else 3):
        port = port or free_port()
        uri = "http://127.0.0.1:%d" % port
        env["ROS_MASTER_URI"] = uri
        core = subprocess.Popen(["roscore", "-p", str(port)], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        deadline = time.time() + 20.0
        os.environ.update(env)
        while time.time() < deadline and core.poll() is None:
            try:
                if rosgraph.Master("/ugvmav_test", master_uri=uri).is_online():
                    return core, uri
            except Exception:
                pass
            time.sleep(0.2)
        stop_roscore(core)
        port = None
    raise RuntimeError("roscore did not start")


def stop_roscore(core):
    """SIGINT to roscore and, if it lingers, to its session; waits for it."""
    if core.poll() is None:
        core.send_signal(signal.SIGINT)
        try:
            core.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(core.pid, signal.SIGKILL)
            core.wait()
    try:  # rosmaster and rosout, in the session roscore led
        os.killpg(core.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def wait_for(condition, seconds, what):
    """Polls `condition` every 50 ms; raises RuntimeError naming `what` after `seconds`."""
    deadline = time.time() + seconds
    while not condition():
        if time.time() > deadline:
            raise RuntimeError("timed out waiting for " + what)
        time.sleep(0.05)


def stop_all(children, core):
    """Kills the processes in `children` still running, then stops roscore `core` (or None)."""
    for child in children:
        if child.poll() is None:
            child.kill()
            child.communicate()
    if core is not None:
        stop_roscore(core)


def report(failures, what):
    """Prints each failure and exits 1, or prints that `what` passed."""
    if failures:
        for failure in failures:
            print("FAIL:", failure)
        sys.exit(1)
    print("%s: all checks passed" % what)
