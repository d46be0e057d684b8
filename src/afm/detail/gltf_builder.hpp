// Internal: a small layer over tinygltf for building and loading glTF 2.0 binary files: one buffer, tightly
// packed 4-byte-aligned views, accessors with the min/max the spec requires, sparse float accessors, and
// conversion between nlohmann::json (used only in .cpp files) and tinygltf extras. Accessors are read
// back through head/gltf_accessors.hpp, shared with the head mesh reader.
#pragma once

#include "afm/face_model.hpp"

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <tiny_gltf.h>
#include <vector>

namespace facedrive::afm::detail
{

class GltfBuilder
{
public:
    GltfBuilder();

    tinygltf::Model& model() noexcept { return model_; }

    // Appends bytes as a new buffer view; target 0 means none (e.g. sparse data, images, animation).
    int add_view(const void* data, std::size_t bytes, int target);

    // Float accessors (VEC2/VEC3/VEC4/SCALAR by `components`) over column-major data, count = columns.
    int add_float_accessor(const float* data, std::size_t count, int components, bool with_min_max,
                           int target);
    // A VEC3 float accessor storing only the nonzero columns as a sparse accessor when that is smaller;
    // min/max over all columns (POSITION targets need them).
    int add_vec3_maybe_sparse(const Eigen::Matrix3Xf& values, bool with_min_max);
    int add_index_accessor(std::span<const std::uint32_t> indices);
    int add_u8_vec4_accessor(std::span<const std::uint8_t> data);

    // Writes GLB atomically.
    void write_glb(const std::filesystem::path& path);

private:
    tinygltf::Model model_;
};

// Loads a .glb (without decoding images); throws Error naming the file.
[[nodiscard]] tinygltf::Model load_glb(const std::filesystem::path& path);
// The same from the file's bytes (`what` names them in errors); external URIs are not followed.
[[nodiscard]] tinygltf::Model load_glb(std::span<const std::uint8_t> bytes, const std::string& what);

// Adds the face model's mesh (one primitive, its targets, material, texture and extras); returns the mesh
// index. Adds no node or scene.
int add_face_model_mesh(GltfBuilder& builder, const FaceModel& model);

// Parses the first mesh of a facedrive AFM file (written by add_face_model_mesh).
[[nodiscard]] FaceModel parse_face_model(const tinygltf::Model& gltf, const std::string& what);

} // namespace facedrive::afm::detail
