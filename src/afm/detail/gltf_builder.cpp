#include "afm/detail/gltf_builder.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

namespace facedrive::afm::detail
{

namespace
{

int type_for_components(int components)
{
    switch (components)
    {
    case 1:
        return TINYGLTF_TYPE_SCALAR;
    case 2:
        return TINYGLTF_TYPE_VEC2;
    case 3:
        return TINYGLTF_TYPE_VEC3;
    case 4:
        return TINYGLTF_TYPE_VEC4;
    case 16:
        return TINYGLTF_TYPE_MAT4;
    default:
        throw Error("glTF: unsupported component count " + std::to_string(components));
    }
}

void min_max(const float* data, std::size_t count, int components, tinygltf::Accessor& accessor)
{
    accessor.minValues.assign(static_cast<std::size_t>(components), std::numeric_limits<double>::max());
    accessor.maxValues.assign(static_cast<std::size_t>(components), std::numeric_limits<double>::lowest());
    if (count == 0)
    {
        std::fill(accessor.minValues.begin(), accessor.minValues.end(), 0.0);
        std::fill(accessor.maxValues.begin(), accessor.maxValues.end(), 0.0);
    }
    for (std::size_t i = 0; i < count; ++i)
    {
        for (int c = 0; c < components; ++c)
        {
            const double v = data[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)];
            accessor.minValues[static_cast<std::size_t>(c)] =
                std::min(accessor.minValues[static_cast<std::size_t>(c)], v);
            accessor.maxValues[static_cast<std::size_t>(c)] =
                std::max(accessor.maxValues[static_cast<std::size_t>(c)], v);
        }
    }
}

} // namespace

GltfBuilder::GltfBuilder()
{
    model_.asset.version = "2.0";
    model_.asset.generator = "facedrive";
    model_.buffers.emplace_back();
}

int GltfBuilder::add_view(const void* data, std::size_t bytes, int target)
{
    auto& buffer = model_.buffers[0].data;
    while (buffer.size() % 4 != 0)
    {
        buffer.push_back(0);
    }
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const std::uint8_t*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size()) - 1;
}

int GltfBuilder::add_float_accessor(const float* data, std::size_t count, int components, bool with_min_max,
                                    int target)
{
    tinygltf::Accessor accessor;
    accessor.bufferView =
        add_view(data, count * static_cast<std::size_t>(components) * sizeof(float), target);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = count;
    accessor.type = type_for_components(components);
    if (with_min_max)
    {
        min_max(data, count, components, accessor);
    }
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
}

int GltfBuilder::add_vec3_maybe_sparse(const Eigen::Matrix3Xf& values, bool with_min_max)
{
    const auto count = static_cast<std::size_t>(values.cols());
    std::vector<std::uint32_t> nonzero;
    for (Eigen::Index i = 0; i < values.cols(); ++i)
    {
        if (values.col(i).cwiseAbs().maxCoeff() != 0.0f)
        {
            nonzero.push_back(static_cast<std::uint32_t>(i));
        }
    }
    // Sparse costs 16 bytes per stored vertex against 12 per vertex dense.
    if (nonzero.size() * 16 >= count * 12)
    {
        return add_float_accessor(values.data(), count, 3, with_min_max, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    tinygltf::Accessor accessor;
    accessor.bufferView = -1; // all zeros except the sparse entries
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    accessor.count = count;
    accessor.type = TINYGLTF_TYPE_VEC3;
    if (with_min_max)
    {
        min_max(values.data(), count, 3, accessor);
    }
    if (!nonzero.empty())
    {
        std::vector<float> packed(nonzero.size() * 3);
        for (std::size_t k = 0; k < nonzero.size(); ++k)
        {
            for (int c = 0; c < 3; ++c)
            {
                packed[k * 3 + static_cast<std::size_t>(c)] = values(c, nonzero[k]);
            }
        }
        accessor.sparse.isSparse = true;
        accessor.sparse.count = static_cast<int>(nonzero.size());
        accessor.sparse.indices.bufferView = add_view(nonzero.data(), nonzero.size() * 4, 0);
        accessor.sparse.indices.byteOffset = 0;
        accessor.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        accessor.sparse.values.bufferView = add_view(packed.data(), packed.size() * 4, 0);
        accessor.sparse.values.byteOffset = 0;
    }
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
}

int GltfBuilder::add_index_accessor(std::span<const std::uint32_t> indices)
{
    tinygltf::Accessor accessor;
    accessor.bufferView =
        add_view(indices.data(), indices.size_bytes(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    accessor.count = indices.size();
    accessor.type = TINYGLTF_TYPE_SCALAR;
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
}

int GltfBuilder::add_u8_vec4_accessor(std::span<const std::uint8_t> data)
{
    tinygltf::Accessor accessor;
    accessor.bufferView = add_view(data.data(), data.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    accessor.count = data.size() / 4;
    accessor.type = TINYGLTF_TYPE_VEC4;
    model_.accessors.push_back(accessor);
    return static_cast<int>(model_.accessors.size()) - 1;
}

void GltfBuilder::write_glb(const std::filesystem::path& path)
{
    tinygltf::TinyGLTF writer;
    model_.buffers[0].uri.clear();
    while (model_.buffers[0].data.size() % 4 != 0)
    {
        model_.buffers[0].data.push_back(0);
    }
    write_file_atomically(path,
                          [&](std::ostream& out)
                          {
                              if (!writer.WriteGltfSceneToStream(&model_, out, false, true))
                              {
                                  throw Error(path.string() +
                                              ": tinygltf could not serialise the glTF model");
                              }
                          });
}

tinygltf::Model load_glb(std::span<const std::uint8_t> bytes, const std::string& what)
{
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                             const unsigned char*, int, void*) { return true; },
                          nullptr);
    tinygltf::Model model;
    std::string err;
    std::string warn;
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
    {
        throw Error(what + ": too large for a glTF binary");
    }
    // No base directory: an AFM file is self-contained, so URIs to other files are not followed.
    if (!loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                     static_cast<unsigned int>(bytes.size()), "/nonexistent"))
    {
        throw Error(what + ": not a readable glTF binary (.glb): " + (err.empty() ? warn : err));
    }
    return model;
}

tinygltf::Model load_glb(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw Error(path.string() + (std::filesystem::exists(path) ? ": not readable" : ": no such file"));
    }
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                          std::istreambuf_iterator<char>()};
    return load_glb(bytes, path.string());
}

} // namespace facedrive::afm::detail
