// Allocation instances as JSON files (format in docs/formulation.md), and allocations as JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "planner/allocation.hpp"

namespace ugvmav::tools {

/// Reads an instance; every problem is an InputError "FILE:LINE: message" (syntax) or
/// "FILE: KEY: message" (content), checked like AllocationInstance::validate.
planner::AllocationInstance readInstance(const std::string& file);

/// The instance as JSON (unreachable distances as null).
nlohmann::json instanceJson(const planner::AllocationInstance& instance);

/// An allocation as JSON: objective (Eq. 6 at it), assignment (one entry per agent: its action
/// "goto", "stay", "become_passive" or "become_active", target index, helper name), solve_ms,
/// status, nodes.
nlohmann::json allocationJson(const planner::AllocationInstance& instance,
                              const planner::Allocation& allocation);

}  // namespace ugvmav::tools
