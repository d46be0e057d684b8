// Whole streams between MPEG-4 FAPs and ARKit: a FAP sequence (.fap, or what `track` encodes) to a Live
// Link Face take and back, with the take's calibration (take_calibration.hpp): none, computed over the
// whole stream ("auto"), or read from a file; optionally saved. `facedrive convert` and
// `track --arkit-csv` call these.
#pragma once

#include "interop/arkit_retarget.hpp"
#include "interop/live_link_csv.hpp"
#include "interop/take_calibration.hpp"
#include "mpeg4/fap_frame.hpp"

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace facedrive::interop
{

struct ConversionOptions
{
    std::string calibration = "none";                      // "none", "auto", or a calibration file
    std::optional<std::filesystem::path> save_calibration; // write the calibration used here
};

// The calibration a conversion of `kind` uses: identity, the given automatic one, or the file's (which
// must be of that kind; throws Error naming it otherwise). Saves it when asked.
[[nodiscard]] TakeCalibration choose_calibration(const ConversionOptions& options, CalibrationKind kind,
                                                 const std::function<TakeCalibration()>& automatic);

// FAP -> ARKit per frame (ArkitSolver), frame rate kept. A stream that came from a Live Link take through
// live_link_to_faps keeps its timecodes (header comments `live_link_start_s`, `live_link_timecode_rate`).
[[nodiscard]] LiveLinkTake faps_to_live_link(const mpeg4::FapSequence& sequence,
                                             const ArkitRetarget& retarget,
                                             const ConversionOptions& options = {});

// ARKit -> FAP per frame (ArkitRetarget::to_faps), integer FAP values, frames numbered from 0.
[[nodiscard]] mpeg4::FapSequence live_link_to_faps(const LiveLinkTake& take, const ArkitRetarget& retarget,
                                                   const ConversionOptions& options = {},
                                                   const std::string& name = "livelink");

// `facedrive convert`: .fap -> .csv or .csv -> .fap, by extension (case-insensitive). Throws Error for
// other pairs, and writes nothing on any error.
void convert_file(const std::filesystem::path& in, const std::filesystem::path& out,
                  const ArkitRetarget& retarget, const ConversionOptions& options = {});

} // namespace facedrive::interop
