// The tracker's per-frame point file (docs/track-jsonl.md): one JSON object per line with the frame
// number, source image name, time, status, quality, the 113 Candide-3 vertices and the MPEG-4 feature
// points the mesh carries, all in input-image pixels, and, when the eye stage ran, both irises (centre,
// radius, lid openness, open or closed). Lost frames carry null vertices, feature points and irises.
#pragma once

#include "candide/fdp_map.hpp"
#include "core/atomic_output.hpp"
#include "track/frame_source.hpp"
#include "track/iris_locator.hpp"
#include "track/tracker.hpp"

#include <filesystem>
#include <fstream>
#include <string>

namespace facedrive::track
{

// Appends one JSONL line (with the newline) for a frame to `line`; `fdp` may be null (no "fdp" points),
// `irises` null (no "iris" key).
void append_points_line(std::string& line, const Frame& frame, const TrackedFrame& tracked,
                        const candide::FdpMap* fdp, const IrisPair* irises = nullptr);

// Writes the lines to a temporary file; commit() renames it onto the target (nothing appears on error).
class PointsWriter
{
public:
    PointsWriter(const std::filesystem::path& target, const candide::FdpMap* fdp);

    void write(const Frame& frame, const TrackedFrame& tracked, const IrisPair* irises = nullptr);
    void commit();

private:
    AtomicOutput output_;
    std::ofstream stream_;
    const candide::FdpMap* fdp_;
    std::string line_;
};

} // namespace facedrive::track
