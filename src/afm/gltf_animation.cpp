#include "afm/gltf_animation.hpp"

#include "afm/detail/gltf_builder.hpp"
#include "afm/gltf_io.hpp"
#include "core/error.hpp"
#include "head/gltf_accessors.hpp"

#include <cmath>

namespace facedrive::afm
{

namespace
{

constexpr const char* head_joint_name = "head_joint";
constexpr const char* left_eye_joint_name = "left_eye_joint";
constexpr const char* right_eye_joint_name = "right_eye_joint";

std::vector<double> to_doubles(const Eigen::Vector3f& v)
{
    return {v.x(), v.y(), v.z()};
}

// glTF quaternions are (x, y, z, w); keep w >= 0 so consecutive keys interpolate the short way.
void push_quaternion(std::vector<float>& out, Eigen::Quaternionf q)
{
    q.normalize();
    if (q.w() < 0.0f)
    {
        q.coeffs() = -q.coeffs();
    }
    out.insert(out.end(), {q.x(), q.y(), q.z(), q.w()});
}

int find_node(const tinygltf::Model& gltf, const std::string& name)
{
    for (std::size_t i = 0; i < gltf.nodes.size(); ++i)
    {
        if (gltf.nodes[i].name == name)
        {
            return static_cast<int>(i);
        }
    }
    return -1;
}

} // namespace

void write_animated_glb(const std::filesystem::path& path, const FaceModel& model,
                        const FaceAnimation& animation)
{
    validate_face_model(model, path.string());
    if (animation.poses.empty() || !(animation.frame_rate > 0.0))
    {
        throw Error(path.string() + ": an animation needs at least one frame and a positive frame rate");
    }
    const std::size_t targets = model.targets.size();
    for (const auto& pose : animation.poses)
    {
        if (pose.weights.size() != targets)
        {
            throw Error(path.string() + ": a pose has " + std::to_string(pose.weights.size()) +
                        " weights for " + std::to_string(targets) + " targets");
        }
    }
    detail::GltfBuilder builder;
    const int mesh_index = detail::add_face_model_mesh(builder, model);
    auto& gltf = builder.model();
    const auto v = model.neutral.positions.cols();

    // Joints: head at the pivot; eyes (when rigged) as its children at their centres.
    struct Joint
    {
        const char* name;
        Eigen::Vector3f world; // bind position
        const EyeRig* eye;
    };
    std::vector<Joint> joints = {{head_joint_name, model.head_pivot, nullptr}};
    if (!model.left_eye.vertices.empty())
    {
        joints.push_back({left_eye_joint_name, model.left_eye.centre, &model.left_eye});
    }
    if (!model.right_eye.vertices.empty())
    {
        joints.push_back({right_eye_joint_name, model.right_eye.centre, &model.right_eye});
    }
    std::vector<std::uint8_t> joint_of_vertex(static_cast<std::size_t>(v) * 4, 0);
    std::vector<float> weights_of_vertex(static_cast<std::size_t>(v) * 4, 0.0f);
    for (Eigen::Index i = 0; i < v; ++i)
    {
        weights_of_vertex[static_cast<std::size_t>(i) * 4] = 1.0f;
    }
    for (std::size_t j = 1; j < joints.size(); ++j)
    {
        for (const auto i : joints[j].eye->vertices)
        {
            joint_of_vertex[static_cast<std::size_t>(i) * 4] = static_cast<std::uint8_t>(j);
        }
    }
    auto& primitives = gltf.meshes[static_cast<std::size_t>(mesh_index)].primitives;
    const int joints_accessor = builder.add_u8_vec4_accessor(joint_of_vertex);
    const int weights_accessor = builder.add_float_accessor(
        weights_of_vertex.data(), static_cast<std::size_t>(v), 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
    for (auto& p : primitives)
    {
        p.attributes["JOINTS_0"] = joints_accessor;
        p.attributes["WEIGHTS_0"] = weights_accessor;
    }

    // Nodes: 0 the skinned mesh (a root without transform, as the spec asks), then the joints.
    tinygltf::Node mesh_node;
    mesh_node.name = "head";
    mesh_node.mesh = mesh_index;
    mesh_node.skin = 0;
    gltf.nodes.push_back(mesh_node);
    std::vector<float> inverse_bind;
    tinygltf::Skin skin;
    skin.name = "head_rig";
    for (std::size_t j = 0; j < joints.size(); ++j)
    {
        tinygltf::Node node;
        node.name = joints[j].name;
        const Eigen::Vector3f local =
            j == 0 ? joints[j].world : Eigen::Vector3f(joints[j].world - model.head_pivot);
        node.translation = to_doubles(local);
        gltf.nodes.push_back(node);
        skin.joints.push_back(static_cast<int>(gltf.nodes.size()) - 1);
        Eigen::Matrix4f ibm = Eigen::Matrix4f::Identity();
        ibm.block<3, 1>(0, 3) = -joints[j].world;
        inverse_bind.insert(inverse_bind.end(), ibm.data(), ibm.data() + 16);
    }
    for (std::size_t j = 1; j < joints.size(); ++j)
    {
        gltf.nodes[1].children.push_back(static_cast<int>(j) + 1);
    }
    skin.skeleton = 1;
    skin.inverseBindMatrices = builder.add_float_accessor(inverse_bind.data(), joints.size(), 16, false, 0);
    gltf.skins.push_back(skin);

    // Animation: shared keyframe times, one sampler per channel.
    const std::size_t frames = animation.poses.size();
    std::vector<float> times(frames);
    for (std::size_t k = 0; k < frames; ++k)
    {
        times[k] = static_cast<float>(static_cast<double>(k) / animation.frame_rate);
    }
    const int time_accessor = builder.add_float_accessor(times.data(), frames, 1, true, 0);
    tinygltf::Animation anim;
    anim.name = "fap";
    auto add_channel = [&](int node, const char* path_name, int output)
    {
        tinygltf::AnimationSampler sampler;
        sampler.input = time_accessor;
        sampler.output = output;
        sampler.interpolation = "LINEAR";
        anim.samplers.push_back(sampler);
        tinygltf::AnimationChannel channel;
        channel.sampler = static_cast<int>(anim.samplers.size()) - 1;
        channel.target_node = node;
        channel.target_path = path_name;
        anim.channels.push_back(channel);
    };
    const std::size_t named = model.named_targets.size(); // not animated: weight 0 in every keyframe
    if (targets + named > 0)
    {
        std::vector<float> weights;
        weights.reserve(frames * (targets + named));
        for (const auto& pose : animation.poses)
        {
            weights.insert(weights.end(), pose.weights.begin(), pose.weights.end());
            weights.insert(weights.end(), named, 0.0f);
        }
        add_channel(0, "weights", builder.add_float_accessor(weights.data(), weights.size(), 1, false, 0));
    }
    for (std::size_t j = 0; j < joints.size(); ++j)
    {
        std::vector<float> rotations;
        rotations.reserve(frames * 4);
        for (const auto& pose : animation.poses)
        {
            push_quaternion(rotations, j == 0                             ? pose.head_rotation
                                       : joints[j].eye == &model.left_eye ? pose.left_eye_rotation
                                                                          : pose.right_eye_rotation);
        }
        add_channel(static_cast<int>(j) + 1, "rotation",
                    builder.add_float_accessor(rotations.data(), frames, 4, false, 0));
    }
    gltf.animations.push_back(anim);

    tinygltf::Scene scene;
    scene.name = "facedrive animated AFM";
    scene.nodes = {0, 1};
    gltf.scenes.push_back(scene);
    gltf.defaultScene = 0;
    builder.write_glb(path);
}

AnimatedFaceModel read_animated_glb(const std::filesystem::path& path)
{
    const std::string what = path.string();
    const tinygltf::Model gltf = detail::load_glb(path);
    AnimatedFaceModel out{detail::parse_face_model(gltf, what), {}};
    if (gltf.animations.empty())
    {
        throw Error(what + ": the file has no animation");
    }
    const auto& anim = gltf.animations[0];
    const std::size_t targets = out.model.targets.size();
    const std::size_t stride = targets + out.model.named_targets.size(); // weights per keyframe
    std::vector<float> times;
    auto channel_output = [&](int node, const std::string& path_name, int components) -> std::vector<float>
    {
        for (const auto& channel : anim.channels)
        {
            if (channel.target_node == node && channel.target_path == path_name)
            {
                const auto& sampler = anim.samplers.at(static_cast<std::size_t>(channel.sampler));
                times = head::read_float_accessor(gltf, sampler.input, 1, what + " animation input");
                return head::read_float_accessor(gltf, sampler.output, components,
                                                 what + " animation output");
            }
        }
        return {};
    };
    const int mesh_node = find_node(gltf, "head");
    const auto weights = channel_output(mesh_node, "weights", 1);
    const auto head = channel_output(find_node(gltf, head_joint_name), "rotation", 4);
    const auto left = channel_output(find_node(gltf, left_eye_joint_name), "rotation", 4);
    const auto right = channel_output(find_node(gltf, right_eye_joint_name), "rotation", 4);
    const std::size_t frames = times.size();
    if (frames == 0 || (stride > 0 && weights.size() != frames * stride) || head.size() != frames * 4)
    {
        throw Error(what + ": the animation's channels do not match its " + std::to_string(frames) +
                    " keyframes");
    }
    // Keyframe times are floats: round the rate to 1/1000 fps.
    out.animation.frame_rate =
        frames > 1 ? std::round(static_cast<double>(frames - 1) / times.back() * 1000.0) / 1000.0 : 25.0;
    auto quaternion = [](const std::vector<float>& q, std::size_t k)
    {
        return q.empty() ? Eigen::Quaternionf::Identity()
                         : Eigen::Quaternionf(q[k * 4 + 3], q[k * 4], q[k * 4 + 1], q[k * 4 + 2]);
    };
    for (std::size_t k = 0; k < frames; ++k)
    {
        FramePose pose;
        pose.weights.assign(weights.begin() + static_cast<std::ptrdiff_t>(k * stride),
                            weights.begin() + static_cast<std::ptrdiff_t>(k * stride + targets));
        pose.head_rotation = quaternion(head, k);
        pose.left_eye_rotation = quaternion(left, k);
        pose.right_eye_rotation = quaternion(right, k);
        out.animation.poses.push_back(std::move(pose));
    }
    return out;
}

} // namespace facedrive::afm
