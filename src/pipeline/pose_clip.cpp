#include "pipeline/pose_clip.hpp"

#include "afm/blend.hpp"
#include "afm/gltf_io.hpp"
#include "candide/pose.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "head/head_description.hpp"
#include "head/mesh_geometry.hpp"
#include "mpeg4/fap_file.hpp"
#include "mpeg4/rotation_faps.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"
#include "video/video_sink.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace facedrive::pipeline
{
namespace
{

constexpr double deg = M_PI / 180.0;

// The frame schedule: a seeded random walk near frontal for training, then the sweeps.
std::vector<std::pair<std::string, Eigen::Vector3d>> schedule(const PoseClipOptions& o, bool training)
{
    std::vector<std::pair<std::string, Eigen::Vector3d>> out;
    if (training)
    {
        cv::RNG rng(o.seed);
        Eigen::Vector3d a = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
        for (int f = 0; f < o.training_frames; ++f)
        {
            for (int k = 0; k < 3; ++k)
            {
                v(k) = 0.8 * v(k) + rng.gaussian(0.4);
                a(k) = std::clamp(a(k) + v(k), -o.training_max_deg, o.training_max_deg);
            }
            out.emplace_back("train", a);
        }
        return out;
    }
    const Eigen::Vector3d limits(o.pitch_max_deg, o.yaw_max_deg, o.roll_max_deg);
    for (const std::string& sweep : o.sweeps)
    {
        const int axis = sweep == "pitch" ? 0 : sweep == "yaw" ? 1 : sweep == "roll" ? 2 : -1;
        if (axis >= 0)
        {
            // 0 -> -max -> +max -> 0: every angle seen twice, from both sides.
            const double m = limits(axis);
            const int n = static_cast<int>(std::ceil(4 * m / o.step_deg));
            for (int f = 0; f <= n; ++f)
            {
                const double t = 4.0 * f / n; // 0..4 quarter periods of a triangle wave
                const double x = t < 1 ? -t : t < 3 ? t - 2 : 4 - t;
                Eigen::Vector3d a = Eigen::Vector3d::Zero();
                a(axis) = m * x;
                out.emplace_back(sweep, a);
            }
        }
        else if (sweep == "combined")
        {
            // A Lissajous figure through the whole range: yaw one period, pitch two, roll three.
            const double path_deg = 2 * M_PI * limits.norm();
            const int n = static_cast<int>(std::ceil(path_deg / o.step_deg));
            for (int f = 0; f <= n; ++f)
            {
                const double t = 2 * M_PI * f / n;
                out.emplace_back(sweep, Eigen::Vector3d(limits(0) * std::sin(2 * t) * 0.9,
                                                        limits(1) * std::sin(t) * 0.9,
                                                        limits(2) * std::sin(3 * t) * 0.9));
            }
        }
        else
        {
            throw Error("pose clip: unknown sweep '" + sweep + "' (expected yaw, pitch, roll or combined)");
        }
    }
    return out;
}

// A static cluttered scene: shapes, lines and text-like strokes in random colours, slightly blurred.
cv::Mat cluttered_background(int width, int height, unsigned seed)
{
    cv::RNG rng(seed * 7919u + 17u);
    cv::Mat bg(height, width, CV_8UC3);
    bg.setTo(cv::Scalar(rng.uniform(60, 200), rng.uniform(60, 200), rng.uniform(60, 200)));
    const auto colour = [&]
    { return cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)); };
    for (int i = 0; i < 40; ++i)
    {
        const cv::Point a(rng.uniform(0, width), rng.uniform(0, height));
        const cv::Point b(rng.uniform(0, width), rng.uniform(0, height));
        switch (i % 4)
        {
        case 0:
            cv::rectangle(bg, a, b, colour(), cv::FILLED);
            break;
        case 1:
            cv::circle(bg, a, rng.uniform(5, width / 6), colour(), cv::FILLED);
            break;
        case 2:
            cv::line(bg, a, b, colour(), rng.uniform(1, 6));
            break;
        default:
            cv::putText(bg, "facedrive", a, cv::FONT_HERSHEY_SIMPLEX, rng.uniform(0.5, 2.0), colour(), 2);
        }
    }
    cv::GaussianBlur(bg, bg, cv::Size(3, 3), 0);
    return bg;
}

