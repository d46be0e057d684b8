#include "core/json_file.hpp"

#include "core/error.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace facedrive
{
namespace
{

struct TooDeep
{
};

// "LINE:COLUMN" (1-based) of byte `offset` of `text`, counting from `first_line`.
std::string line_and_column(std::string_view text, std::size_t offset, std::size_t first_line)
{
    offset = std::min(offset, text.size());
    std::size_t line = first_line;
    std::size_t line_start = 0;
    for (std::size_t i = 0; i < offset; ++i)
    {
        if (text[i] == '\n')
        {
            ++line;
            line_start = i + 1;
        }
    }
    return std::to_string(line) + ":" + std::to_string(offset - line_start + 1);
}

// nlohmann's message without its "[json.exception.parse_error.101] parse error at line 1, column 2: "
// prefix (the position is given in our own FILE:LINE:COLUMN form).
std::string parser_reason(const nlohmann::json::exception& e)
{
    const std::string_view message = e.what();
    if (const auto column = message.find("column "); column != std::string_view::npos)
    {
        if (const auto colon = message.find(": ", column); colon != std::string_view::npos)
        {
            return std::string(message.substr(colon + 2));
        }
    }
    if (const auto bracket = message.find("] "); bracket != std::string_view::npos)
    {
        return std::string(message.substr(bracket + 2));
    }
    return std::string(message);
}

} // namespace

nlohmann::json parse_json(std::string_view text, const std::filesystem::path& source, std::size_t first_line,
                          const JsonLimits& limits)
{
    if (text.size() > limits.max_bytes)
    {
        throw Error(at_file_line(source, first_line,
                                 "JSON text of " + std::to_string(text.size()) +
                                     " bytes is over the limit of " + std::to_string(limits.max_bytes)));
    }
    const auto depth_guard = [&limits](int depth, nlohmann::json::parse_event_t, nlohmann::json&)
    {
        if (depth >= limits.max_depth) // depth counts from 0 at the outermost value
        {
            throw TooDeep{};
        }
        return true;
    };
    try
    {
        return nlohmann::json::parse(text.begin(), text.end(), depth_guard, true, false);
    }
    catch (const nlohmann::json::parse_error& e)
    {
        // e.byte is 1-based and points just past the offending character.
        const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
        throw Error(source.string() + ":" + line_and_column(text, offset, first_line) +
                    ": not valid JSON: " + parser_reason(e));
    }
    catch (const nlohmann::json::out_of_range& e)
    {
        // A number beyond double's range (406: "number overflow parsing '1e999'") comes without a byte
        // offset; the number's first occurrence in the text locates it.
        const std::string reason = parser_reason(e);
        std::size_t offset = 0;
        if (const auto open = reason.find('\''), close = reason.rfind('\'');
            open != std::string::npos && close > open + 1)
        {
            offset = std::min(text.find(reason.substr(open + 1, close - open - 1)), text.size());
        }
        throw Error(source.string() + ":" + line_and_column(text, offset, first_line) +
                    ": not valid JSON: " + reason);
    }
    catch (const TooDeep&)
    {
        throw Error(at_file_line(source, first_line,
                                 "JSON nests arrays and objects deeper than " +
                                     std::to_string(limits.max_depth) + " levels"));
    }
}

nlohmann::json read_json_file(const std::filesystem::path& file, std::string_view what,
                              const JsonLimits& limits)
{
    const std::string kind = what.empty() ? std::string() : " (" + std::string(what) + ")";
    std::ifstream in(file, std::ios::binary);
    if (!in)
    {
        throw Error(file.string() + ": cannot open" + kind +
                    (std::filesystem::exists(file) ? ": not readable" : ": no such file"));
    }
    // Read at most max_bytes + 1 so a huge (or endless) input is refused without being held in memory.
    std::string text;
    char chunk[1 << 16];
    while (in && text.size() <= limits.max_bytes)
    {
        in.read(chunk, sizeof chunk);
        text.append(chunk, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad())
    {
        throw Error(file.string() + ": read error" + kind);
    }
    if (text.size() > limits.max_bytes)
    {
        throw Error(file.string() + ": over the " + std::to_string(limits.max_bytes) +
                    "-byte limit for a JSON file" + kind);
    }
    return parse_json(text, file, 1, limits);
}

const nlohmann::json* number_in_range(const nlohmann::json& doc, const char* key, double lo, double hi,
                                      const std::filesystem::path& file)
{
    const auto it = doc.find(key);
    if (it == doc.end())
    {
        return nullptr;
    }
    if (!it->is_number() || it->get<double>() < lo || it->get<double>() > hi)
    {
        throw Error(file.string() + ": \"" + key + "\" must be a number in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
    }
    return &*it;
}

double required_number_in_range(const nlohmann::json& doc, const char* key, double lo, double hi,
                                const std::filesystem::path& file)
{
    const nlohmann::json* value = number_in_range(doc, key, lo, hi, file);
    if (value == nullptr)
    {
        throw Error(file.string() + ": \"" + key + "\" is missing (a number in [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "])");
    }
    return value->get<double>();
}

} // namespace facedrive
