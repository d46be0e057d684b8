// Typed, bounds-checked reads of glTF 2.0 accessors and buffer views (tinygltf models): the one place
// where facedrive turns a glTF file's bytes into numbers, used by the head mesh reader and the AFM reader.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <tiny_gltf.h>
#include <vector>

namespace facedrive::head
{

// Reads accessor `index` as floats, `components` per element (checks the element type): float, normalised
// or plain integer components, strided views, sparse accessors and accessors without a buffer view (zeros,
// their count bounded by the file's buffers). Throws Error with `what` (the file and the attribute) as
// context.
[[nodiscard]] std::vector<float> read_float_accessor(const tinygltf::Model& model, int index, int components,
                                                     const std::string& what);
// Reads accessor `index` as unsigned indices (byte, short or int scalars with a buffer view).
[[nodiscard]] std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int index,
                                                             const std::string& what);
// The bytes of a buffer view, checked to lie inside its buffer.
[[nodiscard]] std::span<const std::uint8_t> view_bytes(const tinygltf::Model& model, int view,
                                                       const std::string& what);

} // namespace facedrive::head
