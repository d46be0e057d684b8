// Automatic FDP placement (auto_fdp.hpp). Steps: orientation search over the 24 axis-aligned rotations,
// frontal render and face box, a zoomed render of the face, dlib landmarks, lifting, parts from mesh part
// names (data/heads/mesh_part_keywords.json), then the FDP rules (data/heads/ibug68_to_fdp.json).
#include "annotate/auto_fdp.hpp"

#include "core/assets.hpp"
#include "core/error.hpp"
#include "core/json_file.hpp"
#include "detect/face_detector.hpp"
#include "detect/landmark_detector.hpp"
#include "head/mesh_geometry.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"
#include "render/surface_lift.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace facedrive::annotate
{

using render::Camera;
using render::MeshRenderer;
using render::RenderBuffers;
using render::RenderOptions;
using render::frame_face;
namespace
{

using nlohmann::json;

std::string lower(std::string s)
{
    for (auto& c : s)
    {
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return s;
}

// The 24 rotations taking a model axis to +Z (gaze) and another to +Y (up).
std::vector<Eigen::Matrix3d> axis_rotations()
{
    std::vector<Eigen::Matrix3d> out;
    const Eigen::Vector3d axes[6] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                     Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                     Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    for (const auto& forward : axes)
    {
        for (const auto& up : axes)
        {
            if (std::abs(forward.dot(up)) > 0.5)
            {
                continue;
            }
            Eigen::Matrix3d r;
            r.row(0) = up.cross(forward).transpose();
            r.row(1) = up.transpose();
            r.row(2) = forward.transpose();
            out.push_back(r);
        }
    }
    // Identity first, so that ties keep the file's own axes.
    std::stable_partition(out.begin(), out.end(), [](const Eigen::Matrix3d& r) { return r.isIdentity(); });
    return out;
}

head::Mesh in_face_frame(const head::Mesh& mesh, const Eigen::Matrix3d& rotation)
{
    head::Mesh out = mesh;
    head::transform_mesh(out, rotation.cast<float>(), Eigen::Vector3f::Zero());
    return out;
}

cv::Mat to_gray(const cv::Mat& bgr)
{
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    return gray;
}

// The camera moved parallel to its image plane and narrowed so that `box` fills `fill` of the image height.
Camera zoom_on(const Camera& camera, const cv::Rect& box, int width, int height, float fill)
{
    const auto ray = camera.pixel_ray(box.x + box.width * 0.5f, box.y + box.height * 0.5f, width, height);
    const Eigen::Vector3f view = (camera.target - camera.eye).normalized();
    const float distance = (camera.target - camera.eye).norm();
    const Eigen::Vector3f new_target = ray.pointAt(distance / ray.direction().dot(view));
    Camera out = camera;
    out.eye = camera.eye + (new_target - camera.target);
    out.target = new_target;
    const float scale = static_cast<float>(box.height) / static_cast<float>(height) / fill;
    out.fov_y_rad = 2.f * std::atan(std::tan(camera.fov_y_rad / 2.f) * scale);
    return out;
}

struct Lifted
{
    head::FdpLocation location;
    Eigen::Vector3d position; // face frame
};

struct Context
{
    const head::Mesh& face_mesh; // mesh in the face frame
    const RenderBuffers& buffers;
    const Camera& camera;
    const Eigen::Matrix2Xf& landmarks;
    const head::HeadDescription& description;
    double es = 1.0; // eye separation (eye centres), model units

    std::optional<Lifted> lift_image_point(const Eigen::Vector2f& pixel) const
    {
        const auto hit = lift_point(pixel, buffers, camera, face_mesh, 6);
        if (!hit)
        {
            return std::nullopt;
        }
        Lifted l;
        l.location.triangle = hit->triangle;
        l.location.barycentric = hit->barycentric;
        l.position = hit->position.cast<double>();
        return l;
    }

    Eigen::Vector2f image_mean(const json& ibug, const json* weights, const std::string& entry) const
    {
        Eigen::Vector2f p = Eigen::Vector2f::Zero();
        float total = 0;
        for (std::size_t i = 0; i < ibug.size(); ++i)
        {
            const int index = ibug[i].get<int>();
            if (index < 0 || index >= landmarks.cols())
            {
                throw Error("FDP rule " + entry + ": iBUG index " + std::to_string(index) + " is not 0..67");
            }
            const float w = weights != nullptr ? (*weights)[i].get<float>() : 1.f;
            p += w * landmarks.col(index);
            total += w;
        }
        return p / total;
    }

    std::vector<std::uint32_t> part(const std::string& name) const
    {
        return head::part_vertices(description, face_mesh, name);
    }

    Lifted vertex_point(std::uint32_t v) const
    {
        Lifted l;
        l.location.vertex = v;
        l.position = face_mesh.positions.col(v).cast<double>();
        return l;
    }
};

int axis_index(const std::string& axis, double& sign)
{
    if (axis.size() != 2 || (axis[0] != '+' && axis[0] != '-') || axis[1] < 'x' || axis[1] > 'z')
    {
        throw Error("FDP rule: axis must be one of +x -x +y -y +z -z, got '" + axis + "'");
    }
    sign = axis[0] == '+' ? 1.0 : -1.0;
    return axis[1] - 'x';
}

std::optional<Lifted> apply_rule(const Context& ctx, const json& rule, const std::string& entry,
                                 const std::map<std::string, Lifted>& done)
{
    const std::string kind = rule.value("kind", "");
    if (kind == "landmark")
    {
        const json& ibug = rule.at("ibug");
        const json* weights = rule.contains("weights") ? &rule.at("weights") : nullptr;
        return ctx.lift_image_point(ctx.image_mean(ibug, weights, entry));
    }
    if (kind == "surface_max_z")
    {
        // Along the image segment between two landmark means, the lifted point that stands out most.
        const Eigen::Vector2f a = ctx.image_mean(rule.at("from"), nullptr, entry);
        const Eigen::Vector2f b = ctx.image_mean(rule.at("to"), nullptr, entry);
        std::optional<Lifted> best;
        for (int i = 0; i <= 40; ++i)
        {
            const auto l = ctx.lift_image_point(a + (b - a) * (static_cast<float>(i) / 40.f));
            if (l && (!best || l->position.z() > best->position.z()))
            {
                best = l;
            }
        }
        return best;
    }
    if (kind == "part_extreme" || kind == "region_extreme")
    {
        const auto vertices = ctx.part(rule.value("part", "skin"));
        if (vertices.empty())
        {
            return std::nullopt;
        }
        double sign = 1;
        const int axis = axis_index(rule.at("axis").get<std::string>(), sign);
        // Optional box relative to a reference (an iBUG landmark lifted, or an FDP already placed), in ES.
        Eigen::Vector3d ref = Eigen::Vector3d::Zero();
        bool have_ref = false;
        if (rule.contains("ref_ibug"))
        {
            const auto l = ctx.lift_image_point(ctx.image_mean(rule.at("ref_ibug"), nullptr, entry));
            if (!l)
            {
                return std::nullopt;
            }
            ref = l->position;
            have_ref = true;
        }
        else if (rule.contains("ref_fdp"))
        {
            const auto it = done.find(rule.at("ref_fdp").get<std::string>());
            if (it == done.end())
            {
                return std::nullopt;
            }
            ref = it->second.position;
            have_ref = true;
        }
        if (kind == "part_extreme" && !have_ref)
        {
            // Front region of the part near its midline (the incisors of a tooth row, the tip of a tongue).
            const auto box = head::bounds(ctx.face_mesh, vertices);
            ref = box.center().cast<double>();
            ref.z() = box.max().z();
        }
        const char* names[3] = {"x", "y", "z"};
        double lo[3], hi[3];
        for (int k = 0; k < 3; ++k)
        {
            lo[k] = -1e30;
            hi[k] = 1e30;
            if (rule.contains(names[k]))
            {
                lo[k] = ref[k] + rule.at(names[k])[0].get<double>() * ctx.es;
                hi[k] = ref[k] + rule.at(names[k])[1].get<double>() * ctx.es;
            }
        }
        std::optional<std::uint32_t> best;
        double best_value = -1e30;
        for (const auto v : vertices)
        {
            const Eigen::Vector3d p = ctx.face_mesh.positions.col(v).cast<double>();
            if (p.x() < lo[0] || p.x() > hi[0] || p.y() < lo[1] || p.y() > hi[1] || p.z() < lo[2] ||
                p.z() > hi[2])
            {
                continue;
            }
            if (sign * p[axis] > best_value)
            {
                best_value = sign * p[axis];
                best = v;
            }
        }
        if (!best)
        {
            return std::nullopt;
        }
        return ctx.vertex_point(*best);
    }
    throw Error("FDP rule " + entry + ": unknown kind '" + kind +
                "' (expected landmark, surface_max_z, part_extreme, region_extreme)");
}

std::string describe(const json& rule)
{
    std::ostringstream s;
    const std::string kind = rule.value("kind", "");
    if (kind == "landmark")
    {
        s << "ibug";
        for (const auto& i : rule.at("ibug"))
        {
            s << ' ' << i.get<int>();
        }
    }
    else if (kind == "surface_max_z")
    {
        s << "most prominent point between ibug " << rule.at("from").dump() << " and "
          << rule.at("to").dump();
    }
    else
    {
        s << rule.value("axis", "") << " extreme of " << rule.value("part", "skin");
    }
    if (rule.contains("note"))
    {
        s << " (" << rule.at("note").get<std::string>() << ")";
    }
    return s.str();
}

// Assign mesh parts to the canonical anatomical parts by their names (data/heads/mesh_part_keywords.json).
void assign_parts(head::HeadDescription& d, const head::Mesh& face_mesh,
                  const std::filesystem::path& keywords_file, double mouth_y)
{
    const json keys = read_json_file(keywords_file, "feature point keywords");
    auto matches = [&](const head::MeshPart& part, const char* key)
    {
        const std::string name = lower(part.name + " " + part.material);
        for (const auto& word : keys.at(key))
        {
            if (name.find(word.get<std::string>()) != std::string::npos)
            {
                return true;
            }
        }
        return false;
    };
    for (const auto& part : face_mesh.parts)
    {
        const auto box = head::bounds(face_mesh, part.vertices);
        if (matches(part, "hidden"))
        {
            d.hidden_mesh_parts.push_back(part.name);
        }
        else if (matches(part, "eyelashes"))
        {
            d.parts["eyelashes"].mesh_parts.push_back(part.name);
        }
        else if (matches(part, "eyeball"))
        {
            d.parts[box.center().x() > 0.f ? "left_eyeball" : "right_eyeball"].mesh_parts.push_back(
                part.name);
        }
        else if (matches(part, "teeth"))
        {
            // Upper and lower rows: connected components above / below the lip line.
            for (const auto& component : head::connected_components(face_mesh, part.triangles))
            {
                const auto cbox = head::bounds(face_mesh, component);
                auto& spec = d.parts[cbox.center().y() > mouth_y ? "upper_teeth" : "lower_teeth"];
                spec.vertices.insert(spec.vertices.end(), component.begin(), component.end());
                spec.note = "components of mesh part '" + part.name + "' above/below the lip line";
            }
        }
        else if (matches(part, "tongue"))
        {
            // A part that also holds the gums: the tongue is its largest connected component; when gums and
            // tongue are one piece, what lies above the lip line (the upper gums) stays with the skull.
            const auto components = head::connected_components(face_mesh, part.triangles);
            if (matches(part, "gums") && components.size() > 1)
            {
                auto& spec = d.parts["tongue"];
                spec.vertices = components.front();
                spec.note = "largest connected component of mesh part '" + part.name + "'";
            }
            else if (matches(part, "gums"))
            {
                auto& tongue = d.parts["tongue"];
                auto& upper = d.parts["upper_teeth"];
                for (const auto v : part.vertices)
                {
                    (face_mesh.positions(1, v) > mouth_y ? upper : tongue).vertices.push_back(v);
                }
                tongue.note =
                    "vertices of mesh part '" + part.name + "' below the lip line (above: upper gums)";
            }
            else
            {
                d.parts["tongue"].mesh_parts.push_back(part.name);
            }
        }
        else if (!matches(part, "not_skin"))
        {
            d.parts["skin"].mesh_parts.push_back(part.name);
        }
    }
    for (auto& [name, spec] : d.parts)
    {
        std::sort(spec.vertices.begin(), spec.vertices.end());
        spec.vertices.erase(std::unique(spec.vertices.begin(), spec.vertices.end()), spec.vertices.end());
    }
}

// Faces in the whole view, each confirmed by re-detecting it in a view zoomed on its box with ever stricter
// neighbour counts. Returns the zoomed camera of the strongest face and its strength (0: none).
std::pair<Camera, int> confirmed_face(MeshRenderer& renderer, const Camera& whole, int size_px,
                                      const detect::FaceDetector& face_detector)
{
    renderer.set_camera(whole);
    const auto boxes = face_detector.detect(to_gray(renderer.render()));
    std::pair<Camera, int> best{whole, 0};
    for (std::size_t i = 0; i < boxes.size() && i < 4; ++i)
    {
        const Camera zoomed = zoom_on(whole, boxes[i], size_px, size_px, 0.6f);
        renderer.set_camera(zoomed);
        const cv::Mat gray = to_gray(renderer.render());
        int strength = 0;
        for (const int neighbours : {2, 5, 10, 20, 40})
        {
            detect::FaceDetectOptions o;
            o.min_neighbors = neighbours;
            o.min_face_px = size_px / 4;
            const auto again = face_detector.detect(gray, o);
            const bool centred =
                !again.empty() &&
                std::abs(again.front().x + again.front().width / 2 - size_px / 2) < size_px / 5 &&
                std::abs(again.front().y + again.front().height / 2 - size_px / 2) < size_px / 5;
            if (!centred)
            {
                break;
            }
            ++strength;
        }
        if (strength > best.second)
        {
            best = {zoomed, strength};
        }
    }
    return best;
}

struct FrontalView
{
    Camera camera;
    RenderBuffers buffers;
    Eigen::Matrix2Xf landmarks_px;
};

// Renders the face-frame mesh frontally, finds the face, re-renders zoomed on it and finds the landmarks.
std::optional<FrontalView> frontal_landmarks(const head::Mesh& face_mesh, bool textured, int size_px,
                                             const std::vector<std::string>& hidden,
                                             const detect::FaceDetector& face_detector,
                                             const detect::LandmarkDetector& landmark_detector)
{
    RenderOptions ro;
    ro.width = ro.height = size_px;
    ro.supersample = 2;
    ro.use_texture = textured;
    ro.hidden_parts = hidden;
    MeshRenderer renderer(ro);
    renderer.set_mesh(face_mesh);
    const Camera whole = frame_face(head::bounds(face_mesh.positions), ro.width, ro.height, 0.95f);
    const auto [zoomed, strength] = confirmed_face(renderer, whole, size_px, face_detector);
    if (strength == 0)
    {
        return std::nullopt;
    }
    FrontalView view;
    view.camera = zoomed;
    renderer.set_camera(view.camera);
    view.buffers = renderer.render_buffers();
    const cv::Mat gray = to_gray(view.buffers.color);
    const auto faces = face_detector.detect(gray);
    if (faces.empty())
    {
        return std::nullopt;
    }
    view.landmarks_px = landmark_detector.landmarks(gray, faces.front());
    return view;
}

double snap_unit(double metres_per_unit, std::string& how)
{
    for (const double unit : {1.0, 0.1, 0.01, 0.001})
    {
        if (std::abs(metres_per_unit / unit - 1.0) < 0.25)
        {
            how = "eye separation suggests " + std::to_string(metres_per_unit) + " m/unit; snapped to " +
                  std::to_string(unit);
            return unit;
        }
    }
    how = "from the eye separation (63 mm between eye centres)";
    return metres_per_unit;
}

} // namespace

std::filesystem::path default_fdp_rules_path()
{
    return data_path("heads/ibug68_to_fdp.json");
}

AutoFdpResult auto_fdp(const head::Mesh& input_mesh, const std::filesystem::path& mesh_path,
                       const AutoFdpOptions& options)
{
    const json rules = read_json_file(options.rules, "feature point rules");
    head::Mesh mesh = input_mesh;
    if (!options.texture.empty())
    {
        mesh.diffuse_texture = options.texture;
        mesh.embedded_texture.clear();
    }
    AutoFdpResult result;
    head::HeadDescription& d = result.description;
    d.mesh = mesh_path;
    d.texture = options.texture;
    d.name = mesh_path.stem().string();

    // Overlay shells are hidden while searching (their names alone decide that).
    head::HeadDescription names_only;
    assign_parts(names_only, mesh, options.rules.parent_path() / "mesh_part_keywords.json", 0.0);

    const detect::FaceDetector face_detector;
    report_progress(options.progress, "orientation", 0, 24);
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    if (options.frame)
    {
        rotation = options.frame->rotation;
        result.orientation_evidence = "given";
    }
    else
    {
        RenderOptions small;
        small.width = small.height = 360;
        small.supersample = 1;
        small.use_texture = false;
        small.hidden_parts = names_only.hidden_mesh_parts;
        MeshRenderer renderer(small);
        int best_strength = 0;
        int index = 0;
        for (const auto& r : axis_rotations())
        {
            const head::Mesh candidate = in_face_frame(mesh, r);
            renderer.set_mesh(candidate);
            const auto [zoomed, strength] = confirmed_face(
                renderer, frame_face(head::bounds(candidate.positions), small.width, small.height, 0.95f),
                small.width, face_detector);
            if (strength > best_strength)
            {
                best_strength = strength;
                rotation = r;
            }
            report_progress(options.progress, "orientation", static_cast<std::size_t>(++index), 24);
        }
        if (best_strength == 0)
        {
            throw Error("auto FDP: no face found in any of the 24 axis-aligned views of " +
                        mesh_path.string());
        }
        std::ostringstream s;
        s << "strongest Viola-Jones face (re-detected zoomed in at " << best_strength
          << " of 5 neighbour levels) "
          << "among the 24 axis-aligned views; gaze = model " << rotation.row(2) << ", up = model "
          << rotation.row(1);
        result.orientation_evidence = s.str();
    }
    d.frame.rotation = rotation;

    // Frontal render of the whole mesh, face box, then a render zoomed on the face for the landmarks.
    report_progress(options.progress, "landmarks", 0, 3);
    const detect::LandmarkDetector landmark_detector;
    const head::Mesh face_mesh_plain = in_face_frame(mesh, rotation);
    const bool has_texture =
        mesh.uvs.cols() > 0 && (!mesh.diffuse_texture.empty() || !mesh.embedded_texture.empty());
    auto find_landmarks = [&](bool textured, bool flip_v) -> std::optional<FrontalView>
    {
        head::Mesh m = face_mesh_plain;
        if (flip_v)
        {
            m.uvs.row(1) = (1.f - m.uvs.row(1).array()).matrix();
        }
        return frontal_landmarks(m, textured, options.render_size_px, names_only.hidden_mesh_parts,
                                 face_detector, landmark_detector);
    };
    std::optional<FrontalView> view;
    bool flip_v = options.texture_flip_v.value_or(false);
    if (has_texture && !options.texture_flip_v)
    {
        // Which way the texture's v runs: the textured rendering whose landmarks agree with the shaded one.
        const auto shaded = find_landmarks(false, false);
        auto straight = find_landmarks(true, false);
        report_progress(options.progress, "landmarks", 1, 3);
        auto flipped = find_landmarks(true, true);
        auto disagreement = [&](const std::optional<FrontalView>& v)
        {
            return v && shaded ? (v->landmarks_px - shaded->landmarks_px).colwise().norm().mean()
                               : (v ? 1e6f : 1e9f);
        };
        const float d_straight = disagreement(straight), d_flipped = disagreement(flipped);
        flip_v = d_flipped < d_straight;
        view = flip_v ? std::move(flipped) : std::move(straight);
        std::ostringstream s;
        s << "; texture v " << (flip_v ? "flipped" : "as stored") << " (landmarks " << d_straight
          << " px from the "
          << "shaded rendering's as stored, " << d_flipped << " px flipped)";
        result.orientation_evidence += s.str();
    }
    else
    {
        view = find_landmarks(has_texture, flip_v);
    }
    if (!view)
    {
        throw Error("auto FDP: no face found in the frontal rendering of " + mesh_path.string() + " (" +
                    result.orientation_evidence + ")");
    }
    d.texture_flip_v = flip_v;
    head::Mesh face_mesh = face_mesh_plain;
    const RenderBuffers& buffers = view->buffers;
    const Camera& camera = view->camera;
    result.frontal_bgr = buffers.color;
    result.landmarks_px = view->landmarks_px;
    report_progress(options.progress, "landmarks", 3, 3);

    // Landmark vertices (for comparison with annotated meshes).
    const auto hits = lift_points(result.landmarks_px, buffers, camera, face_mesh, 6);
    for (const auto& hit : hits)
    {
        result.landmark_vertices.push_back(hit ? std::optional<std::uint32_t>(hit->nearest_vertex)
                                               : std::nullopt);
    }

    Context ctx{face_mesh, buffers, camera, result.landmarks_px, d, 1.0};
    auto eye_centre = [&](int first_index)
    {
        Eigen::Vector2f p = Eigen::Vector2f::Zero();
        for (int i = 0; i < 6; ++i)
        {
            p += result.landmarks_px.col(first_index + i);
        }
        return ctx.lift_image_point(p / 6.f);
    };
    const auto right_eye = eye_centre(36), left_eye = eye_centre(42);
    if (!right_eye || !left_eye)
    {
        throw Error("auto FDP: the eye landmarks of " + mesh_path.string() + " do not land on the mesh");
    }
    ctx.es = (left_eye->position - right_eye->position).norm();
    std::string unit_note;
    d.frame.metres_per_unit =
        options.metres_per_unit ? *options.metres_per_unit : snap_unit(0.063 / ctx.es, unit_note);
    if (const auto mouth = ctx.lift_image_point(ctx.image_mean(json::array({62, 66}), nullptr, "mouth")))
    {
        assign_parts(d, face_mesh, options.rules.parent_path() / "mesh_part_keywords.json",
                     mouth->position.y());
    }
    std::ostringstream note;
    note << "automatic (facedrive fdp): " << result.orientation_evidence << "; unit "
         << (unit_note.empty() ? "given" : unit_note)
         << ". Edit any point by hand and set its method to \"manual\".";
    d.note = note.str();

    std::map<std::string, Lifted> done;
    const json& list = rules.at("fdps");
    std::size_t n = 0;
    for (const auto& rule : list)
    {
        const std::string name = rule.at("fdp").get<std::string>();
        std::optional<Lifted> got = apply_rule(ctx, rule, name, done);
        const json* used = &rule;
        if (!got && rule.contains("fallback"))
        {
            used = &rule.at("fallback");
            got = apply_rule(ctx, *used, name, done);
        }
        const std::string kind = used->value("kind", "");
        if (got)
        {
            got->location.method =
                kind == "landmark"
                    ? (used->at("ibug").size() == 1 ? "landmark" : "derived")
                    : (kind == "surface_max_z" ? "geometry" : (kind == "part_extreme" ? "part" : "geometry"));
            got->location.note = describe(*used) + (used != &rule ? " [fallback]" : "");
            d.fdps[name] = got->location;
            done[name] = *got;
            result.report.push_back(name + ": " + got->location.method + ", " + got->location.note);
        }
        else
        {
            result.report.push_back(name + ": not placed (" + describe(rule) +
                                    " found nothing on this mesh)");
        }
        report_progress(options.progress, "feature points", ++n, list.size());
    }
    return result;
}

} // namespace facedrive::annotate
