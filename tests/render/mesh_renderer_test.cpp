#include "core/error.hpp"
#include "head/mesh_geometry.hpp"
#include "render/camera.hpp"
#include "render/mesh_renderer.hpp"
#include "render/surface_lift.hpp"

#include <cmath>
#include <filesystem>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using namespace facedrive;

namespace
{
// A UV sphere of radius 1 (rings x segments), counter-clockwise from outside.
head::Mesh sphere(int rings = 24, int segments = 48)
{
    head::Mesh m;
    m.positions.resize(3, (rings + 1) * segments);
    for (int r = 0; r <= rings; ++r)
    {
        const double theta = M_PI * r / rings;
        for (int s = 0; s < segments; ++s)
        {
            const double phi = 2 * M_PI * s / segments;
            m.positions.col(r * segments + s) =
                Eigen::Vector3f(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                                float(std::sin(theta) * std::sin(phi)));
        }
    }
    std::vector<std::uint32_t> t;
    for (int r = 0; r < rings; ++r)
    {
        for (int s = 0; s < segments; ++s)
        {
            const std::uint32_t a = r * segments + s, b = r * segments + (s + 1) % segments, c = a + segments,
                                d = b + segments;
            if (r > 0)
            {
                t.insert(t.end(), {a, b, c});
            }
            if (r < rings - 1)
            {
                t.insert(t.end(), {b, d, c});
            }
        }
    }
    m.triangles =
        Eigen::Map<Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic>>(t.data(), 3, Eigen::Index(t.size() / 3));
    head::compute_normals(m);
    return m;
}
} // namespace

TEST(MeshRenderer, NonBlankAndDeterministic)
{
    render::RenderOptions options;
    options.width = 64;
    options.height = 48;
    render::MeshRenderer renderer(options);
    const auto mesh = sphere();
    renderer.set_mesh(mesh);
    renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 64, 48, 0.8f));
    const cv::Mat a = renderer.render();
    const cv::Mat b = renderer.render();
    ASSERT_EQ(a.type(), CV_8UC3);
    ASSERT_EQ(a.size(), cv::Size(64, 48));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    const cv::Vec3b centre = a.at<cv::Vec3b>(24, 32), corner = a.at<cv::Vec3b>(0, 0);
    EXPECT_EQ(corner, cv::Vec3b(40, 40, 40)); // background
    EXPECT_GT(centre[0], 100);                // lit surface
    // The key light sits upper right: the upper right of the sphere is brighter than the lower left.
    EXPECT_GT(a.at<cv::Vec3b>(16, 40)[1], a.at<cv::Vec3b>(32, 24)[1]);
}

TEST(MeshRenderer, BuffersAndPerFrameUpdate)
{
    render::RenderOptions options;
    options.width = 80;
    options.height = 80;
    render::MeshRenderer renderer(options);
    auto mesh = sphere();
    renderer.set_mesh(mesh);
    const auto camera = render::frame_face(head::bounds(mesh.positions), 80, 80, 0.8f);
    renderer.set_camera(camera);
    const auto buffers = renderer.render_buffers();
    EXPECT_EQ(buffers.triangle_id.at<int>(0, 0), -1);
    EXPECT_TRUE(std::isnan(buffers.depth.at<float>(0, 0)));
    const int id = buffers.triangle_id.at<int>(40, 40);
    ASSERT_GE(id, 0);
    ASSERT_LT(id, int(mesh.triangle_count()));
    // The sphere's front point (0, 0, 1) is at distance |eye| - 1 along the view axis.
    EXPECT_NEAR(buffers.depth.at<float>(40, 40), camera.eye.z() - 1.f, 0.02f);
    // Moving the vertices moves the picture.
    mesh.positions.row(0).array() += 0.5f;
    renderer.update_positions(mesh.positions);
    const auto moved = renderer.render_buffers();
    EXPECT_GT(cv::norm(buffers.color, moved.color, cv::NORM_L1), 1000.0);
    EXPECT_THROW(renderer.update_positions(Eigen::Matrix3Xf::Zero(3, 5)), Error);
}

