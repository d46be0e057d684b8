// For the tests of bad anatomy data: the shipped data folder copied to a temporary folder with its
// fap_targets.json edited, and what load_anatomy_config says about the result.
#pragma once

#include "anatomy/anatomy_config.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace facedrive::anatomy
{

// The message of the Error that loading the edited data raises, or "" when it loads. `folder_name` names
// the temporary copy (one per test, so tests may run in parallel); the copy is removed afterwards.
inline std::string config_error_after_editing_targets(const std::string& folder_name,
                                                      const std::function<void(nlohmann::json&)>& edit)
{
    const auto dir = std::filesystem::temp_directory_path() / folder_name;
    std::filesystem::remove_all(dir);
    std::filesystem::copy(default_anatomy_data_dir(), dir);
    nlohmann::json targets;
    std::ifstream(dir / "fap_targets.json") >> targets;
    edit(targets);
    std::ofstream(dir / "fap_targets.json") << targets.dump();
    std::string message;
    try
    {
        (void)load_anatomy_config(dir);
    }
    catch (const Error& e)
    {
        message = e.what();
    }
    std::filesystem::remove_all(dir);
    return message;
}

} // namespace facedrive::anatomy
