// Runs the built facedrive CLI (FACEDRIVE_CLI) in a shell and captures what it prints, for the
// end-to-end tests of tests/app.
#pragma once

#include <array>
#include <cstdio>
#include <gtest/gtest.h>
#include <string>
#include <sys/wait.h>

namespace facedrive::test_util
{

struct CliResult
{
    int exit_code = -1;
    std::string output; // stdout and stderr together
};

// `arguments` are appended to the CLI path as shell words (quote paths yourself); `environment` goes in
// front of the command, e.g. "env -u DISPLAY".
inline CliResult run_cli(const std::string& arguments, const std::string& environment = "")
{
    const std::string command = environment + " '" + FACEDRIVE_CLI + "' " + arguments + " 2>&1";
    CliResult result;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (pipe == nullptr)
    {
        ADD_FAILURE() << "cannot run " << command;
        return result;
    }
    std::array<char, 4096> buffer{};
    while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe))
    {
        result.output.append(buffer.data(), n);
    }
    const int status = ::pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

} // namespace facedrive::test_util
