// OSMesa + OpenGL 3.3 core renderer (mesh_renderer.hpp). One off-screen context per renderer; all drawing
// goes to framebuffer objects: a supersampled colour target, and an un-antialiased target with integer
// triangle ids (gl_PrimitiveID) and camera-space depth.
#define GL_GLEXT_PROTOTYPES 1
#include "render/mesh_renderer.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"
#include "head/mesh_geometry.hpp"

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
uniform mat4 u_view;
uniform mat4 u_projection;
out vec3 v_position;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_color;
out float v_eye;
void main()
{
    vec4 p = u_view * vec4(in_position, 1.0);
    v_eye = in_eye;
    v_position = p.xyz;
    v_normal = mat3(u_view) * in_normal;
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
    float spec = u_light.w * pow(max(dot(n, h), 0.0), 24.0);
    out_color = vec4(base * diffuse + vec3(spec), 1.0);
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

    void create(int w, int h, std::initializer_list<GLenum> formats)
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
            glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
            const auto attachment = static_cast<GLenum>(GL_COLOR_ATTACHMENT0 + colors.size());
            glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
            colors.push_back(rb);
            draw.push_back(attachment);
        }
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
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

} // namespace

struct MeshRenderer::Impl
{
    RenderOptions options;
    Camera camera;
    OSMesaContext context = nullptr;
    std::vector<unsigned char> dummy_buffer = std::vector<unsigned char>(4 * 4 * 4);
    GLuint shade_program = 0, id_program = 0;
    GLuint vao = 0, position_vbo = 0, normal_vbo = 0, uv_vbo = 0, color_vbo = 0, index_ebo = 0, texture = 0;
    GLuint eye_vbo = 0, eye_texture = 0;
    bool eye_textured = false;
    Framebuffer color_fb, id_fb;
    Eigen::Index vertex_count = 0;
    GLsizei index_count = 0;
    bool textured = false;
    Eigen::Matrix<std::uint32_t, 3, Eigen::Dynamic> triangles;
    std::vector<std::uint32_t> drawn_triangles; // GL primitive id -> Mesh triangle
    Eigen::Matrix3Xf normals_scratch;
    cv::Mat rgba_scratch, flipped_scratch;

