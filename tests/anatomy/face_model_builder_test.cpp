// build_face_model (ANATOMY.md 5.3 -> docs/afm-format.md): the synthesised targets land in an AFM in the
// mesh's vertex order with FAP numbers, names, reference values, normal deltas, FAPUs, FDPs, eye rigs,
// head pivot and visemes/expressions; the AFM survives a glTF round trip and passes the Khronos validator.
#include "afm/gltf_io.hpp"
#include "afm/gltf_validator.hpp"
#include "anatomy/anatomy_config.hpp"
#include "anatomy/face_model_builder.hpp"
#include "anatomy/synthetic_head.hpp"
#include "head/head_description.hpp"

#include <filesystem>
#include <gtest/gtest.h>

namespace facedrive::anatomy
{
namespace
{
head::Mesh face_mesh(const AnatomyInput& in)
{
    head::Mesh mesh;
    mesh.positions = in.positions.cast<float>();
    mesh.triangles = in.triangles;
    return mesh;
}

TEST(AnatomyFaceModel, CarriesTheTargetsAndTheHeadFactsThroughAGltfRoundTrip)
{
    const auto head = test::make_synthetic_head(40, 60);
    const auto config = load_anatomy_config();
    BuildOptions options;
    options.faps = {3, 12, 13, 19, 31, 29};
    BuildReport report;
    const afm::FaceModel model =
        build_face_model(head.input, face_mesh(head.input), config, options, &report);

    ASSERT_EQ(model.targets.size(), report.targets.size());
    ASSERT_GE(model.targets.size(), 5u);
    for (const auto& t : model.targets)
    {
        EXPECT_EQ(t.position_deltas.cols(), head.input.positions.cols()) << t.name;
        EXPECT_EQ(t.normal_deltas.cols(), head.input.positions.cols()) << t.name;
        EXPECT_TRUE(t.position_deltas.allFinite()) << t.name;
        EXPECT_GT(t.position_deltas.cwiseAbs().maxCoeff(), 0.0f) << t.name;
        EXPECT_FALSE(t.name.empty());
    }
    const int jaw = model.find_target(3);
    ASSERT_GE(jaw, 0);
    EXPECT_EQ(model.targets[static_cast<std::size_t>(jaw)].name, "open_jaw");
    // The chin goes down when the jaw opens.
    const auto chin = model.fdp_positions.at("2.1");
    Eigen::Index chin_vertex = 0;
    (model.neutral.positions.colwise() - chin).colwise().squaredNorm().minCoeff(&chin_vertex);
    EXPECT_LT(model.targets[static_cast<std::size_t>(jaw)].position_deltas(1, chin_vertex), 0.0f);

    EXPECT_GT(model.fapu.at("ES0"), 0.0);
    EXPECT_GT(model.fapu.at("MNS0"), 0.0);
    EXPECT_FALSE(model.fdp_positions.empty());
    EXPECT_FALSE(model.visemes.empty());
    EXPECT_FALSE(model.expressions.empty());
    EXPECT_FALSE(report.head_pivot_source.empty());
    // The pivot is behind the face and below the eyes.
    EXPECT_LT(model.head_pivot.z(), model.fdp_positions.at("9.3").z());
    EXPECT_LT(model.head_pivot.y(), model.fdp_positions.at("3.5").y());

    const auto dir = std::filesystem::temp_directory_path() / "facedrive_anatomy_afm_test";
    std::filesystem::create_directories(dir);
    const auto path = dir / "synthetic.afm.glb";
    afm::write_face_model_glb(path, model);
    const afm::FaceModel back = afm::read_face_model_glb(path);
    ASSERT_EQ(back.targets.size(), model.targets.size());
    for (std::size_t k = 0; k < model.targets.size(); ++k)
    {
        EXPECT_EQ(back.targets[k].fap, model.targets[k].fap);
        EXPECT_EQ(back.targets[k].name, model.targets[k].name);
        EXPECT_DOUBLE_EQ(back.targets[k].reference_value, model.targets[k].reference_value);
        EXPECT_LT((back.targets[k].position_deltas - model.targets[k].position_deltas).cwiseAbs().maxCoeff(),
                  1e-6f);
    }
    EXPECT_LT((back.head_pivot - model.head_pivot).norm(), 1e-5f);
    EXPECT_EQ(back.visemes.size(), model.visemes.size());

    if (!afm::test::gltf_validator_available())
    {
        GTEST_SKIP() << "node or gltf-validator not installed: validation skipped";
    }
    std::string output;
    EXPECT_EQ(afm::test::run_gltf_validator(path, output), 0) << output;
    std::filesystem::remove_all(dir);
}

} // namespace
} // namespace facedrive::anatomy
