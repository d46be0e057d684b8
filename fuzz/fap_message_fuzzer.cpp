// The live stream's binary FAP message parser (serve/fap_message.hpp); every accepted message must encode
// back to a message that parses to the same frame number, mask and sequence.
#include "fuzz_support.hpp"
#include "serve/fap_message.hpp"

#include <cstdlib>
#include <span>
#include <vector>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    serve::StreamFrame frame;
    if (!fuzz::accepts([&] { frame = serve::parse_fap_message(std::span<const std::uint8_t>(data, size)); }))
    {
        return 0;
    }
    std::vector<std::uint8_t> bytes;
    serve::StreamFrame again;
    if (!fuzz::accepts(
            [&]
            {
                serve::encode_fap_message(frame, bytes);
                again = serve::parse_fap_message(bytes);
            }) ||
        again.sequence != frame.sequence || again.faps.mask != frame.faps.mask ||
        again.faps.frame_number != frame.faps.frame_number)
    {
        std::abort();
    }
    return 0;
}
