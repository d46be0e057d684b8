#include "core/error.hpp"
#include "head/gltf_accessors.hpp"

#include <cstring>
#include <gtest/gtest.h>

namespace facedrive::head
{
namespace
{

// One buffer, one view over all of it; accessors added by the tests.
struct OneBufferModel
{
    tinygltf::Model model;

    explicit OneBufferModel(std::vector<unsigned char> bytes, int stride = 0)
    {
        model.buffers.emplace_back().data = std::move(bytes);
        tinygltf::BufferView view;
        view.buffer = 0;
        view.byteLength = model.buffers[0].data.size();
        view.byteStride = static_cast<std::size_t>(stride);
        model.bufferViews.push_back(view);
    }

    int add(int view, int type, int component_type, std::size_t count, std::size_t offset = 0,
            bool normalized = false)
    {
        tinygltf::Accessor a;
        a.bufferView = view;
        a.type = type;
        a.componentType = component_type;
        a.count = count;
        a.byteOffset = offset;
        a.normalized = normalized;
        model.accessors.push_back(a);
        return static_cast<int>(model.accessors.size()) - 1;
    }
};

template <typename T>
std::vector<unsigned char> bytes_of(const std::vector<T>& values)
{
    std::vector<unsigned char> out(values.size() * sizeof(T));
    std::memcpy(out.data(), values.data(), out.size());
    return out;
}

std::string error_of(const auto& read)
{
    try
    {
        read();
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return {};
}

TEST(GltfAccessors, StridedFloatsSkipTheInterleavedBytes)
{
    // Two VEC2 elements, each followed by one float of another attribute: stride 12 bytes.
    OneBufferModel m(bytes_of(std::vector<float>{1, 2, 99, 3, 4, 99}), 12);
    const int a = m.add(0, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT, 2);
    EXPECT_EQ(read_float_accessor(m.model, a, 2, "test"), (std::vector<float>{1, 2, 3, 4}));
}

TEST(GltfAccessors, NormalisedIntegersMapToUnitRange)
{
    OneBufferModel m(bytes_of(std::vector<std::uint16_t>{0, 65535, 32768, 0}));
    const int normalised = m.add(0, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 2, 0, true);
    const auto uv = read_float_accessor(m.model, normalised, 2, "test");
    EXPECT_FLOAT_EQ(uv[1], 1.0f);
    EXPECT_NEAR(uv[2], 0.5f, 1e-4f);
    const int plain = m.add(0, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 2);
    EXPECT_FLOAT_EQ(read_float_accessor(m.model, plain, 2, "test")[1], 65535.0f);
}

TEST(GltfAccessors, SparseValuesLandOnZerosWithoutAView)
{
    // Sparse data: indices {2} (uint8, padded to 4 bytes), then one VEC3 value.
    std::vector<unsigned char> bytes{2, 0, 0, 0};
    const auto value = bytes_of(std::vector<float>{7, 8, 9});
    bytes.insert(bytes.end(), value.begin(), value.end());
    bytes.resize(bytes.size() + 24); // the zeros' count is bounded by the file's buffers: 3 VEC3 fit
    OneBufferModel m(bytes);
    m.model.bufferViews[0].byteLength = 4;
    tinygltf::BufferView values_view;
    values_view.buffer = 0;
    values_view.byteOffset = 4;
    values_view.byteLength = 12;
    m.model.bufferViews.push_back(values_view);
    const int a = m.add(-1, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 3);
    auto& sparse = m.model.accessors[static_cast<std::size_t>(a)].sparse;
    sparse.isSparse = true;
    sparse.count = 1;
    sparse.indices.bufferView = 0;
    sparse.indices.byteOffset = 0;
    sparse.values.byteOffset = 0;
    sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    sparse.values.bufferView = 1;
    EXPECT_EQ(read_float_accessor(m.model, a, 3, "test"), (std::vector<float>{0, 0, 0, 0, 0, 0, 7, 8, 9}));
}

TEST(GltfAccessors, IndicesOfEveryUnsignedWidth)
{
    OneBufferModel m(bytes_of(std::vector<std::uint16_t>{3, 1, 2, 0}));
    const int shorts = m.add(0, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, 4);
    EXPECT_EQ(read_index_accessor(m.model, shorts, "test"), (std::vector<std::uint32_t>{3, 1, 2, 0}));
    const int bytes = m.add(0, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, 2);
    EXPECT_EQ(read_index_accessor(m.model, bytes, "test"), (std::vector<std::uint32_t>{3, 0}));
}

TEST(GltfAccessors, ReadsPastTheDataNameTheContextAndAllocateNothing)
{
    OneBufferModel m(bytes_of(std::vector<float>{1, 2, 3}));
    const int too_long = m.add(0, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 2);
    const auto past =
        error_of([&] { (void)read_float_accessor(m.model, too_long, 3, "head.glb: POSITION"); });
    EXPECT_NE(past.find("head.glb: POSITION (accessor 0): accessor data runs past the end of buffer view 0"),
              std::string::npos)
        << past;
    const int huge = m.add(-1, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, std::size_t{1} << 40);
    const auto unbacked = error_of([&] { (void)read_float_accessor(m.model, huge, 3, "test"); });
    EXPECT_NE(unbacked.find("more than the file's buffers could describe"), std::string::npos) << unbacked;
    EXPECT_NE(error_of([&] { (void)read_float_accessor(m.model, too_long, 2, "test"); }).find("components"),
              std::string::npos);
    EXPECT_NE(error_of([&] { (void)read_index_accessor(m.model, 7, "test"); }).find("does not exist"),
              std::string::npos);
}

} // namespace
} // namespace facedrive::head
