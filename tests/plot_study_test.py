#!/usr/bin/python3
"""Tests of tools/plot_study.py on a synthetic study folder: the series and groups it plots
(means, 95% half widths, which arms are compared for which key) and the PNGs it writes."""

import csv
import importlib.util
import os
import struct
import sys
import tempfile
import unittest

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPEC = importlib.util.spec_from_file_location("plot_study",
                                              os.path.join(SOURCE, "tools", "plot_study.py"))
plot_study = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(plot_study)

PLAN = """name: synthetic
scenes: [office_1.yaml, office_2.yaml]
fleet_sizes: [2, 4]
starts: close
start_configurations: 2
sweeps:
  - sensors.lrf.noise.stddev: [0, 0.05]
  - robots.mav.pose_drift: [false, true]
arms:
  ip: {planner.allocator: ip, planner.constraints: full, planner.distributed: false}
  greedy: {planner.allocator: greedy, planner.constraints: full, planner.distributed: false}
  relaxed: {planner.allocator: ip, planner.constraints: relaxed, planner.distributed: false}
  distributed: {planner.allocator: ip, planner.constraints: full, planner.distributed: true}
"""

ARMS = {
    "ip": ("ip", "full", "false"),
    "greedy": ("greedy", "full", "false"),
    "relaxed": ("ip", "relaxed", "false"),
    "distributed": ("ip", "full", "true"),
}
COLUMNS = ["run_id", "status", "exit_code", "scene", "fleet_size", "start", "seed", "arm",
           "sensors.lrf.noise.stddev", "robots.mav.pose_drift", "planner.allocator",
           "planner.constraints", "planner.distributed", "distance_per_agent_at_99_m",
           "mean_distance_per_agent_m", "timing.iteration_ms.total.median", "map_error_F",
           "aerial_rms_m", "coverage_F", "distance_m.total", "collisions",
           "mav_pose_error_m.mean"]


def distance(arm, scene, fleet, start):
    """The synthetic distance per agent: known per arm, fleet size and start."""
    base = {"ip": 100.0, "greedy": 110.0, "relaxed": 120.0, "distributed": 105.0}[arm]
    return base - 10.0 * fleet + (4.0 if start else -4.0) + (50.0 if scene == "office_2.yaml" else 0)


