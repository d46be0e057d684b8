// The ASCII .fap format (MPEG4_FBA.md section 4.1): header "VERSION NAME FPS NFRAMES", then per frame a
// 68-entry mask line and a value line (frame number, then FAP 1 as 4 integers, FAP 2 as 6, FAP 3-68 one
// number each, for the masked FAPs). Parsed by tokens, '#' comments at line starts; a record (the mask, or
// the values) never spans a line break, the values may follow the mask on its line. Masks must be 0/1.
#pragma once

#include "mpeg4/fap_frame.hpp"

#include <filesystem>
#include <iosfwd>

namespace facedrive::mpeg4
{

struct FapReadOptions
{
    // Strict: the frame count must match the header, values must be finite, frame numbers increase,
    // viseme/expression fields are in range. Lenient (default) also accepts what real players accept:
    // inf/-inf/nan values (read as 0) and a frame count that differs from the header (both as warnings).
    bool strict = false;
    // Masked-out FAPs keep the previous frame's value (visage/VREng convention) when true; when false
    // they read as 0 (Xface's per-frame reset).
    bool hold_masked_values = true;
};

struct FapReadResult
{
    FapSequence sequence;
    std::vector<std::string> warnings; // "FILE:LINE: ..." for lenient-mode repairs
};

// Throws Error "FILE:LINE: what was expected" for malformed input.
[[nodiscard]] FapReadResult read_fap_file(const std::filesystem::path& path,
                                          const FapReadOptions& options = {});
[[nodiscard]] FapReadResult read_fap_stream(std::istream& in, const std::string& source_name,
                                            const FapReadOptions& options = {});

// Writes atomically; values are written as integers when integral, else with enough digits to read back
// bit-identically.
void write_fap_file(const std::filesystem::path& path, const FapSequence& sequence);
void write_fap_stream(std::ostream& out, const FapSequence& sequence);

} // namespace facedrive::mpeg4
