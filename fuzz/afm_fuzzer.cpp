// Animatable face model reader (.afm.glb, afm/gltf_io.hpp): tinygltf's GLB parse, then facedrive's own
// reading of the accessors, morph targets and extras, then validation.
#include "afm/detail/gltf_builder.hpp"
#include "fuzz_support.hpp"

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    fuzz::accepts(
        [&]
        {
            (void)afm::detail::parse_face_model(afm::detail::load_glb({data, size}, "fuzz.afm.glb"),
                                                "fuzz.afm.glb");
        });
    return 0;
}
