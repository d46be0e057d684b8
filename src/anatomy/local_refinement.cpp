// Red-green refinement of the skin near the lips and eyelids.
#include "anatomy/local_refinement.hpp"

#include "anatomy/detail/position_key.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>

namespace facedrive::anatomy
{
namespace
{

using Key = detail::PositionKey;
// Edges keyed by their ends' positions: an edge split on one side of a seam is split on the other too.
using EdgeKey = std::pair<Key, Key>;

EdgeKey edge_key(const std::vector<Key>& keys, std::uint32_t a, std::uint32_t b)
{
    const Key& ka = keys[a];
    const Key& kb = keys[b];
    return ka < kb ? EdgeKey{ka, kb} : EdgeKey{kb, ka};
}

// One round; returns false when nothing needed splitting.
bool refine_round(AnatomyInput& in, const std::vector<Eigen::Vector3d>& centres, double radius,
                  double max_edge, RefinementReport& report)
{
    const auto keys = detail::position_keys(in.positions);
    std::vector<char> skin(static_cast<std::size_t>(in.positions.cols()), 0);
    for (const auto v : in.skin)
    {
        skin[v] = 1;
    }
    const Eigen::Index tri_count = in.triangles.cols();
    auto corner = [&](Eigen::Index t, int k) { return in.triangles(k, t); };
    auto is_skin = [&](Eigen::Index t)
    { return skin[corner(t, 0)] != 0 && skin[corner(t, 1)] != 0 && skin[corner(t, 2)] != 0; };

    // Red: coarse triangles near a centre, split 1:4.
    std::vector<char> red(static_cast<std::size_t>(tri_count), 0);
    std::map<EdgeKey, char> split;
    auto mark_red = [&](Eigen::Index t)
    {
        red[static_cast<std::size_t>(t)] = 1;
        for (int k = 0; k < 3; ++k)
        {
            split[edge_key(keys, corner(t, k), corner(t, (k + 1) % 3))] = 1;
        }
    };
    for (Eigen::Index t = 0; t < tri_count; ++t)
    {
        if (!is_skin(t))
        {
            continue;
        }
        const Eigen::Vector3d a = in.positions.col(corner(t, 0)), b = in.positions.col(corner(t, 1)),
                              c = in.positions.col(corner(t, 2));
        // Size: the edge of the equilateral triangle of the same area (a quad's diagonal does not count as
        // coarse).
        const double size = std::sqrt(4.0 * 0.5 * (b - a).cross(c - a).norm() / std::sqrt(3.0));
        const Eigen::Vector3d centroid = (a + b + c) / 3.0;
        const bool near =
            std::any_of(centres.begin(), centres.end(),
                        [&](const Eigen::Vector3d& p) { return (centroid - p).norm() <= radius; });
        if (near && size > max_edge)
        {
            mark_red(t);
        }
    }
    if (split.empty())
    {
        return false;
    }
    // Closure: a triangle with two or three split edges is split 1:4 as well (one split edge: 1:2).
    for (bool grew = true; grew;)
    {
        grew = false;
        for (Eigen::Index t = 0; t < tri_count; ++t)
        {
            if (red[static_cast<std::size_t>(t)] != 0 || !is_skin(t))
            {
                continue;
            }
            int count = 0;
            for (int k = 0; k < 3; ++k)
            {
                count += split.contains(edge_key(keys, corner(t, k), corner(t, (k + 1) % 3))) ? 1 : 0;
            }
            if (count >= 2)
            {
                mark_red(t);
                grew = true;
            }
        }
    }

    // Midpoint vertices, one per split edge of actual vertex indices (seam duplicates get their own).
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    std::vector<Eigen::Vector3d> added;
    const auto original = static_cast<std::uint32_t>(in.positions.cols());
    auto middle = [&](std::uint32_t a, std::uint32_t b)
    {
        const auto pair = std::minmax(a, b);
        const auto [it, fresh] = midpoint.emplace(std::pair{pair.first, pair.second},
                                                  original + static_cast<std::uint32_t>(added.size()));
        if (fresh)
        {
            added.emplace_back(0.5 * (in.positions.col(a) + in.positions.col(b)));
        }
        return it->second;
    };
    std::vector<Eigen::Vector3<std::uint32_t>> triangles;
    triangles.reserve(static_cast<std::size_t>(tri_count) + 3 * split.size());
    for (Eigen::Index t = 0; t < tri_count; ++t)
    {
        const std::uint32_t v[3] = {corner(t, 0), corner(t, 1), corner(t, 2)};
        if (red[static_cast<std::size_t>(t)] != 0)
        {
            const std::uint32_t ab = middle(v[0], v[1]), bc = middle(v[1], v[2]), ca = middle(v[2], v[0]);
            triangles.emplace_back(v[0], ab, ca);
            triangles.emplace_back(ab, v[1], bc);
            triangles.emplace_back(ca, bc, v[2]);
            triangles.emplace_back(ab, bc, ca);
            ++report.split_triangles;
            continue;
        }
        int split_edge = -1;
        if (is_skin(t))
        {
            for (int k = 0; k < 3; ++k)
            {
                if (split.contains(edge_key(keys, v[k], v[(k + 1) % 3])))
                {
                    split_edge = k;
                }
            }
        }
        if (split_edge < 0)
        {
            triangles.emplace_back(v[0], v[1], v[2]);
            continue;
        }
        // Green: halve the one split edge (a, b), keeping the winding.
        const std::uint32_t a = v[split_edge], b = v[(split_edge + 1) % 3], c = v[(split_edge + 2) % 3];
        const std::uint32_t m = middle(a, b);
        triangles.emplace_back(a, m, c);
        triangles.emplace_back(m, b, c);
    }

    Eigen::Matrix3Xd positions(3, in.positions.cols() + static_cast<Eigen::Index>(added.size()));
    positions.leftCols(in.positions.cols()) = in.positions;
    for (std::size_t k = 0; k < added.size(); ++k)
    {
        positions.col(in.positions.cols() + static_cast<Eigen::Index>(k)) = added[k];
        in.skin.push_back(original + static_cast<std::uint32_t>(k)); // appended indices keep it sorted
    }
    in.positions = std::move(positions);
    in.triangles.resize(3, static_cast<Eigen::Index>(triangles.size()));
    for (std::size_t t = 0; t < triangles.size(); ++t)
    {
        in.triangles.col(static_cast<Eigen::Index>(t)) = triangles[t];
    }
    report.added_vertices += added.size();
    return true;
}

} // namespace

AnatomyInput refine_locally(const AnatomyInput& input, const RefinementSpec& spec, double es0,
                            RefinementReport* report)
{
    AnatomyInput out = input;
    std::vector<Eigen::Vector3d> centres;
    for (const auto& name : spec.fdps)
    {
        if (const auto it = input.fdps.find(name); it != input.fdps.end())
        {
            centres.push_back(it->second);
        }
    }
    RefinementReport local;
    if (!centres.empty() && es0 > 0)
    {
        for (int round = 0; round < spec.max_rounds; ++round)
        {
            if (!refine_round(out, centres, spec.radius_es0 * es0, spec.max_edge_es0 * es0, local))
            {
                break;
            }
            ++local.rounds;
        }
    }
    if (report != nullptr)
    {
        *report = local;
    }
    return out;
}

} // namespace facedrive::anatomy
