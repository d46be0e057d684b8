// Candide-3 .wfm reader (candide/model.hpp).
#include "candide/model.hpp"
#include "fuzz_support.hpp"

#include <sstream>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    std::istringstream in{std::string(fuzz::as_text(data, size))};
    fuzz::accepts([&] { (void)candide::parse_model(in, "fuzz.wfm"); });
    return 0;
}
