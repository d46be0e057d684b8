// The Candide-3 vertex <-> MPEG-4 feature point table (Candide-3 report Appendix A, MPEG4_FBA.md
// section 6.2), loaded from data/candide/fdp_map.json and validated against mpeg4::find_fdp, so any
// feature point's position comes from a Candide shape.
#pragma once

#include "candide/surface_point.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace facedrive::candide
{

class FdpMap
{
public:
    FdpMap() = default;
    explicit FdpMap(std::map<std::string, SurfacePoint> points) : points_(std::move(points)) {}

    [[nodiscard]] const std::map<std::string, SurfacePoint>& points() const noexcept { return points_; }
    [[nodiscard]] const SurfacePoint* find(std::string_view fdp_name) const; // nullptr when not carried

    // Position of feature point `fdp_name` ("3.5") on a 3 x 113 or 2 x 113 shape; nullopt when Candide-3
    // does not carry it.
    [[nodiscard]] std::optional<Eigen::Vector3f> position_3d(std::string_view fdp_name,
                                                             const Eigen::Matrix3Xf& shape) const;
    [[nodiscard]] std::optional<Eigen::Vector2f> position_2d(std::string_view fdp_name,
                                                             const Eigen::Matrix2Xf& shape) const;

    // All carried points on a 3D shape in the model frame, ready for mpeg4::measure_fapu.
    [[nodiscard]] mpeg4::FdpPositions positions(const Eigen::Matrix3Xf& shape) const;

private:
    std::map<std::string, SurfacePoint> points_;
};

// Loads and validates (every name is an mpeg4 feature point, vertex ids < vertex_count, weights sum to 1).
[[nodiscard]] FdpMap load_fdp_map(const std::filesystem::path& path, int vertex_count = 113);
[[nodiscard]] FdpMap load_default_fdp_map(); // data/candide/fdp_map.json

} // namespace facedrive::candide
