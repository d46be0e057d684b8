// How closely a head's synthesised morph targets move the skin like captured expressions: each scanned
// blendshape of the same mesh (a ground-truth displacement field, e.g. the ICT expressions) is matched
// with the FAP targets a stream would use for it (data/anatomy/scan_targets.json: FAP and sign per term),
// the non-negative FAP magnitudes are fitted by least squares on the displacement field of the skin (the
// best scale), and the fitted field is scored against the scan: cosine similarity of the two fields
// (scale-free), peak ratio (largest displacement, fitted / scan) and extent ratio (how many vertices move
// more than a tenth of the peak, fitted / scan: the zone of influence). Used by `facedrive
// compare-targets` (pictures) and bench_realism (figures).
#pragma once

#include "afm/face_model.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace facedrive::anatomy
{

struct ScanTerm
{
    int fap = 0;  // MPEG-4 FAP number
    int sign = 1; // +1 / -1: the direction of the FAP value (which of the FAP's targets is used)
};

struct ScanCorrespondence
{
    std::string scan; // blendshape file stem, e.g. "browDown_L"
    std::vector<ScanTerm> terms;
    std::string note;
};

struct ScanCorrespondences
{
    std::filesystem::path head; // head description, relative to the data folder
    std::vector<ScanCorrespondence> scans;
};

// data/anatomy/scan_targets.json (data/README.md). Throws Error "FILE: entry: what is wrong".
[[nodiscard]] ScanCorrespondences load_scan_correspondences(const std::filesystem::path& path);
[[nodiscard]] std::filesystem::path default_scan_correspondences_path();

struct RealismScore
{
    std::string scan;
    double cosine = 0;       // fitted field . scan / (|fitted| |scan|) over the scored vertices
    double peak_ratio = 0;   // max |fitted| / max |scan|
    double extent_ratio = 0; // vertices moving > 0.1 peak: fitted / scan
    double scan_peak = 0;    // model units
    std::vector<std::pair<int, double>> fap_values; // fitted FAP values (signed, FAP units), per term
    std::vector<int> missing_faps;                  // terms the model has no target for
    Eigen::Matrix3Xf fitted;                        // 3 x V fitted field (zero off the scored vertices)
};

// `scan_deltas`: 3 x V displacement of the scan from the model's neutral, in the model's (face) frame;
// `vertices`: the vertices scored (e.g. the skin). Throws Error on a size mismatch.
[[nodiscard]] RealismScore score_against_scan(const afm::FaceModel& model, const ScanCorrespondence& scan,
                                              const Eigen::Matrix3Xf& scan_deltas,
                                              const std::vector<std::uint32_t>& vertices);

} // namespace facedrive::anatomy
