// Module app: the facedrive command line, and nothing but it. Each subcommand lives in its own
// cmd_<name>.cpp, fills an options struct from CLI11 and calls one library function; no algorithm lives
// here. A subcommand registers itself with a static Registration, so adding one touches no other file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace facedrive::app
{

struct Subcommand
{
    std::string name;
    std::string summary;
    // Adds options to the CLI11 subcommand and returns the action to run when it was chosen.
    std::function<std::function<int()>(CLI::App&)> setup;
    int order = 100; // position in --help (pipeline order), then by name
};

// All registered subcommands (constructed on first use, so registration order does not matter).
std::vector<Subcommand>& subcommands();

struct Registration
{
    explicit Registration(Subcommand command) { subcommands().push_back(std::move(command)); }
};

} // namespace facedrive::app
