// Gaze against ground truth (issue 22): the ICT head (its animatable model: $FACEDRIVE_BENCH_AFM, else
// out/demo/ict.afm.glb, else built here by the anatomy module) is played by the project's own player from a
// generated FAP stream whose eyes look at known places: yaw and pitch sweeps over +-25 degrees, random
// fixations with the head still and with the head turning (yaw +-15, pitch +-8, roll +-5 degrees), and
// blinks (FAPs 19-22 closing both lids for 5 frames) in the middle of fixations. The frames are rendered
// into a video (so the tracker follows them frame to frame, as a webcam clip), a person-specific AAM is
// trained on it automatically (as `train --video --auto`), the video is tracked (`track --fap`), and FAPs
// 23-26 are compared with the truth per bin of gaze eccentricity, with and
// without head rotation; a blink must not move the reported gaze. The generator is fixed (seed 22, head yaw
// +-15 degrees; FACEDRIVE_GAZE_BENCH_SEED and FACEDRIVE_GAZE_BENCH_HEAD_YAW choose another clip to check a
// result off the one it was chosen on), so every run renders the same frames. Outputs under
// $FACEDRIVE_GAZE_BENCH_OUT (default /tmp/facedrive_gaze_bench): truth.fap, frames.mp4, model.aam,
// track.jsonl, track.fap, overlay.mp4. Then the Google Benchmark case: IrisLocator::locate on one eye of a
// rendered frame (FACEDRIVE_GAZE_BENCH_REUSE=1: on the frames of an earlier run, without rendering, training
// and tracking).
#include "aam/model_file.hpp"
#include "afm/blend.hpp"
#include "afm/gltf_io.hpp"
#include "anatomy/anatomy_config.hpp"
#include "anatomy/face_model_builder.hpp"
#include "candide/fdp_map.hpp"
#include "core/assets.hpp"
#include "head/head_description.hpp"
#include "mpeg4/fap_file.hpp"
#include "mpeg4/rotation_faps.hpp"
#include "pipeline/training_pipeline.hpp"
#include "render/player.hpp"
#include "render/procedural_eyes.hpp"
#include "track/eye_tracker.hpp"
#include "track/fap_encoder.hpp"
#include "track/fap_stream.hpp"
#include "track/gaze_encoder.hpp"
#include "track/track_outputs.hpp"
#include "track/track_run.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <benchmark/benchmark.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <string_view>

