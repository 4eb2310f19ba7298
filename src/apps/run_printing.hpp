#pragma once
// The human-readable run summaries of `walk`, `robot` and `demo` (the runtime fills them; JSON is
// written by the runtime's writeSummaryJson, so embedders get it without the command-line tool).
#include "runtime/teleop_run.hpp"
#include "runtime/walk_run.hpp"

namespace telewalk::apps {

void printSummary(const runtime::WalkSummary& s);
void printRobotSummary(const runtime::RobotRunSummary& s);

}  // namespace telewalk::apps
