// Completing a shape that gives only the source mesh's vertices (Candide-3's 113) to all of a refined
// model's vertices (aam/model.hpp: the vertices added on Candide's edges come after). The tracker and its
// outputs speak Candide-3; a model on a refined mesh takes the next frame's start from those vertices and
// places the added ones as its shape model does: the similarity and shape parameters that fit the given
// vertices best (least squares, alternating the two a few rounds), then s0 + S p under that similarity for
// all of them.
#pragma once

#include "aam/shape_model.hpp"

#include <Eigen/Core>

namespace facedrive::aam
{

class ShapeCompletion
{
public:
    // `shape`: the model's level-0 shape model; `given`: how many leading vertices a partial shape has.
    ShapeCompletion(const ShapeModel& shape, int given);

    [[nodiscard]] int given() const noexcept { return static_cast<int>(mean_given_.cols()); }

    // `partial`: 2 x given() image points; `full` becomes 2 x the model's vertices (the given ones kept as
    // they are). Allocates nothing once `full` has that size.
    void complete(const Eigen::Matrix2Xf& partial, Eigen::Matrix2Xf& full);

private:
    const ShapeModel* shape_;
    Eigen::Matrix2Xf mean_given_; // s0's given vertices
    Eigen::MatrixXf rows_;        // 2 given x k: the modes' rows of the given vertices
    Eigen::MatrixXf solve_;       // k x 2 given: least-squares parameters from the given vertices' offsets
    Eigen::Matrix2Xf local_;      // workspace: the partial shape in the model frame, minus s0
    Eigen::VectorXf params_;
    Eigen::VectorXf flat_; // 2N: S p
};

} // namespace facedrive::aam
