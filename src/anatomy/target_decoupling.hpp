// Decoupling of overlapping morph targets. The six lower-lip FAPs (inner 5, 10, 11 and outer 52, 57, 58)
// each pull the whole lip, so each target also moves the other five feature points by nearly as much as
// its own; a frame in which all six have a value (as in every real stream) would add the shared motion six
// times over. MPEG-4 defines a FAP value as the motion of its own feature point, so within a group each
// target keeps only its share of the motion of one field shared by the group (the members' fields, each
// normalised to move its own feature point one FAP unit, averaged: partitioning the members' own fields,
// made by different muscles, sheared the lip where the shares cross over, between its inner and outer
// contour, and a value several times the reference folded it into a hanging flap): the share of vertex x for
// FAP k falls off with x's distance to k's feature point relative to the group's other feature points (a soft
// Voronoi partition of unity). The shares are then scaled so that a frame giving the whole group one value
// moves every member's feature point by that value (the members' responses at each other's feature points,
// after the partition, form a small well-conditioned matrix M; the scales solve M c = 1), as real streams
// move the group together; a FAP alone moves its own feature point by about half its value and its
// neighbours' less (the cross-talk the report gives). Scaling each member to reach its value alone instead
// overshot where the shares overlap and pulled the lower lip into a W; inverting the response matrix of the
// targets before the partition is hopeless: they are nearly linearly dependent (condition numbers of 1e4
// to 1e6 on both shared heads).
#pragma once

#include "afm/face_model.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>
#include <map>
#include <vector>

namespace facedrive::anatomy
{

struct DecouplingReport
{
    std::vector<int> faps;    // the group's FAPs that have a target in this direction
    bool negative = false;    // the direction (sign of the reference values)
    double largest_cross = 0; // largest value a target gives another member's feature point, per unit
    double largest_after = 0; // the same after decoupling
};

struct FeaturePoint
{
    Eigen::Vector3f position = Eigen::Vector3f::Zero();
    Eigen::Index vertex = 0; // where the FAP's value is read
};

// Splits the position deltas of `targets` (normal deltas are left for the caller to compute) group by
// group and direction by direction; `feature_points` gives each FAP's. `neutral`: the vertex positions.
// Groups with fewer than two targets in a direction are left alone.
std::vector<DecouplingReport> decouple_targets(std::vector<afm::MorphTarget>& targets,
                                               const std::vector<std::vector<int>>& groups,
                                               const Eigen::Matrix3Xf& neutral,
                                               const std::map<int, FeaturePoint>& feature_points,
                                               const mpeg4::FapuSet& fapu);

// Feature points held still in the targets of other FAPs: MPEG-4 defines every lip FAP as its feature
// point's displacement from the neutral face, as the FAP encoder reads it, and open_jaw as the jaw's
// displacement that "does not affect mouth opening" (MPEG4_FBA.md 1.2). A jaw target that carried the lips
// would add the jaw's drop to the lower lip's own value (a real stream's FAP 5 already holds it: Xface
// streams set it to about -1.2 times FAP 3) and drag the upper lip down against its own; a lower lip target
// that dragged the upper lip would do the same. So from each target of `moving_faps` the `held_faps`'
// targets are subtracted, each in the direction the moving target moved its point (the lower lip's lowering
// target for the jaw), with the weights that bring every held feature point back to its neutral value
// (least squares over the held targets' responses at each other's points). A frame of a real stream (jaw
// open, lower lip down) then adds the same fields back: the lips move as the jaw carried them, by their own
// values; the jaw, the chin and the skin between chin and lip still move as the jaw made them. Run after
// decouple_targets; a FAP in both lists is not held.
struct HeldPointsReport
{
    int fap = 0;                // the moving target's FAP
    double reference_value = 0; // and its direction
    std::vector<int> held_faps; // those held (with a target and a feature point)
    double largest_before = 0;  // largest value the target gave a held FAP's point, per unit of its own FAP
    double largest_after = 0;   // the same after
};
std::vector<HeldPointsReport> hold_feature_points(std::vector<afm::MorphTarget>& targets,
                                                  const std::vector<int>& moving_faps,
                                                  const std::vector<int>& held_faps,
                                                  const std::map<int, FeaturePoint>& feature_points,
                                                  const mpeg4::FapuSet& fapu);

// The same hold spread smoothly, for feature points that no target can hold without creasing the skin: the
// mouth corners. Each corner has two FAPs at nearly the same place (inner 2.4 and outer 8.3, a tenth of the
// mouth width apart) read along two axes, and their targets (the corner raised, lowered, stretched) are
// shares of one field; subtracting them from the jaw's target to pin the corners needed weights of 5 to 10
// times their reference values in opposite directions, which folded 55-91 of Lee Perry-Smith's 2,838 mouth
// triangles. Instead the moving target's own motion is faded out around the held points: each vertex x keeps
// (1 - b(x)) of its displacement, where b is the compactly supported radial interpolant (Wendland C2,
// support `radius`) that is 1 at every held feature point and 0 beyond `radius` of all of them (clamped to
// [0, 1]). A fade of the target's own field cannot turn a triangle over where the field itself does not,
// unless its gradient times the displacement does; the support sets that. Run after hold_feature_points
// (whose held points keep their residual near zero under the fade). Returns, per moving target, the
// largest value a held FAP read before and after, per unit of the target's own FAP.
std::vector<HeldPointsReport>
hold_feature_points_smoothly(std::vector<afm::MorphTarget>& targets, const std::vector<int>& moving_faps,
                             const std::vector<int>& held_faps, const Eigen::Matrix3Xf& neutral, float radius,
                             const std::map<int, FeaturePoint>& feature_points, const mpeg4::FapuSet& fapu);

} // namespace facedrive::anatomy
