#!/usr/bin/python3
"""Plots of a study folder made by `ugvmav study` (docs/studies.md).

Usage: /usr/bin/python3 tools/plot_study.py STUDY_DIR [--out DIR]

Reads STUDY_DIR/plan.yaml, STUDY_DIR/results.csv and each run's iterations.csv, and writes PNGs
into DIR (default STUDY_DIR/plots/), each only when the study has the data for it:

  distance_per_agent.png   distance per agent by 99% coverage of F vs number of agents, one line
                           per arm (`arms`, or the values of `compare`), one panel per scene
                           (the paper's Fig. 4a-c)
  distance_per_agent_total.png  the same for the whole run's distance per agent
  compute_per_iteration.png  median planning compute per iteration vs number of agents (4d-f)
  compute_vs_clusters.png  planning compute of each iteration vs its frontier clusters (4g)
  constraints.png          constraints full vs relaxed: distance per agent (by 99% of F and over
                           the whole run), coverage of A, MAV pose error (4h-i)
  distributed.png          distributed vs centralized: distance per agent and compute (Fig. 5)
  coverage_vs_time.png     coverage of F vs simulated time, mean per arm
  sweep_<key>.png          a swept numeric or true/false key (noise) against map_error_F,
                           aerial_rms_m, coverage_F, coverage_A, distance (whole run and by 99%
                           of F), MAV pose error and collisions

Bands are 95% confidence intervals of the mean (normal approximation, 1.96 standard errors).
Needs Debian's python3-matplotlib and python3-yaml (tools/install-deps installs them).
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import yaml  # noqa: E402

COMPUTE_COLUMN = "timing.iteration_ms.total.median"
PLANNING_COLUMNS = ["frontiers_ms", "distances_ms", "visibility_ms", "allocation_ms"]


def number(text):
    """The float in a CSV field, or None when it is empty or not a number."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        return None
    return value if math.isfinite(value) else None


def mean_and_halfwidth(values):
    """Mean and the 95% normal-approximation half width of the mean (0 for one value)."""
    values = [v for v in values if v is not None]
    if not values:
        return None, None
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, 0.0
    variance = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, 1.96 * math.sqrt(variance / n)


class Study:
    """A study folder: its plan and its finished runs."""

    def __init__(self, directory):
        self.directory = directory
        plan_file = os.path.join(directory, "plan.yaml")
        results_file = os.path.join(directory, "results.csv")
        if not os.path.isfile(results_file):
            raise SystemExit(f"plot_study: {results_file}: no such file (run ugvmav study first)")
        self.plan = {}
        if os.path.isfile(plan_file):
            with open(plan_file, encoding="utf-8") as stream:
                # Every scalar as the text the plan has (as results.csv writes it): arm names
                # such as `off` or `01` must not turn into booleans or numbers.
                self.plan = yaml.load(stream, Loader=yaml.BaseLoader) or {}
        with open(results_file, newline="", encoding="utf-8") as stream:
            self.rows = [row for row in csv.DictReader(stream) if row.get("status") == "ok"]
        self.arm_overrides = {str(name): {str(k): v for k, v in (overrides or {}).items()}
                              for name, overrides in (self.plan.get("arms") or {}).items()}
        self.keys = []  # every override key of the plan: grid, sweeps, arms
        for grid in [self.plan.get("grid") or {}] + list(self.plan.get("sweeps") or []):
            self.keys += [str(k) for k in (grid or {}) if str(k) not in self.keys]
        for overrides in self.arm_overrides.values():
            self.keys += [k for k in overrides if k not in self.keys]
        self.compare = "arm" if self.arm_overrides else self.plan.get("compare")
        if not self.compare and any(row.get("arm") for row in self.rows):
            self.compare = "arm"  # a study whose plan.yaml is missing: the arms of the column

    def values_of(self, key):
        """The values `key` takes in the finished runs, as results.csv writes them, in run order."""
        values = []
        for row in self.rows:
            value = row.get(key, "")
            if value != "" and value not in values:
                values.append(value)
        return values

    def arms(self):
        """The arm names (`arms`) or the compared key's values, in plan order, or [None]."""
        if self.arm_overrides:
            return [name for name in self.arm_overrides if name in self.values_of("arm")]
        if self.compare == "arm":
            return self.values_of("arm")
        if not self.compare:
            return [None]
        return self.values_of(self.compare)

    def groups_for(self, key):
        """(label, rows) groups that differ in `key` alone, or [] when the plan has none: with
        arms, the reference arm and every arm that changes only `key`; else the key's values."""
        if self.arm_overrides:
            names = list(self.arm_overrides)
            reference = self.arm_overrides[names[0]]
            groups = []
            for name in names:
                overrides = self.arm_overrides[name]
                differing = {k for k in set(reference) | set(overrides)
                             if str(reference.get(k)) != str(overrides.get(k))}
                if name == names[0] or differing == {key}:
                    value = overrides.get(key, "the scene's")
                    rows = [r for r in self.rows if r.get("arm") == name]
                    groups.append((f"{key} = {value} (arm {name})", rows))
            return groups if len(groups) > 1 else []
        if key not in self.keys:
            return []
        groups = [(f"{key} = {value}", [r for r in self.rows if r.get(key) == value])
                  for value in self.values_of(key)]
        return groups if len(groups) > 1 else []

    def scenes(self):
        return sorted({row["scene"] for row in self.rows})

    def select(self, **conditions):
        rows = self.rows
        for key, value in conditions.items():
            key = key.replace("__", ".")
            if value is not None:
                rows = [row for row in rows if row.get(key) == value]
        return rows

    def iterations(self, row):
        """The run's iterations.csv rows (empty when missing)."""
        path = os.path.join(self.directory, "runs", row["run_id"], "iterations.csv")
        if not os.path.isfile(path):
            return []
        with open(path, newline="", encoding="utf-8") as stream:
            return list(csv.DictReader(stream))