TEST(SurfaceLift, RecoversKnownSurfacePoints)
{
    render::RenderOptions options;
    options.width = options.height = 200;
    render::MeshRenderer renderer(options);
    const auto mesh = sphere(32, 64);
    renderer.set_mesh(mesh);
    const auto camera = render::frame_face(head::bounds(mesh.positions), 200, 200, 0.8f);
    renderer.set_camera(camera);
    const auto buffers = renderer.render_buffers();
    for (const Eigen::Vector3f& target :
         {Eigen::Vector3f(0.3f, 0.2f, 0.f), Eigen::Vector3f(-0.5f, -0.4f, 0.f)})
    {
        Eigen::Vector3f on_sphere = target;
        on_sphere.z() = std::sqrt(1.f - target.squaredNorm()); // visible front point
        const Eigen::Vector3f pixel = camera.project(on_sphere, 200, 200);
        const auto hit = render::lift_point(pixel.head<2>(), buffers, camera, mesh);
        ASSERT_TRUE(hit.has_value());
        EXPECT_NEAR(hit->barycentric.sum(), 1.0, 1e-9);
        // On the tessellated sphere: within the chord sag of a 64-segment sphere.
        EXPECT_LT((hit->position - on_sphere).norm(), 0.01f);
        const Eigen::Vector3f reproj = camera.project(hit->position, 200, 200);
        EXPECT_LT((reproj.head<2>() - pixel.head<2>()).norm(), 0.05f);
    }
    EXPECT_FALSE(render::lift_point(Eigen::Vector2f(1, 1), buffers, camera, mesh, 2).has_value());
}

TEST(MeshRenderer, GpuDownsamplingMatchesTheCpuAreaAverage)
{
    const auto mesh = sphere();
    auto render_with = [&](render::Downsample downsample)
    {
        render::RenderOptions options;
        options.width = 96;
        options.height = 72;
        options.supersample = 2;
        options.downsample = downsample;
        render::MeshRenderer renderer(options);
        renderer.set_mesh(mesh);
        renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 96, 72, 0.8f));
        return renderer.render();
    };
    const cv::Mat gpu = render_with(render::Downsample::Gpu), cpu = render_with(render::Downsample::Cpu);
    ASSERT_EQ(gpu.size(), cpu.size());
    EXPECT_LE(cv::norm(gpu, cpu, cv::NORM_INF), 1.0); // rounding only
    // The silhouette is anti-aliased: some pixels lie between the surface and the background.
    EXPECT_GT(cv::norm(gpu, cv::NORM_L1), 0.0);
}

TEST(MeshRenderer, SmoothedEdgesSitBetweenNoAntialiasingAndSupersampling)
{
    const auto mesh = sphere();
    auto render_with = [&](int supersample, bool smooth_edges)
    {
        render::RenderOptions options;
        options.width = 96;
        options.height = 72;
        options.supersample = supersample;
        options.smooth_edges = smooth_edges;
        render::MeshRenderer renderer(options);
        renderer.set_mesh(mesh);
        renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 96, 72, 0.8f));
        return renderer.render();
    };
    const cv::Mat hard = render_with(1, false), smooth = render_with(1, true),
                  reference = render_with(4, false);
    ASSERT_EQ(smooth.size(), hard.size());
    // Nearly all changed pixels lie at the silhouette (within 3 pixels of both background and sphere): the
    // shading inside is smooth, but for a few where it falls steeply toward the rim.
    EXPECT_GT(cv::norm(smooth, hard, cv::NORM_L1), 0.0);
    cv::Mat background, background_near, sphere_near, band, changed;
    cv::inRange(hard, cv::Scalar(40, 40, 40), cv::Scalar(40, 40, 40), background);
    cv::dilate(background, background_near, cv::Mat(), cv::Point(-1, -1), 3);
    cv::dilate(255 - background, sphere_near, cv::Mat(), cv::Point(-1, -1), 3);
    cv::bitwise_and(background_near, sphere_near, band);
    cv::Mat difference;
    cv::absdiff(smooth, hard, difference);
    cv::cvtColor(difference, difference, cv::COLOR_BGR2GRAY);
    cv::threshold(difference, changed, 0, 255, cv::THRESH_BINARY);
    EXPECT_LE(cv::countNonZero(changed & ~band), cv::countNonZero(changed) / 20);
    // smooth_edges is ignored with supersampling.
    EXPECT_EQ(cv::norm(render_with(2, true), render_with(2, false), cv::NORM_INF), 0.0);
}

