// OSMesa + OpenGL 3.3 core renderer (mesh_renderer.hpp). One off-screen context per renderer; all drawing
// goes to framebuffer objects: a supersampled colour target, and an un-antialiased target with integer
// triangle ids (gl_PrimitiveID) and camera-space depth.
#define GL_GLEXT_PROTOTYPES 1
#include "render/mesh_renderer.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "head/mesh_geometry.hpp"
#include "render/edge_smoothing.hpp"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace facedrive::render
{
namespace
{

const char* const vertex_shader = R"(#version 330 core
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec3 in_color;
layout(location = 4) in float in_eye;
uniform mat4 u_model_view; // view * model (the model matrix: a rigid transform)
uniform mat4 u_projection;
out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;
out float v_eye;
void main()
{
    vec4 p = u_model_view * vec4(in_position, 1.0);
    v_eye = in_eye;
    v_position = p.xyz;
    v_normal = mat3(u_model_view) * in_normal;
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = u_projection * p;
}
)";

const char* const shade_fragment = R"(#version 330 core
in vec3 v_position;
in vec3 v_normal;
in vec2 v_uv;
in vec3 v_color;
in float v_eye;
uniform sampler2D u_texture;
uniform bool u_textured;
uniform sampler2D u_eye_texture;
uniform bool u_eye_textured;
uniform vec3 u_key_dir;
uniform vec3 u_fill_dir;
uniform vec4 u_light; // key, fill, ambient, specular
uniform float u_opacity;
out vec4 out_color;
void main()
{
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 view = normalize(-v_position);
    vec3 base = u_textured ? texture(u_texture, v_uv).rgb : v_color;
    if (u_eye_textured && v_eye > 0.5) base = texture(u_eye_texture, v_uv).rgb;
    float diffuse = u_light.z + u_light.x * max(dot(n, u_key_dir), 0.0) + u_light.y * max(dot(n, u_fill_dir), 0.0);
    vec3 h = normalize(u_key_dir + view);
    float c = max(dot(n, h), 0.0);
    float c3 = c * c * c;
    float c6 = c3 * c3;
    float c12 = c6 * c6;
    float spec = u_light.w * (c12 * c12);
    out_color = vec4(base * diffuse + vec3(spec), u_opacity);
}
)";

const char* const id_fragment = R"(#version 330 core
in vec3 v_position;
layout(location = 0) out int out_id;
layout(location = 1) out float out_depth;
void main()
{
    out_id = gl_PrimitiveID;
    out_depth = -v_position.z;
}
)";

GLuint compile(GLenum type, const char* source)
{
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok == 0)
    {
        char log[2048] = {};
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        throw Error(std::string("render: shader compilation failed: ") + log);
    }
    return shader;
}

GLuint link(const char* fragment_source)
{
    const GLuint program = glCreateProgram();
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex_shader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source);
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok == 0)
    {
        char log[2048] = {};
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        throw Error(std::string("render: shader link failed: ") + log);
    }
    return program;
}

struct Framebuffer
{
    GLuint fbo = 0;
    GLuint depth = 0;
    std::vector<GLuint> colors;
    int width = 0, height = 0;

    void create(int w, int h, std::initializer_list<GLenum> formats, int samples = 0)
    {
        width = w;
        height = h;
        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        std::vector<GLenum> draw;
        for (const GLenum format : formats)
        {
            GLuint rb = 0;
            glGenRenderbuffers(1, &rb);
            glBindRenderbuffer(GL_RENDERBUFFER, rb);
            glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
            const auto attachment = static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + colors.size());
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
            colors.push_back(rb);
            draw.push_back(attachment);
        }
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
        glDrawBuffers(static_cast<GLsizei>(draw.size()), draw.data());
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        {
            throw Error("render: framebuffer " + std::to_string(w) + "x" + std::to_string(h) +
                        " is incomplete");
        }
    }
    void destroy()
    {
        if (fbo != 0)
        {
            glDeleteRenderbuffers(static_cast<GLsizei>(colors.size()), colors.data());
            glDeleteRenderbuffers(1, &depth);
            glDeleteFramebuffers(1, &fbo);
        }
        fbo = 0;
    }
};

