// facedrive assets: where the shared assets are looked for, and whether each one the tools use is there.
#include "app/subcommand.hpp"
#include "core/assets.hpp"

#include <filesystem>
#include <iostream>

namespace facedrive::app
{
namespace
{
const char* const known_assets[] = {
    "candide/candide3.wfm",
    "faces/cootes",
    "faces/others",
    "video/franck.webm",
    "heads/ict/generic_neutral_mesh.obj",
    "heads/leeperrysmith/LeePerrySmith.glb",
    "fap/anger.fap",
    "fap/joy.fap",
};

int list_assets()
{
    const auto root = assets_root();
    std::cout << "assets root: " << root.string() << "  (FACEDRIVE_ASSETS overrides)\n";
    int missing = 0;
    for (const char* relative : known_assets)
    {
        const bool present = std::filesystem::exists(root / relative);
        missing += present ? 0 : 1;
        std::cout << (present ? "  ok       " : "  MISSING  ") << relative << "\n";
    }
    return missing == 0 ? 0 : 1;
}

const Registration registration{
    Subcommand{"assets", "Show where the shared assets are looked for and which are present",
               [](CLI::App&) { return std::function<int()>(list_assets); }, 900}};
} // namespace
} // namespace facedrive::app