TEST(MeshRenderer, ModelMatrixEqualsTransformedPositions)
{
    const auto mesh = sphere();
    render::RenderOptions options;
    options.width = options.height = 80;
    render::MeshRenderer renderer(options);
    renderer.set_mesh(mesh);
    renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 80, 80, 0.6f));
    const Eigen::Affine3f turn = Eigen::Translation3f(0.2f, 0.0f, 0.0f) *
                                 Eigen::AngleAxisf(0.4f, Eigen::Vector3f(0.3f, 1.0f, 0.2f).normalized());
    // Reference: the vertices and normals turned on the processor.
    const Eigen::Matrix3Xf positions = turn * mesh.positions;
    const Eigen::Matrix3Xf normals = turn.linear() * mesh.normals;
    renderer.update_positions(positions, &normals);
    const cv::Mat reference = renderer.render();
    renderer.update_positions(mesh.positions, &mesh.normals);
    renderer.set_model_matrix(turn.matrix());
    cv::Mat image;
    renderer.render(image);
    EXPECT_LE(cv::norm(image, reference, cv::NORM_INF), 2.0);
    const uchar* data = image.data;
    renderer.render(image); // the same image again, in the same storage
    EXPECT_EQ(image.data, data);
    renderer.set_model_matrix(Eigen::Matrix4f::Identity());
    EXPECT_GT(cv::norm(renderer.render(), reference, cv::NORM_L1), 1000.0); // the matrix did the turn
}

// Two layered black cards in front of a sphere, as a strand part (an eyelash fringe): the sphere shows
// through them at 1 - strand_opacity (once, not once per card), and the triangle-id buffer sees the
// sphere, not the cards.
TEST(MeshRenderer, StrandPartsAreTranslucentAndHideNothing)
{
    head::Mesh mesh = sphere();
    const auto sphere_triangles = static_cast<std::uint32_t>(mesh.triangle_count());
    const auto first = static_cast<std::uint32_t>(mesh.positions.cols());
    mesh.positions.conservativeResize(3, first + 8);
    mesh.positions.rightCols(8) << -0.4f, 0.4f, 0.4f, -0.4f, -0.4f, 0.4f, 0.4f, -0.4f, //
        -0.4f, -0.4f, 0.4f, 0.4f, -0.4f, -0.4f, 0.4f, 0.4f,                            //
        1.5f, 1.5f, 1.5f, 1.5f, 1.6f, 1.6f, 1.6f, 1.6f;
    mesh.triangles.conservativeResize(3, sphere_triangles + 4);
    for (std::uint32_t c = 0; c < 2; ++c)
    {
        mesh.triangles.col(sphere_triangles + 2 * c) << first + 4 * c, first + 4 * c + 1, first + 4 * c + 2;
        mesh.triangles.col(sphere_triangles + 2 * c + 1) << first + 4 * c, first + 4 * c + 2,
            first + 4 * c + 3;
    }
    head::MeshPart ball{"ball", {}, {}, "", Eigen::Vector3f::Constant(0.7f)};
    head::MeshPart card{"lashes", {}, {}, "", Eigen::Vector3f::Zero()};
    for (std::uint32_t k = 0; k < 4; ++k)
    {
        card.triangles.push_back(sphere_triangles + k);
    }
    for (std::uint32_t k = 0; k < 8; ++k)
    {
        card.vertices.push_back(first + k);
    }
    for (std::uint32_t t = 0; t < sphere_triangles; ++t)
    {
        ball.triangles.push_back(t);
    }
    for (std::uint32_t v = 0; v < first; ++v)
    {
        ball.vertices.push_back(v);
    }
    mesh.parts = {ball, card};
    head::compute_normals(mesh);
    const auto centre_of = [&](const render::RenderOptions& options)
    {
        render::MeshRenderer renderer(options);
        renderer.set_mesh(mesh);
        renderer.set_camera(render::frame_face(head::bounds(mesh.positions), 64, 48, 0.8f));
        const render::RenderBuffers buffers = renderer.render_buffers();
        return std::pair{static_cast<double>(buffers.color.at<cv::Vec3b>(24, 32)[1]),
                         buffers.triangle_id.at<int>(24, 32)};
    };
    render::RenderOptions options;
    options.width = 64;
    options.height = 48;
    const auto [opaque, opaque_id] = centre_of(options);
    options.hidden_parts = {"lashes"};
    const auto [bare, bare_id] = centre_of(options);
    options.hidden_parts.clear();
    options.strand_parts = {"lashes"};
    options.strand_opacity = 0.4f;
    const auto [strands, strands_id] = centre_of(options);
    EXPECT_LT(opaque, 25.0); // the black card
    EXPECT_GT(bare, 100.0);  // the lit sphere
    EXPECT_NEAR(strands, (1 - 0.4) * bare + 0.4 * opaque, 4.0);
    EXPECT_GE(static_cast<std::uint32_t>(opaque_id), sphere_triangles);
    EXPECT_LT(static_cast<std::uint32_t>(strands_id), sphere_triangles);
    EXPECT_EQ(strands_id, bare_id);
}