cv::Mat read_texture(const head::Mesh& mesh)
{
    cv::Mat image;
    if (!mesh.diffuse_texture.empty())
    {
        image = cv::imread(mesh.diffuse_texture.string(), cv::IMREAD_COLOR);
        if (image.empty())
        {
            throw Error("cannot read texture " + mesh.diffuse_texture.string() +
                        (std::filesystem::exists(mesh.diffuse_texture) ? " (not an image OpenCV can decode)"
                                                                       : " (no such file)"));
        }
    }
    else if (!mesh.embedded_texture.empty())
    {
        image = cv::imdecode(mesh.embedded_texture, cv::IMREAD_COLOR);
        if (image.empty())
        {
            throw Error("cannot decode the texture embedded in the mesh");
        }
    }
    return image;
}

// Uniform locations, looked up once when the programs are linked.
struct ShadeUniforms
{
    GLint model_view = -1, projection = -1, textured = -1, texture = -1, eye_textured = -1, eye_texture = -1,
          key_dir = -1, fill_dir = -1, light = -1, opacity = -1;
};
struct IdUniforms
{
    GLint model_view = -1, projection = -1;
};

// A vertex buffer whose storage is allocated by the first upload and overwritten in place afterwards.
struct DynamicBuffer
{
    GLuint vbo = 0;
    GLsizeiptr bytes = 0;

    void upload(GLuint location, const Eigen::Matrix3Xf& values)
    {
        const auto size = static_cast<GLsizeiptr>(sizeof(float) * static_cast<std::size_t>(values.size()));
        if (vbo == 0)
        {
            glGenBuffers(1, &vbo);
        }
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        if (size != bytes)
        {
            glBufferData(GL_ARRAY_BUFFER, size, values.data(), GL_DYNAMIC_DRAW);
            glEnableVertexAttribArray(location);
            glVertexAttribPointer(location, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
            bytes = size;
        }
        else
        {
            glBufferSubData(GL_ARRAY_BUFFER, 0, size, values.data());
        }
    }
};

// GL rows run bottom-up: `bgra` (rows x cols, CV_8UC4, bottom row first) into `bgr` top row first, in one
// pass.
void flip_drop_alpha(const cv::Mat& bgra, cv::Mat& bgr)
{
    bgr.create(bgra.rows, bgra.cols, CV_8UC3);
    for (int y = 0; y < bgra.rows; ++y)
    {
        const std::uint8_t* src = bgra.ptr<std::uint8_t>(bgra.rows - 1 - y);
        std::uint8_t* dst = bgr.ptr<std::uint8_t>(y);
        for (int x = 0; x < bgra.cols; ++x)
        {
            dst[3 * x] = src[4 * x];
            dst[3 * x + 1] = src[4 * x + 1];
            dst[3 * x + 2] = src[4 * x + 2];
        }
    }
}

} // namespace

struct MeshRenderer::Impl
{
    RenderOptions options;
    Camera camera;
    Eigen::Matrix4f model_matrix = Eigen::Matrix4f::Identity();
    OSMesaContext context = nullptr;
    std::vector<unsigned char> dummy_buffer = std::vector<unsigned char>(4 * 4 * 4);
    GLuint shade_program = 0, id_program = 0;
    ShadeUniforms shade_uniforms;
    IdUniforms id_uniforms;
    GLuint vao = 0, uv_vbo = 0, color_vbo = 0, index_ebo = 0, texture = 0;
    DynamicBuffer positions_buffer, normals_buffer;
    GLuint eye_vbo = 0, eye_texture = 0;
    bool eye_textured = false;
    // color_fb at the supersampled size; resolve_fb at the output size, the target of the GPU's 2:1 box
    // filter (a linear blit whose samples fall midway between four source pixels).
    Framebuffer color_fb, resolve_fb, id_fb;
    Eigen::Index vertex_count = 0;
    GLsizei index_count = 0;
    GLsizei opaque_index_count = 0; // the translucent strand parts' triangles come after these
    bool textured = false;
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles;
    std::vector<std::uint32_t> drawn_triangles; // GL primitive id -> Mesh triangle
    Eigen::Matrix3Xf normals_scratch;
    cv::Mat bgra_scratch, bgra_small_scratch, bgr_scratch, ids_scratch, depth_scratch;
    EdgeSmoother edge_smoother;

