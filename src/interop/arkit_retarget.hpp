// Retargeting between MPEG-4 FAPs and ARKit-52 weights, driven by data/interop/arkit_faps.json
// (data/README.md, docs/interop.md): each ARKit shape is a vector of FAP values at weight 1, so
// ARKit -> FAP is a matrix product, and FAP -> ARKit is the bounded least-squares inverse of the same
// matrix (weights in 0..1 matching the FAPs a frame sends), so the two directions cannot disagree. Head and
// eye angles map onto FAPs 48-50 and 23-26 through the file's `angles` table. Also the VRM 0 presets a
// VMC sender derives from the weights.
#pragma once

#include "interop/arkit.hpp"
#include "mpeg4/fap_frame.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <array>
#include <bitset>
#include <filesystem>
#include <string>
#include <vector>

namespace facedrive::interop
{

// FAP units at weight 1: row = ARKit shape, column = FAP index (FapId::index()).
using ShapeFapMatrix = Eigen::Matrix<double, arkit_shape_count, mpeg4::fap_count>;

struct AngleMapping
{
    PoseChannel channel = PoseChannel::HeadYaw;
    mpeg4::FapId fap;
    double fap_units_per_radian = 1e5;
};

struct InverseSettings
{
    double ridge = 1e-3;     // per squared weight, against residuals in units of each FAP's largest value
    int max_iterations = 50; // projected Newton iterations per frame
    double tolerance = 1e-9; // on the largest gradient entry of the free weights
};

struct CalibrationSettings
{
    double arkit_rest_percentile = 5, arkit_extent_percentile = 99.5, arkit_min_extent = 0.5;
    double fap_extent_percentile = 99, fap_min_extent_fraction = 0.25;
};

struct VrmPreset
{
    std::string name;                          // "A", "Blink_L", ...
    std::vector<std::pair<int, float>> shapes; // (ARKit shape index, weight)
};

class ArkitRetarget
{
public:
    // Reads and checks the table (every one of the 52 shapes once, FAP numbers 3..68 and not 48-50, finite
    // values, known angle columns); throws Error "FILE: ..." naming the entry.
    [[nodiscard]] static ArkitRetarget load(const std::filesystem::path& file);
    [[nodiscard]] static ArkitRetarget load_default(); // data/interop/arkit_faps.json

    // ARKit -> FAPs: every FAP a shape drives is sent (so a frame of zeros sends zeros), plus 48-50 /
    // 23-26 from the angles when the frame has them (then overriding the eyeLook shapes' eyeball FAPs).
    // Values are rounded to integer FAP units when `round` (as .fap files carry them). No allocation.
    void to_faps(const ArkitFrame& arkit, mpeg4::FapFrame& out, bool round = true) const;

    // The angles a FAP frame implies (for the FAPs it sends), the inverse of the angle table.
    void angles_from_faps(const mpeg4::FapFrame& faps, ArkitFrame& out) const;

    [[nodiscard]] const ShapeFapMatrix& matrix() const noexcept { return matrix_; }
    // The FAPs some shape drives.
    [[nodiscard]] const std::bitset<mpeg4::fap_count>& driven_faps() const noexcept { return driven_; }
    [[nodiscard]] const std::vector<AngleMapping>& angles() const noexcept { return angles_; }
    [[nodiscard]] const InverseSettings& inverse() const noexcept { return inverse_; }
    [[nodiscard]] const CalibrationSettings& calibration() const noexcept { return calibration_; }
    [[nodiscard]] const std::vector<VrmPreset>& vrm_presets() const noexcept { return vrm_; }
    // Per FAP index: the largest |value| any shape asks of it in the positive / negative direction (0: none).
    [[nodiscard]] double largest_value(int fap_index, bool negative) const;

private:
    ShapeFapMatrix matrix_ = ShapeFapMatrix::Zero();
    std::bitset<mpeg4::fap_count> driven_;
    std::vector<AngleMapping> angles_;
    InverseSettings inverse_;
    CalibrationSettings calibration_;
    std::vector<VrmPreset> vrm_;
};

// FAP -> ARKit weights for a stream of frames: bounded least squares (weights in 0..1) over the FAPs each
// frame sends, each residual in units of that FAP's largest table value, plus a small ridge; solved by
// projected Newton iterations warm-started from the previous frame. The normal matrix is rebuilt only
// when the set of sent FAPs changes, so a steady stream does not allocate. One solver per stream.
class ArkitSolver
{
public:
    explicit ArkitSolver(const ArkitRetarget& retarget); // keeps a reference
    void solve(const mpeg4::FapFrame& faps, ArkitFrame& out);
    [[nodiscard]] ArkitFrame solve(const mpeg4::FapFrame& faps);

private:
    using Square = Eigen::Matrix<double, arkit_shape_count, arkit_shape_count>;
    using Weights = Eigen::Matrix<double, arkit_shape_count, 1>;
    void rebuild(const std::bitset<mpeg4::fap_count>& used);

    const ArkitRetarget& retarget_;
    Eigen::Matrix<double, mpeg4::fap_count, 1> inverse_scale_; // 1 / largest |value| per FAP (0: undriven)
    std::bitset<mpeg4::fap_count> used_;
    bool built_ = false;
    Square normal_ = Square::Zero();
    ShapeFapMatrix scaled_ = ShapeFapMatrix::Zero(); // matrix with each used column divided by its scale^2
    Weights weights_ = Weights::Zero();
    Square hessian_ = Square::Zero();              // scratch: normal_ with the active bounds fixed
    Eigen::LLT<Square> factor_{arkit_shape_count}; // fixed size: no allocation
    std::array<bool, arkit_shape_count> active_{}; // at a bound, gradient pointing out
};

// The VRM 0 preset values of a frame (clamped to 0..1), index-aligned with retarget.vrm_presets().
void vrm_preset_values(const ArkitRetarget& retarget, const ArkitFrame& frame, std::vector<float>& out);

} // namespace facedrive::interop
