// glTF 2.0 mesh reader (head/mesh_io.hpp), .gltf JSON and .glb binary (by the "glTF" magic), with tinygltf
// underneath. Relative URIs resolve in a folder that does not exist, so only data: URIs and the GLB
// buffer are read.
#include "fuzz_support.hpp"
#include "head/mesh_io.hpp"

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    fuzz::accepts([&] { (void)head::parse_gltf({data, size}, "/nonexistent/fuzz.gltf"); });
    return 0;
}
