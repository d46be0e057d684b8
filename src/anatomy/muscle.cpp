// Muscle placement and force fields.
#include "anatomy/muscle.hpp"

#include "anatomy/detail/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace facedrive::anatomy
{
namespace
{
double falloff(double r)
{
    return r >= 1.0 ? 0.0 : 0.5 * (1.0 + std::cos(std::numbers::pi * r));
}

Eigen::Vector3d tangential(Eigen::Vector3d d, const Eigen::Vector3d& normal)
{
    d -= d.dot(normal) * normal;
    const double len = d.norm();
    return len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::Zero();
}

struct Builder
{
    const TissueModel& m;
    Eigen::Matrix3Xd surface;
    detail::PointGrid grid;
    double force_scale; // force per unit activation at full weight on a mean-area node

    explicit Builder(const TissueModel& model)
        : m(model), surface(model.points.leftCols(static_cast<Eigen::Index>(model.node_count))),
          grid(surface, active_nodes(model), std::max(model.mean_edge * 2, 1e-9)),
          force_scale(model.mean_edge)
    {
    }

    static std::vector<std::uint32_t> active_nodes(const TissueModel& model)
    {
        std::vector<std::uint32_t> out;
        for (std::uint32_t i = 0; i < model.node_count; ++i)
        {
            if (model.active[i] != 0)
            {
                out.push_back(i);
            }
        }
        return out;
    }

    void add(Muscle& muscle, std::uint32_t node, double weight, const Eigen::Vector3d& direction) const
    {
        if (weight <= 1e-6 || direction.isZero())
        {
            return;
        }
        muscle.nodes.push_back(node);
        muscle.force.conservativeResize(3, static_cast<Eigen::Index>(muscle.nodes.size()));
        muscle.force.col(muscle.force.cols() - 1) = direction * (weight * force_scale * m.area_factor[node]);
    }

    std::optional<Eigen::Vector3d> fdp(const std::string& name) const
    {
        const auto it = m.fdps.find(name);
        return it == m.fdps.end() ? std::nullopt : std::optional<Eigen::Vector3d>(it->second);
    }

    bool linear(const MuscleSpec& s, Muscle& muscle) const
    {
        const auto o = evaluate_point(s.origin, m.fdps, m.es0);
        const auto ins = evaluate_point(s.insertion, m.fdps, m.es0);
        if (!o || !ins)
        {
            return false;
        }
        // Origin on the bone: below the nearest skin node by its thickness.
        const auto on = grid.nearest(*o);
        Eigen::Vector3d origin = *o;
        const double height = (origin - surface.col(on)).dot(m.normals.col(on)); // < 0: below the skin
        if (height > -m.thickness[on])
        {
            origin -= (height + m.thickness[on]) * m.normals.col(on);
        }
        muscle.insertion_node = grid.nearest(*ins);
        muscle.origin = origin;
        muscle.insertion = surface.col(muscle.insertion_node);
        muscle.rest_length = (muscle.insertion - origin).norm();
        const double radius = s.influence_es0 * m.es0;
        const Eigen::Vector3d axis = (muscle.insertion - origin).normalized();
        for (const auto i : grid.within(muscle.insertion, radius))
        {
            const Eigen::Vector3d p = surface.col(i);
            // Waters' zone: only nodes ahead of the origin along the muscle.
            if ((p - origin).dot(axis) <= 0)
            {
                continue;
            }
            add(muscle, i, falloff((p - muscle.insertion).norm() / radius),
                tangential(origin - p, m.normals.col(i)));
        }
        return true;
    }

    bool sphincter(const MuscleSpec& s, Muscle& muscle) const
    {
        const auto c = evaluate_point(s.centre, m.fdps, m.es0);
        const auto ax0 = fdp(s.axis_x[0]), ax1 = fdp(s.axis_x[1]);
        const auto ay0 = fdp(s.axis_y[0]), ay1 = fdp(s.axis_y[1]);
        if (!c || !ax0 || !ax1 || !ay0 || !ay1)
        {
            return false;
        }
        const double sx = 0.5 * std::abs(ax0->x() - ax1->x()) * s.axis_scale;
        // A circle when both axes come from the same points.
        const double sy = (s.axis_x == s.axis_y) ? sx : 0.5 * std::abs(ay0->y() - ay1->y()) * s.axis_scale;
        if (!(sx > 0) || !(sy > 0))
        {
            return false;
        }
        double sector_angle = 0, half_width = std::numbers::pi;
        Eigen::Vector3d sector_point = *c;
        if (s.sector)
        {
            const auto sp = evaluate_point(*s.sector, m.fdps, m.es0);
            if (!sp)
            {
                return false;
            }
            sector_point = *sp;
            sector_angle = std::atan2((sp->y() - c->y()) / sy, (sp->x() - c->x()) / sx);
            half_width = s.sector_width_deg * std::numbers::pi / 180.0;
        }
        muscle.origin = *c;
        muscle.insertion_node = grid.nearest(sector_point);
        muscle.insertion = surface.col(muscle.insertion_node);
        // The ring's radius where the insertion sits: a contraction of 1 would close the ring there.
        const double theta =
            std::atan2((muscle.insertion.y() - c->y()) / sy, (muscle.insertion.x() - c->x()) / sx);
        muscle.rest_length =
            std::max(s.band_centre * std::hypot(sx * std::cos(theta), sy * std::sin(theta)), m.mean_edge);
        const double reach = (s.band_centre + s.band_width) * std::max(sx, sy);
        for (const auto i : grid.within(*c, reach))
        {
            const Eigen::Vector3d p = surface.col(i);
            if (p.z() < c->z() - std::max(sx, sy))
            {
                continue; // behind the muscle's plane (back of the head, inside the mouth)
            }
            const double dx = (p.x() - c->x()) / sx, dy = (p.y() - c->y()) / sy;
            const double rho = std::hypot(dx, dy);
            double w = falloff(std::abs(rho - s.band_centre) / s.band_width);
            if (s.sector)
            {
                double delta = std::atan2(dy, dx) - sector_angle;
                delta = std::remainder(delta, 2 * std::numbers::pi);
                w *= falloff(std::abs(delta) / half_width);
            }
            // Shrink the node's elliptic radius: along -grad(rho), so a flat mouth ellipse closes vertically.
            Eigen::Vector3d toward(-dx / sx, -dy / sy, 0.0);
            add(muscle, i, w, tangential(toward, m.normals.col(i)));
        }
        return true;
    }

    bool pressure(const MuscleSpec& s, Muscle& muscle) const
    {
        const auto c = evaluate_point(s.centre, m.fdps, m.es0);
        if (!c)
        {
            return false;
        }
        muscle.insertion_node = grid.nearest(*c);
        muscle.insertion = surface.col(muscle.insertion_node);
        muscle.origin = muscle.insertion;
        const double radius = s.influence_es0 * m.es0;
        muscle.rest_length = radius;
        for (const auto i : grid.within(muscle.insertion, radius))
        {
            const Eigen::Vector3d dir = s.direction ? *s.direction : Eigen::Vector3d(m.normals.col(i));
            add(muscle, i, falloff((surface.col(i) - muscle.insertion).norm() / radius), dir);
        }
        return true;
    }
};
} // namespace

std::vector<Muscle> build_muscles(const TissueModel& model, const std::vector<MuscleSpec>& specs,
                                  std::vector<std::string>* skipped)
{
    const Builder builder(model);
    std::vector<Muscle> out;
    for (const auto& s : specs)
    {
        Muscle muscle;
        muscle.name = s.name;
        muscle.kind = s.kind;
        muscle.max_contraction = s.max_contraction;
        muscle.force.resize(3, 0);
        bool ok = false;
        switch (s.kind)
        {
        case MuscleKind::Linear:
            ok = builder.linear(s, muscle);
            break;
        case MuscleKind::Sphincter:
            ok = builder.sphincter(s, muscle);
            break;
        case MuscleKind::Pressure:
            ok = builder.pressure(s, muscle);
            break;
        }
        if (ok && !muscle.nodes.empty())
        {
            out.push_back(std::move(muscle));
        }
        else if (skipped != nullptr)
        {
            skipped->push_back(s.name);
        }
    }
    return out;
}

double muscle_contraction(const Muscle& muscle, const Eigen::Vector3d& insertion_displacement)
{
    if (muscle.kind == MuscleKind::Linear)
    {
        const double now = (muscle.insertion + insertion_displacement - muscle.origin).norm();
        return 1.0 - now / muscle.rest_length;
    }
    return insertion_displacement.norm() / muscle.rest_length;
}

} // namespace facedrive::anatomy
