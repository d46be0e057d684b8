// The one way facedrive reads JSON (data tables, head descriptions, rule files, JSON-lines records):
// strict RFC 8259 JSON (no comments, no trailing commas), bounded in size and nesting depth so a hostile or
// damaged file cannot exhaust memory or the stack of the code that walks the result, and one error style:
// "FILE:LINE:COLUMN: not valid JSON: what the parser expected". nlohmann::json is only forward-declared here;
// callers include <nlohmann/json.hpp> in their .cpp files.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string_view>

namespace facedrive
{

struct JsonLimits
{
    std::size_t max_bytes = std::size_t{64} << 20; // a larger file is refused before it is read
    int max_depth = 64;                            // arrays/objects nested deeper are refused
};

// Reads and parses a whole file. `what` names the kind of file in the "cannot open" message ("head
// description"); it may be empty. Throws Error naming the file (and line and column for syntax errors).
[[nodiscard]] nlohmann::json read_json_file(const std::filesystem::path& file, std::string_view what = {},
                                            const JsonLimits& limits = {});

// Parses `text`, which begins at line `first_line` of `source` (a JSON-lines file passes each record
// with its own line number); errors read "SOURCE:LINE:COLUMN: not valid JSON: ...".
[[nodiscard]] nlohmann::json parse_json(std::string_view text, const std::filesystem::path& source,
                                        std::size_t first_line = 1, const JsonLimits& limits = {});

// The value at `key` of object `doc` read from `file`, checked to be a number in [lo, hi]; nullptr when the
// key is absent (the option keeps its default). Throws Error "FILE: "KEY" must be a number in [LO, HI]".
[[nodiscard]] const nlohmann::json* number_in_range(const nlohmann::json& doc, const char* key, double lo,
                                                    double hi, const std::filesystem::path& file);
// The same for a key that must be present: its value; throws Error "FILE: "KEY" is missing (a number in
// [LO, HI])" when it is absent.
[[nodiscard]] double required_number_in_range(const nlohmann::json& doc, const char* key, double lo,
                                              double hi, const std::filesystem::path& file);

} // namespace facedrive
