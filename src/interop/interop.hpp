// Module interop: facedrive's edges in the avatar ecosystem's languages. It owns the ARKit-52 blendshape
// names (arkit.hpp), the retargeting between MPEG-4 FAPs and ARKit weights driven by
// data/interop/arkit_faps.json (arkit_retarget.hpp) with per-take calibration (take_calibration.hpp), the
// Live Link Face CSV format (live_link_csv.hpp), the VMC protocol over OSC (vmc_sender.hpp) and ARKit-named
// morph targets made from a head's own FAP targets (arkit_targets.hpp). It sits above mpeg4 and afm and
// below app; it knows nothing of tracking or rendering.
#pragma once

#include "interop/arkit.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/arkit_targets.hpp"
#include "interop/live_link_csv.hpp"
#include "interop/stream_conversion.hpp"
#include "interop/take_calibration.hpp"
#include "interop/vmc_sender.hpp"