namespace
{
using namespace facedrive;
namespace fs = std::filesystem;

constexpr double degree = std::numbers::pi / 180.0;
constexpr double au = 1e-5;

struct Truth
{
    double yaw_deg = 0, pitch_deg = 0;
    bool head_moving = false;
    bool blink = false; // lids closing or closed
    int fixation = -1;  // index of the fixation the frame belongs to (-1: sweep)
};

// The generated stream and its truth, frame by frame.
// The generator's variation: FACEDRIVE_GAZE_BENCH_SEED (22) and FACEDRIVE_GAZE_BENCH_HEAD_YAW (the turning
// head's yaw amplitude, 15 degrees), so that a result can be checked on fixations and a head motion that
// were not used to choose the method.
double env_number(const char* name, double fallback)
{
    const char* env = std::getenv(name);
    return env != nullptr && *env != '\0' ? std::atof(env) : fallback;
}

void make_truth(mpeg4::FapSequence& sequence, std::vector<Truth>& truth)
{
    const auto seed = static_cast<unsigned>(env_number("FACEDRIVE_GAZE_BENCH_SEED", 22));
    const double head_yaw_deg = env_number("FACEDRIVE_GAZE_BENCH_HEAD_YAW", 15);
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> angle(-25.0, 25.0);
    sequence.name = "gaze_truth";
    sequence.frame_rate = 25;
    sequence.comments = {"facedrive bench_gaze: eyes looking at known places (seed " + std::to_string(seed) +
                         ", head yaw amplitude " + std::to_string(head_yaw_deg) + " degrees)"};
    int fixation = 0;
    auto add = [&](double yaw, double pitch, bool head, double blink_amount, int fix)
    {
        mpeg4::FapFrame f;
        f.frame_number = static_cast<int>(sequence.frames.size());
        const double t = f.frame_number / sequence.frame_rate;
        for (const int fap : {23, 24})
        {
            f.set(mpeg4::FapId{fap}, std::round(yaw * degree / au));
        }
        for (const int fap : {25, 26})
        {
            f.set(mpeg4::FapId{fap}, std::round(pitch * degree / au));
        }
        f.set(mpeg4::FapId{48},
              head ? std::round(8 * degree * std::sin(2 * std::numbers::pi * t / 3.1) / au) : 0);
        f.set(mpeg4::FapId{49},
              head ? std::round(head_yaw_deg * degree * std::sin(2 * std::numbers::pi * t / 4.3) / au) : 0);
        f.set(mpeg4::FapId{50},
              head ? std::round(5 * degree * std::sin(2 * std::numbers::pi * t / 5.7) / au) : 0);
        // Both upper lids down by one IRISD0 (the neutral lid gap) close the eye; the lower lids rise a
        // little.
        for (const int fap : {19, 20})
        {
            f.set(mpeg4::FapId{fap}, std::round(1100 * blink_amount));
        }
        for (const int fap : {21, 22})
        {
            f.set(mpeg4::FapId{fap}, std::round(150 * blink_amount));
        }
        sequence.frames.push_back(f);
        truth.push_back({yaw, pitch, head, blink_amount > 0, fix});
    };
    // Sweeps, head still: yaw, then pitch, -25..25 in 2.5 degree steps, 3 frames each.
    for (int axis = 0; axis < 2; ++axis)
    {
        for (int k = 0; k <= 20; ++k)
        {
            const double a = -25.0 + 2.5 * k;
            for (int r = 0; r < 3; ++r)
            {
                add(axis == 0 ? a : 0.0, axis == 1 ? a : 0.0, false, 0.0, -1);
            }
        }
    }
    // Random fixations, 4 frames each, head still then turning; every 6th holds 9 frames with a blink.
    for (int head = 0; head < 2; ++head)
    {
        for (int k = 0; k < 36; ++k, ++fixation)
        {
            const double yaw = angle(random), pitch = angle(random);
            if (k % 6 == 3)
            {
                const double lids[] = {0, 0, 0.5, 1, 1, 1, 0.5, 0, 0};
                for (const double b : lids)
                {
                    add(yaw, pitch, head == 1, b, fixation);
                }
            }
            else
            {
                for (int r = 0; r < 4; ++r)
                {
                    add(yaw, pitch, head == 1, 0.0, fixation);
                }
            }
        }
    }
}

afm::FaceModel load_or_build_head()
{
    const char* env = std::getenv("FACEDRIVE_BENCH_AFM");
    const fs::path demo = "out/demo/ict.afm.glb";
    if (env != nullptr && *env != '\0')
    {
        return afm::read_face_model_glb(env);
    }
    if (fs::exists(demo))
    {
        return afm::read_face_model_glb(demo);
    }
    std::fprintf(stderr,
                 "bench_gaze: building the ICT head (anatomy; set FACEDRIVE_BENCH_AFM to reuse one)\n");
    const auto description = head::load_head_description(data_path("heads/ict.head.json"));
    return anatomy::build_face_model(description, head::load_head_mesh(description),
                                     anatomy::load_anatomy_config(), anatomy::BuildOptions{});
}

struct Estimate
{
    bool valid = false;
    double yaw_deg[2] = {0, 0}, pitch_deg[2] = {0, 0};
};

std::vector<Estimate> estimates_of(const mpeg4::FapSequence& sequence, std::size_t frames)
{
    std::vector<Estimate> out(frames);
    for (const auto& f : sequence.frames)
    {
        if (f.frame_number < 0 || static_cast<std::size_t>(f.frame_number) >= frames ||
            !f.has(mpeg4::FapId{23}))
        {
            continue;
        }
        Estimate& e = out[static_cast<std::size_t>(f.frame_number)];
        e.valid = true;
        for (int eye = 0; eye < 2; ++eye)
        {
            e.yaw_deg[eye] = f.value(mpeg4::FapId{23 + eye}) * au / degree;
            e.pitch_deg[eye] = f.value(mpeg4::FapId{25 + eye}) * au / degree;
        }
    }
    return out;
}

std::vector<Estimate> read_estimates(const fs::path& fap, std::size_t frames)
{
    return estimates_of(mpeg4::read_fap_file(fap).sequence, frames);
}

double angle_between_deg(double yaw1, double pitch1, double yaw2, double pitch2)
{
    const auto dir = [](double yaw, double pitch)
    {
        return Eigen::Vector3d(Eigen::AngleAxisd(yaw * degree, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(pitch * degree, Eigen::Vector3d::UnitX()) *
                               Eigen::Vector3d::UnitZ());
    };
    return std::acos(std::clamp(dir(yaw1, pitch1).dot(dir(yaw2, pitch2)), -1.0, 1.0)) / degree;
}

double median(std::vector<double> v)
{
    if (v.empty())
    {
        return std::nan("");
    }
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double percentile(std::vector<double> v, double p)
{
    if (v.empty())
    {
        return std::nan("");
    }
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::floor(p / 100.0 * static_cast<double>(v.size() - 1)))];
}

void report(const std::vector<Truth>& truth, const std::vector<Estimate>& estimates)
{
    // Bins of eccentricity: the larger of |yaw| and |pitch|.
    const double edges[] = {0, 5, 10, 15, 20, 25.01};
    std::printf(
        "\ngaze error per eye-frame (degrees: angle between true and tracked gaze; yaw and pitch alone)\n");
    std::printf("%-12s %-8s %6s %8s %8s %8s %8s\n", "head", "bin", "n", "median", "p90", "yaw_med",
                "pitch_med");
    for (int moving = 0; moving < 3; ++moving)
    {
        for (int b = 0; b < 6; ++b)
        {
            const double lo = b < 5 ? edges[b] : 0, hi = b < 5 ? edges[b + 1] : 20.0;
            std::vector<double> err, yaw_err, pitch_err;
            for (std::size_t k = 0; k < truth.size(); ++k)
            {
                const Truth& t = truth[k];
                const double ecc = std::max(std::abs(t.yaw_deg), std::abs(t.pitch_deg));
                if (t.blink || !estimates[k].valid || (moving < 2 && t.head_moving != (moving == 1)) ||
                    ecc < lo || ecc >= hi + (b == 5 ? 1e-9 : 0))
                {
                    continue;
                }
                for (int e = 0; e < 2; ++e)
                {
                    err.push_back(angle_between_deg(t.yaw_deg, t.pitch_deg, estimates[k].yaw_deg[e],
                                                    estimates[k].pitch_deg[e]));
                    yaw_err.push_back(std::abs(estimates[k].yaw_deg[e] - t.yaw_deg));
                    pitch_err.push_back(std::abs(estimates[k].pitch_deg[e] - t.pitch_deg));
                }
            }
            char bin[32];
            std::snprintf(bin, sizeof bin, b < 5 ? "%g-%g" : "<=%g", b < 5 ? lo : hi, hi > 25 ? 25.0 : hi);
            std::printf("%-12s %-8s %6zu %8.2f %8.2f %8.2f %8.2f\n",
                        moving == 0   ? "still"
                        : moving == 1 ? "turning"
                                      : "all",
                        bin, err.size(), median(err), percentile(err, 90), median(yaw_err),
                        median(pitch_err));
        }
    }
    // Blinks: the largest change of the reported gaze over a blink, from the frame before the lids move.
    std::printf("\nblinks: reported gaze change during each blink (degrees, the larger eye)\n");
    double worst = 0;
    int blinks = 0;
    for (std::size_t k = 1; k < truth.size(); ++k)
    {
        if (!truth[k].blink || truth[k - 1].blink)
        {
            continue;
        }
        ++blinks;
        double change = 0;
        for (std::size_t j = k; j < truth.size() && truth[j].blink; ++j)
        {
            for (int e = 0; e < 2; ++e)
            {
                change = std::max(
                    change, angle_between_deg(estimates[k - 1].yaw_deg[e], estimates[k - 1].pitch_deg[e],
                                              estimates[j].yaw_deg[e], estimates[j].pitch_deg[e]));
            }
        }
        worst = std::max(worst, change);
        std::printf("  blink at frame %zu (%s head): %.2f\n", k, truth[k].head_moving ? "turning" : "still",
                    change);
    }
    std::printf("%d blinks, largest gaze change during a blink %.2f degrees\n\n", blinks, worst);
}

constexpr int frame_px = 480; // rendered frame width and height

// Each rendered frame's image position (pixels) of one point per eye, which `place` gives in world
// coordinates from the frame's pose and head transform (eye e: 0 the face's left).
template <typename Place>
std::vector<std::array<Eigen::Vector2f, 2>> eye_points_px(const afm::FaceModel& model,
                                                          const mpeg4::FapSequence& sequence, Place place)
{
    const render::Camera camera = render::player_camera(model, frame_px, frame_px);
    afm::FapBlender blender(model);
    afm::FramePose pose;
    std::vector<std::array<Eigen::Vector2f, 2>> out;
    for (const auto& frame : sequence.frames)
    {
        blender.pose(frame, pose);
        const Eigen::Affine3f head = blender.head_transform(pose);
        std::array<Eigen::Vector2f, 2> px{};
        for (std::size_t e = 0; e < 2; ++e)
        {
            px[e] = camera.project(place(pose, head, e), frame_px, frame_px).template head<2>();
        }
        out.push_back(px);
    }
    return out;
}

// Where each eye's iris centre (the centre of the limbus circle: the iris plane's centre on the eye's axis)
// truly is in every rendered frame, in image pixels: the eye rig's front pole turned by the frame's eye
// rotation about the rig centre, pulled in to the limbus plane (render/procedural_eyes.hpp's limbus
// angle), moved by the head transform and projected by the player's camera.
std::vector<std::array<Eigen::Vector2f, 2>> true_iris_px(const afm::FaceModel& model,
                                                         const mpeg4::FapSequence& sequence)
{
    const double limbus_cos = std::cos(render::ProceduralEyeOptions{}.iris_angle_deg * degree);
    const afm::EyeRig* rigs[2] = {&model.left_eye, &model.right_eye};
    std::array<Eigen::Vector3f, 2> axis{}; // limbus-plane centre - rig centre, neutral
    for (int e = 0; e < 2; ++e)
    {
        float front = -std::numeric_limits<float>::max();
        for (const std::uint32_t v : rigs[e]->vertices)
        {
            const Eigen::Vector3f p = model.neutral.positions.col(static_cast<Eigen::Index>(v));
            if (p.z() > front)
            {
                front = p.z();
                axis[static_cast<std::size_t>(e)] =
                    static_cast<float>(limbus_cos) * (p - rigs[e]->centre).norm() * Eigen::Vector3f::UnitZ();
            }
        }
    }
    return eye_points_px(model, sequence,
                         [&](const afm::FramePose& pose, const Eigen::Affine3f& head, std::size_t e)
                         {
                             const Eigen::Quaternionf& q =
                                 e == 0 ? pose.left_eye_rotation : pose.right_eye_rotation;
                             return Eigen::Vector3f(head * (rigs[e]->centre + q * axis[e]));
                         });
}

// Where each eye's corner midpoint (FDPs 3.7/3.11, 3.12/3.8 of the head, as rendered: the lids do not move
// the corners) is in every rendered frame, in image pixels.
std::vector<std::array<Eigen::Vector2f, 2>> true_corners_px(const afm::FaceModel& model,
                                                            const mpeg4::FapSequence& sequence)
{
    const char* const corners[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
    std::array<Eigen::Vector3f, 2> mid{};
    for (int e = 0; e < 2; ++e)
    {
        mid[static_cast<std::size_t>(e)] =
            0.5f * (model.fdp_positions.at(corners[e][0]) + model.fdp_positions.at(corners[e][1]));
    }
    return eye_points_px(model, sequence,
                         [&](const afm::FramePose&, const Eigen::Affine3f& head, std::size_t e)
                         { return Eigen::Vector3f(head * mid[e]); });
}

// The tracked frames back from the points JSONL (shape and irises), as the FAP stream encoder takes them.
std::vector<track::RecordedFrame> read_points(const fs::path& jsonl, const track::EyeLandmarks& landmarks)
{
    std::ifstream in(jsonl);
    std::vector<track::RecordedFrame> frames;
    std::string line;
    while (std::getline(in, line))
    {
        const auto j = nlohmann::json::parse(line);
        track::RecordedFrame f;
        f.index = j["frame"].get<int>();
        if (!j["vertices"].is_null())
        {
            f.status = track::FrameStatus::Tracked;
            f.shape.resize(2, static_cast<Eigen::Index>(j["vertices"].size()));
            for (std::size_t i = 0; i < j["vertices"].size(); ++i)
            {
                f.shape.col(static_cast<Eigen::Index>(i)) =
                    Eigen::Vector2f(j["vertices"][i][0].get<float>(), j["vertices"][i][1].get<float>());
            }
        }
        if (j.contains("iris") && !j["iris"].is_null())
        {
            f.has_irises = true;
            for (int e = 0; e < 2; ++e)
            {
                const auto& o = j["iris"][e == 0 ? "left" : "right"];
                track::IrisObservation& iris = f.irises[static_cast<std::size_t>(e)];
                if (o.is_null())
                {
                    continue;
                }
                iris.found = true;
                iris.centre_px = Eigen::Vector2f(o["centre"][0].get<float>(), o["centre"][1].get<float>());
                iris.circle_fit = !o["radius"].is_null();
                iris.radius_px = iris.circle_fit ? o["radius"].get<float>() : 0.0f;
                iris.openness = o["openness"].get<float>();
                iris.contrast = o["contrast"].get<float>();
                iris.opening_range = o.value("range", 0.0f);
                iris.open = o["open"].get<bool>();
                const track::EyeOutline eye = landmarks.outline(e, f.shape);
                iris.corners_mid_px = 0.5f * (eye.outer_corner + eye.inner_corner);
            }
        }
        frames.push_back(std::move(f));
    }
    return frames;
}

// Where the error comes from, per bin: (1) the iris centre in the image against the truth (pixels, along
// and across the corner line; signed medians show a bias), (2) the gaze the stream encoder gives when fed
// the TRUE iris centres (eye model and head-pose removal alone), (3) the head pose the FAP encoder
// reports (FAPs 48-50) against the rendered head rotation.
// `pose` with its scale and translation refitted (linear least squares) so that the head-fixed `reference`
// (model frame) turned by `pose.rotation_rad` projects onto the tracked `shape` at `vertices`: a placement of
// the eye by the whole head that agrees with the reported rotation, against which the tracked corners'
// slide is measured (diagnose_anchor).
candide::Pose anchor_head_pose(const Eigen::Matrix2Xf& shape, const std::vector<int>& vertices,
                               const Eigen::Matrix3Xf& reference, const candide::Pose& pose)
{
    // View frame (y up): p = s m + t with m = [R X]_xy.
    const Eigen::Matrix<double, 2, 3> top = candide::rotation_matrix(pose.rotation_rad).topRows<2>();
    Eigen::Vector2d p_mean = Eigen::Vector2d::Zero(), m_mean = Eigen::Vector2d::Zero();
    for (const int v : vertices)
    {
        p_mean += Eigen::Vector2d(shape(0, v), -shape(1, v)) / static_cast<double>(vertices.size());
        m_mean += top * reference.col(v).cast<double>() / static_cast<double>(vertices.size());
    }
    double num = 0, den = 0;
    for (const int v : vertices)
    {
        const Eigen::Vector2d p = Eigen::Vector2d(shape(0, v), -shape(1, v)) - p_mean;
        const Eigen::Vector2d m = top * reference.col(v).cast<double>() - m_mean;
        num += m.dot(p);
        den += m.squaredNorm();
    }
    candide::Pose out = pose;
    if (den > 0 && num > 0)
    {
        out.scale_px = num / den;
        const Eigen::Vector2d t = p_mean - out.scale_px * m_mean;
        out.translation_px = Eigen::Vector2d(t.x(), -t.y());
    }
    return out;
}

double slope(const std::vector<double>& x, const std::vector<double>& y)
{
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
    {
        mx += x[i] / static_cast<double>(x.size());
        my += y[i] / static_cast<double>(x.size());
    }
    double num = 0, den = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
    {
        num += (x[i] - mx) * (y[i] - my);
        den += (x[i] - mx) * (x[i] - mx);
    }
    return den > 0 ? num / den : std::nan("");
}

// How well each way of placing the eye in the frame finds the eye corners' midpoint, head turning: the
// tracked shape's own corners (what the gaze encoder anchors the eye on), and the head-fixed neutral corners
// under the frame's head pose (anchor_head_pose). Pixels; the slope of the x error on the head's yaw (and of
// y on its pitch) shows an error that follows the turn.
void diagnose_anchor(const std::vector<Truth>& truth, const mpeg4::FapSequence& truth_sequence,
                     const std::vector<std::array<Eigen::Vector2f, 2>>& corner_truth,
                     const std::vector<track::RecordedFrame>& frames, const track::TrackingModels& models,
                     const track::EyeLandmarks& landmarks)
{
    track::FapEncoder encoder(models.candide, models.fdp_map, track::load_fap_encoder_options());
    std::vector<Eigen::Matrix2Xf> shapes;
    for (const auto& f : frames)
    {
        if (f.shape.cols() > 0)
        {
            shapes.push_back(f.shape);
        }
    }
    (void)encoder.set_neutral_from_sequence(shapes, track::load_sequence_neutral_options());
    const char* const corners[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
    {
        const Eigen::Matrix3Xf& neutral = encoder.neutral_shape();
        std::array<Eigen::Vector3d, 2> mid{};
        for (std::size_t e = 0; e < 2; ++e)
        {
            mid[e] = 0.5 * (models.fdp_map.position_3d(corners[e][0], neutral)->cast<double>() +
                            models.fdp_map.position_3d(corners[e][1], neutral)->cast<double>());
        }
        std::vector<double> yaw, pitch, err[2], ex[2], ey[2];
        for (std::size_t k = 0; k < truth.size() && k < frames.size(); ++k)
        {
            if (frames[k].shape.cols() == 0)
            {
                continue;
            }
            (void)encoder.encode(frames[k].shape, static_cast<int>(k));
            if (truth[k].blink || !truth[k].head_moving)
            {
                continue;
            }
            const candide::Pose pose =
                anchor_head_pose(frames[k].shape, encoder.pose_vertices(), neutral, encoder.last_head_pose());
            const Eigen::Matrix3d r = candide::rotation_matrix(pose.rotation_rad);
            for (std::size_t e = 0; e < 2; ++e)
            {
                const track::EyeOutline eye = landmarks.outline(static_cast<int>(e), frames[k].shape);
                const Eigen::Vector2d tracked = (0.5f * (eye.outer_corner + eye.inner_corner)).cast<double>();
                const Eigen::Vector3d m = r * mid[e];
                const Eigen::Vector2d anchored(pose.scale_px * m.x() + pose.translation_px.x(),
                                               -pose.scale_px * m.y() + pose.translation_px.y());
                const Eigen::Vector2d t = corner_truth[k][e].cast<double>();
                yaw.push_back(truth_sequence.frames[k].value(mpeg4::FapId{49}) * au / degree);
                pitch.push_back(truth_sequence.frames[k].value(mpeg4::FapId{48}) * au / degree);
                for (int a = 0; a < 2; ++a)
                {
                    const Eigen::Vector2d d = (a == 0 ? tracked : anchored) - t;
                    err[a].push_back(d.norm());
                    ex[a].push_back(d.x());
                    ey[a].push_back(d.y());
                }
            }
        }
        for (int a = 0; a < 2; ++a)
        {
            const auto spread = [](const std::vector<double>& v)
            {
                const double m = median(v);
                std::vector<double> d;
                for (const double x : v)
                {
                    d.push_back(std::abs(x - m));
                }
                return median(d);
            };
            std::printf(
                "corner midpoint, turning head, %-17s: |err| median %.2f px (x, y about their medians "
                "%.2f, %.2f); x err %.3f px per degree of head yaw, y err %.3f px per degree of head "
                "pitch\n",
                a == 0 ? "tracked corners" : "head pose anchor", median(err[a]), spread(ex[a]), spread(ey[a]),
                slope(yaw, ex[a]), slope(pitch, ey[a]));
        }
    }
}

// The gaze from the tracked irises and shape with the TRUE head rotation in place of the one FAPs 48-50
// report (the neutral's rotation composed with the rendered head's): what the head-pose read-out costs the
// gaze. Straight ahead calibrated as the stream encoder does; a closed or blinking eye holds, without the
// stream encoder's hold of the neighbouring frames.
std::vector<Estimate> gaze_with_true_rotation(const mpeg4::FapSequence& truth_sequence,
                                              const std::vector<track::RecordedFrame>& frames,
                                              const track::TrackingModels& models)
{
    track::FapEncoder encoder(models.candide, models.fdp_map,
                              track::load_fap_encoder_options()); // unfiltered: 48-50 are this frame's
    std::vector<Eigen::Matrix2Xf> shapes;
    for (const auto& f : frames)
    {
        if (f.shape.cols() > 0)
        {
            shapes.push_back(f.shape);
        }
    }
    (void)encoder.set_neutral_from_sequence(shapes, track::load_sequence_neutral_options());
    const track::GazeOptions options = track::load_gaze_options();
    const auto angles = [](const mpeg4::FapFrame& f) -> Eigen::Vector3d
    {
        return au * Eigen::Vector3d(f.value(mpeg4::FapId{48}), f.value(mpeg4::FapId{49}),
                                    f.value(mpeg4::FapId{50}));
    };
    std::vector<candide::Pose> poses(frames.size());
    std::vector<track::IrisPair> irises;
    std::vector<candide::Pose> calibration_poses;
    for (std::size_t k = 0; k < frames.size() && k < truth_sequence.frames.size(); ++k)
    {
        if (frames[k].shape.cols() == 0)
        {
            continue;
        }
        const mpeg4::FapFrame reported = encoder.encode(frames[k].shape, static_cast<int>(k));
        candide::Pose pose = encoder.last_head_pose();
        const Eigen::Matrix3d neutral_rotation =
            candide::rotation_matrix(pose.rotation_rad) * mpeg4::head_rotation(angles(reported)).transpose();
        pose.rotation_rad = candide::rotation_angles(neutral_rotation *
                                                     mpeg4::head_rotation(angles(truth_sequence.frames[k])));
        poses[k] = pose;
        irises.push_back(frames[k].irises);
        calibration_poses.push_back(poses[k]);
    }
    track::GazeEncoder gaze(models.fdp_map, encoder.neutral_shape(), options);
    gaze.calibrate(irises, calibration_poses);
    mpeg4::FapSequence out;
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
        mpeg4::FapFrame f;
        f.frame_number = static_cast<int>(k);
        if (frames[k].shape.cols() > 0)
        {
            (void)gaze.encode(frames[k].irises, poses[k], f);
            out.frames.push_back(f);
        }
    }
    return estimates_of(out, frames.size());
}

void diagnose(const std::vector<Truth>& truth, const mpeg4::FapSequence& truth_sequence,
              const std::vector<std::array<Eigen::Vector2f, 2>>& iris_truth,
              const std::vector<std::array<Eigen::Vector2f, 2>>& corner_truth, const fs::path& out)
{
    const track::TrackingModels models = track::load_tracking_models(out / "model.aam");
    const auto landmarks = track::EyeLandmarks::from_fdp_map(models.fdp_map);
    std::vector<track::RecordedFrame> frames = read_points(out / "track.jsonl", landmarks);
    const auto tracked_fap = mpeg4::read_fap_file(out / "track.fap").sequence;
    const double edges[] = {0, 5, 10, 15, 20, 25.01};
    std::printf("\ndiagnosis: iris centre error against the rendered truth (pixels; along = the corner line, "
                "across = image-down perpendicular; signed medians)\n");
    std::printf("%-8s %-8s %6s %8s %8s %8s %8s %9s %9s %9s\n", "head", "bin", "n", "|err|", "along", "across",
                "eye_w", "pose_yaw", "pose_pit", "pose_rol");
    for (int moving = 0; moving < 2; ++moving)
    {
        for (int b = 0; b < 5; ++b)
        {
            std::vector<double> err, along, across, width, pose_err[3];
            for (std::size_t k = 0; k < truth.size() && k < frames.size(); ++k)
            {
                const Truth& t = truth[k];
                const double ecc = std::max(std::abs(t.yaw_deg), std::abs(t.pitch_deg));
                if (t.blink || t.head_moving != (moving == 1) || ecc < edges[b] || ecc >= edges[b + 1] ||
                    frames[k].shape.cols() == 0)
                {
                    continue;
                }
                for (int e = 0; e < 2; ++e)
                {
                    const auto& iris = frames[k].irises[static_cast<std::size_t>(e)];
                    if (!iris.found)
                    {
                        continue;
                    }
                    const track::EyeOutline eye = landmarks.outline(e, frames[k].shape);
                    Eigen::Vector2f u = (eye.inner_corner - eye.outer_corner).normalized();
                    if (u.x() < 0)
                    {
                        u = -u;
                    }
                    const Eigen::Vector2f v(-u.y(), u.x());
                    const Eigen::Vector2f d = iris.centre_px - iris_truth[k][static_cast<std::size_t>(e)];
                    err.push_back(d.norm());
                    along.push_back(d.dot(u));
                    across.push_back(d.dot(v));
                    width.push_back((eye.inner_corner - eye.outer_corner).norm());
                }
                if (k < tracked_fap.frames.size())
                {
                    for (int a = 0; a < 3; ++a)
                    {
                        const mpeg4::FapId id{48 + a};
                        pose_err[a].push_back(
                            (tracked_fap.frames[k].value(id) - truth_sequence.frames[k].value(id)) * au /
                            degree);
                    }
                }
            }
            char bin[32];
            std::snprintf(bin, sizeof bin, "%g-%g", edges[b], edges[b + 1] > 25 ? 25.0 : edges[b + 1]);
            std::printf("%-8s %-8s %6zu %8.2f %8.2f %8.2f %8.1f %9.2f %9.2f %9.2f\n",
                        moving ? "turning" : "still", bin, err.size(), median(err), median(along),
                        median(across), median(width), median(pose_err[0]), median(pose_err[1]),
                        median(pose_err[2]));
        }
    }
    diagnose_anchor(truth, truth_sequence, corner_truth, frames, models, landmarks);
    const std::vector<track::RecordedFrame> as_tracked = frames;
    // The gaze from the true iris centres, through the same stream encoder (calibration, eye model, pose).
    for (std::size_t k = 0; k < frames.size() && k < iris_truth.size(); ++k)
    {
        for (int e = 0; e < 2; ++e)
        {
            frames[k].irises[static_cast<std::size_t>(e)].centre_px =
                iris_truth[k][static_cast<std::size_t>(e)];
        }
    }
    track::FapStreamOptions options;
    const auto oracle = track::encode_fap_stream(frames, models.candide, models.fdp_map, options);
    if (std::getenv("GAZE_DEBUG") != nullptr)
    {
        const auto tracked = estimates_of(
            track::encode_fap_stream(as_tracked, models.candide, models.fdp_map, options), truth.size());
        const auto o = estimates_of(oracle, truth.size());
        for (std::size_t k = 0; k < truth.size(); ++k)
        {
            std::fprintf(stderr, "L %.1f %.1f (%.1f %.1f) R %.1f %.1f (%.1f %.1f) ", iris_truth[k][0].x(),
                         iris_truth[k][0].y(), as_tracked[k].irises[0].centre_px.x(),
                         as_tracked[k].irises[0].centre_px.y(), iris_truth[k][1].x(), iris_truth[k][1].y(),
                         as_tracked[k].irises[1].centre_px.x(), as_tracked[k].irises[1].centre_px.y());
            std::fprintf(stderr, "%zu truth %.1f %.1f tracked %.1f %.1f oracle %.1f %.1f open %d %d\n", k,
                         truth[k].yaw_deg, truth[k].pitch_deg, tracked[k].yaw_deg[0], tracked[k].pitch_deg[0],
                         o[k].yaw_deg[0], o[k].pitch_deg[0], int(frames[k].irises[0].open),
                         int(frames[k].irises[1].open));
        }
    }
    std::printf("\ngaze re-encoded from the points file\n");
    report(truth, estimates_of(track::encode_fap_stream(as_tracked, models.candide, models.fdp_map, options),
                               truth.size()));
    std::printf("\ndiagnosis: gaze from the TRUE iris centres (eye model and head-pose removal alone)\n");
    report(truth, estimates_of(oracle, truth.size()));
    std::printf(
        "\ndiagnosis: gaze from the tracked irises with the TRUE head rotation (what the reported head "
        "pose costs; a blink's neighbour frames are not held here, so its blink figures do not count)\n");
    std::vector<Estimate> with_true_rotation = gaze_with_true_rotation(truth_sequence, as_tracked, models);
    with_true_rotation.resize(truth.size());
    report(truth, with_true_rotation);
}

// The rendered head's own eye geometry, against the gaze encoder's eye model (data/track/gaze.json): how far
// each eyeball's centre of rotation lies behind the midpoint of its eye corners (FDPs 3.7/3.11, 3.12/3.8),
// and how far in front of it the limbus plane's centre lies, both in eye widths (corner to corner, x-y).
void print_eye_geometry(const afm::FaceModel& model)
{
    const char* const corners[2][2] = {{"3.7", "3.11"}, {"3.12", "3.8"}};
    const afm::EyeRig* rigs[2] = {&model.left_eye, &model.right_eye};
    for (int e = 0; e < 2; ++e)
    {
        const auto outer = model.fdp_positions.find(corners[e][0]);
        const auto inner = model.fdp_positions.find(corners[e][1]);
        if (outer == model.fdp_positions.end() || inner == model.fdp_positions.end() ||
            rigs[e]->vertices.empty())
        {
            continue;
        }
        const Eigen::Vector3f mid = 0.5f * (outer->second + inner->second);
        const float width = (outer->second - inner->second).head<2>().norm();
        std::printf("head eye %d: eyeball centre %.3f eye widths behind the corners' midpoint\n", e,
                    (mid.z() - rigs[e]->centre.z()) / width);
    }
}

fs::path out_dir()
{
    const char* env = std::getenv("FACEDRIVE_GAZE_BENCH_OUT");
    return env != nullptr && *env != '\0' ? fs::path(env)
                                          : fs::temp_directory_path() / "facedrive_gaze_bench";
}

void run_ground_truth()
{
    const fs::path out = out_dir();
    fs::create_directories(out);
    mpeg4::FapSequence sequence;
    std::vector<Truth> truth;
    make_truth(sequence, truth);
    mpeg4::write_fap_file(out / "truth.fap", sequence);
    const fs::path frames = out / "frames.mp4";
    afm::FaceModel model = load_or_build_head();
    print_eye_geometry(model);
    render::add_procedural_eyes(model);
    if (!fs::exists(frames))
    {
        render::PlayOptions play;
        play.width = play.height = frame_px;
        std::fprintf(stderr, "bench_gaze: rendering %zu frames\n", truth.size());
        (void)render::play_fap_sequence(model, sequence, frames, play);
    }
    const fs::path aam = out / "model.aam";
    if (!fs::exists(aam))
    {
        std::fprintf(stderr, "bench_gaze: training the AAM on the rendered frames\n");
        pipeline::PipelineOptions train;
        train.frames = 40;
        aam::save_model(pipeline::train_from_video_auto(frames, train), aam);
    }
    track::TrackRunOptions run;
    run.model = aam;
    run.input = frames.string();
    run.points = out / "track.jsonl";
    run.fap = out / "track.fap";
    run.overlay = out / "overlay.mp4";
    if (std::getenv("GAZE_BENCH_REUSE_TRACK") == nullptr || !fs::exists(*run.points))
    {
        const auto summary = track::run_track(run);
        std::printf("tracked %zu frames (%zu lost)\n", summary.frames, summary.lost);
        report(truth, read_estimates(out / "track.fap", truth.size()));
    }
    diagnose(truth, sequence, true_iris_px(model, sequence), true_corners_px(model, sequence), out);
}

// One eye of the first rendered frame, located repeatedly.
void locate_one_eye(benchmark::State& state)
{
    const fs::path out = out_dir();
    cv::VideoCapture video((out / "frames.mp4").string());
    cv::Mat bgr, gray;
    if (video.read(bgr))
    {
        cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    }
    std::ifstream points(out / "track.jsonl");
    std::string line;
    if (gray.empty() || !std::getline(points, line))
    {
        state.SkipWithError("no rendered frame / track: run the ground-truth part first");
        return;
    }
    const auto j = nlohmann::json::parse(line);
    Eigen::Matrix2Xf shape(2, static_cast<Eigen::Index>(j["vertices"].size()));
    for (std::size_t i = 0; i < j["vertices"].size(); ++i)
    {
        shape.col(static_cast<Eigen::Index>(i)) =
            Eigen::Vector2f(j["vertices"][i][0].get<float>(), j["vertices"][i][1].get<float>());
    }
    cv::Mat gray_f32;
    gray.convertTo(gray_f32, CV_32F);
    const auto landmarks = track::EyeLandmarks::from_fdp_map(candide::load_default_fdp_map());
    const track::EyeOutline outline = landmarks.outline(0, shape);
    track::IrisLocator locator(track::load_iris_locator_options());
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(locator.locate(gray_f32, outline));
    }
}
BENCHMARK(locate_one_eye)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

} // namespace

int main(int argc, char** argv)
{
    // FACEDRIVE_GAZE_BENCH_REUSE=1 times the locator on the frames of an earlier run
    // (FACEDRIVE_GAZE_BENCH_OUT) without rendering, training and tracking again.
    const char* reuse = std::getenv("FACEDRIVE_GAZE_BENCH_REUSE");
    if (reuse == nullptr || std::string_view(reuse) != "1")
    {
        run_ground_truth();
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
