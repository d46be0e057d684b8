// A synthetic, exactly left/right symmetric test head for the anatomy tests: an ellipsoid skin (units ~cm,
// MPEG-4 face frame) with a mouth slit between the lip corners, hand-placed FDPs, two eyeball spheres behind
// the eyelids and upper / lower teeth plates behind the lips.
#pragma once

#include "anatomy/anatomy_input.hpp"
#include "mpeg4/fdp_table.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <vector>

namespace facedrive::anatomy::test
{

struct SyntheticHead
{
    AnatomyInput input;
    std::vector<std::uint32_t> mirror; // vertex -> mirrored vertex
};

inline SyntheticHead make_synthetic_head(int rows = 72, int columns = 104)
{
    constexpr double a = 7.5, b = 10.0, c = 9.0, lip_y = -3.05, corner_x = 2.2;
    SyntheticHead head;
    auto& in = head.input;
    std::vector<Eigen::Vector3d> p;
    std::vector<Eigen::Vector3<std::uint32_t>> tris;
    // Rows at heights lip_y + k h, strictly inside (-b, b).
    const double h = 2 * b / rows;
    std::vector<double> ys;
    for (int k = -rows; k <= rows; ++k)
    {
        const double y = lip_y + k * h;
        if (y > -b + 0.3 * h && y < b - 0.3 * h)
        {
            ys.push_back(y);
        }
    }
    auto ring_point = [&](double y, int j)
    {
        const double s = std::sqrt(1 - y * y / (b * b));
        const double u = -std::numbers::pi + 2 * std::numbers::pi * j / columns;
        return Eigen::Vector3d(a * s * std::sin(u), y, c * s * std::cos(u));
    };
    const auto nrows = static_cast<int>(ys.size());
    for (int r = 0; r < nrows; ++r)
    {
        for (int j = 0; j < columns; ++j)
        {
            Eigen::Vector3d q = ring_point(ys[static_cast<std::size_t>(r)], j);
            if (std::abs(q.x()) < 1e-12)
            {
                q.x() = 0;
            }
            p.push_back(q);
        }
    }
    const auto bottom = static_cast<std::uint32_t>(p.size());
    p.emplace_back(0, -b, 0);
    const auto top = static_cast<std::uint32_t>(p.size());
    p.emplace_back(0, b, 0);
    auto id = [&](int r, int j)
    { return static_cast<std::uint32_t>(r * columns + ((j % columns) + columns) % columns); };
    // Mouth slit: duplicate the lip-row vertices strictly between the corners for the lower lip.
    int lip_row = 0;
    for (int r = 0; r < nrows; ++r)
    {
        if (std::abs(ys[static_cast<std::size_t>(r)] - lip_y) < 1e-9)
        {
            lip_row = r;
        }
    }
    std::map<std::uint32_t, std::uint32_t> lower_copy;
    for (int j = 0; j < columns; ++j)
    {
        const Eigen::Vector3d q = p[id(lip_row, j)];
        if (q.z() > 0 && std::abs(q.x()) < corner_x - 1e-9)
        {
            lower_copy[id(lip_row, j)] = static_cast<std::uint32_t>(p.size());
            p.push_back(q);
        }
    }
    for (int r = 0; r + 1 < nrows; ++r)
    {
        for (int j = 0; j < columns; ++j)
        {
            std::uint32_t v00 = id(r, j), v01 = id(r, j + 1), v10 = id(r + 1, j), v11 = id(r + 1, j + 1);
            if (r + 1 == lip_row)
            {
                // quads below the lip line (rows r .. lip_row): their top vertices are lower-lip copies
                if (lower_copy.contains(v10))
                {
                    v10 = lower_copy[v10];
                }
                if (lower_copy.contains(v11))
                {
                    v11 = lower_copy[v11];
                }
            }
            // Mirror-symmetric diagonals: x >= 0 half one way, x < 0 the other.
            const bool right_half = j >= columns / 2;
            if (right_half)
            {
                tris.push_back({v00, v01, v11});
                tris.push_back({v00, v11, v10});
            }
            else
            {
                tris.push_back({v00, v01, v10});
                tris.push_back({v01, v11, v10});
            }
        }
    }
    for (int j = 0; j < columns; ++j)
    {
        tris.push_back({bottom, id(0, j + 1), id(0, j)});
        tris.push_back({top, id(nrows - 1, j), id(nrows - 1, j + 1)});
    }
    const auto skin_count = static_cast<std::uint32_t>(p.size());

    // Eyeballs and teeth.
    auto front = [&](double x, double y)
    { return Eigen::Vector3d(x, y, c * std::sqrt(1 - x * x / (a * a) - y * y / (b * b))); };
    auto add_sphere = [&](const Eigen::Vector3d& centre, double radius, std::vector<std::uint32_t>& set)
    {
        const int n = 8, m = 12;
        const auto first = static_cast<std::uint32_t>(p.size());
        for (int i = 1; i < n; ++i)
        {
            for (int j = 0; j < m; ++j)
            {
                const double th = std::numbers::pi * i / n, ph = 2 * std::numbers::pi * j / m;
                p.push_back(centre + radius * Eigen::Vector3d(std::sin(th) * std::sin(ph), std::cos(th),
                                                              std::sin(th) * std::cos(ph)));
            }
        }
        for (int i = 0; i + 1 < n - 1; ++i)
        {
            for (int j = 0; j < m; ++j)
            {
                const auto q00 = first + static_cast<std::uint32_t>(i * m + j),
                           q01 = first + static_cast<std::uint32_t>(i * m + (j + 1) % m);
                const auto q10 = q00 + static_cast<std::uint32_t>(m),
                           q11 = q01 + static_cast<std::uint32_t>(m);
                tris.push_back({q00, q10, q11});
                tris.push_back({q00, q11, q01});
            }
        }
        for (auto v = first; v < p.size(); ++v)
        {
            set.push_back(v);
        }
    };
    const Eigen::Vector3d eye_l = front(3.25, 3.0) - Eigen::Vector3d(0, 0, 1.4);
    add_sphere(eye_l, 1.2, in.left_eyeball);
    add_sphere(Eigen::Vector3d(-eye_l.x(), eye_l.y(), eye_l.z()), 1.2, in.right_eyeball);
    auto add_plate = [&](double y0, double y1, std::vector<std::uint32_t>& set)
    {
        const auto first = static_cast<std::uint32_t>(p.size());
        const int nx = 9;
        for (int i = 0; i < nx; ++i)
        {
            const double x = -2.0 + 4.0 * i / (nx - 1);
            for (const double y : {y0, y1})
            {
                Eigen::Vector3d q = front(x, 0.5 * (y0 + y1));
                q.y() = y;
                q.z() -= 0.9;
                p.push_back(q);
            }
        }
        for (int i = 0; i + 1 < nx; ++i)
        {
            const auto q = first + static_cast<std::uint32_t>(2 * i);
            tris.push_back({q, q + 2, q + 3});
            tris.push_back({q, q + 3, q + 1});
        }
        for (auto v = first; v < p.size(); ++v)
        {
            set.push_back(v);
        }
    };
    add_plate(lip_y + 0.02, lip_y + 0.8, in.upper_teeth);
    add_plate(lip_y - 0.8, lip_y - 0.02, in.lower_teeth);

    in.positions.resize(3, static_cast<Eigen::Index>(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i)
    {
        in.positions.col(static_cast<Eigen::Index>(i)) = p[i];
    }
    in.triangles.resize(3, static_cast<Eigen::Index>(tris.size()));
    for (std::size_t t = 0; t < tris.size(); ++t)
    {
        in.triangles.col(static_cast<Eigen::Index>(t)) = tris[t];
    }
    for (std::uint32_t v = 0; v < skin_count; ++v)
    {
        in.skin.push_back(v);
    }

    // Feature points of the face's left (x > 0) and the midline; the right side mirrored.
    const std::map<std::string, Eigen::Vector2d> left = {
        {"3.5", {3.25, 3.0}},  {"3.1", {3.25, 3.5}},  {"3.3", {3.25, 2.5}},  {"3.7", {4.7, 3.0}},
        {"3.11", {1.8, 3.0}},  {"3.9", {3.25, 2.2}},  {"3.13", {3.25, 3.9}}, {"4.1", {1.5, 4.6}},
        {"4.3", {3.3, 5.1}},   {"4.5", {5.0, 4.7}},   {"9.1", {1.2, -0.6}},  {"9.7", {0.7, 2.0}},
        {"2.4", {2.2, lip_y}}, {"2.6", {1.1, -3.0}},  {"2.8", {1.1, -3.1}},  {"8.3", {2.5, lip_y}},
        {"8.5", {1.25, -2.5}}, {"8.7", {1.25, -3.7}}, {"2.11", {2.0, -5.3}}, {"5.1", {4.0, -1.5}},
        {"5.3", {4.2, 1.0}},   {"9.15", {0, -1.0}},   {"9.3", {0, -0.3}},    {"2.2", {0, -3.0}},
        {"2.3", {0, -3.1}},    {"8.1", {0, -2.4}},    {"8.2", {0, -3.8}},    {"2.10", {0, -5.0}},
        {"2.1", {0, -6.3}}};
    for (const auto& [name, xy] : left)
    {
        const Eigen::Vector3d q = front(xy.x(), xy.y());
        in.fdps[name] = q;
        const auto* info = mpeg4::find_fdp(name);
        if (info != nullptr && !info->mirror.empty())
        {
            in.fdps[std::string(info->mirror)] = Eigen::Vector3d(-q.x(), q.y(), q.z());
        }
    }
    // Jaw corners and ear contacts on the sides.
    auto side = [&](double y, double z)
    { return Eigen::Vector3d(a * std::sqrt(1 - y * y / (b * b) - z * z / (c * c)), y, z); };
    for (const auto& [name, q] : std::map<std::string, Eigen::Vector3d>{
             {"2.13", side(-4.8, 1.5)}, {"10.9", side(1.2, -0.5)}, {"10.7", side(-0.8, -0.6)}})
    {
        in.fdps[name] = q;
        in.fdps[std::string(mpeg4::find_fdp(name)->mirror)] = Eigen::Vector3d(-q.x(), q.y(), q.z());
    }
    // Exact mirror map.
    std::vector<char> copy(p.size(), 0);
    for (const auto& [original, duplicate] : lower_copy)
    {
        copy[duplicate] = 1;
    }
    head.mirror.resize(p.size());
    for (std::size_t v = 0; v < p.size(); ++v)
    {
        const Eigen::Vector3d m(-p[v].x(), p[v].y(), p[v].z());
        std::size_t best = v;
        double best_d = 1e30;
        for (std::size_t w = 0; w < p.size(); ++w)
        {
            if (copy[w] != copy[v])
            {
                continue;
            }
            const double d = (p[w] - m).squaredNorm();
            if (d < best_d)
            {
                best_d = d;
                best = w;
            }
        }
        head.mirror[v] = static_cast<std::uint32_t>(best);
    }
    return head;
}

} // namespace facedrive::anatomy::test
