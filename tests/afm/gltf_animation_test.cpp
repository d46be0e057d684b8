#include "afm/detail/gltf_builder.hpp"
#include "afm/gltf_animation.hpp"
#include "afm/gltf_io.hpp"
#include "afm/gltf_validator.hpp"
#include "afm/synthetic.hpp"
#include "head/gltf_accessors.hpp"
#include "temp_file.hpp"

#include <Eigen/Geometry>
#include <functional>
#include <gtest/gtest.h>
#include <set>

namespace facedrive::afm
{
namespace
{

// A short performance: jaw and lip FAPs ramping, head and eyes turning.
FaceAnimation performance(const FaceModel& model, FapBlender& blender)
{
    FaceAnimation animation;
    animation.frame_rate = 25.0;
    for (int k = 0; k < 12; ++k)
    {
        mpeg4::FapFrame frame;
        frame.frame_number = k;
        frame.set(mpeg4::FapId{3}, 40.0 * k);
        frame.set(mpeg4::FapId{53}, -20.0 * k);
        frame.set(mpeg4::FapId{48}, 2000.0 * k);  // head pitch
        frame.set(mpeg4::FapId{49}, -1500.0 * k); // head yaw
        frame.set(mpeg4::FapId{23}, 3000.0 * k);  // left eye yaw
        frame.set(mpeg4::FapId{26}, -1000.0 * k); // right eye pitch
        animation.poses.push_back(blender.pose(frame));
    }
    (void)model;
    return animation;
}

TEST(AfmGltfAnimation, ReloadsWithTheSameFrameByFrameGeometry)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    const FaceAnimation animation = performance(model, blender);
    const auto path = temp_file("animated.glb");
    write_animated_glb(path, model, animation);

    const AnimatedFaceModel back = read_animated_glb(path);
    EXPECT_DOUBLE_EQ(back.animation.frame_rate, 25.0);
    ASSERT_EQ(back.animation.poses.size(), animation.poses.size());
    FapBlender reloaded(back.model);
    Eigen::Matrix3Xf expected;
    Eigen::Matrix3Xf actual;
    for (std::size_t k = 0; k < animation.poses.size(); ++k)
    {
        blender.apply(animation.poses[k], expected);
        reloaded.apply(back.animation.poses[k], actual);
        EXPECT_LE((expected - actual).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << k;
    }
    // Still a plain AFM for read_face_model_glb.
    EXPECT_EQ(read_face_model_glb(path).targets.size(), model.targets.size());
}

// What a glTF viewer computes at keyframe k, straight from the spec: morph the base positions with the
// animated weights, then skin with joint matrix = global(joint) * inverseBind.
Eigen::Matrix3Xf evaluate_like_a_viewer(const tinygltf::Model& gltf, std::size_t k)
{
    const auto& primitive = gltf.meshes[0].primitives[0];
    const auto base = head::read_float_accessor(gltf, primitive.attributes.at("POSITION"), 3, "test");
    Eigen::Matrix3Xf positions =
        Eigen::Map<const Eigen::Matrix3Xf>(base.data(), 3, static_cast<Eigen::Index>(base.size() / 3));
    const auto& anim = gltf.animations[0];
    std::vector<Eigen::Quaternionf> rotation(gltf.nodes.size(), Eigen::Quaternionf::Identity());
    for (const auto& channel : anim.channels)
    {
        const auto& sampler = anim.samplers[static_cast<std::size_t>(channel.sampler)];
        if (channel.target_path == "weights")
        {
            const auto w = head::read_float_accessor(gltf, sampler.output, 1, "test");
            const std::size_t n = primitive.targets.size();
            for (std::size_t t = 0; t < n; ++t)
            {
                const auto d =
                    head::read_float_accessor(gltf, primitive.targets[t].at("POSITION"), 3, "test");
                positions += w[k * n + t] * Eigen::Map<const Eigen::Matrix3Xf>(d.data(), 3, positions.cols());
            }
        }
        else
        {
            const auto q = head::read_float_accessor(gltf, sampler.output, 4, "test");
            rotation[static_cast<std::size_t>(channel.target_node)] =
                Eigen::Quaternionf(q[k * 4 + 3], q[k * 4], q[k * 4 + 1], q[k * 4 + 2]);
        }
    }
    // Global transforms: joints only (the skinned mesh node's own transform is ignored by the spec).
    std::vector<Eigen::Affine3f> global(gltf.nodes.size(), Eigen::Affine3f::Identity());
    std::function<void(int, const Eigen::Affine3f&)> walk = [&](int node, const Eigen::Affine3f& parent)
    {
        const auto& n = gltf.nodes[static_cast<std::size_t>(node)];
        Eigen::Affine3f local = Eigen::Affine3f::Identity();
        if (n.translation.size() == 3)
        {
            local.translate(Eigen::Vector3f(static_cast<float>(n.translation[0]),
                                            static_cast<float>(n.translation[1]),
                                            static_cast<float>(n.translation[2])));
        }
        local.rotate(rotation[static_cast<std::size_t>(node)]);
        global[static_cast<std::size_t>(node)] = parent * local;
        for (const int child : n.children)
        {
            walk(child, global[static_cast<std::size_t>(node)]);
        }
    };
    for (const int root : gltf.scenes[0].nodes)
    {
        walk(root, Eigen::Affine3f::Identity());
    }
    const auto& skin = gltf.skins[0];
    const auto ibm = head::read_float_accessor(gltf, skin.inverseBindMatrices, 16, "test");
    const auto joints = head::read_float_accessor(gltf, primitive.attributes.at("JOINTS_0"), 4, "test");
    for (Eigen::Index i = 0; i < positions.cols(); ++i)
    {
        const auto j =
            static_cast<std::size_t>(joints[static_cast<std::size_t>(i) * 4]); // weight 1 on joint 0 slot
        const Eigen::Matrix4f inverse_bind = Eigen::Map<const Eigen::Matrix4f>(ibm.data() + 16 * j);
        const Eigen::Matrix4f m = global[static_cast<std::size_t>(skin.joints[j])].matrix() * inverse_bind;
        positions.col(i) = (m * positions.col(i).homogeneous()).head<3>();
    }
    return positions;
}

TEST(AfmGltfAnimation, ViewerSemanticsReproduceThePlayer)
{
    const FaceModel model = make_synthetic_face_model();
    FapBlender blender(model);
    const FaceAnimation animation = performance(model, blender);
    const auto path = temp_file("animated_viewer.glb");
    write_animated_glb(path, model, animation);
    const tinygltf::Model gltf = detail::load_glb(path);
    Eigen::Matrix3Xf expected;
    for (const std::size_t k : {std::size_t{0}, std::size_t{5}, std::size_t{11}})
    {
        blender.apply(animation.poses[k], expected);
        EXPECT_LE((evaluate_like_a_viewer(gltf, k) - expected).cwiseAbs().maxCoeff(), 1e-5f) << "frame " << k;
    }
}

} // namespace
} // namespace facedrive::afm

