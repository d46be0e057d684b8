#include "render/head_view.hpp"

#include "head/mesh_geometry.hpp"
#include "render/camera.hpp"
#include "render/fdp_overlay.hpp"
#include "render/mesh_renderer.hpp"

#include <Eigen/Geometry>

namespace facedrive::render
{

cv::Mat render_head_view(const head::HeadDescription& description, const head::Mesh& mesh,
                         const HeadViewOptions& options)
{
    head::check_description_fits(description, mesh);
    const Eigen::Matrix3f turn =
        Eigen::AngleAxisf(options.yaw_rad, Eigen::Vector3f::UnitY()).toRotationMatrix();
    const Eigen::Matrix3f to_face = turn * description.frame.rotation.cast<float>();
    const Eigen::Vector3f offset = -to_face * description.frame.origin.cast<float>();
    head::Mesh face_mesh = mesh;
    head::transform_mesh(face_mesh, to_face, offset);

    mpeg4::FdpPositions points;
    for (const auto& [name, location] : description.fdps)
    {
        points[name] =
            (turn.cast<double>() * description.frame.to_face(head::fdp_model_position(location, mesh)));
    }
    Eigen::AlignedBox3f box;
    if (points.size() >= 4)
    {
        for (const auto& [name, p] : points)
        {
            box.extend(p.cast<float>());
        }
        const Eigen::Vector3f centre = box.center(), half = box.sizes() * 0.5f * 1.35f;
        box = Eigen::AlignedBox3f(centre - half, centre + half);
    }
    else
    {
        box = head::bounds(face_mesh.positions);
    }
    RenderOptions ro;
    ro.width = options.width;
    ro.height = options.height;
    ro.hidden_parts = description.hidden_mesh_parts;
    MeshRenderer renderer(ro);
    renderer.set_mesh(face_mesh);
    const Camera camera = frame_face(box, ro.width, ro.height, 0.9f);
    renderer.set_camera(camera);
    if (!options.show_fdp)
    {
        return renderer.render();
    }
    RenderBuffers buffers = renderer.render_buffers();
    FdpOverlayOptions overlay;
    overlay.labels = options.labels;
    overlay.depth = &buffers.depth;
    overlay.font_scale = 0.35 * options.width / 800.0 + 0.1;
    draw_fdps(buffers.color, camera, points, overlay);
    return buffers.color;
}

} // namespace facedrive::render
