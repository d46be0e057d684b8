#include "anatomy/detail/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facedrive::anatomy::detail
{

PointGrid::PointGrid(const Eigen::Matrix3Xd& points, std::vector<std::uint32_t> ids, double cell)
    : points_(points), cell_(cell > 0 ? cell : 1.0)
{
    if (ids.empty())
    {
        ids.resize(static_cast<std::size_t>(points.cols()));
        for (std::uint32_t i = 0; i < ids.size(); ++i)
        {
            ids[i] = i;
        }
    }
    bool first = true;
    for (const auto id : ids)
    {
        const Eigen::Vector3i c = cell_of(points.col(id));
        cells_[key(c.x(), c.y(), c.z())].push_back(id);
        lo_ = first ? c : lo_.cwiseMin(c);
        hi_ = first ? c : hi_.cwiseMax(c);
        first = false;
    }
}

std::int64_t PointGrid::key(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept
{
    return (x & 0x1fffff) | ((y & 0x1fffff) << 21) | ((z & 0x1fffff) << 42);
}

Eigen::Vector3i PointGrid::cell_of(const Eigen::Vector3d& p) const
{
    return (p / cell_).array().floor().cast<int>();
}

std::uint32_t PointGrid::nearest(const Eigen::Vector3d& p) const
{
    if (cells_.empty())
    {
        return std::numeric_limits<std::uint32_t>::max();
    }
    const Eigen::Vector3i c = cell_of(p);
    std::uint32_t best = std::numeric_limits<std::uint32_t>::max();
    double best_d2 = std::numeric_limits<double>::infinity();
    const int max_ring = (hi_ - lo_).cwiseAbs().maxCoeff() + (c - lo_).cwiseAbs().maxCoeff() +
                         (c - hi_).cwiseAbs().maxCoeff() + 1;
    for (int ring = 0; ring <= max_ring; ++ring)
    {
        for (int dx = -ring; dx <= ring; ++dx)
        {
            for (int dy = -ring; dy <= ring; ++dy)
            {
                for (int dz = -ring; dz <= ring; ++dz)
                {
                    if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring)
                    {
                        continue;
                    }
                    const auto it = cells_.find(key(c.x() + dx, c.y() + dy, c.z() + dz));
                    if (it == cells_.end())
                    {
                        continue;
                    }
                    for (const auto id : it->second)
                    {
                        const double d2 = (points_.col(id) - p).squaredNorm();
                        if (d2 < best_d2 || (d2 == best_d2 && id < best))
                        {
                            best_d2 = d2;
                            best = id;
                        }
                    }
                }
            }
        }
        // Any point in a farther ring is at least ring * cell away.
        if (best_d2 <= std::pow(ring * cell_, 2))
        {
            break;
        }
    }
    return best;
}

template <class Visit>
bool PointGrid::visit_within(const Eigen::Vector3d& p, double radius, Visit&& visit) const
{
    const Eigen::Vector3i a = cell_of(p - Eigen::Vector3d::Constant(radius));
    const Eigen::Vector3i b = cell_of(p + Eigen::Vector3d::Constant(radius));
    for (int x = a.x(); x <= b.x(); ++x)
    {
        for (int y = a.y(); y <= b.y(); ++y)
        {
            for (int z = a.z(); z <= b.z(); ++z)
            {
                const auto it = cells_.find(key(x, y, z));
                if (it == cells_.end())
                {
                    continue;
                }
                for (const auto id : it->second)
                {
                    if ((points_.col(id) - p).squaredNorm() <= radius * radius && !visit(id))
                    {
                        return false;
                    }
                }
            }
        }
    }
    return true;
}

std::vector<std::uint32_t> PointGrid::within(const Eigen::Vector3d& p, double radius) const
{
    std::vector<std::uint32_t> out;
    visit_within(p, radius,
                 [&](std::uint32_t id)
                 {
                     out.push_back(id);
                     return true;
                 });
    std::sort(out.begin(), out.end());
    return out;
}

bool PointGrid::any_within(const Eigen::Vector3d& p, double radius) const
{
    return !visit_within(p, radius, [](std::uint32_t) { return false; });
}

} // namespace facedrive::anatomy::detail
