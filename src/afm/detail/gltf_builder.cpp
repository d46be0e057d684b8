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

int components_for_type(int type)
{
    switch (type)
    {
    case TINYGLTF_TYPE_SCALAR:
        return 1;
    case TINYGLTF_TYPE_VEC2:
        return 2;
    case TINYGLTF_TYPE_VEC3:
        return 3;
    case TINYGLTF_TYPE_VEC4:
        return 4;
    case TINYGLTF_TYPE_MAT4:
        return 16;
    default:
        return 0;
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

// Element i of an accessor's raw bytes as float (float or normalised integer components).
float component_as_float(const std::uint8_t* p, int component_type, bool normalized)
{
    switch (component_type)
    {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
    {
        float f;
        std::memcpy(&f, p, 4);
        return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized ? *p / 255.0f : *p;
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    {
        const auto v = static_cast<float>(static_cast<std::int8_t>(*p));
        return normalized ? std::max(v / 127.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
    {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0f : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return normalized ? std::max(v / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    default:
        throw Error("glTF: unsupported component type " + std::to_string(component_type));
    }
}

std::uint32_t index_value(const std::uint8_t* p, int component_type)
{
    switch (component_type)
    {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
    {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    default:
        throw Error("glTF: index component type " + std::to_string(component_type) + " is not unsigned");
    }
}

// Start of the bytes of element 0 of an accessor-like (view, offset) pair, with stride and checked extent.
const std::uint8_t* element_base(const tinygltf::Model& model, int view_index, std::size_t offset,
                                 std::size_t count, std::size_t element_bytes, std::size_t& stride,
                                 const std::string& what)
{
    const auto bytes = view_bytes(model, view_index, what);
    const auto& view = model.bufferViews[static_cast<std::size_t>(view_index)];
    stride = view.byteStride != 0 ? view.byteStride : element_bytes;
    // Written so that no product or sum can wrap around (count and offsets come from the file).
    const bool fits =
        offset <= bytes.size() && element_bytes <= bytes.size() - offset &&
        (count == 0 || stride == 0 || count - 1 <= (bytes.size() - offset - element_bytes) / stride);
    if (!fits)
    {
        throw Error(what + ": accessor data runs past the end of buffer view " + std::to_string(view_index));
    }
    return bytes.data() + offset;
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

std::span<const std::uint8_t> view_bytes(const tinygltf::Model& model, int view, const std::string& what)
{
    if (view < 0 || static_cast<std::size_t>(view) >= model.bufferViews.size())
    {
        throw Error(what + ": buffer view " + std::to_string(view) + " does not exist");
    }
    const auto& v = model.bufferViews[static_cast<std::size_t>(view)];
    if (v.buffer < 0 || static_cast<std::size_t>(v.buffer) >= model.buffers.size())
    {
        throw Error(what + ": buffer view " + std::to_string(view) + " names a missing buffer");
    }
    const auto& data = model.buffers[static_cast<std::size_t>(v.buffer)].data;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
    {
        throw Error(what + ": buffer view " + std::to_string(view) + " runs past the end of its buffer");
    }
    return {data.data() + v.byteOffset, v.byteLength};
}

std::vector<float> read_float_accessor(const tinygltf::Model& model, int index, int components,
                                       const std::string& what)
{
    if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    {
        throw Error(what + ": accessor " + std::to_string(index) + " does not exist");
    }
    const auto& a = model.accessors[static_cast<std::size_t>(index)];
    const std::string context = what + " (accessor " + std::to_string(index) + ")";
    if (components_for_type(a.type) != components)
    {
        throw Error(context + ": expected " + std::to_string(components) + " components per element");
    }
    const auto n = static_cast<std::size_t>(components);
    const int component_size = tinygltf::GetComponentSizeInBytes(a.componentType);
    if (component_size <= 0)
    {
        throw Error(context + ": unknown component type " + std::to_string(a.componentType));
    }
    const auto component_bytes = static_cast<std::size_t>(component_size);
    const std::uint8_t* base = nullptr;
    std::size_t stride = 0;
    if (a.bufferView >= 0)
    {
        base = element_base(model, a.bufferView, a.byteOffset, a.count, component_bytes * n, stride, context);
    }
    else
    {
        // All zeros (plus sparse values): no data backs the count, so bound it by the file's own buffers
        // (an AFM target has as many elements as the neutral mesh, whose positions the buffer holds).
        std::size_t buffer_bytes = 0;
        for (const auto& buffer : model.buffers)
        {
            buffer_bytes += buffer.data.size();
        }
        if (a.count > buffer_bytes / (component_bytes * n))
        {
            throw Error(context + ": " + std::to_string(a.count) +
                        " elements without a buffer view is more than the file's buffers could describe");
        }
    }
    std::vector<float> out(a.count * n, 0.0f);
    if (base != nullptr)
    {
        for (std::size_t i = 0; i < a.count; ++i)
        {
            for (std::size_t c = 0; c < n; ++c)
            {
                out[i * n + c] = component_as_float(base + i * stride + c * component_bytes, a.componentType,
                                                    a.normalized);
            }
        }
    }
    if (a.sparse.isSparse)
    {
        const auto count = static_cast<std::size_t>(a.sparse.count);
        const auto index_bytes =
            static_cast<std::size_t>(tinygltf::GetComponentSizeInBytes(a.sparse.indices.componentType));
        std::size_t index_stride = 0;
        std::size_t value_stride = 0;
        const auto* indices = element_base(model, a.sparse.indices.bufferView,
                                           static_cast<std::size_t>(a.sparse.indices.byteOffset), count,
                                           index_bytes, index_stride, context + " sparse indices");
        const auto* values = element_base(model, a.sparse.values.bufferView,
                                          static_cast<std::size_t>(a.sparse.values.byteOffset), count,
                                          component_bytes * n, value_stride, context + " sparse values");
        index_stride = index_bytes; // sparse views are tightly packed by the spec
        value_stride = component_bytes * n;
        for (std::size_t k = 0; k < count; ++k)
        {
            const std::size_t i = index_value(indices + k * index_stride, a.sparse.indices.componentType);
            if (i >= a.count)
            {
                throw Error(context + ": sparse index " + std::to_string(i) + " out of range");
            }
            for (std::size_t c = 0; c < n; ++c)
            {
                out[i * n + c] = component_as_float(values + k * value_stride + c * component_bytes,
                                                    a.componentType, a.normalized);
            }
        }
    }
    return out;
}

std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int index,
                                               const std::string& what)
{
    if (index < 0 || static_cast<std::size_t>(index) >= model.accessors.size())
    {
        throw Error(what + ": index accessor " + std::to_string(index) + " does not exist");
    }
    const auto& a = model.accessors[static_cast<std::size_t>(index)];
    const std::string context = what + " (accessor " + std::to_string(index) + ")";
    if (a.type != TINYGLTF_TYPE_SCALAR || a.bufferView < 0 || a.sparse.isSparse)
    {
        throw Error(context + ": indices must be a plain scalar accessor");
    }
    const auto bytes = static_cast<std::size_t>(tinygltf::GetComponentSizeInBytes(a.componentType));
    std::size_t stride = 0;
    const auto* base = element_base(model, a.bufferView, a.byteOffset, a.count, bytes, stride, context);
    std::vector<std::uint32_t> out(a.count);
    for (std::size_t i = 0; i < a.count; ++i)
    {
        out[i] = index_value(base + i * stride, a.componentType);
    }
    return out;
}

} // namespace facedrive::afm::detail
