// .pts landmark reader (core/pts_file.hpp).
#include "core/pts_file.hpp"
#include "fuzz_support.hpp"

#include <sstream>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    std::istringstream in{std::string(fuzz::as_text(data, size))};
    fuzz::accepts([&] { (void)read_pts(in, "fuzz.pts"); });
    return 0;
}
