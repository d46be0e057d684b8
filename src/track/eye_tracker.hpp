// The eye stage of tracking, fed by the tracked Candide-3 shape: each frame, both eyes' outlines (corners and
// lid margins, MPEG-4 feature points 3.7/3.11/3.1/3.13/3.3/3.9 for the left eye
// and 3.12/3.8/3.2/3.14/3.4/3.10 for the right, resolved once through the Candide FDP map) go to the iris
// locator (iris_locator.hpp), which finds each iris in the frame's grey image. Runs after the tracker and
// never changes its shape.
#pragma once

#include "candide/fdp_map.hpp"
#include "track/iris_locator.hpp"

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

namespace facedrive::track
{

// The outline points of both eyes as Candide surface points (index 0: the face's own left eye).
struct EyeLandmarks
{
    struct Eye
    {
        candide::SurfacePoint outer_corner, inner_corner, upper_lid, upper_outer_lid, lower_lid,
            lower_outer_lid;
    };
    std::array<Eye, 2> eyes;

    // Throws Error when the map lacks one of the twelve feature points.
    [[nodiscard]] static EyeLandmarks from_fdp_map(const candide::FdpMap& fdp_map);
    // The outline of eye `e` on a 2 x N shape (image pixels).
    [[nodiscard]] EyeOutline outline(int e, const Eigen::Matrix2Xf& shape) const;
};

// Thread safety: one per stream; process() does not allocate.
class EyeTracker
{
public:
    EyeTracker(const candide::FdpMap& fdp_map, const IrisLocatorOptions& options = {});

    // Both irises for a frame (CV_32FC1 grey image, 2 x 113 tracked shape in its pixels). An empty shape
    // (lost frame) gives two not-found observations.
    const IrisPair& process(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& shape);
    [[nodiscard]] const IrisPair& last() const noexcept { return last_; }
    [[nodiscard]] const EyeLandmarks& landmarks() const noexcept { return landmarks_; }

private:
    EyeLandmarks landmarks_;
    IrisLocator locator_;
    IrisPair last_{};
    Eigen::Index min_vertices_ = 0; // shapes with fewer columns than the landmarks need are skipped
};

} // namespace facedrive::track
