// Module core: what every other facedrive module stands on and nothing else: the error type that carries
// where a problem was found (source location plus data file and line), locating the shared assets through
// FACEDRIVE_ASSETS, the progress callback the library reports long work through (it never prints), and
// atomic output files (write to a temporary name, rename on success), the one bounded JSON reader. Depends
// on the C++ standard library, Eigen and nlohmann-json only.
#pragma once

#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "core/progress.hpp"
#include "core/pts_file.hpp"
#include "core/stage_runner.hpp"
