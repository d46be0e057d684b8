// glTF 2.0 reader (mesh_io.hpp) on tinygltf: the triangle primitives of the default scene, with node
// transforms applied, one MeshPart per primitive, base colour factor and texture.
#include "core/error.hpp"
#include "head/detail/mesh_builder.hpp"
#include "head/gltf_accessors.hpp"
#include "head/mesh_io.hpp"

#include <Eigen/Geometry>
#include <limits>
#include <tiny_gltf.h>

namespace facedrive::head
{
namespace
{

struct GltfContext
{
    const tinygltf::Model& model;
    const std::filesystem::path& file;
    [[noreturn]] void fail(const std::string& message) const { throw Error(file.string() + ": " + message); }
    // Error context for one attribute of one primitive: the file, the mesh and the attribute.
    [[nodiscard]] std::string what(const tinygltf::Mesh& mesh, std::size_t primitive,
                                   const char* attribute) const
    {
        return file.string() + ": mesh '" + mesh.name + "' primitive " + std::to_string(primitive) + " " +
               attribute;
    }
};

Eigen::Matrix4f node_matrix(const tinygltf::Node& node)
{
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    if (node.matrix.size() == 16)
    {
        for (int i = 0; i < 16; ++i)
        {
            m(i % 4, i / 4) = static_cast<float>(node.matrix[static_cast<std::size_t>(i)]); // column-major
        }
        return m;
    }
    Eigen::Affine3f t = Eigen::Affine3f::Identity();
    if (node.translation.size() == 3)
    {
        t.translate(Eigen::Vector3f(static_cast<float>(node.translation[0]),
                                    static_cast<float>(node.translation[1]),
                                    static_cast<float>(node.translation[2])));
    }
    if (node.rotation.size() == 4)
    {
        t.rotate(
            Eigen::Quaternionf(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                               static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2])));
    }
    if (node.scale.size() == 3)
    {
        t.scale(Eigen::Vector3f(static_cast<float>(node.scale[0]), static_cast<float>(node.scale[1]),
                                static_cast<float>(node.scale[2])));
    }
    return t.matrix();
}

struct SceneReader
{
    const GltfContext& ctx;
    detail::MeshBuilder builder;
    std::vector<Eigen::Vector2f> uvs;     // per builder vertex
    std::vector<Eigen::Vector3f> normals; // per builder vertex
    bool all_uvs = true, all_normals = true;
    std::vector<std::pair<std::string, int>> part_materials; // part name -> material index
    std::vector<std::uint32_t> corners;
    std::vector<bool> visited; // per glTF node

