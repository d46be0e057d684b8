// A progress line on stderr: "stage  42% [12/30]  ETA 0:07", redrawn in place on a terminal and printed
// every few seconds otherwise (logs stay short).
#pragma once

#include "core/progress.hpp"

namespace facedrive::app
{

// A ProgressCallback that draws the line; the returned callback keeps its own timing state.
[[nodiscard]] ProgressCallback stderr_progress();

} // namespace facedrive::app
