#include "track/fap_encoder.hpp"

#include "candide/deformation.hpp"
#include "candide/face_depth.hpp"
#include "candide/fit.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "mpeg4/fapu.hpp"
#include "mpeg4/rotation_faps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

namespace facedrive::track
{
namespace
{

// Vertices on the mesh's outline (an edge of only one triangle): the tracked shape keeps them on the face's
// silhouette, which slides over the head as it turns, so they are not fixed points of the surface.
std::set<int> outline_vertices(const candide::Model& model)
{
    std::map<std::pair<int, int>, int> edge_use;
    for (const auto& t : model.triangles)
    {
        for (int k = 0; k < 3; ++k)
        {
            const int a = t[static_cast<std::size_t>(k)];
            const int b = t[static_cast<std::size_t>((k + 1) % 3)];
            ++edge_use[{std::min(a, b), std::max(a, b)}];
        }
    }
    std::set<int> outline;
    for (const auto& [edge, uses] : edge_use)
    {
        if (uses == 1)
        {
            outline.insert(edge.first);
            outline.insert(edge.second);
        }
    }
    return outline;
}

// Vertices that no animation unit moves and that are not on the outline: they follow the head alone, so
// the pose is fitted to them.
std::vector<int> rigid_vertices(const candide::Model& model)
{
    std::set<int> moved = outline_vertices(model);
    for (const auto& unit : model.animation_units)
    {
        for (std::size_t r = 0; r < unit.vertices.size(); ++r)
        {
            if (unit.displacements.col(static_cast<Eigen::Index>(r)).squaredNorm() > 0)
            {
                moved.insert(unit.vertices[r]);
            }
        }
    }
    std::vector<int> rigid;
    for (int v = 0; v < model.vertex_count(); ++v)
    {
        if (!moved.contains(v))
        {
            rigid.push_back(v);
        }
    }
    return rigid;
}

candide::LandmarkScheme vertex_scheme(int vertex_count, const std::vector<int>& vertices)
{
    candide::LandmarkScheme scheme;
    scheme.name = "candide-vertices";
    scheme.landmark_count = vertex_count;
    scheme.points.assign(static_cast<std::size_t>(vertex_count), std::nullopt);
    scheme.notes.assign(static_cast<std::size_t>(vertex_count), "");
    scheme.weights.assign(static_cast<std::size_t>(vertex_count), 1.0f);
    for (const int v : vertices)
    {
        scheme.points[static_cast<std::size_t>(v)] = candide::SurfacePoint::vertex(v);
    }
    return scheme;
}

// FAPs measurable from a 2D Candide shape: a translation in the image plane of a carried feature point.
std::bitset<mpeg4::fap_count> observable(const candide::FdpMap& fdp_map)
{
    std::bitset<mpeg4::fap_count> mask;
    for (const auto& info : mpeg4::fap_table())
    {
        const bool planar = std::abs(info.direction.z()) < 1e-9 && info.direction.head<2>().norm() > 0.5;
        if (!info.is_rotation && planar && !info.feature_point.empty() &&
            fdp_map.find(info.feature_point) != nullptr)
        {
            mask.set(static_cast<std::size_t>(info.id.index()));
        }
    }
    return mask;
}

constexpr mpeg4::FapId head_pitch{48}, head_yaw{49}, head_roll{50};

std::vector<int> all_vertices(int vertex_count)
{
    std::vector<int> v(static_cast<std::size_t>(vertex_count));
    for (std::size_t i = 0; i < v.size(); ++i)
    {
        v[i] = static_cast<int>(i);
    }
    return v;
}

// Vertices the model's jaw, chin and lip FAP units move (from the model file, not a vertex list).
std::vector<bool> mouth_vertices(const candide::Model& model)
{
    std::vector<bool> mouth(static_cast<std::size_t>(model.vertex_count()), false);
    for (const auto& unit : model.animation_units)
    {
        if (!unit.fap)
        {
            continue;
        }
        const auto group = mpeg4::fap_info(*unit.fap).group;
        if (group != mpeg4::FapGroup::JawChinInnerLips && group != mpeg4::FapGroup::OuterLips)
        {
            continue;
        }
        for (std::size_t r = 0; r < unit.vertices.size(); ++r)
        {
            if (unit.displacements.col(static_cast<Eigen::Index>(r)).squaredNorm() > 0)
            {
                mouth[static_cast<std::size_t>(unit.vertices[r])] = true;
            }
        }
    }
    return mouth;
}

// Median of the values (reordered); the mean of the two middle ones for an even count.
template <typename T>
T median_in_place(std::vector<T>& values)
{
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    if (values.size() % 2 == 1)
    {
        return *mid;
    }
    return (*mid + *std::max_element(values.begin(), mid)) / T(2);
}

// How open the mouth is in a pose-free model-frame shape (model units, up to a constant): the chin's
// drop along open_jaw's direction plus the inner lip gap (the upper lip moving against
// lower_t_midlip's direction and the lower lip against raise_b_midlip's). Terms whose feature point the
// FDP map lacks are left out.
struct OpeningTerm
{
    const candide::SurfacePoint* point;
    Eigen::Vector3f direction; // signed so that a larger projection is a wider opening
};

std::vector<OpeningTerm> opening_terms(const candide::FdpMap& fdp_map)
{
    std::vector<OpeningTerm> terms;
    for (const auto& [number, sign] : {std::pair{3, 1.0}, std::pair{4, -1.0}, std::pair{5, -1.0}})
    {
        const auto& info = mpeg4::fap_info(mpeg4::FapId{number});
        if (const auto* point = fdp_map.find(info.feature_point))
        {
            terms.push_back({point, (sign * info.direction).cast<float>()});
        }
    }
    return terms;
}

nlohmann::json read_encoder_tuning(const std::filesystem::path& path, std::filesystem::path& file)
{
    file = path.empty() ? data_path("track/fap_encoder.json") : path;
    return read_json_file(file, "FAP encoder tuning");
}

} // namespace

FapEncoderOptions load_fap_encoder_options(const std::filesystem::path& path)
{
    std::filesystem::path file;
    const nlohmann::json doc = read_encoder_tuning(path, file);
    if (!doc.contains("filter") || !doc["filter"].is_object())
    {
        throw Error(file.string() +
                    ": \"filter\" must be an object (min_cutoff_hz, beta, derivative_cutoff_hz)");
    }
    const nlohmann::json& filter = doc["filter"];
    FapEncoderOptions options;
    options.filter_options.min_cutoff_hz =
        required_number_in_range(filter, "min_cutoff_hz", 1e-3, 100.0, file);
    options.filter_options.beta = required_number_in_range(filter, "beta", 0.0, 100.0, file);
    options.filter_options.derivative_cutoff_hz =
        required_number_in_range(filter, "derivative_cutoff_hz", 1e-3, 100.0, file);
    options.yaw_depth_scale = candide::load_face_depth_scale();
    return options;
}

SequenceNeutralOptions load_sequence_neutral_options(const std::filesystem::path& path)
{
    std::filesystem::path file;
    const nlohmann::json doc = read_encoder_tuning(path, file);
    SequenceNeutralOptions options;
    options.closed_mouth_percentile =
        required_number_in_range(doc, "closed_mouth_percentile", 0.0, 100.0, file);
    const double fits = required_number_in_range(doc, "sequence_shape_fits", 1.0, 100000.0, file);
    if (fits != std::floor(fits))
    {
        throw Error(file.string() + ": \"sequence_shape_fits\" must be a whole number of frames");
    }
    options.max_shape_fits = static_cast<std::size_t>(fits);
    return options;
}

struct FapEncoder::Impl
{
    const candide::Model* model;
    candide::FdpMap fdp_map;
    FapEncoderOptions options;
    candide::Deformation deformation;
    std::vector<int> rigid;
    candide::LandmarkScheme rigid_scheme;
    std::unique_ptr<candide::LandmarkFitter> pose_fitter; // pose only, shape held at neutral_sigma
    candide::Model yaw_model;                             // Candide deepened by options.yaw_depth_scale
    std::unique_ptr<candide::LandmarkFitter> yaw_fitter;  // the same pose fit on yaw_model; null at scale 1
    Eigen::Vector3d neutral_yaw_rotation = Eigen::Vector3d::Zero(); // the neutral's pose in yaw_fitter
    Eigen::VectorXd neutral_sigma;
    Eigen::Matrix3Xf rigid_reference; // base + S sigma: what the pose fit projects
    Eigen::Matrix3Xf neutral;         // the neutral shape (model frame)
    Eigen::Vector3d neutral_rotation = Eigen::Vector3d::Zero();
    mpeg4::FapuSet fapu;
    std::bitset<mpeg4::fap_count> mask;
    std::vector<mpeg4::FapId> faps;                       // observable, in FAP order
    std::vector<const candide::SurfacePoint*> fap_points; // feature point per entry of faps
    std::vector<Eigen::Vector3f> neutral_points;          // feature point positions on the neutral
    candide::Pose pose;
    candide::Pose head_pose; // pose with the rotation FAPs 48-50 report (last_head_pose)
    OneEuroFilter filter;
    Eigen::ArrayXf filter_values;
    Eigen::Matrix3Xf lifted; // scratch: the frame's shape lifted into the model frame

