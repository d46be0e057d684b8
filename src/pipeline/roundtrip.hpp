// The closed loop's analysis (issue 17, `facedrive roundtrip`): a FAP stream played on an animatable face
// model, rendered, tracked by an AAM trained automatically on the render and encoded as FAPs again, is
// compared with the stream played, FAP by FAP (mpeg4/fap_comparison.hpp). To say where a FAP is lost the
// loop is also read at three earlier points, without a camera:
//   alone:  each FAP played by itself (the player copies an inner/outer lip FAP to its unset twin), its
//           feature point's 3-D displacement read back as the encoder defines a FAP (absolute, along the
//           FAP's direction, over its FAPU): what its own target shows;
//   target: the whole stream blended (FapBlender, no head rotation), read back the same way: what the
//           targets show together (another FAP's target that moves this feature point adds to it);
//   image:  the same displacement without its depth component: what a frontal camera can see of it.
// A FAP lost at `alone` is lost in its own target (or the head cannot show it), one lost between alone and
// target is lost to cross-talk (other targets move its feature point, and the encoder reads the point's
// whole motion), one lost between target and image is not visible from the front, one lost between image
// and tracked is lost by the renderer, tracker or encoder.
#pragma once

#include "afm/face_model.hpp"
#include "mpeg4/fap_comparison.hpp"
#include "mpeg4/fap_frame.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace facedrive::pipeline
{

enum class ReadbackPlane
{
    Volume, // the 3-D displacement (target)
    Image   // the displacement without its Z (gaze) component (image)
};

// One frame per frame of `stream`: for every FAP 3..68 that the stream sends, has a direction and whose
// feature point the model has, the value its feature point's displacement represents; head and eye
// rotations (FAPs 23-26, 48-50) are copied when the model has the rig (they are rigid, not targets).
// Throws Error when the model lacks a FAPU that a sent FAP needs.
// With `only_fap` > 0 every frame is played with that FAP alone (the others read as 0).
[[nodiscard]] mpeg4::FapSequence fap_values_shown(const afm::FaceModel& model,
                                                  const mpeg4::FapSequence& stream, ReadbackPlane plane,
                                                  int only_fap = 0);

struct RoundtripRow
{
    int fap = 0;
    bool moves = false;      // the played values' standard deviation reaches the threshold
    bool has_target = false; // the model has a morph target (or rig) for it
    mpeg4::FapAgreement alone, target, image, tracked;
};

struct RoundtripResult
{
    std::string stream; // name of the played stream
    std::string head;
    int played_frames = 0, tracked_frames = 0;
    std::vector<RoundtripRow> rows; // FAPs the played stream varies, in FAP order
};

struct RoundtripOptions
{
    mpeg4::FapComparisonOptions comparison;
    double moving_std = 20; // FAP units: a FAP "moves" when its played standard deviation is at least this
};

// Compares the played stream with its readbacks on `model` and with the tracked stream.
[[nodiscard]] RoundtripResult analyse_roundtrip(const afm::FaceModel& model, const mpeg4::FapSequence& played,
                                                const mpeg4::FapSequence& tracked,
                                                const RoundtripOptions& options);

// Where the loop loses a FAP, in words: "ok" (tracked r >= 0.8), "no target", "target", "cross-talk",
// "not visible", "render/track/encode". Thresholds: r 0.8 for ok, a drop of more than 0.15 in r between two
// stages.
[[nodiscard]] std::string where_lost(const RoundtripRow& row);

// The results as one Markdown table (a row per FAP and stream) and as CSV; written atomically.
[[nodiscard]] std::string roundtrip_table(const std::vector<RoundtripResult>& results);
void write_roundtrip_csv(const std::filesystem::path& csv, const std::vector<RoundtripResult>& results);

} // namespace facedrive::pipeline
