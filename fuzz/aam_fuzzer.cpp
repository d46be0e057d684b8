// .aam model reader (aam/model_file.hpp). The file's checksum would stop nearly every mutation at the door,
// so an input whose first byte is even is taken as a payload and framed with a valid header and checksum
// (the reader's size checks and level parsing are what is fuzzed); an odd first byte passes the rest of
// the input as the whole file (the header checks).
#include "aam/model_file.hpp"
#include "fuzz_support.hpp"

#include <cstring>

using namespace facedrive;

namespace
{
std::uint64_t fnv1a64(const char* data, std::size_t size)
{
    std::uint64_t hash = 1469598103934665603ull;
    for (std::size_t i = 0; i < size; ++i)
    {
        hash = (hash ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
    }
    return hash;
}

std::string framed(std::string_view payload)
{
    std::string out("FDAAM\r\n\x1a", 8);
    const auto append = [&out](auto value)
    { out.append(reinterpret_cast<const char*>(&value), sizeof value); };
    append(aam::aam_format_version);
    append(std::uint32_t{0});
    append(static_cast<std::uint64_t>(payload.size()));
    out += payload;
    append(fnv1a64(payload.data(), payload.size()));
    return out;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0)
    {
        return 0;
    }
    const auto rest = fuzz::as_text(data + 1, size - 1);
    const std::string bytes = (data[0] & 1) == 0 ? framed(rest) : std::string(rest);
    fuzz::accepts([&] { (void)aam::deserialise_model(bytes, "fuzz.aam"); });
    return 0;
}
