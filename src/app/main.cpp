// facedrive: drive virtual talking heads from a face in an ordinary video.
#include "app/subcommand.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace facedrive::app
{

std::vector<Subcommand>& subcommands()
{
    static std::vector<Subcommand> all;
    return all;
}

namespace
{
int run(int argc, char** argv)
{
    CLI::App cli{"facedrive: track a face in a video, encode it as MPEG-4 facial animation parameters and "
                 "play them on any 3D head.\nQuick start: facedrive demo",
                 "facedrive"};
    cli.require_subcommand(1);
    cli.set_version_flag("--version", "facedrive 0.1.0");
    auto& commands = subcommands();
    std::sort(commands.begin(), commands.end(),
              [](const Subcommand& a, const Subcommand& b)
              { return a.order != b.order ? a.order < b.order : a.name < b.name; });
    std::function<int()> action;
    for (auto& command : commands)
    {
        CLI::App* sub = cli.add_subcommand(command.name, command.summary);
        auto run_it = command.setup(*sub);
        sub->callback([&action, run_it] { action = run_it; });
    }
    try
    {
        cli.parse(argc, argv);
    }
    catch (const CLI::ParseError& e)
    {
        return cli.exit(e);
    }
    return action ? action() : 0;
}
} // namespace
} // namespace facedrive::app

int main(int argc, char** argv)
{
    // Ctrl-C, a kill or a full disk must never leave a partial output file behind.
    facedrive::remove_temporaries_on_signals();
    try
    {
        return facedrive::app::run(argc, argv);
    }
    catch (const facedrive::Error& e)
    {
        std::cerr << "facedrive: error: " << e.what() << "\n  (reported at " << e.thrown_at() << ")\n";
        return 1;
    }
    catch (const std::exception& e)
    {
        std::cerr << "facedrive: error: " << e.what() << "\n";
        return 1;
    }
}