def agents_of(row):
    fleet = number(row.get("fleet_size"))
    if fleet and fleet > 0:
        return 2 * int(fleet)
    distance_keys = [k for k in row if k.startswith("distance_m.") and k != "distance_m.total"]
    return len([k for k in distance_keys if row[k] != ""]) or None


def label_of(study, arm):
    return f"{study.compare} = {arm}" if arm is not None else "all runs"


def arm_rows(study, rows, arm):
    return rows if arm is None else [r for r in rows if r.get(study.compare) == arm]


def arm_groups(study):
    """(label, rows) per arm of the comparison (one group of all runs without one)."""
    return [(label_of(study, arm), arm_rows(study, study.rows, arm)) for arm in study.arms()]


def series(rows, column):
    """Agents -> (mean, 95% half width) of `column` over `rows`, as sorted lists xs, means,
    halves."""
    by_agents = {}
    for row in rows:
        if agents_of(row) is not None:
            by_agents.setdefault(agents_of(row), []).append(number(row.get(column)))
    xs, means, halves = [], [], []
    for agents in sorted(by_agents):
        mean, half = mean_and_halfwidth(by_agents[agents])
        if mean is not None:
            xs.append(agents)
            means.append(mean)
            halves.append(half)
    return xs, means, halves


def line_panels(study, column, ylabel, title, file_name, out, groups=None):
    """One panel per scene: `column` against the number of agents, a line per group (arm)."""
    groups = groups if groups is not None else arm_groups(study)
    scenes = study.scenes()
    if not scenes or not any(agents_of(r) for r in study.rows):
        return False
    figure, axes = plt.subplots(1, len(scenes), figsize=(5 * len(scenes), 4), squeeze=False)
    drawn = False
    for axis, scene in zip(axes[0], scenes):
        for label, rows in groups:
            xs, means, halves = series([r for r in rows if r["scene"] == scene], column)
            if not xs:
                continue
            axis.plot(xs, means, marker="o", label=label)
            axis.fill_between(xs, [m - h for m, h in zip(means, halves)],
                              [m + h for m, h in zip(means, halves)], alpha=0.2)
            drawn = True
        axis.set_title(f"{scene}")
        axis.set_xlabel("number of agents (UGVs + MAVs)")
        axis.set_ylabel(ylabel)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    if drawn:
        figure.savefig(os.path.join(out, file_name), dpi=120)
    plt.close(figure)
    return drawn