struct Scene
{
    head::HeadDescription description;
    head::Mesh mesh; // neutral, face frame
    Eigen::Vector3f pivot = Eigen::Vector3f::Zero();
    std::vector<float> turn_weight; // per vertex: 1 turns with the head, 0 stays (shoulders), between: neck
    std::optional<afm::FaceModel> face_model;
    std::optional<mpeg4::FapSequence> expression;
};

Scene load_scene(const std::filesystem::path& head_path, const PoseClipOptions& o)
{
    Scene s;
    s.description = head::load_head_description(head_path);
    head::Mesh model_mesh = head::load_head_mesh(s.description);
    head::check_description_fits(s.description, model_mesh);
    s.mesh = model_mesh;
    const Eigen::Matrix3f to_face = s.description.frame.rotation.cast<float>();
    head::transform_mesh(s.mesh, to_face, -to_face * s.description.frame.origin.cast<float>());
    if (o.face_model)
    {
        s.face_model = afm::read_face_model_glb(*o.face_model);
        if (s.face_model->neutral.vertex_count() != s.mesh.vertex_count())
        {
            throw Error(o.face_model->string() + ": " + std::to_string(s.face_model->neutral.vertex_count()) +
                        " vertices, but " + head_path.string() + "'s mesh has " +
                        std::to_string(s.mesh.vertex_count()) + " (not a face model of this head)");
        }
        // Its neutral is in the face frame already; keep the description's mesh for texture and parts.
        s.mesh.positions = s.face_model->neutral.positions;
        s.mesh.normals.resize(3, 0);
        s.pivot = s.face_model->head_pivot;
    }
    else if (const auto it = s.description.fdps.find("7.1"); it != s.description.fdps.end())
    {
        s.pivot = head::fdp_model_position(it->second, s.mesh).cast<float>();
    }
    else if (s.description.fdps.count("10.5") && s.description.fdps.count("10.6"))
    {
        // No top-of-spine point: the atlas joint sits about between the ear lobes, on the midline.
        s.pivot = 0.5f * (head::fdp_model_position(s.description.fdps.at("10.5"), s.mesh) +
                          head::fdp_model_position(s.description.fdps.at("10.6"), s.mesh))
                             .cast<float>();
        s.pivot.x() = 0;
    }
    // The head turns, the shoulders stay: full rotation above the chin, none a chin-to-eye height below it.
    s.turn_weight.assign(s.mesh.vertex_count(), 1.0f);
    if (s.description.fdps.count("2.1") && s.description.fdps.count("3.5"))
    {
        const float chin =
            static_cast<float>(head::fdp_model_position(s.description.fdps.at("2.1"), s.mesh).y());
        const float eye =
            static_cast<float>(head::fdp_model_position(s.description.fdps.at("3.5"), s.mesh).y());
        const float band = eye - chin;
        for (Eigen::Index v = 0; v < s.mesh.positions.cols(); ++v)
        {
            const float t = std::clamp((s.mesh.positions(1, v) - (chin - band)) / band, 0.0f, 1.0f);
            s.turn_weight[static_cast<std::size_t>(v)] = t * t * (3 - 2 * t);
        }
    }
    if (o.expression)
    {
        if (!s.face_model)
        {
            throw Error("pose clip: an expression stream (" + o.expression->string() +
                        ") needs the head's face model (--face-model HEAD.afm.glb from build-head)");
        }
        s.expression = mpeg4::read_fap_file(*o.expression).sequence;
        if (s.expression->frames.empty())
        {
            throw Error(o.expression->string() + ": no frames");
        }
    }
    return s;
}

nlohmann::json frame_json(const PoseClipFrame& f)
{
    nlohmann::json points = nlohmann::json::object();
    for (const auto& [name, p] : f.fdp_px)
    {
        points[name] = {std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000,
                        static_cast<int>(p.z())};
    }
    return {{"segment", f.segment},
            {"pitch_deg", f.angles_deg(0)},
            {"yaw_deg", f.angles_deg(1)},
            {"roll_deg", f.angles_deg(2)},
            {"fdp_px", points}};
}

} // namespace

