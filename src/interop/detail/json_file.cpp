#include "interop/detail/json_file.hpp"

#include "core/error.hpp"

#include <fstream>

namespace facedrive::interop::detail
{

nlohmann::json read_json(const std::filesystem::path& file)
{
    std::ifstream in(file);
    if (!in)
    {
        throw Error(file.string() + ": cannot open");
    }
    try
    {
        return nlohmann::json::parse(in);
    }
    catch (const nlohmann::json::exception& e)
    {
        throw Error(file.string() + ": not valid JSON: " + e.what());
    }
}

} // namespace facedrive::interop::detail