def compute_vs_clusters(study, out):
    figure, axis = plt.subplots(figsize=(6, 4))
    drawn = False
    for arm in study.arms():
        xs, ys = [], []
        for row in arm_rows(study, study.rows, arm):
            for iteration in study.iterations(row):
                clusters = sum(number(iteration.get(k)) or 0 for k in
                               ("ugv_candidates", "passive_mav_candidates", "mav_candidates"))
                compute = sum(number(iteration.get(k)) or 0 for k in PLANNING_COLUMNS)
                xs.append(clusters)
                ys.append(compute)
        if xs:
            axis.scatter(xs, ys, s=6, alpha=0.5, label=label_of(study, arm))
            drawn = True
    axis.set_xlabel("frontier clusters offered (UGV + passive MAV + MAV candidates)")
    axis.set_ylabel("planning compute per iteration, ms")
    axis.set_title("Compute vs frontier clusters (frontiers, distances, visibility, allocation)")
    axis.grid(alpha=0.3)
    if drawn:
        axis.legend(fontsize=8)
        figure.tight_layout()
        figure.savefig(os.path.join(out, "compute_vs_clusters.png"), dpi=120)
    plt.close(figure)
    return drawn


def bars_by_key(study, key, columns, file_name, title, out):
    """Mean with 95% CI per group differing in `key` alone, per scene, for each column."""
    groups = study.groups_for(key)
    if not groups:
        return False
    scenes = study.scenes()
    figure, axes = plt.subplots(1, len(columns), figsize=(5 * len(columns), 4), squeeze=False)
    width = 0.8 / max(1, len(groups))
    for axis, (column, ylabel) in zip(axes[0], columns):
        for index, (label, group_rows) in enumerate(groups):
            means, halves = [], []
            for scene in scenes:
                rows = [r for r in group_rows if r["scene"] == scene]
                mean, half = mean_and_halfwidth([number(r.get(column)) for r in rows])
                means.append(mean if mean is not None else float("nan"))
                halves.append(half or 0.0)
            positions = [s + index * width for s in range(len(scenes))]
            axis.bar(positions, means, width, yerr=halves, capsize=3, label=label)
        axis.set_xticks([s + 0.4 - width / 2 for s in range(len(scenes))])
        axis.set_xticklabels(scenes, fontsize=8)
        axis.set_ylabel(ylabel)
        axis.grid(alpha=0.3, axis="y")
        axis.legend(fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(os.path.join(out, file_name), dpi=120)
    plt.close(figure)
    return True


def coverage_vs_time(study, out):
    figure, axis = plt.subplots(figsize=(6, 4))
    drawn = False
    horizon = number(study.plan.get("max_sim_time")) or 1800.0
    grid = [horizon * i / 100.0 for i in range(101)]
    for arm in study.arms():
        curves = []
        for row in arm_rows(study, study.rows, arm):
            samples = [(number(i.get("sim_time_s")), number(i.get("coverage_F")))
                       for i in study.iterations(row)]
            samples = [(t, c) for t, c in samples if t is not None and c is not None]
            if not samples:
                continue
            curve, k, last = [], 0, 0.0
            for t in grid:  # coverage as of the last iteration at or before t (a step curve)
                while k < len(samples) and samples[k][0] <= t:
                    last = samples[k][1]
                    k += 1
                curve.append(last)
            curves.append(curve)
        if not curves:
            continue
        stats = [mean_and_halfwidth([c[i] for c in curves]) for i in range(len(grid))]
        means = [m for m, _ in stats]
        halves = [h for _, h in stats]
        axis.plot(grid, means, label=f"{label_of(study, arm)} (n = {len(curves)})")
        axis.fill_between(grid, [m - h for m, h in zip(means, halves)],
                          [m + h for m, h in zip(means, halves)], alpha=0.2)
        drawn = True
    axis.set_xlabel("simulated time, s")
    axis.set_ylabel("coverage of F")
    axis.set_title("Coverage vs time (all scenes)")
    axis.grid(alpha=0.3)
    if drawn:
        axis.legend(fontsize=8)
        figure.tight_layout()
        figure.savefig(os.path.join(out, "coverage_vs_time.png"), dpi=120)
    plt.close(figure)
    return drawn


def sweep_values(study, key):
    """The x positions of a swept key's values: numbers, or 0 / 1 for false / true; None when
    the key is not numeric."""
    values = study.values_of(key)
    if values and all(v in ("true", "false") for v in values):
        return {v: float(v == "true") for v in values}
    numbers = {v: number(v) for v in values}
    if not values or any(x is None for x in numbers.values()):
        return None
    return numbers


def sweeps(study, out):
    written = []
    metrics = [("map_error_F", "map error F"), ("aerial_rms_m", "aerial RMS, m"),
               ("coverage_F", "coverage F"), ("coverage_A", "coverage A"),
               ("distance_m.total", "distance (whole run), m"),
               ("distance_per_agent_at_99_m", "distance per agent by 99% of F, m"),
               ("mav_pose_error_m.mean", "MAV pose error (mean), m"),
               ("collisions", "collisions")]
    arm_keys = {k for overrides in study.arm_overrides.values() for k in overrides}
    for key in study.keys:
        if key == study.compare or key in arm_keys:
            continue
        positions = sweep_values(study, key)
        if positions is None or len(positions) < 2:
            continue
        figure, axes = plt.subplots(2, 4, figsize=(16, 7.2), squeeze=False)
        for axis, (column, ylabel) in zip(axes.flatten(), metrics):
            for scene in study.scenes():
                for arm in study.arms():
                    xs, means, halves = [], [], []
                    for value, x in sorted(positions.items(), key=lambda item: item[1]):
                        rows = [r for r in arm_rows(study, study.select(scene=scene), arm)
                                if r.get(key) == value]
                        mean, half = mean_and_halfwidth([number(r.get(column)) for r in rows])
                        if mean is not None:
                            xs.append(x)
                            means.append(mean)
                            halves.append(half)
                    if xs:
                        label = scene if arm is None else f"{scene}, {arm}"
                        axis.errorbar(xs, means, yerr=halves, marker="o", capsize=3, label=label)
            if all(v in ("true", "false") for v in positions):
                axis.set_xticks([0.0, 1.0])
                axis.set_xticklabels(["false", "true"])
            axis.set_xlabel(key, fontsize=8)
            axis.set_ylabel(ylabel)
            axis.grid(alpha=0.3)
        axes[0][0].legend(fontsize=7)
        figure.suptitle(f"{key}: mean and 95% CI over the runs of each value")
        figure.tight_layout()
        name = "sweep_" + key.replace(".", "_") + ".png"
        figure.savefig(os.path.join(out, name), dpi=120)
        plt.close(figure)
        written.append(name)
    return written


def main(argv):
    parser = argparse.ArgumentParser(description="Plots of a ugvmav study folder")
    parser.add_argument("study", help="the study folder (with results.csv and plan.yaml)")
    parser.add_argument("--out", help="folder for the PNGs (default STUDY/plots)")
    options = parser.parse_args(argv)
    study = Study(options.study)
    if not study.rows:
        raise SystemExit(f"plot_study: {options.study}/results.csv: no finished runs")
    out = options.out or os.path.join(options.study, "plots")
    os.makedirs(out, exist_ok=True)
    written = []
    if line_panels(study, "distance_per_agent_at_99_m", "distance per agent by 99% of F, m",
                   "Distance per agent to explore 99% of F vs number of agents",
                   "distance_per_agent.png", out):
        written.append("distance_per_agent.png")
    if line_panels(study, "mean_distance_per_agent_m", "distance per agent (whole run), m",
                   "Distance per agent over the whole run vs number of agents",
                   "distance_per_agent_total.png", out):
        written.append("distance_per_agent_total.png")
    if line_panels(study, COMPUTE_COLUMN, "median compute per iteration, ms",
                   "Planning compute per iteration vs number of agents",
                   "compute_per_iteration.png", out):
        written.append("compute_per_iteration.png")
    if compute_vs_clusters(study, out):
        written.append("compute_vs_clusters.png")
    if bars_by_key(study, "planner.constraints",
                   [("distance_per_agent_at_99_m", "distance per agent by 99% of F, m"),
                    ("mean_distance_per_agent_m", "distance per agent (whole run), m"),
                    ("coverage_A", "coverage of the elevated region A"),
                    ("mav_pose_error_m.mean", "MAV pose error (mean), m")],
                   "constraints.png", "Constraints intact vs relaxed", out):
        written.append("constraints.png")
    groups = study.groups_for("planner.distributed")
    if groups and line_panels(study, "distance_per_agent_at_99_m",
                              "distance per agent by 99% of F, m",
                              "Distributed vs centralized: distance", "distributed.png", out,
                              groups=groups):
        written.append("distributed.png")
    if coverage_vs_time(study, out):
        written.append("coverage_vs_time.png")
    written += sweeps(study, out)
    for name in written:
        print(os.path.join(out, name))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
