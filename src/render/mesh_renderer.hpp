// Offscreen OpenGL rendering of a head::Mesh through OSMesa (Mesa's off-screen GL, software llvmpipe; no
// window or GPU needed). Topology, UVs, per-part colours and the diffuse texture are uploaded once by
// set_mesh; positions (and normals) can change every frame. Shading: two directional lights (key and fill,
// Lambert + a little Blinn-Phong), the diffuse texture modulating when present, else the part colour.
// Anti-aliasing by supersampling (render at `supersample` x size, area-downsample: for the usual factor 2
// on the GPU, one linear blit whose samples fall midway between four pixels, so only the final image is
// read back). Per frame this code allocates nothing: vertex buffers are overwritten in place, uniform
// locations are looked up once, images are reused (render(cv::Mat&)). The GL driver does allocate inside its
// calls (Mesa's llvmpipe: about 45 blocks, 1.8 MB, per frame of a 64x48 test sphere, traced under gdb), so a
// counting-allocator test cannot tell this module's allocations from the driver's.
#pragma once

#include "head/mesh.hpp"
#include "render/camera.hpp"

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace facedrive::render
{

// Where the supersampled image is averaged down. Gpu (factor 2 only; other factors fall back to Cpu) and
// Cpu give the same picture to within rounding (one grey level); Cpu reads back the whole supersampled
// image and is the reference that the tests and bench_render compare against.
enum class Downsample
{
    Gpu,
    Cpu
};

struct RenderOptions
{
    int width = 640;
    int height = 480;
    int supersample = 2; // 1: no anti-aliasing
    Downsample downsample = Downsample::Gpu;
    // Instead of supersampling (which must then be 1): this many coverage samples per pixel (MSAA, e.g. 4),
    // shading once per pixel, resolved on the GPU. 0: off.
    int multisample = 0;
    // With one sample per pixel (supersample 1, no multisampling): the staircase edges smoothed afterwards
    // on the CPU (render/edge_smoothing.hpp), at a fraction of supersampling's cost.
    bool smooth_edges = false;
    cv::Scalar background_bgr = {40, 40, 40}; // 0..255
    bool use_texture = true;                  // when the mesh has a diffuse texture
    // Mesh parts not drawn (e.g. transparent eye-occlusion shells); the triangle-id buffer still reports
    // indices into the full Mesh::triangles.
    std::vector<std::string> hidden_parts;
    // Mesh parts drawn translucent, after the rest (hair-strand cards such as eyelashes,
    // afm::FaceModel::strand_parts): the nearest strand surface's colour covers this fraction of what lies
    // behind, once per pixel however many cards are layered there. They are left out of the triangle-id
    // buffer (fine hairs hide no surface point).
    std::vector<std::string> strand_parts;
    float strand_opacity = 0.4f; // the players use afm::strand_part_opacity
    Eigen::Vector3f key_light_dir = Eigen::Vector3f(0.4f, 0.5f, 1.0f);   // toward the light, camera space
    Eigen::Vector3f fill_light_dir = Eigen::Vector3f(-0.6f, 0.1f, 0.6f); // toward the light, camera space
    float key_intensity = 0.8f, fill_intensity = 0.35f, ambient = 0.12f, specular = 0.08f;
};

// Colour plus the buffers needed to map pixels back onto the mesh (all at width x height, no AA).
struct RenderBuffers
{
    cv::Mat color;       // CV_8UC3 BGR (anti-aliased)
    cv::Mat depth;       // CV_32FC1 camera-space depth along the view axis (model units); NaN: background
    cv::Mat triangle_id; // CV_32SC1 triangle index (Mesh::triangles column); -1: background
};

// Not thread-safe; one renderer per thread (the GL context is made current on each call).
class MeshRenderer
{
public:
    // Creates the OSMesa context and framebuffers; throws Error when OSMesa or GL 3.3 is unavailable.
    explicit MeshRenderer(const RenderOptions& options = {});
    ~MeshRenderer();
    MeshRenderer(MeshRenderer&&) noexcept;
    MeshRenderer& operator=(MeshRenderer&&) noexcept;

    // Uploads topology, UVs, part colours and the texture (read from mesh.diffuse_texture; Error if
    // unreadable) and the initial positions/normals (normals computed when empty).
    void set_mesh(const head::Mesh& mesh);
    // A second texture for some vertices (e.g. the eyeballs' procedural eye texture,
    // render/procedural_eyes.hpp), sampled at their UVs from set_mesh instead of the diffuse texture or part
    // colour: CV_8UC3 BGR; an empty image or vertex list turns it off. Call after set_mesh.
    void set_eye_texture(const cv::Mat& bgr, const std::vector<std::uint32_t>& vertices);
    // Per-frame update (3 x V, same V as set_mesh). Normals recomputed when `normals` is null.
    void update_positions(const Eigen::Matrix3Xf& positions, const Eigen::Matrix3Xf* normals = nullptr);

    // The model's rigid transform (e.g. the head rotation about its pivot), applied to positions and
    // normals in the vertex shader; identity until set. Its linear part must be a rotation.
    void set_model_matrix(const Eigen::Matrix4f& model);

    void set_camera(const Camera& camera);
    [[nodiscard]] const Camera& camera() const;
    [[nodiscard]] const RenderOptions& options() const;

    [[nodiscard]] cv::Mat render(); // CV_8UC3 BGR, width x height, a new image
    // The same into `image`, reusing its storage when it already has that size and type (no allocation).
    void render(cv::Mat& image);
    [[nodiscard]] RenderBuffers render_buffers(); // colour + depth + triangle ids

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// PNG (or any OpenCV-writable extension) written atomically; throws Error naming the file.
void write_image(const std::filesystem::path& path, const cv::Mat& image);

} // namespace facedrive::render
