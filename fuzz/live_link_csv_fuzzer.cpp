// Live Link Face CSV reader (interop/live_link_csv.hpp); every accepted take must survive a write and a
// re-read with the same number of frames (the writer's exact layout is the reader's own input).
#include "fuzz_support.hpp"
#include "interop/live_link_csv.hpp"

#include <cstdlib>
#include <sstream>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string_view text = fuzz::as_text(data, size);
    interop::LiveLinkTake take;
    if (!fuzz::accepts([&] { take = interop::parse_live_link_csv(text, "fuzz.csv"); }))
    {
        return 0;
    }
    std::ostringstream out;
    if (!fuzz::accepts([&] { interop::write_live_link_stream(out, take); }))
    {
        return 0; // e.g. a value the layout cannot carry
    }
    interop::LiveLinkTake again;
    if (!fuzz::accepts([&] { again = interop::parse_live_link_csv(out.str(), "rewritten.csv"); }) ||
        again.frames.size() != take.frames.size())
    {
        std::abort(); // the writer produced a file its own reader refuses or reads differently
    }
    return 0;
}