PoseClipTruth make_pose_clip(const std::filesystem::path& head_path, const std::filesystem::path& out_dir,
                             const PoseClipOptions& o)
{
    Scene scene = load_scene(head_path, o);
    // Both schedules first: a bad sweep name fails before anything is written.
    const std::array<std::vector<std::pair<std::string, Eigen::Vector3d>>, 2> schedules = {
        schedule(o, true), schedule(o, false)};
    std::filesystem::create_directories(out_dir);

    // Camera: frontal, framing the feature points so the face has the asked height.
    Eigen::AlignedBox3f box;
    for (const auto& [name, loc] : scene.description.fdps)
    {
        const Eigen::Vector3f p = head::fdp_model_position(loc, scene.mesh).cast<float>();
        if (name.rfind("2.", 0) == 0 || name.rfind("4.", 0) == 0 || name.rfind("3.", 0) == 0)
        {
            box.extend(p); // chin (2.x), brows (4.x), eyes (3.x)
        }
    }
    if (box.isEmpty())
    {
        box = head::bounds(scene.mesh.positions);
    }
    const float fill = static_cast<float>(o.face_height_fraction) * static_cast<float>(o.height) /
                       static_cast<float>(std::min(o.width, o.height));
    const render::Camera camera = render::frame_face(box, o.width, o.height, fill);

    render::RenderOptions ro;
    ro.width = o.width;
    ro.height = o.height;
    ro.supersample = o.supersample;
    ro.hidden_parts = scene.description.hidden_mesh_parts;
    render::MeshRenderer renderer(ro);
    renderer.set_mesh(scene.mesh);
    renderer.set_camera(camera);
    const cv::Mat background = o.background == ClipBackground::Cluttered
                                   ? cluttered_background(o.width, o.height, o.seed)
                                   : cv::Mat(o.height, o.width, CV_8UC3, cv::Scalar(128, 128, 128));

    std::optional<afm::FapBlender> blender;
    afm::FramePose expression_pose;
    if (scene.expression)
    {
        blender.emplace(*scene.face_model);
    }

    PoseClipTruth truth;
    truth.head = head_path.string();
    truth.width = o.width;
    truth.height = o.height;
    truth.frame_rate = o.frame_rate;
    truth.seed = o.seed;
    head::Mesh posed = scene.mesh;
    Eigen::Matrix3Xf deformed = scene.mesh.positions;
    int expression_frame = 0;
    for (const bool training : {true, false})
    {
        const auto& frames = schedules[training ? 0 : 1];
        const std::filesystem::path video = out_dir / (training ? "train.mp4" : "sweep.mp4");
        // MPEG-4 Part 2 (FFmpeg's own encoder), not H.264: the same frames encoded twice in one process by
        // libx264 (then behind OpenCV's writer) came out different, up to 80 grey levels after decoding, so
        // the benchmark and its test scored a different clip each run; this encoder gives the same bytes
        // (PoseClip.IntegrationSameOptionsGiveTheSameClip).
        video::VideoSinkOptions sink_options;
        sink_options.frames_per_second = o.frame_rate;
        sink_options.codecs = {"mpeg4"};
        video::VideoSink sink(video, cv::Size(o.width, o.height), sink_options);
        std::vector<PoseClipFrame>& out = training ? truth.train : truth.sweep;
        for (std::size_t f = 0; f < frames.size(); ++f)
        {
            if (f % 25 == 0)
            {
                std::cerr << "\rpose clip: " << video.filename().string() << " frame " << f << "/"
                          << frames.size() << std::flush;
            }
            if (blender)
            {
                const auto& seq = scene.expression->frames;
                blender->pose(seq[static_cast<std::size_t>(expression_frame++) % seq.size()],
                              expression_pose);
                expression_pose.head_rotation = Eigen::Quaternionf::Identity();
                blender->apply(expression_pose, deformed);
            }
            const Eigen::Quaternionf q(mpeg4::head_rotation(frames[f].second * deg).cast<float>());
            const Eigen::Matrix3f r = q.toRotationMatrix();
            for (Eigen::Index v = 0; v < deformed.cols(); ++v)
            {
                const float w = scene.turn_weight[static_cast<std::size_t>(v)];
                const Eigen::Vector3f d = deformed.col(v) - scene.pivot;
                posed.positions.col(v) =
                    scene.pivot + (w >= 1.0f   ? r * d
                                   : w <= 0.0f ? d
                                               : Eigen::Quaternionf::Identity().slerp(w, q) * d);
            }
            renderer.update_positions(posed.positions);
            render::RenderBuffers buffers = renderer.render_buffers();
            cv::Mat frame = background.clone();
            buffers.color.copyTo(frame, buffers.triangle_id >= 0);
            sink.write(frame);

            PoseClipFrame truth_frame{frames[f].first, frames[f].second, {}};
            for (const auto& [name, loc] : scene.description.fdps)
            {
                const Eigen::Vector3f p = head::fdp_model_position(loc, posed).cast<float>();
                const Eigen::Vector3f px = camera.project(p, o.width, o.height);
                bool visible = false;
                const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
                if (x >= 0 && y >= 0 && x < o.width && y < o.height)
                {
                    const float d = buffers.depth.at<float>(y, x);
                    visible = std::isfinite(d) && px.z() <= d + 0.02f * box.sizes().y();
                }
                truth_frame.fdp_px[name] = Eigen::Vector3d(px.x(), px.y(), visible ? 1 : 0);
            }
            out.push_back(std::move(truth_frame));
        }
        sink.finish();
        std::cerr << "\rpose clip: " << video.filename().string() << " " << frames.size()
                  << " frames      \n";
    }

    nlohmann::json j = {{"format", "facedrive-pose-clip 1"},
                        {"head", truth.head},
                        {"width", truth.width},
                        {"height", truth.height},
                        {"frame_rate", truth.frame_rate},
                        {"seed", truth.seed},
                        {"background", o.background == ClipBackground::Cluttered ? "cluttered" : "plain"},
                        {"expression", o.expression ? o.expression->string() : ""},
                        {"rotation", "R = R_yaw(+Y) R_pitch(+X) R_roll(+Z) about FDP 7.1, face frame"}};
    for (const bool training : {true, false})
    {
        nlohmann::json frames = nlohmann::json::array();
        for (const PoseClipFrame& f : training ? truth.train : truth.sweep)
        {
            frames.push_back(frame_json(f));
        }
        j[training ? "train" : "sweep"] = {{"video", training ? "train.mp4" : "sweep.mp4"},
                                           {"frames", frames}};
    }
    write_file_atomically(out_dir / "truth.json", [&](std::ostream& s) { s << j.dump(1) << "\n"; });
    return truth;
}