    void make_current()
    {
        if (OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 4, 4) == 0)
        {
            throw Error("render: OSMesaMakeCurrent failed");
        }
    }

    [[nodiscard]] bool resolves_on_gpu() const
    {
        return options.multisample > 0 || (options.supersample == 2 && options.downsample == Downsample::Gpu);
    }

    [[nodiscard]] bool smooths_edges() const
    {
        return options.smooth_edges && options.supersample == 1 && options.multisample == 0;
    }

    void set_matrices(GLint model_view_location, GLint projection_location) const
    {
        const Eigen::Matrix4f model_view = camera.view_matrix() * model_matrix;
        const Eigen::Matrix4f projection =
            camera.projection_matrix(static_cast<float>(options.width) / static_cast<float>(options.height));
        glUniformMatrix4fv(model_view_location, 1, GL_FALSE, model_view.data());
        glUniformMatrix4fv(projection_location, 1, GL_FALSE, projection.data());
    }

    // The uniforms that change only with set_mesh / set_eye_texture (the shade program must be in use).
    void set_static_shade_uniforms() const
    {
        const ShadeUniforms& u = shade_uniforms;
        glUniform1i(u.textured, textured ? 1 : 0);
        glUniform1i(u.texture, 0);
        glUniform1i(u.eye_textured, eye_textured ? 1 : 0);
        glUniform1i(u.eye_texture, 1);
        const Eigen::Vector3f key = options.key_light_dir.normalized(),
                              fill = options.fill_light_dir.normalized();
        glUniform3fv(u.key_dir, 1, key.data());
        glUniform3fv(u.fill_dir, 1, fill.data());
        glUniform4f(u.light, options.key_intensity, options.fill_intensity, options.ambient,
                    options.specular);
        glUniform1f(u.opacity, 1.0f);
    }

    // The opaque triangles; with `strands`, then the strand parts blended over them once per pixel: a
    // depth-only pass keeps the nearest strand surface (a fringe is several layered cards, which blended
    // one over another would darken back into a band), then its colour is blended where it is that
    // surface. The depth buffer then holds the strands too: nothing is drawn after them.
    void draw(const Framebuffer& fb, bool strands) const
    {
        glBindFramebuffer(GL_FRAMEBUFFER, fb.fbo);
        glViewport(0, 0, fb.width, fb.height);
        glBindVertexArray(vao);
        glDrawElements(GL_TRIANGLES, opaque_index_count, GL_UNSIGNED_INT, nullptr);
        if (!strands || index_count == opaque_index_count)
        {
            return;
        }
        const auto* first = reinterpret_cast<const void*>(sizeof(std::uint32_t) *
                                                          static_cast<std::size_t>(opaque_index_count));
        const GLsizei count = index_count - opaque_index_count;
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, first);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glUniform1f(shade_uniforms.opacity, options.strand_opacity);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        glDepthFunc(GL_EQUAL);
        glDepthMask(GL_FALSE);
        glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, first);
        glDepthMask(GL_TRUE);
        glDepthFunc(GL_LESS);
        glDisable(GL_BLEND);
        glUniform1f(shade_uniforms.opacity, 1.0f);
    }

    // Draws the shaded image and leaves it, anti-aliased, in `bgr` (width x height, CV_8UC3).
    void render_color(cv::Mat& bgr)
    {
        if (index_count == 0)
        {
            throw Error("render: set_mesh was not called");
        }
        make_current();
        glUseProgram(shade_program);
        set_matrices(shade_uniforms.model_view, shade_uniforms.projection);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, eye_texture);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);
        glBindFramebuffer(GL_FRAMEBUFFER, color_fb.fbo);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw(color_fb, true);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        if (options.supersample == 1 || resolves_on_gpu())
        {
            const Framebuffer* source = &color_fb;
            if (resolves_on_gpu())
            {
                glBindFramebuffer(GL_READ_FRAMEBUFFER, color_fb.fbo);
                glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fb.fbo);
                // A multisampled target resolves at its own size (GL_NEAREST is the rule for that).
                glBlitFramebuffer(0, 0, color_fb.width, color_fb.height, 0, 0, resolve_fb.width,
                                  resolve_fb.height, GL_COLOR_BUFFER_BIT,
                                  options.multisample > 0 ? GL_NEAREST : GL_LINEAR);
                source = &resolve_fb;
            }
            glBindFramebuffer(GL_FRAMEBUFFER, source->fbo);
            bgra_scratch.create(source->height, source->width, CV_8UC4);
            glReadPixels(0, 0, source->width, source->height, GL_BGRA, GL_UNSIGNED_BYTE, bgra_scratch.data);
            if (smooths_edges())
            {
                flip_drop_alpha(bgra_scratch, bgr_scratch);
                edge_smoother.apply(bgr_scratch, bgr);
                return;
            }
            flip_drop_alpha(bgra_scratch, bgr);
            return;
        }
        // Any other factor: the supersampled image read back and area-averaged on the CPU.
        bgra_scratch.create(color_fb.height, color_fb.width, CV_8UC4);
        glReadPixels(0, 0, color_fb.width, color_fb.height, GL_BGRA, GL_UNSIGNED_BYTE, bgra_scratch.data);
        // Averaged first (OpenCV's vectorised area filter; exact 2:1 blocks do not care which way is up),
        // then flipped and stripped of alpha at the output size.
        cv::resize(bgra_scratch, bgra_small_scratch, cv::Size(options.width, options.height), 0, 0,
                   cv::INTER_AREA);
        flip_drop_alpha(bgra_small_scratch, bgr);
    }

    void render_ids(RenderBuffers& out)
    {
        make_current();
        glUseProgram(id_program);
        set_matrices(id_uniforms.model_view, id_uniforms.projection);
        glBindFramebuffer(GL_FRAMEBUFFER, id_fb.fbo);
        const GLint no_id[4] = {-1, 0, 0, 0};
        const GLfloat no_depth[4] = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0};
        glClearBufferiv(GL_COLOR, 0, no_id);
        glClearBufferfv(GL_COLOR, 1, no_depth);
        glClear(GL_DEPTH_BUFFER_BIT);
        draw(id_fb, false);
        ids_scratch.create(id_fb.height, id_fb.width, CV_32SC1);
        depth_scratch.create(id_fb.height, id_fb.width, CV_32FC1);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadBuffer(GL_COLOR_ATTACHMENT0);
        glReadPixels(0, 0, id_fb.width, id_fb.height, GL_RED_INTEGER, GL_INT, ids_scratch.data);
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, id_fb.width, id_fb.height, GL_RED, GL_FLOAT, depth_scratch.data);
        cv::flip(ids_scratch, out.triangle_id, 0);
        cv::flip(depth_scratch, out.depth, 0);
        for (int y = 0; y < out.depth.rows; ++y)
        {
            int* id_row = out.triangle_id.ptr<int>(y);
            float* depth_row = out.depth.ptr<float>(y);
            for (int x = 0; x < out.depth.cols; ++x)
            {
                if (id_row[x] < 0)
                {
                    depth_row[x] = std::numeric_limits<float>::quiet_NaN();
                }
                else
                {
                    id_row[x] = static_cast<int>(drawn_triangles[static_cast<std::size_t>(id_row[x])]);
                }
            }
        }
    }
};

