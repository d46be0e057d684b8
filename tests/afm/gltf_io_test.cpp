#include "afm/gltf_io.hpp"
#include "afm/gltf_validator.hpp"
#include "afm/synthetic.hpp"
#include "core/error.hpp"
#include "temp_file.hpp"

#include <fstream>
#include <gtest/gtest.h>

namespace facedrive::afm
{
namespace
{

void expect_same_model(const FaceModel& a, const FaceModel& b)
{
    EXPECT_EQ(a.neutral.positions, b.neutral.positions);
    EXPECT_EQ(a.neutral.normals, b.neutral.normals);
    ASSERT_EQ(a.neutral.uvs.cols(), b.neutral.uvs.cols());
    // v is flipped to glTF's top-left origin and back: exact within half an ulp of 1.
    if (a.neutral.uvs.cols() > 0)
    {
        EXPECT_LE((a.neutral.uvs - b.neutral.uvs).cwiseAbs().maxCoeff(), 1e-7f);
    }
    EXPECT_EQ(a.neutral.triangles, b.neutral.triangles);
    ASSERT_EQ(a.neutral.parts.size(), b.neutral.parts.size());
    for (std::size_t i = 0; i < a.neutral.parts.size(); ++i)
    {
        EXPECT_EQ(a.neutral.parts[i].name, b.neutral.parts[i].name);
        EXPECT_EQ(a.neutral.parts[i].triangles, b.neutral.parts[i].triangles);
        EXPECT_EQ(a.neutral.parts[i].vertices, b.neutral.parts[i].vertices);
        EXPECT_EQ(a.neutral.parts[i].material, b.neutral.parts[i].material);
        EXPECT_EQ(a.neutral.parts[i].diffuse_color, b.neutral.parts[i].diffuse_color);
    }
    ASSERT_EQ(a.targets.size(), b.targets.size());
    for (std::size_t i = 0; i < a.targets.size(); ++i)
    {
        EXPECT_EQ(a.targets[i].fap, b.targets[i].fap);
        EXPECT_EQ(a.targets[i].name, b.targets[i].name);
        EXPECT_EQ(a.targets[i].reference_value, b.targets[i].reference_value);
        EXPECT_EQ(a.targets[i].position_deltas, b.targets[i].position_deltas);
        EXPECT_EQ(a.targets[i].normal_deltas, b.targets[i].normal_deltas);
    }
    EXPECT_EQ(a.fapu, b.fapu);
    EXPECT_EQ(a.fdp_positions, b.fdp_positions);
    EXPECT_EQ(a.head_pivot, b.head_pivot);
    ASSERT_EQ(a.visemes.size(), b.visemes.size());
    for (std::size_t i = 0; i < a.visemes.size(); ++i)
    {
        EXPECT_EQ(a.visemes[i].index, b.visemes[i].index);
        EXPECT_EQ(a.visemes[i].name, b.visemes[i].name);
        EXPECT_EQ(a.visemes[i].fap_values, b.visemes[i].fap_values);
    }
    ASSERT_EQ(a.expressions.size(), b.expressions.size());
    for (std::size_t i = 0; i < a.expressions.size(); ++i)
    {
        EXPECT_EQ(a.expressions[i].fap_values, b.expressions[i].fap_values);
    }
    EXPECT_EQ(a.left_eye.vertices, b.left_eye.vertices);
    EXPECT_EQ(a.left_eye.centre, b.left_eye.centre);
    EXPECT_EQ(a.right_eye.vertices, b.right_eye.vertices);
    EXPECT_EQ(a.hidden_parts, b.hidden_parts);
    EXPECT_EQ(a.strand_parts, b.strand_parts);
    EXPECT_EQ(a.neutral.embedded_texture, b.neutral.embedded_texture);
}

TEST(AfmGltf, RoundTripIsIdentical)
{
    const FaceModel model = make_synthetic_face_model();
    const auto path = temp_file("round_trip.afm.glb");
    write_face_model_glb(path, model);
    const FaceModel back = read_face_model_glb(path);
    expect_same_model(model, back);
}

TEST(AfmGltf, RoundTripWithoutNormalsOrTexture)
{
    SyntheticModelOptions options;
    options.with_texture = false;
    options.with_normal_deltas = false;
    options.faps = {3};
    FaceModel model = make_synthetic_face_model(options);
    model.neutral.normals.resize(3, 0);
    model.neutral.uvs.resize(2, 0);
    model.visemes.clear();
    model.expressions.clear();
    const auto path = temp_file("bare.afm.glb");
    write_face_model_glb(path, model);
    expect_same_model(model, read_face_model_glb(path));
}

TEST(AfmGltf, DenseAndEmptyTargetsRoundTrip)
{
    SyntheticModelOptions options;
    options.faps = {3, 4};
    options.bump_radius = 3.0f; // every vertex moves: dense accessor
    FaceModel model = make_synthetic_face_model(options);
    model.targets[1].position_deltas.setZero(); // nothing moves: accessor without data
    model.targets[1].normal_deltas.setZero();
    const auto path = temp_file("dense.afm.glb");
    write_face_model_glb(path, model);
    expect_same_model(model, read_face_model_glb(path));
}

// Two parts that partition the triangles become two primitives; their order is not the triangle order.
FaceModel two_part_model()
{
    FaceModel model = make_synthetic_face_model();
    head::MeshPart odd{"odd", {}, {}, "teeth", Eigen::Vector3f(0.9f, 0.9f, 0.85f)};
    head::MeshPart even{"even", {}, {}, "skin", Eigen::Vector3f(0.8f, 0.6f, 0.5f)};
    for (std::uint32_t t = 0; t < model.neutral.triangle_count(); ++t)
    {
        (t % 2 ? odd : even).triangles.push_back(t);
    }
    odd.vertices = {1, 2, 3};
    model.neutral.parts = {odd, even};
    model.hidden_parts = {"odd"};
    model.strand_parts = {"even"};
    return model;
}

TEST(AfmGltf, PartsBecomePrimitivesAndRoundTrip)
{
    const FaceModel model = two_part_model();
    const auto path = temp_file("parts.afm.glb");
    write_face_model_glb(path, model);
    expect_same_model(model, read_face_model_glb(path));
}

TEST(AfmGltf, PassesKhronosValidator)
{
    if (!test::gltf_validator_available())
    {
        GTEST_SKIP() << "node or tools/node_modules/gltf-validator not installed";
    }
    const auto path = temp_file("validate.afm.glb");
    write_face_model_glb(path, two_part_model());
    std::string report;
    EXPECT_EQ(test::run_gltf_validator(path, report), 0) << report;
}

TEST(AfmGltf, RejectsInconsistentModel)
{
    FaceModel model = make_synthetic_face_model();
    model.targets[0].position_deltas.resize(3, 5);
    EXPECT_THROW(write_face_model_glb(temp_file("bad.afm.glb"), model), Error);
    model = make_synthetic_face_model();
    model.targets[1].fap = model.targets[0].fap;
    EXPECT_THROW(write_face_model_glb(temp_file("bad.afm.glb"), model), Error);
    EXPECT_FALSE(std::filesystem::exists(temp_file("bad.afm.glb")));
}

TEST(AfmGltf, ReadErrorsNameTheFile)
{
    const auto path = temp_file("not_a_glb.afm.glb");
    {
        std::ofstream out(path);
        out << "hello";
    }
    try
    {
        (void)read_face_model_glb(path);
        FAIL() << "expected Error";
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("not_a_glb"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)read_face_model_glb(temp_file("missing.afm.glb")), Error);
}

TEST(AfmGltf, AttributeShorterThanTheMeshIsRefused)
{
    // Found by the afm fuzz target (reproducer in tests/data/fuzz/afm/): a target's NORMAL accessor with
    // fewer elements than the mesh has vertices was viewed as 3 x V floats and read past its end.
    const std::filesystem::path file =
        FACEDRIVE_TEST_DATA_DIR "/fuzz/afm/target_normals_shorter_than_mesh.afm.glb";
    try
    {
        (void)read_face_model_glb(file);
        FAIL() << "expected Error";
    }
    catch (const Error& e)
    {
        const std::string message = e.what();
        EXPECT_NE(message.find("target_normals_shorter_than_mesh.afm.glb"), std::string::npos) << message;
        EXPECT_NE(message.find("NORMAL displacements"), std::string::npos) << message;
        EXPECT_NE(message.find("vertices"), std::string::npos) << message;
    }
}

} // namespace
} // namespace facedrive::afm
