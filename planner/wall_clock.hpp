// Wall-clock timing of the planner's parts (internal to planner/; the records report it in ms).
#pragma once

#include <chrono>

namespace ugvmav::planner {

using WallClock = std::chrono::steady_clock;

/// Wall-clock time since `start`, ms.
inline double millisecondsSince(WallClock::time_point start) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - start).count();
}

}  // namespace ugvmav::planner
