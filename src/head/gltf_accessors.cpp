// Typed, bounds-checked reads of glTF 2.0 accessors on tinygltf: float attributes (float, normalised or
// plain integer components, strided, sparse, or without a buffer view) and unsigned indices. Every count,
// offset and stride comes from the file, so each read is checked against its buffer before anything of
// that size is allocated. Shared by the head mesh reader and the AFM reader above it.
#include "head/gltf_accessors.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cstring>

namespace facedrive::head
{
namespace
{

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

} // namespace facedrive::head