    void add_primitive(const tinygltf::Mesh& gmesh, std::size_t primitive_index, const Eigen::Matrix4f& world)
    {
        const auto& prim = gmesh.primitives[primitive_index];
        if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES)
        {
            return; // points/lines/strips carry no surface we use
        }
        const auto pos_it = prim.attributes.find("POSITION");
        if (pos_it == prim.attributes.end())
        {
            ctx.fail("mesh '" + gmesh.name + "' primitive " + std::to_string(primitive_index) +
                     " has no POSITION");
        }
        const auto positions =
            read_float_accessor(ctx.model, pos_it->second, 3, ctx.what(gmesh, primitive_index, "POSITION"));
        const std::size_t count = positions.size() / 3;
        std::vector<float> prim_normals, prim_uvs;
        if (const auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end())
        {
            prim_normals =
                read_float_accessor(ctx.model, it->second, 3, ctx.what(gmesh, primitive_index, "NORMAL"));
        }
        if (const auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end())
        {
            prim_uvs =
                read_float_accessor(ctx.model, it->second, 2, ctx.what(gmesh, primitive_index, "TEXCOORD_0"));
        }
        all_normals = all_normals && prim_normals.size() == positions.size();
        all_uvs = all_uvs && prim_uvs.size() == count * 2;
        const Eigen::Matrix3f normal_matrix = world.topLeftCorner<3, 3>().inverse().transpose();
        const auto base = static_cast<std::uint32_t>(builder.vertex_count());
        for (std::size_t i = 0; i < count; ++i)
        {
            const Eigen::Vector3f p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
            builder.add_vertex((world * p.homogeneous()).head<3>());
            normals.push_back(
                prim_normals.size() == positions.size()
                    ? (normal_matrix *
                       Eigen::Vector3f(prim_normals[3 * i], prim_normals[3 * i + 1], prim_normals[3 * i + 2]))
                          .normalized()
                    : Eigen::Vector3f::Zero());
            // glTF puts v = 0 at the top of the image; head::Mesh at the bottom.
            uvs.push_back(prim_uvs.size() == count * 2
                              ? Eigen::Vector2f(prim_uvs[2 * i], 1.f - prim_uvs[2 * i + 1])
                              : Eigen::Vector2f::Zero());
        }
        std::vector<std::uint32_t> indices;
        if (prim.indices >= 0)
        {
            indices =
                read_index_accessor(ctx.model, prim.indices, ctx.what(gmesh, primitive_index, "indices"));
        }
        else
        {
            indices.resize(count);
            for (std::size_t i = 0; i < count; ++i)
            {
                indices[i] = static_cast<std::uint32_t>(i);
            }
        }
        if (indices.size() % 3 != 0)
        {
            ctx.fail("mesh '" + gmesh.name + "': index count " + std::to_string(indices.size()) +
                     " is not a multiple of 3");
        }
        std::string part = gmesh.name.empty() ? "mesh" : gmesh.name;
        if (gmesh.primitives.size() > 1)
        {
            part += "#" + std::to_string(primitive_index);
        }
        std::string material;
        if (prim.material >= 0 && prim.material < static_cast<int>(ctx.model.materials.size()))
        {
            material = ctx.model.materials[static_cast<std::size_t>(prim.material)].name;
        }
        part_materials.emplace_back(part, prim.material);
        for (std::size_t t = 0; t < indices.size(); t += 3)
        {
            corners.clear();
            for (std::size_t k = 0; k < 3; ++k)
            {
                if (indices[t + k] >= count)
                {
                    ctx.fail("mesh '" + gmesh.name + "': triangle " + std::to_string(t / 3) +
                             " uses vertex " + std::to_string(indices[t + k]) + " of " +
                             std::to_string(count));
                }
                corners.push_back(base + indices[t + k]);
            }
            builder.add_polygon(corners, part, material);
        }
    }

    void add_node(int index, const Eigen::Matrix4f& parent, int depth)
    {
        if (index < 0 || index >= static_cast<int>(ctx.model.nodes.size()) || depth > 64)
        {
            ctx.fail("node " + std::to_string(index) + " does not exist (or the node graph has a cycle)");
        }
        // The spec's node hierarchy is a set of disjoint trees: a node reached twice would be instanced
        // again (a small file of shared children could expand exponentially).
        visited.resize(ctx.model.nodes.size(), false);
        if (visited[static_cast<std::size_t>(index)])
        {
            ctx.fail("node " + std::to_string(index) + " has more than one parent (glTF nodes form trees)");
        }
        visited[static_cast<std::size_t>(index)] = true;
        const auto& node = ctx.model.nodes[static_cast<std::size_t>(index)];
        const Eigen::Matrix4f world = parent * node_matrix(node);
        if (node.mesh >= 0)
        {
            if (static_cast<std::size_t>(node.mesh) >= ctx.model.meshes.size())
            {
                ctx.fail("node " + std::to_string(index) + " names mesh " + std::to_string(node.mesh) +
                         ", which does not exist");
            }
            const auto& gmesh = ctx.model.meshes[static_cast<std::size_t>(node.mesh)];
            for (std::size_t p = 0; p < gmesh.primitives.size(); ++p)
            {
                add_primitive(gmesh, p, world);
            }
        }
        for (const int child : node.children)
        {
            add_node(child, world, depth + 1);
        }
    }
};

bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*)
{
    image->width = image->height = -1;
    if (image->bufferView >= 0)
    {
        // tinygltf hands over a buffer view's bytes without checking that the view fits its buffer: they are
        // copied after loading through head::view_bytes, which does.
        return true;
    }
    image->image.assign(bytes, bytes + size); // keep the encoded bytes; the renderer decodes them
    return true;
}

// External buffers and images: regular files only (a device or FIFO would never end), bounded in size.
bool external_file_exists(const std::string& name, void*)
{
    std::error_code ec;
    return std::filesystem::is_regular_file(name, ec);
}

bool read_external_file(std::vector<unsigned char>* out, std::string* error, const std::string& name, void*)
{
    try
    {
        const std::string bytes = detail::read_mesh_file(name);
        out->assign(bytes.begin(), bytes.end());
        return true;
    }
    catch (const Error& e)
    {
        *error += e.what();
        return false;
    }
}

