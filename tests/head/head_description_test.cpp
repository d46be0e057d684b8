#include "core/assets.hpp"
#include "core/error.hpp"
#include "head/head_description.hpp"
#include "head/mesh_io.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

using namespace facedrive;

namespace
{
const std::filesystem::path data = std::filesystem::path(FACEDRIVE_TEST_DATA_DIR) / "head";
const std::filesystem::path temp = std::filesystem::temp_directory_path();

head::HeadDescription sample()
{
    head::HeadDescription d;
    d.name = "quads";
    d.mesh = data / "quads.obj";
    d.frame.rotation << 0, 0, 1, 0, 1, 0, -1, 0, 0; // face +X = model +Z, face +Z = model -X
    d.frame.origin = {2, 0.5, 0.25};
    d.frame.metres_per_unit = 0.01;
    head::FdpLocation v;
    v.vertex = 6;
    v.method = "manual";
    v.note = "tip";
    d.fdps["9.3"] = v;
    head::FdpLocation t;
    t.triangle = 1;
    t.barycentric = {0.2, 0.3, 0.5};
    t.method = "landmark";
    d.fdps["2.1"] = t;
    d.parts["skin"].mesh_parts = {"right"};
    d.parts["tongue"].vertices = {0, 1, 2, 3, 5};
    d.hidden_mesh_parts = {"left"};
    d.texture_flip_v = true;
    return d;
}
} // namespace

TEST(HeadDescription, RoundTrip)
{
    const auto path = temp / "facedrive_head_round_trip.head.json";
    const auto d = sample();
    head::save_head_description(path, d);
    const auto back = head::load_head_description(path);
    std::filesystem::remove(path);
    EXPECT_EQ(back.name, d.name);
    EXPECT_EQ(back.mesh, d.mesh);
    EXPECT_TRUE(back.frame.rotation.isApprox(d.frame.rotation));
    EXPECT_TRUE(back.frame.origin.isApprox(d.frame.origin));
    EXPECT_DOUBLE_EQ(back.frame.metres_per_unit, 0.01);
    ASSERT_EQ(back.fdps.size(), 2u);
    EXPECT_EQ(back.fdps.at("9.3").vertex, std::optional<std::uint32_t>(6));
    EXPECT_EQ(back.fdps.at("9.3").note, "tip");
    EXPECT_FALSE(back.fdps.at("2.1").vertex.has_value());
    EXPECT_EQ(back.fdps.at("2.1").triangle, 1u);
    EXPECT_TRUE(back.fdps.at("2.1").barycentric.isApprox(Eigen::Vector3d(0.2, 0.3, 0.5)));
    EXPECT_EQ(back.fdps.at("2.1").method, "landmark");
    EXPECT_EQ(back.parts.at("tongue").vertices, d.parts.at("tongue").vertices); // written as ranges
    EXPECT_EQ(back.parts.at("skin").mesh_parts, d.parts.at("skin").mesh_parts);
    EXPECT_EQ(back.hidden_mesh_parts, d.hidden_mesh_parts);
    EXPECT_TRUE(back.texture_flip_v);
}

TEST(HeadDescription, FdpPositionsInTheFaceFrame)
{
    const auto d = sample();
    const auto mesh = head::load_mesh(data / "quads.obj");
    const auto points = head::fdp_positions(d, mesh);
    // vertex 6 = (3, 0.5, 0.25) minus origin (2, 0.5, 0.25) = (1, 0, 0); rotated: x = z, y = y, z = -x
    EXPECT_TRUE(points.at("9.3").isApprox(Eigen::Vector3d(0, 0, -1)));
    EXPECT_EQ(head::part_vertices(d, mesh, "skin"), (std::vector<std::uint32_t>{1, 2, 4, 5, 6}));
    auto bad = d;
    bad.fdps["9.3"].vertex = 70;
    EXPECT_THROW((void)head::fdp_positions(bad, mesh), Error);
}

TEST(HeadDescription, RejectsBadEntries)
{
    const auto path = temp / "facedrive_head_bad.head.json";
    auto expect_error = [&](const std::string& text, const std::string& fragment)
    {
        std::ofstream(path) << text;
        try
        {
            (void)head::load_head_description(path);
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expect_error(R"({"mesh": "a.obj", "fdps": {"12.1": {"vertex": 1}}})", "fdps.12.1");
    expect_error(R"({"mesh": "a.obj", "fdps": {"2.1": {"triangle": 1, "barycentric": [0.5, 0.6, 0]}}})",
                 "barycentric");
    expect_error(R"({"mesh": "a.obj", "frame": {"rotation": [[2,0,0],[0,1,0],[0,0,1]]}})", "not a rotation");
    expect_error(R"({"fdps": {}})", "mesh");
    expect_error("{ not json", "not valid JSON");
    // Hostile ranges and types: refused, not expanded into 2^32 indices (or looped over forever) and no
    // nlohmann exception escaping without the file's name.
    expect_error(R"({"mesh": "a.obj", "parts": {"skin": {"vertices": [[0, 4294967295]]}}})",
                 "skin.vertices: ranges list more than 16777216 indices");
    expect_error(R"({"mesh": "a.obj", "hidden_mesh_parts": 7})", "facedrive_head_bad.head.json: ");
    expect_error(R"({"mesh": "a.obj", "hidden_mesh_parts": [{"a": 1}]})", "facedrive_head_bad.head.json: ");
    std::filesystem::remove(path);
}

TEST(HeadDescription, PortablePaths)
{
    const auto mesh = assets_root() / "heads" / "ict" / "generic_neutral_mesh.obj";
    EXPECT_EQ(head::portable_path(mesh, "/tmp/x.head.json").generic_string(),
              "assets:heads/ict/generic_neutral_mesh.obj");
    EXPECT_EQ(head::portable_path("/tmp/meshes/a.obj", "/tmp/heads/a.head.json").generic_string(),
              "../meshes/a.obj");
}

TEST(HeadDescriptionIntegration, CommittedHeadsLoadAndMeasure)
{
    for (const char* name : {"ict", "leeperrysmith"})
    {
        const auto d = head::load_head_description(std::filesystem::path(FACEDRIVE_SOURCE_DIR) / "data" /
                                                   "heads" / (std::string(name) + ".head.json"));
        const auto mesh = head::load_head_mesh(d);
        const auto fapu = head::measure_head_fapu(d, mesh);
        const double mm = d.frame.metres_per_unit * 1000.0;
        EXPECT_NEAR(fapu.es0 * mm, 63.0, 8.0) << name;  // adult eye separation
        EXPECT_NEAR(fapu.mw0 * mm, 50.0, 10.0) << name; // mouth width
        EXPECT_GT(fapu.irisd0, 0.0) << name;
        EXPECT_GT(fapu.ens0, fapu.mns0) << name;
    }
}