    void make_current()
    {
        if (OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 4, 4) == 0)
        {
            throw Error("render: OSMesaMakeCurrent failed");
        }
    }

    void set_uniforms(GLuint program)
    {
        glUseProgram(program);
        const Eigen::Matrix4f view = camera.view_matrix();
        const Eigen::Matrix4f projection =
            camera.projection_matrix(static_cast<float>(options.width) / static_cast<float>(options.height));
        glUniformMatrix4fv(glGetUniformLocation(program, "u_view"), 1, GL_FALSE, view.data());
        glUniformMatrix4fv(glGetUniformLocation(program, "u_projection"), 1, GL_FALSE, projection.data());
    }

    void draw(const Framebuffer& fb)
    {
        glBindFramebuffer(GL_FRAMEBUFFER, fb.fbo);
        glViewport(0, 0, fb.width, fb.height);
        glEnable(GL_DEPTH_TEST);
        glBindVertexArray(vao);
        glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
    }

    cv::Mat render_color()
    {
        if (index_count == 0)
        {
            throw Error("render: set_mesh was not called");
        }
        make_current();
        set_uniforms(shade_program);
        glUniform1i(glGetUniformLocation(shade_program, "u_textured"), textured ? 1 : 0);
        glUniform1i(glGetUniformLocation(shade_program, "u_texture"), 0);
        glUniform1i(glGetUniformLocation(shade_program, "u_eye_textured"), eye_textured ? 1 : 0);
        glUniform1i(glGetUniformLocation(shade_program, "u_eye_texture"), 1);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, eye_texture);
        const Eigen::Vector3f key = options.key_light_dir.normalized(),
                              fill = options.fill_light_dir.normalized();
        glUniform3fv(glGetUniformLocation(shade_program, "u_key_dir"), 1, key.data());
        glUniform3fv(glGetUniformLocation(shade_program, "u_fill_dir"), 1, fill.data());
        glUniform4f(glGetUniformLocation(shade_program, "u_light"), options.key_intensity,
                    options.fill_intensity, options.ambient, options.specular);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);
        glBindFramebuffer(GL_FRAMEBUFFER, color_fb.fbo);
        const auto& bg = options.background_bgr;
        glClearColor(static_cast<float>(bg[2] / 255.0), static_cast<float>(bg[1] / 255.0),
                     static_cast<float>(bg[0] / 255.0), 1.f);
        glClearDepth(1.0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        draw(color_fb);
        rgba_scratch.create(color_fb.height, color_fb.width, CV_8UC4);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, color_fb.width, color_fb.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_scratch.data);
        cv::flip(rgba_scratch, flipped_scratch, 0); // GL rows start at the bottom
        cv::Mat bgr;
        cv::cvtColor(flipped_scratch, bgr, cv::COLOR_RGBA2BGR);
        if (options.supersample > 1)
        {
            cv::Mat small;
            cv::resize(bgr, small, cv::Size(options.width, options.height), 0, 0, cv::INTER_AREA);
            return small;
        }
        return bgr;
    }

    void render_ids(RenderBuffers& out)
    {
        make_current();
        set_uniforms(id_program);
        glBindFramebuffer(GL_FRAMEBUFFER, id_fb.fbo);
        const GLint no_id[4] = {-1, 0, 0, 0};
        const GLfloat no_depth[4] = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 0};
        glClearBufferiv(GL_COLOR, 0, no_id);
        glClearBufferfv(GL_COLOR, 1, no_depth);
        glClearDepth(1.0);
        glClear(GL_DEPTH_BUFFER_BIT);
        draw(id_fb);
        cv::Mat ids(id_fb.height, id_fb.width, CV_32SC1), depth(id_fb.height, id_fb.width, CV_32FC1);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadBuffer(GL_COLOR_ATTACHMENT0);
        glReadPixels(0, 0, id_fb.width, id_fb.height, GL_RED_INTEGER, GL_INT, ids.data);
        glReadBuffer(GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, id_fb.width, id_fb.height, GL_RED, GL_FLOAT, depth.data);
        cv::flip(ids, out.triangle_id, 0);
        cv::flip(depth, out.depth, 0);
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
    if (options.width <= 0 || options.height <= 0 || options.supersample < 1)
    {
        throw Error("render: bad image size " + std::to_string(options.width) + "x" +
                    std::to_string(options.height) + " or supersampling " +
                    std::to_string(options.supersample));
    }
    impl_->options = options;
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
    impl_->context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (impl_->context == nullptr)
    {
        throw Error("render: cannot create an OSMesa OpenGL 3.3 core context (is libosmesa6 installed?)");
    }
    impl_->make_current();
    impl_->shade_program = link(shade_fragment);
    impl_->id_program = link(id_fragment);
    impl_->color_fb.create(options.width * options.supersample, options.height * options.supersample,
                           {GL_RGBA8});
    impl_->id_fb.create(options.width, options.height, {GL_R32I, GL_R32F});
    glGenVertexArrays(1, &impl_->vao);
    glEnable(GL_DEPTH_TEST);
}

MeshRenderer::~MeshRenderer()
{
    if (impl_ && impl_->context != nullptr)
    {
        impl_->make_current();
        impl_->color_fb.destroy();
        impl_->id_fb.destroy();
        const GLuint buffers[] = {impl_->position_vbo, impl_->normal_vbo, impl_->uv_vbo,
                                  impl_->color_vbo,    impl_->index_ebo,  impl_->eye_vbo};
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
    std::vector<bool> hidden(mesh.triangle_count(), false);
    for (const auto& part : mesh.parts)
    {
        if (std::find(s.options.hidden_parts.begin(), s.options.hidden_parts.end(), part.name) !=
            s.options.hidden_parts.end())
        {
            for (const auto t : part.triangles)
            {
                hidden[t] = true;
            }
        }
    }
    s.drawn_triangles.clear();
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * mesh.triangle_count());
    for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t)
    {
        if (!hidden[t])
        {
            s.drawn_triangles.push_back(t);
            indices.insert(indices.end(), mesh.triangles.col(t).data(), mesh.triangles.col(t).data() + 3);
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
    update_positions(mesh.positions, mesh.normals.cols() == v ? &mesh.normals : nullptr);
}

void MeshRenderer::set_eye_texture(const cv::Mat& bgr, const std::vector<std::uint32_t>& vertices)
{
    auto& s = *impl_;
    s.make_current();
    s.eye_textured = !bgr.empty() && !vertices.empty() && s.vertex_count > 0;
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
    s.position_vbo =
        upload_attribute(s.position_vbo, 0, 3, positions.data(), s.vertex_count, GL_DYNAMIC_DRAW);
    const Eigen::Matrix3Xf* n = normals;
    if (n == nullptr || n->cols() != s.vertex_count)
    {
        head::compute_normals(positions, s.triangles, s.normals_scratch);
        n = &s.normals_scratch;
    }
    s.normal_vbo = upload_attribute(s.normal_vbo, 1, 3, n->data(), s.vertex_count, GL_DYNAMIC_DRAW);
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
    return impl_->render_color();
}

RenderBuffers MeshRenderer::render_buffers()
{
    RenderBuffers out;
    out.color = impl_->render_color();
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
