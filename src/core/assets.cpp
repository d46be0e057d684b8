#include "core/assets.hpp"

#include "core/error.hpp"

#include <cstdlib>

#ifndef FACEDRIVE_DATA_DIR
#define FACEDRIVE_DATA_DIR "data"
#endif
#ifndef FACEDRIVE_DEFAULT_ASSETS
#define FACEDRIVE_DEFAULT_ASSETS "../shared/assets"
#endif

namespace facedrive
{

std::filesystem::path assets_root()
{
    if (const char* env = std::getenv("FACEDRIVE_ASSETS"); env != nullptr && *env != '\0')
    {
        return std::filesystem::path(env);
    }
    return std::filesystem::path(FACEDRIVE_DEFAULT_ASSETS).lexically_normal();
}

std::filesystem::path asset_path(std::string_view relative)
{
    const auto root = assets_root();
    const auto path = root / relative;
    if (!std::filesystem::exists(path))
    {
        const char* env = std::getenv("FACEDRIVE_ASSETS");
        throw Error("asset not found: " + path.string() +
                    (env != nullptr && *env != '\0' ? " (FACEDRIVE_ASSETS=" + std::string(env) + ")"
                                                    : " (FACEDRIVE_ASSETS is not set; set it to the folder "
                                                      "that holds candide/, faces/, heads/, video/, fap/)"));
    }
    return path;
}

std::filesystem::path data_root()
{
    if (const char* env = std::getenv("FACEDRIVE_DATA"); env != nullptr && *env != '\0')
    {
        return std::filesystem::path(env);
    }
    return std::filesystem::path(FACEDRIVE_DATA_DIR);
}

std::filesystem::path data_path(std::string_view relative)
{
    const auto root = data_root();
    auto path = root / relative;
    if (!std::filesystem::exists(path))
    {
        throw Error(path.string() + ": data file not found (data root " + root.string() +
                    "; set FACEDRIVE_DATA to the repository's data/ folder)");
    }
    return path;
}

} // namespace facedrive