MeshRenderer::MeshRenderer(const RenderOptions& options) : impl_(std::make_unique<Impl>())
{
    if (options.width <= 0 || options.height <= 0 || options.supersample < 1 || options.multisample < 0 ||
        (options.multisample > 0 && options.supersample != 1))
    {
        throw Error("render: bad image size " + std::to_string(options.width) + "x" +
                    std::to_string(options.height) + " or supersampling " +
                    std::to_string(options.supersample) + " with multisampling " +
                    std::to_string(options.multisample) + " (multisampling needs supersample 1)");
    }
    auto& s = *impl_;
    s.options = options;
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_PROFILE,
                              OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION,
                              3,
                              OSMESA_CONTEXT_MINOR_VERSION,
                              3,
                              0};
    s.context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (s.context == nullptr)
    {
        throw Error("render: cannot create an OSMesa OpenGL 3.3 core context (is libosmesa6 installed?)");
    }
    s.make_current();
    s.shade_program = link(shade_fragment);
    s.id_program = link(id_fragment);
    const GLuint shade = s.shade_program;
    s.shade_uniforms = {
        glGetUniformLocation(shade, "u_model_view"),   glGetUniformLocation(shade, "u_projection"),
        glGetUniformLocation(shade, "u_textured"),     glGetUniformLocation(shade, "u_texture"),
        glGetUniformLocation(shade, "u_eye_textured"), glGetUniformLocation(shade, "u_eye_texture"),
        glGetUniformLocation(shade, "u_key_dir"),      glGetUniformLocation(shade, "u_fill_dir"),
        glGetUniformLocation(shade, "u_light"),        glGetUniformLocation(shade, "u_opacity")};
    s.id_uniforms = {glGetUniformLocation(s.id_program, "u_model_view"),
                     glGetUniformLocation(s.id_program, "u_projection")};
    s.color_fb.create(options.width * options.supersample, options.height * options.supersample, {GL_RGBA8},
                      options.multisample);
    // The clear colour and depth stay set: only the colour target is cleared with them (the id target
    // clears its attachments with glClearBuffer).
    const auto& bg = options.background_bgr;
    glClearColor(static_cast<float>(bg[2] / 255.0), static_cast<float>(bg[1] / 255.0),
                 static_cast<float>(bg[0] / 255.0), 1.f);
    glClearDepth(1.0);
    if (s.resolves_on_gpu())
    {
        s.resolve_fb.create(options.width, options.height, {GL_RGBA8});
    }
    s.id_fb.create(options.width, options.height, {GL_R32I, GL_R32F});
    glGenVertexArrays(1, &s.vao);
    glEnable(GL_DEPTH_TEST);
    glUseProgram(s.shade_program);
    s.set_static_shade_uniforms();
}