namespace facedrive::afm
{
namespace
{

// The synthetic head without a diffuse texture, its eye triangles split into an "eyes" part that maps into
// an eye texture (the synthetic texture's PNG bytes stand in for render's procedural one).
FaceModel model_with_eye_texture()
{
    SyntheticModelOptions options;
    options.with_texture = false;
    FaceModel model = make_synthetic_face_model(options);
    model.eye_texture = make_synthetic_face_model().neutral.embedded_texture;
    auto& mesh = model.neutral;
    std::vector<bool> eye(static_cast<std::size_t>(mesh.positions.cols()), false);
    for (const auto* rig : {&model.left_eye, &model.right_eye})
    {
        for (const auto v : rig->vertices)
        {
            eye[v] = true;
        }
    }
    // Every triangle touching an eye vertex is an eye triangle, and its vertices join that side's rig.
    head::MeshPart skin{"skin", {}, {}}, eyes{"eyes", {}, {}};
    std::set<std::uint32_t> skin_vertices, eye_vertices;
    for (std::uint32_t t = 0; t < static_cast<std::uint32_t>(mesh.triangles.cols()); ++t)
    {
        const bool any_eye =
            eye[mesh.triangles(0, t)] || eye[mesh.triangles(1, t)] || eye[mesh.triangles(2, t)];
        (any_eye ? eyes : skin).triangles.push_back(t);
        for (int c = 0; c < 3; ++c)
        {
            (any_eye ? eye_vertices : skin_vertices).insert(mesh.triangles(c, t));
        }
    }
    model.left_eye.vertices.clear();
    model.right_eye.vertices.clear();
    for (const auto v : eye_vertices)
    {
        (mesh.positions(0, v) > 0 ? model.left_eye : model.right_eye).vertices.push_back(v);
        skin_vertices.erase(v);
    }
    skin.vertices.assign(skin_vertices.begin(), skin_vertices.end());
    eyes.vertices.assign(eye_vertices.begin(), eye_vertices.end());
    mesh.parts = {skin, eyes};
    return model;
}

TEST(AfmGltfAnimation, EyeTextureRoundTripsAndOnlyTheEyesUseIt)
{
    const FaceModel model = model_with_eye_texture();
    ASSERT_FALSE(model.eye_texture.empty());
    ASSERT_FALSE(model.neutral.parts[1].triangles.empty());
    const auto path = temp_file("eye_texture.afm.glb");
    write_face_model_glb(path, model);
    const FaceModel back = read_face_model_glb(path);
    EXPECT_EQ(back.eye_texture, model.eye_texture);
    EXPECT_TRUE(back.neutral.embedded_texture.empty()) << "the eye texture is not the diffuse texture";
    const tinygltf::Model gltf = detail::load_glb(path);
    ASSERT_EQ(gltf.meshes[0].primitives.size(), 2u);
    const auto texture_of = [&](std::size_t p)
    {
        return gltf.materials[static_cast<std::size_t>(gltf.meshes[0].primitives[p].material)]
            .pbrMetallicRoughness.baseColorTexture.index;
    };
    EXPECT_LT(texture_of(0), 0) << "skin keeps its colour";
    EXPECT_GE(texture_of(1), 0) << "the eyes use the eye texture";
}

// The plain synthetic head and the one whose eyes have their own texture and material.
TEST(AfmGltfAnimation, PassesKhronosValidator)
{
    if (!test::gltf_validator_available())
    {
        GTEST_SKIP() << "node or tools/node_modules/gltf-validator not installed";
    }
    for (const bool eye_texture : {false, true})
    {
        const FaceModel model = eye_texture ? model_with_eye_texture() : make_synthetic_face_model();
        FapBlender blender(model);
        const auto path = temp_file(eye_texture ? "animated_eyes_validate.glb" : "animated_validate.glb");
        write_animated_glb(path, model, performance(model, blender));
        std::string report;
        EXPECT_EQ(test::run_gltf_validator(path, report), 0) << report;
        EXPECT_EQ(read_animated_glb(path).model.eye_texture, model.eye_texture);
    }
}

} // namespace
} // namespace facedrive::afm