def make_study(directory):
    with open(os.path.join(directory, "plan.yaml"), "w", encoding="utf-8") as stream:
        stream.write(PLAN)
    rows = []
    cells = [("0", ""), ("0.05", ""), ("", "false"), ("", "true")]
    for scene in ("office_1.yaml", "office_2.yaml"):
        for lrf, drift in cells:
            for arm, (allocator, constraints, distributed) in ARMS.items():
                for fleet in (2, 4):
                    for start in (0, 1):
                        run_id = f"{len(rows):016x}"
                        d = distance(arm, scene, fleet, start)
                        rows.append({
                            "run_id": run_id, "status": "ok", "exit_code": "0", "scene": scene,
                            "fleet_size": str(fleet), "start": str(start), "seed": "1",
                            "arm": arm, "sensors.lrf.noise.stddev": lrf,
                            "robots.mav.pose_drift": drift, "planner.allocator": allocator,
                            "planner.constraints": constraints,
                            "planner.distributed": distributed,
                            "distance_per_agent_at_99_m": str(d),
                            "mean_distance_per_agent_m": str(d + 20.0),
                            "timing.iteration_ms.total.median": str(5.0 * fleet),
                            "map_error_F": str(0.01 + (float(lrf) if lrf else 0.0)),
                            "aerial_rms_m": "0.02", "coverage_F": "0.99",
                            "distance_m.total": str(2 * fleet * d), "collisions": "3",
                            "mav_pose_error_m.mean": "0.1"})
                        run = os.path.join(directory, "runs", run_id)
                        os.makedirs(run)
                        with open(os.path.join(run, "iterations.csv"), "w", encoding="utf-8") as f:
                            f.write("iteration,sim_time_s,ugv_candidates,passive_mav_candidates,"
                                    "mav_candidates,coverage_F,frontiers_ms,distances_ms,"
                                    "visibility_ms,allocation_ms\n")
                            for k in range(5):
                                f.write(f"{k},{60 * k},{10 - k},1,2,{0.2 * k},1,2,0.5,3\n")
    rows.append({"run_id": "f" * 16, "status": "failed", "exit_code": "2", "scene": "office_1.yaml",
                 "fleet_size": "2", "start": "0", "seed": "1", "arm": "ip"})
    with open(os.path.join(directory, "results.csv"), "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow(row)


def png_size(path):
    with open(path, "rb") as stream:
        header = stream.read(24)
    assert header[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", header[16:24])


class PlotStudyTest(unittest.TestCase):
    def setUp(self):
        self.temporary = tempfile.TemporaryDirectory()
        self.directory = self.temporary.name
        make_study(self.directory)
        self.study = plot_study.Study(self.directory)

    def tearDown(self):
        self.temporary.cleanup()

    def test_mean_and_halfwidth(self):
        mean, half = plot_study.mean_and_halfwidth([10.0, 20.0, None])
        self.assertAlmostEqual(mean, 15.0)
        self.assertAlmostEqual(half, 1.96 * (50.0 / 2) ** 0.5)
        self.assertEqual(plot_study.mean_and_halfwidth([7.0]), (7.0, 0.0))
        self.assertEqual(plot_study.mean_and_halfwidth([None]), (None, None))

    def test_failed_runs_are_left_out_and_arms_keep_plan_order(self):
        self.assertEqual(len(self.study.rows), 2 * 4 * 4 * 2 * 2)
        self.assertEqual(self.study.compare, "arm")
        self.assertEqual(self.study.arms(), ["ip", "greedy", "relaxed", "distributed"])
        self.assertEqual(self.study.values_of("sensors.lrf.noise.stddev"), ["0", "0.05"])

    def test_series_per_arm_and_agent_count(self):
        rows = [r for r in plot_study.arm_rows(self.study, self.study.rows, "greedy")
                if r["scene"] == "office_1.yaml"]
        xs, means, halves = plot_study.series(rows, "distance_per_agent_at_99_m")
        self.assertEqual(xs, [4, 8])  # agents = 2 x pairs
        self.assertAlmostEqual(means[0], 110.0 - 20.0)
        self.assertAlmostEqual(means[1], 110.0 - 40.0)
        # 4 cells x 2 starts, values -4 / +4 around the mean: sample std 4 * sqrt(8 / 7).
        self.assertAlmostEqual(halves[0], 1.96 * 4.0 * (8.0 / 7.0) ** 0.5 / 8 ** 0.5)

    def test_groups_compare_the_arms_that_change_one_key(self):
        labels = [label for label, _ in self.study.groups_for("planner.constraints")]
        self.assertEqual(labels, ["planner.constraints = full (arm ip)",
                                  "planner.constraints = relaxed (arm relaxed)"])
        labels = [label for label, _ in self.study.groups_for("planner.distributed")]
        self.assertEqual(labels, ["planner.distributed = false (arm ip)",
                                  "planner.distributed = true (arm distributed)"])
        groups = self.study.groups_for("planner.allocator")
        self.assertEqual([len(rows) for _, rows in groups], [32, 32])
        self.assertEqual(self.study.groups_for("planner.replan"), [])

    def test_sweep_positions(self):
        self.assertEqual(plot_study.sweep_values(self.study, "robots.mav.pose_drift"),
                         {"false": 0.0, "true": 1.0})
        self.assertEqual(plot_study.sweep_values(self.study, "sensors.lrf.noise.stddev"),
                         {"0": 0.0, "0.05": 0.05})
        self.assertIsNone(plot_study.sweep_values(self.study, "planner.constraints"))

    def test_main_writes_every_plot(self):
        out = os.path.join(self.directory, "plots")
        self.assertEqual(plot_study.main([self.directory]), 0)
        expected = {"distance_per_agent.png", "distance_per_agent_total.png",
                    "compute_per_iteration.png", "compute_vs_clusters.png", "constraints.png",
                    "distributed.png", "coverage_vs_time.png",
                    "sweep_sensors_lrf_noise_stddev.png", "sweep_robots_mav_pose_drift.png"}
        self.assertEqual(set(os.listdir(out)), expected)
        for name in expected:
            width, height = png_size(os.path.join(out, name))
            self.assertGreater(width, 300)
            self.assertGreater(height, 300)

    def test_arm_names_stay_text_and_a_missing_plan_keeps_the_arm_column(self):
        with tempfile.TemporaryDirectory() as directory:
            with open(os.path.join(directory, "plan.yaml"), "w", encoding="utf-8") as stream:
                stream.write("scenes: [a.yaml]\narms:\n  off: {}\n  01: {planner.allocator: greedy}\n")
            with open(os.path.join(directory, "results.csv"), "w", encoding="utf-8") as stream:
                stream.write("run_id,status,scene,arm,planner.allocator\n"
                             "a,ok,a.yaml,off,\nb,ok,a.yaml,01,greedy\n")
            self.assertEqual(plot_study.Study(directory).arms(), ["off", "01"])
            os.remove(os.path.join(directory, "plan.yaml"))  # as after --collect elsewhere
            study = plot_study.Study(directory)
            self.assertEqual(study.compare, "arm")
            self.assertEqual(study.arms(), ["off", "01"])

    def test_a_folder_without_results_is_refused(self):
        with tempfile.TemporaryDirectory() as empty:
            with self.assertRaises(SystemExit) as raised:
                plot_study.main([empty])
            self.assertIn("results.csv: no such file", str(raised.exception))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=1)