    Impl(const candide::Model& m, const candide::FdpMap& map, const FapEncoderOptions& o)
        : model(&m), fdp_map(map), options(o), deformation(m), rigid(rigid_vertices(m)),
          rigid_scheme(vertex_scheme(m.vertex_count(), rigid)),
          yaw_model(candide::deepened(m, o.yaw_depth_scale)), filter(o.filter_options)
    {
        if (!(o.yaw_depth_scale > 0) || !std::isfinite(o.yaw_depth_scale))
        {
            throw Error("FAP encoder: yaw_depth_scale must be a positive number, got " +
                        std::to_string(o.yaw_depth_scale));
        }
        if (rigid.size() < 6)
        {
            throw Error("FAP encoder: the Candide model has only " + std::to_string(rigid.size()) +
                        " rigid vertices; at least 6 are needed to fit the head pose");
        }
        mask = observable(fdp_map);
        for (const auto& info : mpeg4::fap_table())
        {
            if (mask.test(static_cast<std::size_t>(info.id.index())))
            {
                faps.push_back(info.id);
                fap_points.push_back(fdp_map.find(info.feature_point));
            }
        }
        set_shape(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.shape_units.size())));
        set_neutral_face(deformation.base().cast<float>(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    }

    // Shape units fitted to one frame (pose and expression units free, so they do not bend the shape).
    Eigen::VectorXd fit_person_shape(const Eigen::Matrix2Xf& shape_2d) const
    {
        return candide::fit_to_landmarks(
                   *model, vertex_scheme(model->vertex_count(), all_vertices(model->vertex_count())),
                   shape_2d)
            .shape_params;
    }

    void check_shape(const Eigen::Matrix2Xf& shape_2d, const std::string& what) const
    {
        if (shape_2d.cols() != model->vertex_count())
        {
            throw Error("FAP encoder: " + what + " has " + std::to_string(shape_2d.cols()) +
                        " points, Candide has " + std::to_string(model->vertex_count()));
        }
    }

    // The person's shape (shape units) the pose is fitted with.
    void set_shape(const Eigen::VectorXd& sigma)
    {
        neutral_sigma = sigma;
        const Eigen::VectorXd alpha = Eigen::VectorXd::Zero(deformation.animation_unit_count());
        rigid_reference = deformation.shape_3d(sigma, alpha).cast<float>();
        candide::FitOptions fit;
        fit.fit_shape = false;
        fit.fit_animation = false;
        fit.fixed_shape_params = sigma;
        fit.max_iterations = 50;
        fit.tolerance = 1e-12;
        pose_fitter = std::make_unique<candide::LandmarkFitter>(*model, rigid_scheme, fit);
        if (options.yaw_depth_scale != 1.0)
        {
            yaw_fitter = std::make_unique<candide::LandmarkFitter>(yaw_model, rigid_scheme, fit);
        }
    }

    // The neutral face in the model frame and its head rotation; FAPUs are measured on it.
    void set_neutral_face(const Eigen::Matrix3Xf& neutral_shape, const Eigen::Vector3d& rotation,
                          const Eigen::Vector3d& yaw_rotation)
    {
        neutral = neutral_shape;
        neutral_rotation = rotation;
        neutral_yaw_rotation = yaw_rotation;
        fapu = mpeg4::measure_fapu(fdp_map.positions(neutral));
        neutral_points.clear();
        for (const auto* p : fap_points)
        {
            neutral_points.push_back(p->on(neutral));
        }
        filter.reset();
    }
};

FapEncoder::FapEncoder(const candide::Model& model, const candide::FdpMap& fdp_map,
                       const FapEncoderOptions& options)
    : impl_(std::make_unique<Impl>(model, fdp_map, options))
{
}

FapEncoder::~FapEncoder() = default;
FapEncoder::FapEncoder(FapEncoder&&) noexcept = default;
FapEncoder& FapEncoder::operator=(FapEncoder&&) noexcept = default;

Eigen::Matrix3Xf FapEncoder::lift(const Eigen::Matrix2Xf& shape_2d, const candide::Pose& pose,
                                  const Eigen::Matrix3Xf& reference)
{
    Eigen::Matrix3Xf out;
    lift_into(shape_2d, pose, reference, out);
    return out;
}

void FapEncoder::lift_into(const Eigen::Matrix2Xf& shape_2d, const candide::Pose& pose,
                           const Eigen::Matrix3Xf& reference, Eigen::Matrix3Xf& out)
{
    const Eigen::Matrix3d rt = candide::rotation_matrix(pose.rotation_rad).transpose();
    if (out.cols() != reference.cols())
    {
        out.resize(3, reference.cols());
    }
    for (Eigen::Index v = 0; v < reference.cols(); ++v)
    {
        const Eigen::Vector3d point = reference.col(v).cast<double>();
        const Eigen::Vector2d d = shape_2d.col(v).cast<double>() - candide::project(pose, point);
        const Eigen::Vector3d in_view(d.x() / pose.scale_px, -d.y() / pose.scale_px, 0.0);
        out.col(v) = reference.col(v) + (rt * in_view).cast<float>();
    }
}

void FapEncoder::set_neutral(const Eigen::Matrix2Xf& shape_2d)
{
    Impl& s = *impl_;
    s.check_shape(shape_2d, "the neutral shape");
    s.set_shape(s.fit_person_shape(shape_2d));
    // The neutral's pose as every frame's: from the rigid vertices with the person's shape.
    const candide::FitResult pose = s.pose_fitter->fit(shape_2d);
    const Eigen::Vector3d yaw_rotation =
        s.yaw_fitter ? s.yaw_fitter->fit(shape_2d).pose.rotation_rad : pose.pose.rotation_rad;
    s.set_neutral_face(lift(shape_2d, pose.pose, s.rigid_reference), pose.pose.rotation_rad, yaw_rotation);
}

SequenceNeutralSummary FapEncoder::set_neutral_from_sequence(std::span<const Eigen::Matrix2Xf> shapes,
                                                             const SequenceNeutralOptions& options)
{
    Impl& s = *impl_;
    if (shapes.empty())
    {
        throw Error("FAP encoder: no tracked frame to estimate the neutral face from");
    }
    for (std::size_t f = 0; f < shapes.size(); ++f)
    {
        s.check_shape(shapes[f], "sequence shape " + std::to_string(f));
    }
    const std::size_t n = shapes.size();

    // The person's shape: per-unit median of the shape-unit fits to evenly spread frames.
    const std::size_t fits = std::clamp<std::size_t>(options.max_shape_fits, 1, n);
    std::vector<Eigen::VectorXd> sigmas;
    for (std::size_t k = 0; k < fits; ++k)
    {
        sigmas.push_back(s.fit_person_shape(shapes[k * n / fits]));
    }
    Eigen::VectorXd sigma(sigmas.front().size());
    std::vector<double> values(fits);
    for (Eigen::Index u = 0; u < sigma.size(); ++u)
    {
        for (std::size_t k = 0; k < fits; ++k)
        {
            values[k] = sigmas[k](u);
        }
        sigma(u) = median_in_place(values);
    }
    s.set_shape(sigma);

    // Every frame without its pose, in the model frame, and how open its mouth is.
    std::vector<Eigen::Matrix3Xf> lifted(n);
    std::vector<Eigen::Vector3d> rotations(n);
    std::vector<Eigen::Vector3d> yaw_rotations(n);
    std::vector<float> opening(n, 0.0f);
    const std::vector<OpeningTerm> terms = opening_terms(s.fdp_map);
    for (std::size_t f = 0; f < n; ++f)
    {
        const candide::Pose pose = s.pose_fitter->fit(shapes[f]).pose;
        rotations[f] = pose.rotation_rad;
        yaw_rotations[f] = s.yaw_fitter ? s.yaw_fitter->fit(shapes[f]).pose.rotation_rad : pose.rotation_rad;
        lifted[f] = lift(shapes[f], pose, s.rigid_reference);
        for (const auto& term : terms)
        {
            opening[f] += term.direction.dot(term.point->on(lifted[f]));
        }
    }
    // The mouth-closed set: frames at or below the opening percentile (all frames without the points).
    std::vector<float> sorted = opening;
    std::sort(sorted.begin(), sorted.end());
    const double rank = std::clamp(options.closed_mouth_percentile, 0.0, 100.0) / 100.0 * (n - 1);
    const float threshold = sorted[static_cast<std::size_t>(std::floor(rank))];
    std::vector<std::size_t> all(n), closed;
    for (std::size_t f = 0; f < n; ++f)
    {
        all[f] = f;
        if (opening[f] <= threshold)
        {
            closed.push_back(f);
        }
    }

    const std::vector<bool> mouth =
        terms.empty() ? std::vector<bool>(static_cast<std::size_t>(s.model->vertex_count()), false)
                      : mouth_vertices(*s.model);
    SequenceNeutralSummary summary;
    summary.frames = n;
    summary.closed_mouth_frames = terms.empty() ? n : closed.size();
    Eigen::Matrix3Xf neutral(3, s.model->vertex_count());
    std::vector<float> buffer;
    buffer.reserve(n);
    for (Eigen::Index v = 0; v < neutral.cols(); ++v)
    {
        const bool in_mouth = mouth[static_cast<std::size_t>(v)];
        summary.mouth_vertices += in_mouth ? 1 : 0;
        const auto& frames = in_mouth ? closed : all;
        for (Eigen::Index c = 0; c < 3; ++c)
        {
            buffer.clear();
            for (const std::size_t f : frames)
            {
                buffer.push_back(lifted[f](c, v));
            }
            neutral(c, v) = median_in_place(buffer);
        }
    }
    std::vector<double> angles(n);
    const auto median_rotation = [&](const std::vector<Eigen::Vector3d>& of)
    {
        Eigen::Vector3d rotation;
        for (int k = 0; k < 3; ++k)
        {
            for (std::size_t f = 0; f < n; ++f)
            {
                angles[f] = of[f](k);
            }
            rotation(k) = median_in_place(angles);
        }
        return rotation;
    };
    s.set_neutral_face(neutral, median_rotation(rotations), median_rotation(yaw_rotations));
    return summary;
}

mpeg4::FapFrame FapEncoder::encode(const Eigen::Matrix2Xf& shape_2d, int frame_number)
{
    Impl& s = *impl_;
    if (shape_2d.cols() != s.model->vertex_count())
    {
        s.check_shape(shape_2d,
                      "frame " + std::to_string(frame_number)); // throws; no message built per frame
    }
    // Only the pose is needed, and fit_points gives it without building a FitResult (nothing allocated).
    static_cast<void>(s.pose_fitter->fit_points(shape_2d, s.pose));
    s.head_pose = s.pose;
    lift_into(shape_2d, s.pose, s.rigid_reference, s.lifted);
    const Eigen::Matrix3Xf& lifted = s.lifted;

    mpeg4::FapFrame frame;
    frame.frame_number = frame_number;
    const std::size_t n = s.faps.size();
    const std::size_t n_all = n + (s.options.head_rotation ? 3 : 0);
    if (s.filter_values.size() != static_cast<Eigen::Index>(n_all))
    {
        s.filter_values.resize(static_cast<Eigen::Index>(n_all));
    }
    for (std::size_t i = 0; i < n; ++i)
    {
        const Eigen::Vector3f p = s.fap_points[i]->on(lifted);
        s.filter_values(static_cast<Eigen::Index>(i)) = static_cast<float>(
            mpeg4::fap_value_from_displacement(s.faps[i], (p - s.neutral_points[i]).cast<double>(), s.fapu));
    }
    if (s.options.head_rotation)
    {
        // The rotation relative to the neutral's head pose (R = R0 R_rel: the neutral's pose is the camera's
        // view of the head at rest), as the player's angles (docs/head-pose.md), in AU (1e-5 rad).
        Eigen::Vector3d angles =
            mpeg4::head_rotation_angles(candide::rotation_matrix(s.neutral_rotation).transpose() *
                                        candide::rotation_matrix(s.pose.rotation_rad));
        if (s.yaw_fitter)
        {
            // Yaw from the deepened fit (FapEncoderOptions::yaw_depth_scale), pitch and roll from Candide's.
            candide::Pose yaw_pose;
            static_cast<void>(s.yaw_fitter->fit_points(shape_2d, yaw_pose)); // the pose is what is wanted
            angles.y() =
                mpeg4::head_rotation_angles(candide::rotation_matrix(s.neutral_yaw_rotation).transpose() *
                                            candide::rotation_matrix(yaw_pose.rotation_rad))
                    .y();
        }
        for (int k = 0; k < 3; ++k)
        {
            s.filter_values(static_cast<Eigen::Index>(n) + k) = static_cast<float>(angles(k) / 1e-5);
        }
        s.head_pose.rotation_rad = candide::rotation_angles(candide::rotation_matrix(s.neutral_rotation) *
                                                            mpeg4::head_rotation(angles));
    }
    if (s.options.filter)
    {
        s.filter.filter(s.filter_values, frame_number / s.options.frame_rate);
    }
    const auto put = [&](mpeg4::FapId id, double value)
    { frame.set(id, s.options.round_to_integers ? std::round(value) : value); };
    for (std::size_t i = 0; i < n; ++i)
    {
        put(s.faps[i], s.filter_values(static_cast<Eigen::Index>(i)));
    }
    if (s.options.head_rotation)
    {
        put(head_pitch, s.filter_values(static_cast<Eigen::Index>(n)));
        put(head_yaw, s.filter_values(static_cast<Eigen::Index>(n) + 1));
        put(head_roll, s.filter_values(static_cast<Eigen::Index>(n) + 2));
    }
    return frame;
}

const std::bitset<mpeg4::fap_count>& FapEncoder::observable_faps() const noexcept
{
    return impl_->mask;
}

const mpeg4::FapuSet& FapEncoder::fapu() const noexcept
{
    return impl_->fapu;
}

const candide::Pose& FapEncoder::last_pose() const noexcept
{
    return impl_->pose;
}

const candide::Pose& FapEncoder::last_head_pose() const noexcept
{
    return impl_->head_pose;
}

const std::vector<int>& FapEncoder::pose_vertices() const noexcept
{
    return impl_->rigid;
}

const Eigen::Matrix3Xf& FapEncoder::neutral_shape() const noexcept
{
    return impl_->neutral;
}

std::optional<std::size_t> choose_neutral_frame(const candide::Model& model, const candide::FdpMap& fdp_map,
                                                std::span<const Eigen::Matrix2Xf> shapes)
{
    (void)fdp_map;
    if (shapes.empty())
    {
        return std::nullopt;
    }
    // Fit pose, shape units and the action units to every vertex; the relaxed face is the one whose
    // action units are smallest (Candide's own neutral expression), whatever the person's shape.
    const std::vector<int> all = all_vertices(model.vertex_count());
    // The free animation units are Candide's MPEG-4 FAP units (not the action units, which lack e.g. the lip
    // corner puller, so a smile would look relaxed).
    candide::FitOptions options;
    for (const auto& unit : model.animation_units)
    {
        if (unit.fap)
        {
            options.animation_units.push_back(unit.label);
        }
    }
    candide::LandmarkFitter fitter(model, vertex_scheme(model.vertex_count(), all), options);
    std::size_t best = 0;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < shapes.size(); ++f)
    {
        const candide::FitResult fit = fitter.fit(shapes[f]);
        // A head turned sideways makes a poor reference (the lifted points and FAPUs lose depth), so yaw
        // counts too. Roll is in the image plane and removed exactly; pitch is not counted because
        // Candide's mean face sits a few degrees off most people's frontal pitch.
        const double yaw = fit.pose.rotation_rad.y();
        const double cost = fit.animation_params.squaredNorm() + yaw * yaw / (0.1 * 0.1);
        if (cost < best_cost)
        {
            best_cost = cost;
            best = f;
        }
    }
    return best;
}

} // namespace facedrive::track
