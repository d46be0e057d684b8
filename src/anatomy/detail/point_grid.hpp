// A uniform hash grid over a point set for nearest-point and radius queries (deterministic: ties go to the
// lower index).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace facedrive::anatomy::detail
{

class PointGrid
{
public:
    // points: 3 x P; ids: which columns to index (empty: all). cell: the cell size (> 0).
    PointGrid(const Eigen::Matrix3Xd& points, std::vector<std::uint32_t> ids, double cell);

    // The nearest indexed point (its column); UINT32_MAX when the grid is empty.
    [[nodiscard]] std::uint32_t nearest(const Eigen::Vector3d& p) const;
    // Indexed points within `radius` of p, ascending.
    [[nodiscard]] std::vector<std::uint32_t> within(const Eigen::Vector3d& p, double radius) const;
    // Whether any indexed point is within `radius` of p (what within() would find, without listing it).
    [[nodiscard]] bool any_within(const Eigen::Vector3d& p, double radius) const;

private:
    [[nodiscard]] std::int64_t key(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept;
    [[nodiscard]] Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
    // Calls visit(id) for each indexed point within `radius` of p until it returns false; false if it did.
    template <class Visit>
    bool visit_within(const Eigen::Vector3d& p, double radius, Visit&& visit) const;
    const Eigen::Matrix3Xd& points_;
    double cell_;
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> cells_;
    Eigen::Vector3i lo_ = Eigen::Vector3i::Zero(), hi_ = Eigen::Vector3i::Zero();
};

} // namespace facedrive::anatomy::detail
