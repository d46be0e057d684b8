// facedrive inspect: prints a trained AAM's sizes and retained variance per level and writes pictures of
// its mean appearance, shape modes and first appearance modes.
#include "aam/inspect.hpp"
#include "aam/model_file.hpp"
#include "app/subcommand.hpp"

#include <iostream>
#include <memory>

namespace facedrive::app
{
namespace
{
struct InspectArgs
{
    std::string model, out;
    aam::InspectOptions options;
};

int inspect(const InspectArgs& args)
{
    const aam::AamModel model = aam::load_model(args.model);
    std::cout << aam::describe_model(model);
    if (!args.out.empty())
    {
        const auto files = aam::write_inspection(model, args.out, args.options);
        std::cout << "wrote " << files.size() << " pictures to " << args.out << "\n";
    }
    return 0;
}

const Registration registration{Subcommand{
    "inspect", "Describe a trained AAM (.aam) and draw its mean appearance and modes",
    [](CLI::App& app)
    {
        auto args = std::make_shared<InspectArgs>();
        app.add_option("model", args->model, "Model file (.aam)")->required()->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "Directory for the PNG pictures");
        app.add_option("--appearance-modes", args->options.appearance_modes,
                       "Appearance modes drawn per level")
            ->capture_default_str();
        app.add_option("--zoom", args->options.zoom, "Magnification of the reference frame")
            ->capture_default_str();
        return std::function<int()>([args] { return inspect(*args); });
    },
    310}};
} // namespace
} // namespace facedrive::app
