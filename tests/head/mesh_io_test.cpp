#include "core/assets.hpp"
#include "core/error.hpp"
#include "head/mesh_geometry.hpp"
#include "head/mesh_io.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>

using namespace facedrive;

namespace
{
const std::filesystem::path data = std::filesystem::path(FACEDRIVE_TEST_DATA_DIR) / "head";

std::string error_of(const std::filesystem::path& path)
{
    try
    {
        (void)head::load_mesh(path);
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}
} // namespace

TEST(MeshIo, ObjQuadsGroupsUvsMaterials)
{
    const auto mesh = head::load_mesh(data / "quads.obj");
    EXPECT_EQ(mesh.vertex_count(), 7u);
    EXPECT_EQ(mesh.triangle_count(), 5u); // two quads -> 4, plus one triangle
    EXPECT_TRUE(mesh.positions.col(6).isApprox(Eigen::Vector3f(3, 0.5f, 0.25f)));
    ASSERT_EQ(mesh.parts.size(), 2u);
    EXPECT_EQ(mesh.parts[0].name, "left");
    EXPECT_EQ(mesh.parts[1].name, "right");
    EXPECT_EQ(mesh.parts[1].triangles.size(), 3u);
    EXPECT_EQ(mesh.parts[1].vertices, (std::vector<std::uint32_t>{1, 2, 4, 5, 6}));
    EXPECT_TRUE(mesh.parts[0].diffuse_color.isApprox(Eigen::Vector3f(0.8f, 0.1f, 0.1f)));
    EXPECT_EQ(mesh.diffuse_texture.filename(), "quads.png");
    ASSERT_EQ(mesh.uvs.cols(), 7);
    EXPECT_TRUE(mesh.uvs.col(1).isApprox(Eigen::Vector2f(1, 0))); // first use of vertex 2 wins
    EXPECT_TRUE(mesh.uvs.col(6).isApprox(Eigen::Vector2f(0.5f, 0.5f)));
    ASSERT_EQ(mesh.normals.cols(), 7); // computed: the square faces +Z
    EXPECT_NEAR(mesh.normals(2, 0), 1.f, 1e-5f);
}

TEST(MeshIo, GltfNodeTransformMaterialAndUvConvention)
{
    const auto mesh = head::load_mesh(data / "square.gltf");
    EXPECT_EQ(mesh.vertex_count(), 4u);
    EXPECT_EQ(mesh.triangle_count(), 2u);
    EXPECT_TRUE(mesh.positions.col(2).isApprox(Eigen::Vector3f(1, 1, 2))); // node translation applied
    ASSERT_EQ(mesh.parts.size(), 1u);
    EXPECT_EQ(mesh.parts[0].name, "square");
    EXPECT_TRUE(mesh.parts[0].diffuse_color.isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.9f)));
    EXPECT_NEAR(mesh.uvs(1, 0), 1.f, 1e-6f); // glTF v = 0 (top) -> Mesh v = 1
}

TEST(MeshIo, MalformedMeshesNameTheFileAndLine)
{
    EXPECT_NE(error_of(data / "missing.obj").find("missing.obj"), std::string::npos);
    EXPECT_NE(error_of(data / "missing.obj").find("no such file"), std::string::npos);
    const auto bad = error_of(data / "bad_index.obj");
    EXPECT_NE(bad.find("bad_index.obj:4"), std::string::npos) << bad;
    EXPECT_NE(bad.find("out of range"), std::string::npos) << bad;
    const auto nan = error_of(data / "nan.obj");
    EXPECT_NE(nan.find("nan.obj:2"), std::string::npos) << nan;
    EXPECT_NE(nan.find("non-finite"), std::string::npos) << nan;
    EXPECT_NE(error_of(data / "repeated.obj").find("twice"), std::string::npos);
    EXPECT_NE(error_of(data / "quads.mtl").find("unknown extension"), std::string::npos);
}

