// Building the layered tissue model: weld, normals, thickness, jaw region, layers, springs, constraints.
#include "anatomy/tissue_model.hpp"

#include "anatomy/detail/point_grid.hpp"
#include "anatomy/detail/position_key.hpp"
#include "core/error.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

namespace facedrive::anatomy
{
namespace
{
double smoothstep(double t)
{
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Raised-cosine fall-off: 1 at 0, 0 at r >= 1.
double falloff(double r)
{
    return r >= 1.0 ? 0.0 : 0.5 * (1.0 + std::cos(std::numbers::pi * r));
}

// Merge skin vertices at the same position (UV / normal seams), in vertex order.
void weld(const AnatomyInput& in, TissueModel& m)
{
    const auto keys = detail::position_keys(in.positions);
    std::map<detail::PositionKey, std::uint32_t> seen;
    m.vertex_node.assign(static_cast<std::size_t>(in.positions.cols()), TissueModel::no_node);
    for (const auto v : in.skin)
    {
        const auto [it, fresh] = seen.emplace(keys[v], static_cast<std::uint32_t>(m.node_vertex.size()));
        if (fresh)
        {
            m.node_vertex.push_back(v);
        }
        m.vertex_node[v] = it->second;
    }
    m.node_count = m.node_vertex.size();
    std::vector<Eigen::Vector3<std::uint32_t>> tris;
    for (Eigen::Index t = 0; t < in.triangles.cols(); ++t)
    {
        Eigen::Vector3<std::uint32_t> n;
        bool ok = true;
        for (int k = 0; k < 3; ++k)
        {
            n[k] = m.vertex_node[in.triangles(k, t)];
            ok = ok && n[k] != TissueModel::no_node;
        }
        if (ok && n[0] != n[1] && n[1] != n[2] && n[0] != n[2])
        {
            tris.push_back(n);
        }
    }
    m.triangles.resize(3, static_cast<Eigen::Index>(tris.size()));
    for (std::size_t t = 0; t < tris.size(); ++t)
    {
        m.triangles.col(static_cast<Eigen::Index>(t)) = tris[t];
    }
}

struct Topology
{
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;    // i < j
    std::vector<std::pair<std::uint32_t, std::uint32_t>> opposite; // bending pairs
};

Topology topology(const TissueModel& m)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edge_opposite;
    for (Eigen::Index t = 0; t < m.triangles.cols(); ++t)
    {
        for (int k = 0; k < 3; ++k)
        {
            std::uint32_t a = m.triangles(k, t), b = m.triangles((k + 1) % 3, t);
            if (a > b)
            {
                std::swap(a, b);
            }
            edge_opposite[{a, b}].push_back(m.triangles((k + 2) % 3, t));
        }
    }
    Topology topo;
    std::map<std::pair<std::uint32_t, std::uint32_t>, char> bend;
    for (const auto& [e, opp] : edge_opposite)
    {
        topo.edges.push_back(e);
        if (opp.size() == 2 && opp[0] != opp[1])
        {
            const auto p = std::minmax(opp[0], opp[1]);
            if (!edge_opposite.contains({p.first, p.second}))
            {
                bend.emplace(std::pair{p.first, p.second}, 1);
            }
        }
    }
    for (const auto& [p, unused] : bend)
    {
        topo.opposite.push_back(p);
    }
    return topo;
}

// Area-weighted normals, smoothed over the 1-ring, and the area per node.
void normals_and_areas(const Eigen::Matrix3Xd& surface, TissueModel& m, const Topology& topo)
{
    const auto n = static_cast<Eigen::Index>(m.node_count);
    Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Zero(3, n);
    Eigen::VectorXd area = Eigen::VectorXd::Zero(n);
    for (Eigen::Index t = 0; t < m.triangles.cols(); ++t)
    {
        const auto a = m.triangles(0, t), b = m.triangles(1, t), c = m.triangles(2, t);
        const Eigen::Vector3d cr = (surface.col(b) - surface.col(a)).cross(surface.col(c) - surface.col(a));
        for (const auto v : {a, b, c})
        {
            normals.col(v) += cr;
            area[v] += cr.norm() / 6.0;
        }
    }
    for (int pass = 0; pass < 3; ++pass)
    {
        Eigen::Matrix3Xd next = normals.colwise().normalized();
        Eigen::Matrix3Xd sum = next;
        for (const auto& [i, j] : topo.edges)
        {
            sum.col(i) += next.col(j);
            sum.col(j) += next.col(i);
        }
        normals = sum;
    }
    for (Eigen::Index i = 0; i < n; ++i)
    {
        const double len = normals.col(i).norm();
        normals.col(i) = len > 0 ? Eigen::Vector3d(normals.col(i) / len) : Eigen::Vector3d::UnitZ();
    }
    m.normals = normals;
    const double mean_area = area.sum() / std::max<double>(1.0, static_cast<double>(n));
    m.area_factor = mean_area > 0 ? Eigen::VectorXd(area / mean_area) : Eigen::VectorXd::Ones(n);
    // Isolated or sliver nodes still need a little attachment.
    m.area_factor = m.area_factor.cwiseMax(0.05);
}

// Region-blended thickness and attachment factor at p.
std::pair<double, double>
tissue_at(const Eigen::Vector3d& p, const TissueSpec& spec,
          const std::vector<std::pair<Eigen::Vector3d, const TissueRegion*>>& regions, double es0)
{
    double total = 0, thickness = 0, attachment = 0;
    for (const auto& [centre, region] : regions)
    {
        const double w = falloff((p - centre).norm() / (region->radius_es0 * es0));
        total += w;
        thickness += w * region->thickness_es0;
        attachment += w * std::log(region->attachment);
    }
    if (total > 1.0)
    {
        thickness /= total;
        attachment /= total;
        total = 1.0;
    }
    // Thickness blends linearly, attachment geometrically (it spans orders of magnitude).
    thickness += (1.0 - total) * spec.thickness_es0;
    return {thickness * es0, std::exp(attachment)};
}

Eigen::Vector3d require(const mpeg4::FdpPositions& fdps, const std::string& name, const char* why)
{
    const auto it = fdps.find(name);
    if (it == fdps.end())
    {
        throw Error("anatomy: feature point " + name + " is needed for " + why + " but the head has none");
    }
    return it->second;
}

std::optional<Eigen::Vector3d> first_point(const std::vector<PointSpec>& specs,
                                           const mpeg4::FdpPositions& fdps, double es0)
{
    for (const auto& s : specs)
    {
        if (auto p = evaluate_point(s, fdps, es0))
        {
            return p;
        }
    }
    return std::nullopt;
}

// The jaw weight of every node: below the line lip seam -> condyle, above the line chin -> jaw corner, in
// front of the condyle (in the side view, per face half).
void jaw_region(const Eigen::Matrix3Xd& surface, TissueModel& m, const TissueSpec& spec)
{
    const auto& f = m.fdps;
    const Eigen::Vector3d seam =
        0.5 * (require(f, "2.2", "the jaw line") + require(f, "2.3", "the jaw line"));
    const Eigen::Vector3d chin = require(f, "2.1", "the jaw line");
    const auto cl = first_point(spec.condyle, f, m.es0);
    const auto cr = first_point(spec.condyle_right, f, m.es0);
    if (!cl && !cr)
    {
        throw Error(
            "anatomy: cannot estimate the jaw condyles (tissue_layers.json jaw.condyle needs FDPs the "
            "head does not have)");
    }
    // A missing side is the mirror of the other through the midline x = 0 of the face frame... use the seam.
    m.condyle_left = cl ? *cl : Eigen::Vector3d(2 * seam.x() - cr->x(), cr->y(), cr->z());
    m.condyle_right = cr ? *cr : Eigen::Vector3d(2 * seam.x() - cl->x(), cl->y(), cl->z());
    auto corner = [&](const char* name, const Eigen::Vector3d& condyle)
    {
        const auto it = f.find(name);
        // Without the jaw corner: below the condyle at the chin's height.
        return it != f.end() ? it->second : Eigen::Vector3d(condyle.x(), chin.y() + 0.3 * m.es0, condyle.z());
    };
    const Eigen::Vector3d gl = corner("2.13", m.condyle_left), gr = corner("2.14", m.condyle_right);
    const double band = spec.jaw_band_es0 * m.es0;
    auto lerp_height = [](double z, const Eigen::Vector3d& front, const Eigen::Vector3d& back)
    {
        if (z >= front.z())
        {
            return front.y();
        }
        if (z <= back.z())
        {
            return back.y();
        }
        const double t = (z - back.z()) / (front.z() - back.z());
        return back.y() + t * (front.y() - back.y());
    };
    m.jaw_weight.resize(static_cast<Eigen::Index>(m.node_count));
    for (std::size_t i = 0; i < m.node_count; ++i)
    {
        const Eigen::Vector3d p = surface.col(static_cast<Eigen::Index>(i));
        const bool left = p.x() >= seam.x();
        const Eigen::Vector3d& c = left ? m.condyle_left : m.condyle_right;
        const Eigen::Vector3d& g = left ? gl : gr;
        const double up = lerp_height(p.z(), seam, c);
        const double low = lerp_height(p.z(), chin, g);
        const double w = smoothstep((up - p.y()) / band) * smoothstep((p.y() - (low - band)) / band) *
                         smoothstep((p.z() - (c.z() - band)) / band);
        m.jaw_weight[static_cast<Eigen::Index>(i)] = w;
    }
}

void eyeball(const AnatomyInput& in, const std::vector<std::uint32_t>& vertices, Eyeball& eye)
{
    if (vertices.size() < 4)
    {
        return;
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto v : vertices)
    {
        c += in.positions.col(v);
    }
    c /= static_cast<double>(vertices.size());
    double r = 0;
    for (const auto v : vertices)
    {
        r += (in.positions.col(v) - c).norm();
    }
    eye.present = true;
    eye.centre = c;
    eye.radius = r / static_cast<double>(vertices.size());
}

// Outward normals of the input mesh at the given vertices (area-weighted over all input triangles).
Eigen::Matrix3Xd input_normals(const AnatomyInput& in)
{
    Eigen::Matrix3Xd n = Eigen::Matrix3Xd::Zero(3, in.positions.cols());
    for (Eigen::Index t = 0; t < in.triangles.cols(); ++t)
    {
        const auto a = in.triangles(0, t), b = in.triangles(1, t), c = in.triangles(2, t);
        const Eigen::Vector3d cr =
            (in.positions.col(b) - in.positions.col(a)).cross(in.positions.col(c) - in.positions.col(a));
        n.col(a) += cr;
        n.col(b) += cr;
        n.col(c) += cr;
    }
    for (Eigen::Index v = 0; v < n.cols(); ++v)
    {
        const double len = n.col(v).norm();
        n.col(v) = len > 0 ? Eigen::Vector3d(n.col(v) / len) : Eigen::Vector3d::UnitZ();
    }
    return n;
}
} // namespace

std::optional<Eigen::Vector3d> evaluate_point(const PointSpec& spec, const mpeg4::FdpPositions& fdps,
                                              double es0)
{
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0;
    for (std::size_t i = 0; i < spec.fdps.size(); ++i)
    {
        const auto it = fdps.find(spec.fdps[i]);
        if (it == fdps.end())
        {
            return std::nullopt;
        }
        const double w = spec.weights.empty() ? 1.0 : spec.weights[i];
        sum += w * it->second;
        total += w;
    }
    if (!(total > 0))
    {
        return std::nullopt;
    }
    return Eigen::Vector3d(sum / total + spec.offset_es0 * es0);
}

TissueModel build_tissue_model(const AnatomyInput& in, const TissueSpec& spec)
{
    TissueModel m;
    m.fdps = in.fdps;
    m.fapu = mpeg4::measure_fapu(in.fdps);
    m.es0 = m.fapu.es0;
    weld(in, m);
    const auto n = static_cast<Eigen::Index>(m.node_count);
    if (m.triangles.cols() == 0)
    {
        throw Error("anatomy: the skin has no triangles");
    }
    Eigen::Matrix3Xd surface(3, n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        surface.col(i) = in.positions.col(m.node_vertex[static_cast<std::size_t>(i)]);
    }
    const Topology topo = topology(m);
    normals_and_areas(surface, m, topo);
    double edge_sum = 0;
    for (const auto& [i, j] : topo.edges)
    {
        edge_sum += (surface.col(i) - surface.col(j)).norm();
    }
    m.mean_edge = edge_sum / std::max<double>(1.0, static_cast<double>(topo.edges.size()));

    // Regions that can be placed on this head.
    std::vector<std::pair<Eigen::Vector3d, const TissueRegion*>> regions;
    for (const auto& r : spec.regions)
    {
        if (auto c = evaluate_point(r.centre, in.fdps, m.es0))
        {
            regions.emplace_back(*c, &r);
        }
    }
    m.thickness.resize(n);
    Eigen::VectorXd attachment(n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        const auto [t, a] = tissue_at(surface.col(i), spec, regions, m.es0);
        m.thickness[i] = t;
        attachment[i] = a;
    }
    jaw_region(surface, m, spec);

    // Active nodes: near a facial feature point (groups 2-5, 8, 9) or on the jaw.
    std::vector<Eigen::Vector3d> face_points;
    for (const auto& [name, p] : in.fdps)
    {
        const int group = std::atoi(name.c_str());
        if ((group >= 2 && group <= 5) || group == 8 || group == 9)
        {
            face_points.push_back(p);
        }
    }
    const double active_r = spec.active_radius_es0 * m.es0;
    m.active.assign(m.node_count, 0);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        bool near = m.jaw_weight[i] > 0;
        for (const auto& p : face_points)
        {
            near = near || (surface.col(i) - p).squaredNorm() < active_r * active_r;
        }
        m.active[static_cast<std::size_t>(i)] = near ? 1 : 0;
    }