MeshRenderer::~MeshRenderer()
{
    if (impl_ && impl_->context != nullptr)
    {
        impl_->make_current();
        impl_->color_fb.destroy();
        impl_->resolve_fb.destroy();
        impl_->id_fb.destroy();
        const GLuint buffers[] = {impl_->positions_buffer.vbo,
                                  impl_->normals_buffer.vbo,
                                  impl_->uv_vbo,
                                  impl_->color_vbo,
                                  impl_->index_ebo,
                                  impl_->eye_vbo};
        glDeleteBuffers(6, buffers);
        glDeleteTextures(1, &impl_->texture);
        glDeleteTextures(1, &impl_->eye_texture);
        glDeleteVertexArrays(1, &impl_->vao);
        glDeleteProgram(impl_->shade_program);
        glDeleteProgram(impl_->id_program);
        OSMesaDestroyContext(impl_->context);
    }
}

MeshRenderer::MeshRenderer(MeshRenderer&&) noexcept = default;
MeshRenderer& MeshRenderer::operator=(MeshRenderer&&) noexcept = default;

namespace
{
GLuint upload_attribute(GLuint vbo, GLuint location, int components, const float* data, Eigen::Index count,
                        GLenum usage)
{
    if (vbo == 0)
    {
        glGenBuffers(1, &vbo);
    }
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER,
                 static_cast<GLsizeiptr>(sizeof(float) * static_cast<std::size_t>(components * count)), data,
                 usage);
    glEnableVertexAttribArray(location);
    glVertexAttribPointer(location, components, GL_FLOAT, GL_FALSE, 0, nullptr);
    return vbo;
}
// Uploads a BGR image as an RGB mipmapped texture (image row 0 at t = 1, the Mesh::uvs convention).
void upload_texture(GLuint& texture, const cv::Mat& bgr)
{
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    cv::flip(rgb, rgb, 0); // texture row 0 at t = 0, the image bottom (Mesh::uvs convention)
    if (texture == 0)
    {
        glGenTextures(1, &texture);
    }
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, rgb.cols, rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb.data);
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
}
} // namespace

void MeshRenderer::set_mesh(const head::Mesh& mesh)
{
    auto& s = *impl_;
    s.make_current();
    s.vertex_count = mesh.positions.cols();
    s.triangles = mesh.triangles;
    glBindVertexArray(s.vao);
    const Eigen::Index v = s.vertex_count;
    Eigen::Matrix2Xf uvs = mesh.uvs.cols() == v ? mesh.uvs : Eigen::Matrix2Xf::Zero(2, v);
    s.uv_vbo = upload_attribute(s.uv_vbo, 2, 2, uvs.data(), v, GL_STATIC_DRAW);
    Eigen::Matrix3Xf colors = Eigen::Matrix3Xf::Constant(3, v, 0.7f);
    for (const auto& part : mesh.parts)
    {
        for (const auto i : part.vertices)
        {
            colors.col(i) = part.diffuse_color;
        }
    }
    s.color_vbo = upload_attribute(s.color_vbo, 3, 3, colors.data(), v, GL_STATIC_DRAW);
    if (s.index_ebo == 0)
    {
        glGenBuffers(1, &s.index_ebo);
    }
    // Per triangle: 0 opaque, 1 a translucent strand part (drawn last), 2 hidden.
    enum : std::uint8_t
    {
        opaque,
        strand,
        hidden
    };
    std::vector<std::uint8_t> kind(mesh.triangle_count(), opaque);
    const auto listed = [](const std::vector<std::string>& names, const std::string& name)
    { return std::find(names.begin(), names.end(), name) != names.end(); };
    for (const auto& part : mesh.parts)
    {
        const bool is_hidden = listed(s.options.hidden_parts, part.name);
        if (is_hidden || listed(s.options.strand_parts, part.name))
        {
            for (const auto t : part.triangles)
            {
                kind[t] = is_hidden ? hidden : strand;
            }
        }
    }
    s.drawn_triangles.clear();
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * mesh.triangle_count());
    for (const std::uint8_t pass : {opaque, strand})
    {
        for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t)
        {
            if (kind[t] == pass)
            {
                s.drawn_triangles.push_back(t);
                indices.insert(indices.end(), mesh.triangles.col(t).data(), mesh.triangles.col(t).data() + 3);
            }
        }
        if (pass == opaque)
        {
            s.opaque_index_count = static_cast<GLsizei>(indices.size());
        }
    }
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.index_ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(sizeof(std::uint32_t) * indices.size()),
                 indices.data(), GL_STATIC_DRAW);
    s.index_count = static_cast<GLsizei>(indices.size());

    s.textured = false;
    if (s.options.use_texture && mesh.uvs.cols() == v)
    {
        const cv::Mat image = read_texture(mesh);
        if (!image.empty())
        {
            upload_texture(s.texture, image);
            s.textured = true;
        }
    }
    s.eye_textured = false;
    glUseProgram(s.shade_program);
    s.set_static_shade_uniforms();
    update_positions(mesh.positions, mesh.normals.cols() == v ? &mesh.normals : nullptr);
}

