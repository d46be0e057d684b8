// facedrive convert: between MPEG-4 FAP streams (.fap) and Live Link Face CSV takes (.csv) through the
// ARKit-52 retargeting of data/interop/arkit_faps.json (docs/interop.md).
#include "app/subcommand.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/stream_conversion.hpp"

#include <iostream>
#include <memory>

namespace facedrive::app
{
namespace
{
struct ConvertArgs
{
    std::string in, out, save_calibration;
    interop::ConversionOptions options;
};

int run_convert(ConvertArgs& args)
{
    if (!args.save_calibration.empty())
    {
        args.options.save_calibration = args.save_calibration;
    }
    interop::convert_file(args.in, args.out, interop::ArkitRetarget::load_default(), args.options);
    std::cout << "wrote " << args.out << "\n";
    return 0;
}

const Registration registration{Subcommand{
    "convert", "Convert between MPEG-4 FAP streams (.fap) and Live Link Face ARKit takes (.csv)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<ConvertArgs>();
        app.add_option("in", args->in, "IN.fap or IN.csv (Live Link Face export)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("out", args->out, "OUT.csv (Live Link Face layout) or OUT.fap")->required();
        app.add_option("--calibration", args->options.calibration,
                       "'none' (default), 'auto' (the person's rest and range over the whole take, "
                       "docs/interop.md) or a calibration file saved before")
            ->capture_default_str();
        app.add_option("--save-calibration", args->save_calibration, "write the calibration used (JSON)");
        return std::function<int()>([args] { return run_convert(*args); });
    },
    520}};
} // namespace
} // namespace facedrive::app
