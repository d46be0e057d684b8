// .fap reader (mpeg4/fap_file.hpp), lenient and strict; every accepted file must survive a write and a
// re-read unchanged (the writer's promise of bit-identical round trips).
#include "fuzz_support.hpp"
#include "mpeg4/fap_file.hpp"

#include <sstream>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(fuzz::as_text(data, size));
    mpeg4::FapReadResult lenient;
    const bool accepted = fuzz::accepts(
        [&]
        {
            std::istringstream in(text);
            lenient = mpeg4::read_fap_stream(in, "fuzz.fap", {});
        });
    fuzz::accepts(
        [&]
        {
            std::istringstream in(text);
            (void)mpeg4::read_fap_stream(in, "fuzz.fap", {.strict = true, .hold_masked_values = false});
        });
    if (!accepted)
    {
        return 0;
    }
    std::ostringstream out;
    if (!fuzz::accepts([&] { mpeg4::write_fap_stream(out, lenient.sequence); }))
    {
        return 0; // e.g. a name with characters the header cannot carry
    }
    mpeg4::FapReadResult again;
    if (!fuzz::accepts(
            [&]
            {
                std::istringstream in(out.str());
                again = mpeg4::read_fap_stream(in, "rewritten.fap", {});
            }))
    {
        fuzz::finding("a written .fap file does not read back:\n" + out.str());
    }
    if (!(again.sequence == lenient.sequence))
    {
        fuzz::finding("a .fap file read, written and read again changed:\n" + out.str());
    }
    return 0;
}
