// Test helper: runs the Khronos glTF-Validator (tools/validate_gltf.mjs) on a file when node and the
// validator's npm package are installed; tests GTEST_SKIP otherwise.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace facedrive::afm::test
{

// True when `node` and tools/node_modules/gltf-validator exist.
inline bool gltf_validator_available()
{
    const std::filesystem::path tools = std::filesystem::path(FACEDRIVE_SOURCE_DIR) / "tools";
    return std::system("node --version > /dev/null 2>&1") == 0 &&
           std::filesystem::exists(tools / "node_modules" / "gltf-validator") &&
           std::filesystem::exists(tools / "validate_gltf.mjs");
}

// The validator's exit status (0: no errors) with its summary in `output`.
inline int run_gltf_validator(const std::filesystem::path& file, std::string& output)
{
    const auto log = file.string() + ".validator.txt";
    const std::string command =
        "node '" + (std::filesystem::path(FACEDRIVE_SOURCE_DIR) / "tools" / "validate_gltf.mjs").string() +
        "' '" + file.string() + "' > '" + log + "' 2>&1";
    const int status = std::system(command.c_str());
    output.clear();
    if (FILE* f = std::fopen(log.c_str(), "r"))
    {
        char buffer[512];
        while (std::fgets(buffer, sizeof buffer, f) != nullptr)
        {
            output += buffer;
        }
        std::fclose(f);
    }
    std::filesystem::remove(log);
    return status;
}

} // namespace facedrive::afm::test