    m.points.resize(3, 3 * n);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        m.points.col(i) = surface.col(i);
        m.points.col(n + i) = surface.col(i) - 0.5 * m.thickness[i] * m.normals.col(i);
        m.points.col(2 * n + i) = surface.col(i) - m.thickness[i] * m.normals.col(i);
    }
    m.unknown_of_point.assign(static_cast<std::size_t>(3 * n), -1);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        if (m.active[static_cast<std::size_t>(i)] != 0)
        {
            for (const Eigen::Index p : {i, n + i})
            {
                m.unknown_of_point[static_cast<std::size_t>(p)] =
                    static_cast<std::int32_t>(m.point_of_unknown.size());
                m.point_of_unknown.push_back(static_cast<std::uint32_t>(p));
            }
        }
    }

    // Springs (only those touching an unknown point).
    const auto& w = spec.springs;
    auto add = [&](Eigen::Index a, Eigen::Index b, double weight)
    {
        if (weight <= 0 || (m.unknown_of_point[static_cast<std::size_t>(a)] < 0 &&
                            m.unknown_of_point[static_cast<std::size_t>(b)] < 0))
        {
            return;
        }
        m.springs.push_back(Spring{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b),
                                   (m.points.col(a) - m.points.col(b)).norm(), weight});
    };
    for (const auto& [i, j] : topo.edges)
    {
        const Eigen::Index a = i, b = j;
        add(a, b, w.surface_structural);
        add(n + a, n + b, w.intermediate_structural);
        add(a, n + b, w.shear);
        add(b, n + a, w.shear);
    }
    m.anchor_weight = Eigen::VectorXd::Zero(n);
    for (const auto& [i, j] : topo.opposite)
    {
        add(i, j, w.surface_bending);
    }
    for (Eigen::Index i = 0; i < n; ++i)
    {
        add(i, n + i, w.vertical * m.area_factor[i]);
        m.anchor_weight[i] = (w.attachment + w.attachment_shear) * m.area_factor[i] * attachment[i];
    }

    // Feature point -> nearest surface node.
    {
        const detail::PointGrid grid(surface, {}, std::max(m.mean_edge * 2, 1e-9));
        for (const auto& [name, p] : in.fdps)
        {
            m.fdp_node[name] = grid.nearest(p);
        }
    }

    // Constraints.
    m.tension = spec.springs.tension;
    m.skull_gap_surface = spec.skull_min_gap_surface;
    m.skull_gap_intermediate = spec.skull_min_gap_intermediate;
    m.eyeball_min_distance = spec.eyeball_min_distance;
    eyeball(in, in.left_eyeball, m.left_eye);
    eyeball(in, in.right_eyeball, m.right_eye);
    for (Eigen::Index i = 0; i < n; ++i)
    {
        if (m.active[static_cast<std::size_t>(i)] == 0)
        {
            continue;
        }
        for (int side = 0; side < 2; ++side)
        {
            const Eyeball& e = side == 0 ? m.left_eye : m.right_eye;
            if (e.present && (surface.col(i) - e.centre).norm() < 1.6 * e.radius)
            {
                m.eyeball_nodes.push_back(static_cast<std::uint32_t>(i));
                m.eyeball_side.push_back(static_cast<char>(side));
            }
        }
    }
    if (!in.upper_teeth.empty() || !in.lower_teeth.empty())
    {
        const Eigen::Matrix3Xd normals = input_normals(in);
        const double radius = spec.teeth_contact_radius_es0 * m.es0;
        // A lip rests on the teeth of its own jaw: the lower lip (carried by the jaw) on the lower teeth, the
        // upper lip on the upper ones, so opening the mouth never drags one lip along the other's teeth.
        const double cell = std::max(radius, 2 * m.mean_edge);
        const detail::PointGrid upper_grid(in.positions, in.upper_teeth, cell);
        const detail::PointGrid lower_grid(in.positions, in.lower_teeth, cell);
        for (Eigen::Index i = 0; i < n; ++i)
        {
            if (m.active[static_cast<std::size_t>(i)] == 0)
            {
                continue;
            }
            const bool on_jaw = m.jaw_weight[i] >= 0.5;
            const auto& own = on_jaw ? in.lower_teeth : in.upper_teeth;
            if (own.empty())
            {
                continue;
            }
            const auto t = (on_jaw ? lower_grid : upper_grid).nearest(surface.col(i));
            const Eigen::Vector3d d = surface.col(i) - in.positions.col(t);
            if (d.norm() > radius)
            {
                continue;
            }
            TeethContact c;
            c.node = static_cast<std::uint32_t>(i);
            c.teeth_vertex = t;
            c.teeth_point = in.positions.col(t);
            c.normal = normals.col(t);
            c.lower = on_jaw;
            c.min_offset = std::min(0.0, d.dot(c.normal));
            // Only lips in front of the teeth (skin facing away from the teeth surface).
            if (d.dot(c.normal) >= 0)
            {
                m.teeth_contacts.push_back(c);
            }
        }
    }
    return m;
}

} // namespace facedrive::anatomy