PoseClipTruth read_pose_clip_truth(const std::filesystem::path& path)
{
    const nlohmann::json j = read_json_file(path, "pose clip truth");
    PoseClipTruth t;
    try
    {
        if (j.at("format") != "facedrive-pose-clip 1")
        {
            throw Error(path.string() + ": not a facedrive-pose-clip 1 file");
        }
        t.head = j.at("head").get<std::string>();
        t.width = j.at("width").get<int>();
        t.height = j.at("height").get<int>();
        t.frame_rate = j.at("frame_rate").get<double>();
        t.seed = j.at("seed").get<unsigned>();
        for (const bool training : {true, false})
        {
            for (const auto& f : j.at(training ? "train" : "sweep").at("frames"))
            {
                PoseClipFrame frame;
                frame.segment = f.at("segment").get<std::string>();
                frame.angles_deg =
                    Eigen::Vector3d(f.at("pitch_deg").get<double>(), f.at("yaw_deg").get<double>(),
                                    f.at("roll_deg").get<double>());
                for (const auto& [name, p] : f.at("fdp_px").items())
                {
                    frame.fdp_px[name] =
                        Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
                }
                (training ? t.train : t.sweep).push_back(std::move(frame));
            }
        }
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(path.string() + ": " + e.what());
    }
    return t;
}

} // namespace facedrive::pipeline
