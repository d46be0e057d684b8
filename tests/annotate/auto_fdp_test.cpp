#include "annotate/auto_fdp.hpp"
#include "core/assets.hpp"
#include "head/head_description.hpp"
#include "head/mesh_io.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <iostream>
#include <nlohmann/json.hpp>

using namespace facedrive;

// The ICT mesh ships the vertex of each iBUG landmark (vertex_indices.json): our landmarks lifted from
// dlib on the rendering must land close to them.
TEST(AutoFdpIntegration, IctLandmarksMatchTheShippedLandmarkVertices)
{
    const auto mesh_path = asset_path("heads/ict/generic_neutral_mesh.obj");
    const auto mesh = head::load_mesh(mesh_path);
    const auto result = annotate::auto_fdp(mesh, "assets:heads/ict/generic_neutral_mesh.obj");
    std::ifstream in(asset_path("heads/ict/vertex_indices.json"));
    const auto reference = nlohmann::json::parse(in).at("idx_to_landmark_verts");
    ASSERT_EQ(reference.size(), 68u);
    ASSERT_EQ(result.landmark_vertices.size(), 68u);
    double sum = 0, worst = 0, inner_sum = 0;
    int worst_index = -1;
    for (int i = 0; i < 68; ++i)
    {
        ASSERT_TRUE(result.landmark_vertices[i].has_value()) << "landmark " << i;
        const double d = (mesh.positions.col(*result.landmark_vertices[i]) -
                          mesh.positions.col(reference[std::size_t(i)].get<int>()))
                             .norm();
        sum += d;
        inner_sum += i >= 17 ? d : 0.0;
        if (d > worst)
        {
            worst = d;
            worst_index = i;
        }
    }
    const double mm = result.description.frame.metres_per_unit * 1000.0;
    std::cout << "ICT landmark distance to vertex_indices.json: mean " << sum / 68 * mm
              << " mm, inner (17-67) " << inner_sum / 51 * mm << " mm, worst " << worst * mm << " mm (ibug "
              << worst_index << ")\n";
    EXPECT_NEAR(result.description.frame.metres_per_unit, 0.01, 1e-12); // centimetres
    EXPECT_TRUE(result.description.frame.rotation.isIdentity());
    EXPECT_LT(inner_sum / 51 * mm, 6.0);
    EXPECT_LT(sum / 68 * mm, 10.0);
    EXPECT_GE(result.description.fdps.size(), 60u);
    // Pupils from the eyeball parts, in front of the eye corners.
    const auto points = head::fdp_positions(result.description, mesh);
    EXPECT_GT(points.at("3.5").x(), 0.0); // the face's left is +X
    EXPECT_LT(points.at("3.6").x(), 0.0);
    EXPECT_EQ(result.description.fdps.at("3.5").method, "part");
}