void MeshRenderer::set_eye_texture(const cv::Mat& bgr, const std::vector<std::uint32_t>& vertices)
{
    auto& s = *impl_;
    s.make_current();
    s.eye_textured = !bgr.empty() && !vertices.empty() && s.vertex_count > 0;
    glUseProgram(s.shade_program);
    s.set_static_shade_uniforms();
    if (!s.eye_textured)
    {
        return;
    }
    if (bgr.type() != CV_8UC3)
    {
        throw Error("render: the eye texture must be 8-bit BGR");
    }
    std::vector<float> flags(static_cast<std::size_t>(s.vertex_count), 0.0f);
    for (const auto v : vertices)
    {
        if (v >= flags.size())
        {
            throw Error("render: an eye-texture vertex index is out of range");
        }
        flags[v] = 1.0f;
    }
    glBindVertexArray(s.vao);
    s.eye_vbo = upload_attribute(s.eye_vbo, 4, 1, flags.data(), s.vertex_count, GL_STATIC_DRAW);
    upload_texture(s.eye_texture, bgr);
}

void MeshRenderer::update_positions(const Eigen::Matrix3Xf& positions, const Eigen::Matrix3Xf* normals)
{
    auto& s = *impl_;
    if (positions.cols() != s.vertex_count)
    {
        throw Error("render: update_positions got " + std::to_string(positions.cols()) +
                    " vertices, the mesh has " + std::to_string(s.vertex_count));
    }
    s.make_current();
    glBindVertexArray(s.vao);
    s.positions_buffer.upload(0, positions);
    const Eigen::Matrix3Xf* n = normals;
    if (n == nullptr || n->cols() != s.vertex_count)
    {
        head::compute_normals(positions, s.triangles, s.normals_scratch);
        n = &s.normals_scratch;
    }
    s.normals_buffer.upload(1, *n);
}

void MeshRenderer::set_model_matrix(const Eigen::Matrix4f& model)
{
    impl_->model_matrix = model;
}

void MeshRenderer::set_camera(const Camera& camera)
{
    impl_->camera = camera;
}
const Camera& MeshRenderer::camera() const
{
    return impl_->camera;
}
const RenderOptions& MeshRenderer::options() const
{
    return impl_->options;
}

cv::Mat MeshRenderer::render()
{
    cv::Mat image;
    impl_->render_color(image);
    return image;
}

void MeshRenderer::render(cv::Mat& image)
{
    impl_->render_color(image);
}

RenderBuffers MeshRenderer::render_buffers()
{
    RenderBuffers out;
    impl_->render_color(out.color);
    impl_->render_ids(out);
    return out;
}

void write_image(const std::filesystem::path& path, const cv::Mat& image)
{
    if (image.empty())
    {
        throw Error("cannot write " + path.string() + ": the image is empty");
    }
    AtomicOutput output(path);
    bool ok = false;
    try
    {
        ok = cv::imwrite(output.temp_path().string(), image);
    }
    catch (const cv::Exception& e)
    {
        throw Error("cannot write " + path.string() + ": " + e.what());
    }
    if (!ok)
    {
        throw Error("cannot write " + path.string() + " (unknown image extension or unwritable folder)");
    }
    output.commit();
}

} // namespace facedrive::render
