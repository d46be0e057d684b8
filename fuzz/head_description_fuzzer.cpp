// Head description reader (*.head.json, head/head_description.hpp) over the core JSON reader.
#include "fuzz_support.hpp"
#include "head/head_description.hpp"

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    fuzz::accepts(
        [&]
        { (void)head::parse_head_description(fuzz::as_text(data, size), "/nonexistent/fuzz.head.json"); });
    return 0;
}