std::string expand_path(const std::string& path, void*)
{
    return path; // no environment-variable or ~ expansion of names found in a file
}

bool write_nothing(std::string*, const std::string&, const std::vector<unsigned char>&, void*)
{
    return false;
}

} // namespace

Mesh load_gltf(const std::filesystem::path& path, const MeshLoadOptions& options)
{
    const std::string bytes = detail::read_mesh_file(path);
    return parse_gltf({reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()}, path, options);
}

Mesh parse_gltf(std::span<const unsigned char> bytes, const std::filesystem::path& path,
                const MeshLoadOptions& options)
{
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&keep_encoded_image, nullptr);
    loader.SetFsCallbacks(
        {&external_file_exists, &expand_path, &read_external_file, &write_nothing, nullptr});
    tinygltf::Model model;
    std::string error, warning;
    const std::string base_dir = path.parent_path().string();
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
    {
        throw Error(path.string() + ": too large for a glTF file");
    }
    const auto size = static_cast<unsigned int>(bytes.size());
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &error, &warning, bytes.data(), size, base_dir)
               : loader.LoadASCIIFromString(&model, &error, &warning,
                                            reinterpret_cast<const char*>(bytes.data()), size, base_dir);
    if (!ok)
    {
        throw Error(path.string() + ": not a valid glTF 2.0 file: " + (error.empty() ? warning : error));
    }
    for (std::size_t i = 0; i < model.images.size(); ++i)
    {
        tinygltf::Image& image = model.images[i];
        if (image.bufferView >= 0)
        {
            const auto view =
                view_bytes(model, image.bufferView, path.string() + ": image " + std::to_string(i));
            image.image.assign(view.begin(), view.end());
        }
    }
    const GltfContext ctx{model, path};
    SceneReader reader{ctx, {}, {}, {}, true, true, {}, {}, {}};
    const int scene = model.defaultScene >= 0 ? model.defaultScene : (model.scenes.empty() ? -1 : 0);
    if (scene >= 0)
    {
        if (static_cast<std::size_t>(scene) >= model.scenes.size())
        {
            ctx.fail("the default scene " + std::to_string(scene) + " does not exist");
        }
        for (const int node : model.scenes[static_cast<std::size_t>(scene)].nodes)
        {
            reader.add_node(node, Eigen::Matrix4f::Identity(), 0);
        }
    }
    else
    {
        for (std::size_t m = 0; m < model.meshes.size(); ++m)
        {
            for (std::size_t p = 0; p < model.meshes[m].primitives.size(); ++p)
            {
                reader.add_primitive(model.meshes[m], p, Eigen::Matrix4f::Identity());
            }
        }
    }
    for (std::size_t i = 0; i < reader.uvs.size(); ++i)
    {
        reader.builder.set_uv_once(static_cast<std::uint32_t>(i), reader.uvs[i]);
        reader.builder.set_normal_once(static_cast<std::uint32_t>(i), reader.normals[i]);
    }
    Mesh mesh = reader.builder.finish(reader.all_uvs && !reader.uvs.empty(), reader.all_normals);
    for (auto& part : mesh.parts)
    {
        for (const auto& [name, material_index] : reader.part_materials)
        {
            if (name != part.name || material_index < 0 ||
                material_index >= static_cast<int>(model.materials.size()))
            {
                continue;
            }
            const auto& pbr = model.materials[static_cast<std::size_t>(material_index)].pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() >= 3)
            {
                part.diffuse_color = {static_cast<float>(pbr.baseColorFactor[0]),
                                      static_cast<float>(pbr.baseColorFactor[1]),
                                      static_cast<float>(pbr.baseColorFactor[2])};
            }
            const int texture = pbr.baseColorTexture.index;
            if (texture >= 0 && texture < static_cast<int>(model.textures.size()) &&
                mesh.diffuse_texture.empty() && mesh.embedded_texture.empty())
            {
                const int source = model.textures[static_cast<std::size_t>(texture)].source;
                if (source >= 0 && source < static_cast<int>(model.images.size()))
                {
                    const auto& image = model.images[static_cast<std::size_t>(source)];
                    if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0)
                    {
                        mesh.diffuse_texture = path.parent_path() / image.uri;
                    }
                    else
                    {
                        mesh.embedded_texture = image.image;
                    }
                }
            }
        }
    }
    detail::finish_mesh(mesh, path, options);
    return mesh;
}

} // namespace facedrive::head
