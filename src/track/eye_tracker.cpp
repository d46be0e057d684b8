#include "track/eye_tracker.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <string>

namespace facedrive::track
{
namespace
{
candide::SurfacePoint required(const candide::FdpMap& fdp_map, const char* name)
{
    const candide::SurfacePoint* p = fdp_map.find(name);
    if (p == nullptr)
    {
        throw Error(std::string("eye tracking: the Candide FDP map has no feature point ") + name +
                    " (data/candide/fdp_map.json)");
    }
    return *p;
}
} // namespace

EyeLandmarks EyeLandmarks::from_fdp_map(const candide::FdpMap& fdp_map)
{
    EyeLandmarks out;
    // MPEG4_FBA.md section 6: 3.7 / 3.12 outer corners, 3.11 / 3.8 inner corners, 3.1 / 3.2 upper lid
    // centres, 3.13 / 3.14 upper outer lids, 3.3 / 3.4 lower lid centres, 3.9 / 3.10 lower outer lids.
    const char* names[2][6] = {{"3.7", "3.11", "3.1", "3.13", "3.3", "3.9"},
                               {"3.12", "3.8", "3.2", "3.14", "3.4", "3.10"}};
    for (int e = 0; e < 2; ++e)
    {
        auto& eye = out.eyes[static_cast<std::size_t>(e)];
        eye.outer_corner = required(fdp_map, names[e][0]);
        eye.inner_corner = required(fdp_map, names[e][1]);
        eye.upper_lid = required(fdp_map, names[e][2]);
        eye.upper_outer_lid = required(fdp_map, names[e][3]);
        eye.lower_lid = required(fdp_map, names[e][4]);
        eye.lower_outer_lid = required(fdp_map, names[e][5]);
    }
    return out;
}

EyeOutline EyeLandmarks::outline(int e, const Eigen::Matrix2Xf& shape) const
{
    const Eye& eye = eyes[static_cast<std::size_t>(e)];
    EyeOutline out;
    out.outer_corner = eye.outer_corner.on(shape);
    out.inner_corner = eye.inner_corner.on(shape);
    out.upper_lid = {eye.upper_lid.on(shape), eye.upper_outer_lid.on(shape)};
    out.lower_lid = {eye.lower_lid.on(shape), eye.lower_outer_lid.on(shape)};
    return out;
}

EyeTracker::EyeTracker(const candide::FdpMap& fdp_map, const IrisLocatorOptions& options)
    : landmarks_(EyeLandmarks::from_fdp_map(fdp_map)), locator_(options)
{
    for (const auto& eye : landmarks_.eyes)
    {
        for (const auto* p : {&eye.outer_corner, &eye.inner_corner, &eye.upper_lid, &eye.upper_outer_lid,
                              &eye.lower_lid, &eye.lower_outer_lid})
        {
            for (int k = 0; k < p->count; ++k)
            {
                min_vertices_ =
                    std::max<Eigen::Index>(min_vertices_, p->vertices[static_cast<std::size_t>(k)] + 1);
            }
        }
    }
}

const IrisPair& EyeTracker::process(const cv::Mat& gray_f32, const Eigen::Matrix2Xf& shape)
{
    for (int e = 0; e < 2; ++e)
    {
        last_[static_cast<std::size_t>(e)] = shape.cols() < min_vertices_
                                                 ? IrisObservation{}
                                                 : locator_.locate(gray_f32, landmarks_.outline(e, shape));
    }
    return last_;
}

} // namespace facedrive::track
