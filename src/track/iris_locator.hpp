// Iris and pupil localisation inside one eye of a tracked face, every frame, without allocating: the eye's
// outline (corners and lid points of the tracked shape) fixes an upright patch along the corner line, which
// is resampled at a fixed size; the eye centre is the maximum of Timm & Barth's gradient objective (Timm &
// Barth, "Accurate eye centre localisation by means of gradients", VISAPP 2011: the centre c maximises
// the mean of max(0, d_i . g_i)^2 over strong gradients g_i, d_i the unit vector from c to pixel i, weighted
// by the darkness at c), each candidate centre's value multiplied by the lateral limbus contrast of a circle
// of the expected iris radius (Daugman's integro-differential idea, on the arcs beside the centre only:
// the lids cover the limbus top and bottom, and a dark lash line has dark, not sclera, on both sides
// along it). Then the limbus is searched along rays in the lateral sectors (strongest dark-to-bright step
// whose image gradient points along the ray, after Starburst, Li, Winfield & Parkhurst 2005) and a
// geometric circle fit with a prior on the radius refines the centre to sub-pixel precision. An eye
// whose lids are nearly shut, or with no dark disc and sclera beside it, is reported closed (the gaze
// stage then holds the last gaze).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace facedrive::track
{

// One eye's outline in image pixels, from the tracked shape: the two corners and the lid margins.
struct EyeOutline
{
    Eigen::Vector2f outer_corner = Eigen::Vector2f::Zero();
    Eigen::Vector2f inner_corner = Eigen::Vector2f::Zero();
    std::array<Eigen::Vector2f, 2> upper_lid{}; // centre of the upper lid, then its outer half
    std::array<Eigen::Vector2f, 2> lower_lid{}; // centre of the lower lid, then its outer half
};

// Tuning constants (data/track/iris_locator.json; load_iris_locator_options). The defaults here are the
// values of that file, so a locator built without it behaves the same.
struct IrisLocatorOptions
{
    int patch_width_px = 64;          // the eye patch (corner to corner plus margins) is resampled to this
    int patch_height_px = 32;         // ... and this (rows across the corner line)
    float margin = 0.12f;             // patch extends this fraction of the eye width beyond each corner
    float gradient_sigma = 0.3f;      // gradients weaker than mean + this * std are ignored (Timm & Barth)
    float iris_radius = 0.2f;         // expected iris (limbus) radius, fraction of the eye width
    float radius_tolerance = 0.15f;   // the centre search tries the radius x (1 -+ this) too
    float limbus_band = 0.3f;         // limbus contrast: samples at (1 -+ this) x the radius
    float arc_half_angle_deg = 20;    // limbus contrast: samples within this of the corner line, each side
    int arc_samples = 5;              // ... per side
    float ray_half_angle_deg = 50;    // limbus edge search rays: within this of the corner line, each side
    int rays = 12;                    // ... per side
    float lid_slack = 0.04f;          // limbus samples may lie this x eye width beyond the tracked lids
    float centre_under_lid = 0.35f;   // the centre may lie this x the iris radius under a lid (the
                                      // limbus arcs beside it still show)
    float min_edge_alignment = 0.7f;  // a limbus edge's image gradient has at least this cosine to its ray
    float radius_prior_weight = 1.0f; // circle fit: weight of (r - search radius)^2 per edge point
    float min_openness = 0.12f;       // lid gap / eye width below this: closed
    float min_contrast = 0.08f;       // limbus contrast / opening's range below this: closed (no iris)
    float max_circle_shift = 0.1f;    // circle centre farther than this x eye width from the search
                                      // centre: the fit is rejected and the search centre kept
};

// Reads data/track/iris_locator.json (or `path`); keys absent keep their defaults. Throws Error naming the
// file for a bad entry.
[[nodiscard]] IrisLocatorOptions load_iris_locator_options(const std::filesystem::path& path = {});

// Where one eye's iris is in one frame.
struct IrisObservation
{
    bool found = false; // a centre was located (false: degenerate outline or patch)
    bool open = false;  // found, lids open and a dark iris: the gaze stage may use it
    Eigen::Vector2f centre_px = Eigen::Vector2f::Zero();      // image pixels
    Eigen::Vector2f corners_mid_px = Eigen::Vector2f::Zero(); // midpoint of the eye's two corners (pixels)
    float radius_px = 0;     // iris radius (0 when the circle fit was rejected)
    float openness = 0;      // lid gap (upper to lower lid centre) / eye width
    float contrast = 0;      // how much brighter the sclera beside the iris is than the iris (0..1)
    float opening_range = 0; // the opening's intensity range over the mean of the patch around it (skin and
                             // lashes): an open eye spans a dark pupil to a white sclera, a shut lid only
                             // skin and a lash line
    bool circle_fit = false; // the limbus circle refined the centre
};

// Both eyes of a frame: index 0 the face's own left eye (FDP 3.5), 1 the right (3.6).
using IrisPair = std::array<IrisObservation, 2>;

// Thread safety: one locator per thread (it owns its scratch buffers). All buffers are sized by the
// constructor, so locate() does not allocate.
class IrisLocator
{
public:
    explicit IrisLocator(const IrisLocatorOptions& options = {});

    // `gray_f32`: CV_32FC1 image (any intensity scale). Never throws; a degenerate outline gives
    // found = false.
    [[nodiscard]] IrisObservation locate(const cv::Mat& gray_f32, const EyeOutline& eye);

    [[nodiscard]] const IrisLocatorOptions& options() const noexcept { return options_; }

private:
    struct Frame2; // patch <-> image transform
    IrisLocatorOptions options_;
    int w_ = 0, h_ = 0;
    std::vector<float> patch_, smooth_, gx_, gy_;
    std::vector<unsigned char> mask_;
    std::vector<int> gradient_index_; // strong-gradient pixels of the current patch
    // The strong gradients packed for the objective's inner loop: position and unit direction.
    std::vector<float> strong_x_, strong_y_, strong_gx_, strong_gy_, strong_term_;
    std::vector<float> edge_x_, edge_y_;
    std::vector<float> arc_dx_, arc_dy_;      // limbus contrast sample directions (lateral sectors)
    std::vector<float> ray_dx_, ray_dy_;      // limbus edge search rays (lateral sectors)
    std::vector<float> lid_top_, lid_bottom_; // per patch column, the lid opening
};

} // namespace facedrive::track
