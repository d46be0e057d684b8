// Per-take calibration of ARKit weights or FAPs before retargeting (settings in
// data/interop/arkit_faps.json `calibration`), computed automatically over the whole take like
// `track --neutral auto`, and saved / reused as a small JSON file (docs/interop.md):
// - an ARKit take (a capture going to FAPs): per shape, the value at rest (a low percentile: ARKit
//   reports e.g. mouthStretch ~0.1 on a relaxed face) is removed and the observed range (a high
//   percentile) is stretched to 0..1, never by more than 1 / min_extent;
// - a FAP take (a tracked stream going to ARKit): FAPs are displacements from the neutral face already,
//   so per FAP and direction only the observed excursion is mapped onto the largest value a shape of the
//   table asks of that FAP (the person's range becomes ARKit's full range), the gain at most
//   1 / min_extent_fraction.
#pragma once

#include "interop/arkit.hpp"
#include "interop/arkit_retarget.hpp"
#include "mpeg4/fap_frame.hpp"

#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace facedrive::interop
{

enum class CalibrationKind
{
    Arkit, // channels: the 52 shapes, in shape order
    Fap    // channels: FAPs 1..68 by index (undriven ones identity)
};

struct ChannelCalibration
{
    double rest = 0;          // subtracted first
    double positive_gain = 1; // then multiplied by, for values above rest
    double negative_gain = 1; // for values below rest
};

struct TakeCalibration
{
    CalibrationKind kind = CalibrationKind::Arkit;
    std::vector<ChannelCalibration> channels; // 52 (Arkit) or 68 (Fap)
    std::string source;                       // the take it was computed from (informative)
};

[[nodiscard]] TakeCalibration identity_calibration(CalibrationKind kind);
[[nodiscard]] TakeCalibration calibrate_arkit_take(std::span<const ArkitFrame> frames,
                                                   const CalibrationSettings& settings);
[[nodiscard]] TakeCalibration calibrate_fap_take(const mpeg4::FapSequence& sequence,
                                                 const ArkitRetarget& retarget);

// In place; weights are clamped to 0..1. Asserts the kind matches.
void apply_calibration(const TakeCalibration& calibration, ArkitFrame& frame);
void apply_calibration(const TakeCalibration& calibration, mpeg4::FapFrame& frame);

// JSON {"format": "facedrive-arkit-calibration", "version": 1, "kind": "arkit" | "fap", "source": ...,
// "channels": [{"name", "rest", "positive_gain", "negative_gain"}, ...]}, channels by name (ARKit Apple
// spelling, FAP standard name). Writing is atomic; reading throws Error "FILE: ..." for a malformed file.
void save_calibration(const std::filesystem::path& path, const TakeCalibration& calibration);
[[nodiscard]] TakeCalibration load_calibration(const std::filesystem::path& path);

} // namespace facedrive::interop
