// The running facedrive binary, for commands that run other facedrive subcommands as cached stages
// (demo, roundtrip; core/stage_runner.hpp): its path and an identity that changes when it is rebuilt.
#pragma once

#include <filesystem>
#include <string>

namespace facedrive::app
{

// /proc/self/exe.
[[nodiscard]] std::filesystem::path self_executable();

// Size and modification time of the binary: a rebuilt facedrive recomputes every stage keyed on it.
[[nodiscard]] std::string program_identity(const std::filesystem::path& exe);

} // namespace facedrive::app
