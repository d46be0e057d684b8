#include "track/gaze_encoder.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

namespace facedrive::track
{
namespace
{

constexpr double angle_unit_rad = 1e-5; // AU (MPEG4_FBA.md 2)
// FAPs 23-26 by eye (0: left) and axis.
constexpr mpeg4::FapId yaw_fap[2] = {mpeg4::FapId{23}, mpeg4::FapId{24}};
constexpr mpeg4::FapId pitch_fap[2] = {mpeg4::FapId{25}, mpeg4::FapId{26}};

const char* const corner_names[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
const char* const iris_names[2] = {"3.5", "3.6"};

Eigen::Vector3d point(const candide::FdpMap& fdp_map, const Eigen::Matrix3Xf& shape, const char* name)
{
    const auto p = fdp_map.position_3d(name, shape);
    if (!p)
    {
        throw Error(std::string("gaze: the Candide FDP map has no feature point ") + name);
    }
    return p->cast<double>();
}

template <typename T>
T median(std::vector<T>& values)
{
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

// The view-frame position (model units, y up) of an image point under the pose's scale and translation.
Eigen::Vector2d to_view(const Eigen::Vector2f& u, const candide::Pose& pose)
{
    return {(u.x() - pose.translation_px.x()) / pose.scale_px,
            -(u.y() - pose.translation_px.y()) / pose.scale_px};
}

} // namespace

GazeOptions load_gaze_options(const std::filesystem::path& path)
{
    const std::filesystem::path file = path.empty() ? data_path("track/gaze.json") : path;
    const nlohmann::json doc = read_json_file(file, "gaze options");
    GazeOptions options;
    const auto read = [&](const char* key, float& value, float lo, float hi)
    {
        if (const auto* j = number_in_range(doc, key, lo, hi, file))
        {
            value = j->get<float>();
        }
    };
    read("eyeball_radius_per_eye_width", options.eyeball_radius_per_eye_width, 0.1f, 2.0f);
    read("eyeball_depth_per_eye_width", options.eyeball_depth_per_eye_width, -1.0f, 1.0f);
    read("closing_openness_ratio", options.closing_openness_ratio, 0.0f, 1.0f);
    read("max_angle_rad", options.max_angle_rad, 0.05f, 1.5f);
    read("closing_contrast_ratio", options.closing_contrast_ratio, 0.0f, 1.0f);
    read("max_vergence_rad", options.max_vergence_rad, 0.01f, 1.5f);
    read("closing_range_ratio", options.closing_range_ratio, 0.0f, 1.0f);
    read("lone_eye_contrast_ratio", options.lone_eye_contrast_ratio, 0.0f, 2.0f);
    if (doc.contains("conjugate"))
    {
        if (!doc["conjugate"].is_boolean())
        {
            throw Error(file.string() + ": \"conjugate\" must be true or false");
        }
        options.conjugate = doc["conjugate"].get<bool>();
    }
    return options;
}

GazeEncoder::GazeEncoder(const candide::FdpMap& fdp_map, const Eigen::Matrix3Xf& neutral_model,
                         const GazeOptions& options)
    : options_(options)
{
    for (int e = 0; e < 2; ++e)
    {
        const Eigen::Vector3d outer = point(fdp_map, neutral_model, corner_names[e][0]);
        const Eigen::Vector3d inner = point(fdp_map, neutral_model, corner_names[e][1]);
        const Eigen::Vector3d iris = point(fdp_map, neutral_model, iris_names[e]);
        // The eye width as seen from the front (the palpebral fissure is measured so; the outer corner lies
        // deeper than the inner, so the 3D distance is longer).
        const double width = (outer - inner).head<2>().norm();
        radius_[static_cast<std::size_t>(e)] = options_.eyeball_radius_per_eye_width * width;
        // x, y: the iris point's until calibrate(); depth: behind the corners (GazeOptions).
        const Eigen::Vector3d mid = 0.5 * (outer + inner);
        centre_[static_cast<std::size_t>(e)] =
            Eigen::Vector3d(iris.x(), iris.y(), mid.z() - options_.eyeball_depth_per_eye_width * width);
        corners_mid_[static_cast<std::size_t>(e)] = mid;
    }
}

void GazeEncoder::calibrate(std::span<const IrisPair> irises, std::span<const candide::Pose> poses)
{
    const std::size_t n = std::min(irises.size(), poses.size());
    for (int e = 0; e < 2; ++e)
    {
        const auto ei = static_cast<std::size_t>(e);
        std::vector<float> openness, contrast, range;
        for (std::size_t f = 0; f < n; ++f)
        {
            if (irises[f][ei].open)
            {
                openness.push_back(irises[f][ei].openness);
                contrast.push_back(irises[f][ei].contrast);
                range.push_back(irises[f][ei].opening_range);
            }
        }
        median_openness_[ei] = openness.empty() ? 0.0f : median(openness);
        median_contrast_[ei] = contrast.empty() ? 0.0f : median(contrast);
        median_range_[ei] = range.empty() ? 0.0f : median(range);
        held_[ei] = {};
    }
    // Straight ahead from all open frames, then again from the frames whose two eyes agree under it.
    std::vector<bool> agree(n, true);
    for (int pass = 0; pass < 3; ++pass)
    {
        for (int e = 0; e < 2; ++e)
        {
            const auto ei = static_cast<std::size_t>(e);
            // The centre a straight gaze implies: [R (c + r z)]_xy = q, solved for c_x, c_y at the model's
            // c_z.
            std::vector<double> xs, ys;
            const double r = radius_[ei];
            for (std::size_t f = 0; f < n; ++f)
            {
                if (!agree[f] || !usable(e, irises[f][ei]) || !(poses[f].scale_px > 0))
                {
                    continue;
                }
                const Eigen::Matrix3d rotation = candide::rotation_matrix(poses[f].rotation_rad);
                const Eigen::Vector2d q = anchored_view(e, irises[f][ei], poses[f], rotation);
                const Eigen::Vector2d rhs = q - rotation.block<2, 1>(0, 2) * (centre_[ei].z() + r);
                const Eigen::Matrix2d a = rotation.block<2, 2>(0, 0);
                if (std::abs(a.determinant()) < 1e-6)
                {
                    continue;
                }
                const Eigen::Vector2d c = a.inverse() * rhs;
                xs.push_back(c.x());
                ys.push_back(c.y());
            }
            if (!xs.empty())
            {
                centre_[ei].x() = median(xs);
                centre_[ei].y() = median(ys);
            }
        }
        for (std::size_t f = 0; f < n; ++f)
        {
            const auto left = gaze(0, irises[f][0], poses[f]), right = gaze(1, irises[f][1], poses[f]);
            agree[f] = !left || !right || vergence_ok(*left, *right);
        }
    }
}

Eigen::Vector2d GazeEncoder::anchored_view(int e, const IrisObservation& iris, const candide::Pose& pose,
                                           const Eigen::Matrix3d& rotation) const
{
    // The eye's own corners place it: the iris relative to their midpoint, put back where the rotated
    // model puts that midpoint. The pose's rotation then only turns the short corner-to-eyeball-centre
    // offset, so a degree of head-pose error costs about a degree of gaze, not several (the whole face's
    // translation fit would move the deep eyeball centre by its depth times the error).
    const Eigen::Vector3d mid = rotation * corners_mid_[static_cast<std::size_t>(e)];
    return to_view(iris.centre_px, pose) - to_view(iris.corners_mid_px, pose) + mid.head<2>();
}

bool GazeEncoder::usable(int e, const IrisObservation& iris) const
{
    const auto ei = static_cast<std::size_t>(e);
    return iris.open && iris.openness >= options_.closing_openness_ratio * median_openness_[ei] &&
           iris.contrast >= options_.closing_contrast_ratio * median_contrast_[ei] &&
           iris.opening_range >= options_.closing_range_ratio * median_range_[ei];
}

bool GazeEncoder::vergence_ok(const EyeGaze& left, const EyeGaze& right) const
{
    return std::hypot(left.yaw_rad - right.yaw_rad, left.pitch_rad - right.pitch_rad) <=
           options_.max_vergence_rad;
}

std::optional<EyeGaze> GazeEncoder::gaze(int e, const IrisObservation& iris, const candide::Pose& pose) const
{
    const auto ei = static_cast<std::size_t>(e);
    if (!usable(e, iris) || !(pose.scale_px > 0))
    {
        return std::nullopt;
    }
    const Eigen::Matrix3d rotation = candide::rotation_matrix(pose.rotation_rad);
    const Eigen::Vector2d q = anchored_view(e, iris, pose, rotation);
    const Eigen::Vector3d c = rotation * centre_[ei];
    Eigen::Vector2d w_xy = (q - c.head<2>()) / radius_[ei];
    const double len = w_xy.norm();
    if (len > 0.999)
    {
        w_xy *= 0.999 / len;
    }
    const Eigen::Vector3d w(w_xy.x(), w_xy.y(), std::sqrt(1.0 - w_xy.squaredNorm()));
    const Eigen::Vector3d g = rotation.transpose() * w;
    const double limit = options_.max_angle_rad;
    return EyeGaze{std::clamp(std::atan2(g.x(), g.z()), -limit, limit),
                   std::clamp(std::asin(std::clamp(-g.y(), -1.0, 1.0)), -limit, limit)};
}

std::array<std::optional<EyeGaze>, 2> GazeEncoder::gazes(const IrisPair& irises,
                                                         const candide::Pose& pose) const
{
    std::array<std::optional<EyeGaze>, 2> seen{gaze(0, irises[0], pose), gaze(1, irises[1], pose)};
    if (seen[0] && seen[1] && !vergence_ok(*seen[0], *seen[1]))
    {
        seen = {};
    }
    for (std::size_t e = 0; e < 2; ++e)
    {
        if (seen[e] && !seen[1 - e] &&
            irises[e].contrast < options_.lone_eye_contrast_ratio * median_contrast_[e])
        {
            seen[e].reset(); // the other eye is closed or closing: this one most likely too
        }
    }
    return seen;
}

int GazeEncoder::encode(const IrisPair& irises, const candide::Pose& pose, mpeg4::FapFrame& frame,
                        std::array<bool, 2> hold)
{
    std::array<std::optional<EyeGaze>, 2> seen = gazes(irises, pose);
    for (std::size_t e = 0; e < 2; ++e)
    {
        if (hold[e])
        {
            seen[e].reset();
        }
    }
    if (options_.conjugate && seen[0] && seen[1])
    {
        const EyeGaze mean{0.5 * (seen[0]->yaw_rad + seen[1]->yaw_rad),
                           0.5 * (seen[0]->pitch_rad + seen[1]->pitch_rad)};
        seen[0] = seen[1] = mean;
    }
    int held = 0;
    for (int e = 0; e < 2; ++e)
    {
        const auto ei = static_cast<std::size_t>(e);
        if (seen[ei])
        {
            held_[ei] = *seen[ei];
        }
        else
        {
            ++held;
        }
        frame.set(yaw_fap[e], std::round(held_[ei].yaw_rad / angle_unit_rad));
        frame.set(pitch_fap[e], std::round(held_[ei].pitch_rad / angle_unit_rad));
    }
    return held;
}

} // namespace facedrive::track
