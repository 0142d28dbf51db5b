// The local process pool of `ugvmav study`: each run is a child process `ugvmav run ...`
// (Study::arguments), a number of them at a time; what became of each is left in its folder
// (status.json). Stopping the pool stops and reaps every child.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/study/study_runs.hpp"

namespace ugvmav::tools::study {

/// The file of the running program (/proc/self/exe), to start runs of the same binary.
std::string currentProgram();

/// Runs study.runs[pending[i]], in order, as child processes of `program`, at most `workers` at
/// a time: stdin and stdout /dev/null, stderr into the run folder's stderr.txt, SIGINT and
/// SIGTERM at their defaults; an old status.json and summary.json of the run are removed
/// first. When a child ends, its run folder gets status.json (run_id, status ok or failed, exit
/// code (128 + signal when killed), the last 20 lines of stderr); `*failures` counts the failed
/// ones and a progress line (done, failed, ETA) goes to stderr unless `quiet`. Polls
/// `stop_requested` every 20 ms: when it turns true every child is stopped (SIGTERM) and reaped,
/// the runs it stopped are not recorded, and the pool returns false; true when every run ended.
/// Any error (a folder, a start, a record that cannot be written) stops every child first.
bool runPool(const Study& study, const std::vector<std::size_t>& pending, int workers, bool quiet,
             const std::string& program, const std::function<bool()>& stop_requested,
             int* failures);

}  // namespace ugvmav::tools::study
