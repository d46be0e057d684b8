// The core JSON reader (core/json_file.hpp) every JSON-reading module goes through: bounded depth and
// size, one error style; an accepted document must serialise and parse back to itself.
#include "core/json_file.hpp"
#include "fuzz_support.hpp"

#include <nlohmann/json.hpp>

using namespace facedrive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    nlohmann::json document;
    if (!fuzz::accepts([&] { document = parse_json(fuzz::as_text(data, size), "fuzz.json"); }))
    {
        return 0;
    }
    const std::string text = document.dump();
    nlohmann::json again;
    if (!fuzz::accepts([&] { again = parse_json(text, "dumped.json"); }))
    {
        fuzz::finding("dump() of an accepted document does not parse: " + text.substr(0, 200));
    }
    if (again.dump() != text)
    {
        fuzz::finding("a JSON document changed through dump and parse: " + text.substr(0, 200));
    }
    return 0;
}
