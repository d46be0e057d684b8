// Correction of a fitted Candide-3 2D shape so that it passes through the annotated landmarks (issue 15).
// The least-squares Candide fit (fit.hpp) keeps topology, FDP meaning and depth but leaves several pixels
// between the mesh and the hand-placed points; a person-specific AAM trained on such shapes learns the
// misfit. Here the landmark residuals are spread over the mesh by a smooth 2D displacement field d that
// minimises the discrete thin-plate (bi-Laplacian) energy of the mesh graph plus a small membrane term:
//   min_d  |L d|^2 + m d^T G d + w sum_l |A_l d - r_l|^2,  d_v = r_l fixed for a landmark alone on vertex v
//   (no other landmark uses v),
// L the random-walk Laplacian and G the graph Laplacian of the mesh's edges, A_l the surface weights of a
// landmark that fixes no vertex (a stiff penalty), r_l its residual (Sorkine et al.
// 2004, "Laplacian surface editing", in 2D on the fitted mesh). Unconstrained vertices follow smoothly.
// On the AAM mesh refined for the scheme (refined_mesh.hpp) every landmark has its own vertex and is met
// exactly; on Candide-3 itself several landmarks share one vertex chain (a 58-point markup's 13 jaw points
// on 7 jaw vertices, 5 brow points on 3) and are met in the least-squares sense only.
// Where the field would fold a triangle (its orientation flipping) the membrane term of that triangle's
// edges is raised and the solve repeated; a triangle that still folds with stiff edges releases the vertices
// it fixes (their landmarks become stiff penalties), so the result keeps every checked triangle's
// orientation and misses only the landmarks near a fold. Where it misses some, the thin-plate spline of the
// residuals in the image plane (Bookstein 1989) is tried instead and kept when it folds nothing and comes
// closer: it moves a dense patch of small triangles (nostrils, mouth corners) along with its landmark.
#pragma once

#include "candide/landmark_scheme.hpp"

#include <Eigen/Core>
#include <array>
#include <span>

namespace facedrive::candide
{

struct LandmarkCorrectionOptions
{
    double membrane_weight = 0.02;  // m: against stretching, relative to the bending term
    double landmark_weight = 1.0e4; // w: stiffness of each landmark's constraint
    int max_fold_rounds = 30;       // stiffening rounds for folded triangles
    // A folded triangle whose edges are this stiff releases the vertices its landmarks fix.
    double release_stiffness = 10.0;
    // A mesh-field result further than this (landmark RMS, px) from the points is compared with the plane
    // spline's.
    double exact_px = 0.01;
};

struct LandmarkCorrection
{
    Eigen::Matrix2Xf shape;   // 2 x N corrected image points
    double rms_before_px = 0; // landmark RMS (Euclidean per point) of the input shape
    double rms_after_px = 0;  // the same after correction
    int landmarks_used = 0;   // mapped landmarks with finite coordinates
    int folded_triangles = 0; // checked triangles whose orientation still flipped (0 on success)
    int fold_rounds = 0;      // stiffening rounds that were needed
};

// Corrects `shape` (2 x N image points, e.g. FitResult::shape_2d) toward `landmarks` (2 x
// scheme.landmark_count; NaN columns and unmapped landmarks are skipped). `mesh` gives the connectivity of
// the smoothness terms (all of the model's triangles); `checked` the triangles whose orientation must be
// kept (those a piecewise-affine warp uses; degenerate ones in the input are ignored). Throws Error when
// the landmark count does not match the scheme or fewer than 3 landmarks are usable.
[[nodiscard]] LandmarkCorrection
correct_to_landmarks(const Eigen::Matrix2Xf& shape, std::span<const std::array<int, 3>> mesh,
                     std::span<const std::array<int, 3>> checked, const LandmarkScheme& scheme,
                     const Eigen::Matrix2Xf& landmarks, const LandmarkCorrectionOptions& options = {});

// The mesh field's first solve (no fold handling) as a linear map, for landmarks that are always the same:
// a shape's displacement d (N x 2) = map * r for the residuals r (L x 2, row l: landmark l's target minus
// points[l] on the shape). The system depends only on the mesh and the constraint set, so per-frame use
// (track's --refine) is one small product; the caller checks the result for folds. `reference` (2 x N)
// places vertices that are in no triangle (tied to their nearest connected vertices). Throws Error when a
// triangle or point names a vertex outside 0..N-1 or fewer than 3 points are given.
[[nodiscard]] Eigen::MatrixXf correction_map(const Eigen::Matrix2Xf& reference,
                                             std::span<const std::array<int, 3>> mesh,
                                             std::span<const SurfacePoint> points,
                                             const LandmarkCorrectionOptions& options = {});

// Landmark RMS of `shape` against `landmarks` through the scheme (mapped, finite landmarks only).
[[nodiscard]] double landmark_rms_px(const Eigen::Matrix2Xf& shape, const LandmarkScheme& scheme,
                                     const Eigen::Matrix2Xf& landmarks);

// Checked triangles of `shape` whose orientation differs from that in `reference` (both 2 x N); triangles
// whose reference area is below 1e-6 px^2 are not counted.
[[nodiscard]] int count_flipped_triangles(const Eigen::Matrix2Xf& reference, const Eigen::Matrix2Xf& shape,
                                          std::span<const std::array<int, 3>> checked);

} // namespace facedrive::candide
