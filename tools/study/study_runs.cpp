#include "tools/study/study_runs.hpp"

#include <fmt/format.h>

#include "tools/study/text.hpp"

namespace ugvmav::tools::study {

std::string Study::robotsKey(const RunSpec& run) const {
  return fmt::format("{}|{}|{}", run.scene_index, run.fleet_size, run.start);
}

std::filesystem::path Study::runDirectory(const RunSpec& run) const {
  return out / "runs" / run.id;
}

std::vector<std::string> Study::arguments(const RunSpec& run) const {
  std::vector<std::string> args = {"run",
                                   plan.scenes[run.scene_index].string(),
                                   "--out",
                                   runDirectory(run).string(),
                                   "--quiet",
                                   "--seed",
                                   std::to_string(run.seed),
                                   "--allocator",
                                   allocatorOf(run),
                                   "--max-sim-time",
                                   fmt::format("{}", plan.max_sim_time),
                                   "--threads",
                                   std::to_string(run_threads)};
  for (const std::string& set : setOptions(run)) {
    args.push_back("--set");
    args.push_back(set);
  }
  if (run.fleet_size > 0) {
    args.push_back("--set");
    args.push_back("robots=" + robots.at(robotsKey(run)));
  }
  return args;
}

std::vector<std::string> sceneSets(const RunSpec& run) { return setOptions(run); }

world::SceneDiagnostic planDiagnostic(const Plan& plan, const RunSpec& run,
                                      const world::SceneDiagnostic& diagnostic) {
  world::SceneDiagnostic out = diagnostic;
  const std::string scene = plan.scenes[run.scene_index].filename().string();
  out.file = plan.file.string();
  if (diagnostic.line == 0 && diagnostic.file.rfind("--set ", 0) == 0) {
    const std::string option = diagnostic.file.substr(6);
    const std::string key = option.substr(0, option.find('='));
    // The arm that set the key, else the grid or sweep that varies it.
    std::string section = "grid";
    out.line = 0;
    for (const Arm& arm : plan.arms)
      if (arm.name == run.arm)
        for (const auto& entry : arm.values)
          if (entry.first == key) {
            out.line = arm.line;
            section = "arms: " + arm.name;
          }
    if (out.line == 0) {
      out.line = lineOfKey(plan, key);
      for (const auto& sweep : plan.sweeps)
        for (const GridAxis& axis : sweep)
          if (axis.key == key) section = "sweeps";
    }
    if (out.line == 0) out.line = plan.line_of_starts ? plan.line_of_starts : 1;
    out.message = section + ": " + option + ": " + diagnostic.message + " (scene " + scene + ")";
  } else {
    out.line = plan.scene_lines[run.scene_index];
    out.message = "scenes: " + diagnostic.str();
  }
  return out;
}

std::string jobList(const Study& study, const std::string& program) {
  std::string jobs;
  for (const RunSpec& run : study.runs) {
    const std::filesystem::path directory = study.runDirectory(run);
    std::string command =
        "mkdir -p " + shellQuote(directory.string()) + " && " + shellQuote(program);
    for (const std::string& arg : study.arguments(run)) command += " " + shellQuote(arg);
    command += " 2> " + shellQuote((directory / "stderr.txt").string()) +
               "; code=$?; echo $code > " + shellQuote((directory / "exit_code").string()) +
               "; exit $code";
    jobs += command + "\n";
  }
  return jobs;
}

}  // namespace ugvmav::tools::study