TEST(MeshIo, HostileFilesAreRefusedBeforeAllocatingOrLooping)
{
    // Reproducers in tests/data/fuzz/ (replayed by the fuzz targets too).
    const std::filesystem::path fuzz = FACEDRIVE_TEST_DATA_DIR "/fuzz";
    const auto unbacked = error_of(fuzz / "gltf/unbacked_two_billion_vertices.gltf");
    EXPECT_NE(unbacked.find("without a buffer view is more than the file's buffers could describe"),
              std::string::npos)
        << unbacked;
    EXPECT_NE(unbacked.find("unbacked_two_billion_vertices.gltf: mesh '' primitive 0 POSITION"),
              std::string::npos)
        << unbacked;
    const auto wraps = error_of(fuzz / "gltf/count_times_stride_wraps.gltf");
    EXPECT_NE(wraps.find("runs past the end of buffer view 0"), std::string::npos) << wraps;
    const auto shared = error_of(fuzz / "gltf/shared_children_explode.gltf");
    EXPECT_NE(shared.find("more than one parent"), std::string::npos) << shared;
    const auto device = error_of(fuzz / "obj/mtllib_dev_zero.obj");
    EXPECT_NE(device.find("/dev/zero: not a regular file"), std::string::npos) << device;
}

TEST(MeshIo, LargePolygonsAreCheckedForRepeatedCorners)
{
    std::string obj;
    const int corners = 100000;
    for (int i = 0; i < corners; ++i)
    {
        obj += "v " + std::to_string(std::cos(i * 6.283185 / corners)) + " " +
               std::to_string(std::sin(i * 6.283185 / corners)) + " 0\n";
    }
    std::string face = "f";
    for (int i = 1; i <= corners; ++i)
    {
        face += " " + std::to_string(i);
    }
    const head::Mesh mesh = head::parse_obj(obj + face + "\n", "polygon.obj");
    EXPECT_EQ(mesh.triangle_count(), static_cast<std::uint32_t>(corners - 2));
    try
    {
        (void)head::parse_obj(obj + face + " 777\n", "polygon.obj");
        FAIL() << "a repeated corner must be refused";
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("polygon.obj:100001: face uses vertex 777 twice"),
                  std::string::npos)
            << e.what();
    }
}

TEST(MeshIo, ValidateRejectsBadIndicesAndNan)
{
    auto mesh = head::load_mesh(data / "quads.obj");
    auto broken = mesh;
    broken.triangles(1, 3) = 99;
    EXPECT_THROW(head::validate_mesh(broken, "x.obj"), Error);
    broken = mesh;
    broken.positions(0, 2) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(head::validate_mesh(broken, "x.obj"), Error);
}

TEST(MeshIo, SaveObjRoundTrip)
{
    const auto mesh = head::load_mesh(data / "quads.obj");
    const auto path = std::filesystem::temp_directory_path() / "facedrive_mesh_io_test.obj";
    head::save_obj(path, mesh);
    const auto again = head::load_mesh(path);
    std::filesystem::remove(path);
    EXPECT_EQ(again.vertex_count(), mesh.vertex_count());
    EXPECT_EQ(again.triangle_count(), mesh.triangle_count());
    EXPECT_TRUE(again.positions.isApprox(mesh.positions));
    EXPECT_EQ(again.triangles, mesh.triangles);
    ASSERT_EQ(again.parts.size(), 2u);
    EXPECT_EQ(again.parts[1].triangles, mesh.parts[1].triangles);
}

TEST(MeshGeometry, ComponentsAndTransform)
{
    auto mesh = head::load_mesh(data / "quads.obj");
    EXPECT_EQ(head::connected_components(mesh).size(), 1u);
    const std::vector<std::uint32_t> first_quad = {0, 1};
    EXPECT_EQ(head::connected_components(mesh, first_quad).front().size(), 4u);
    head::transform_mesh(mesh, Eigen::Matrix3f::Identity() * 2.f, Eigen::Vector3f(1, 0, 0));
    EXPECT_TRUE(mesh.positions.col(1).isApprox(Eigen::Vector3f(3, 0, 0)));
    EXPECT_NEAR(mesh.normals.col(0).norm(), 1.f, 1e-5f);
}

TEST(MeshIoIntegration, SharedHeads)
{
    const auto ict = head::load_mesh(asset_path("heads/ict/generic_neutral_mesh.obj"));
    EXPECT_EQ(ict.vertex_count(), 26719u);
    EXPECT_EQ(ict.triangle_count(), 52220u);
    EXPECT_EQ(ict.parts.size(), 12u);
    EXPECT_TRUE(ict.positions.col(0).isApprox(Eigen::Vector3f(0, -2.48251f, 11.8387f), 1e-5f));
    const auto lee = head::load_mesh(asset_path("heads/leeperrysmith/LeePerrySmith.glb"));
    EXPECT_EQ(lee.vertex_count(), 9279u);
    EXPECT_EQ(lee.triangle_count(), 17684u);
    EXPECT_EQ(lee.uvs.cols(), 9279);
}
