// facedrive fap-plot: curves of chosen FAPs over time, grouped (jaw/lips, eyes, brows, head), as a PNG.
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_file.hpp"
#include "track/fap_plot.hpp"

#include <iostream>
#include <memory>
#include <sstream>

namespace facedrive::app
{
namespace
{
struct FapPlotArgs
{
    std::string input, out, faps;
    int width = 1400;
};

std::vector<mpeg4::FapId> parse_fap_list(const std::string& list)
{
    std::vector<mpeg4::FapId> ids;
    std::stringstream in(list);
    std::string item;
    while (std::getline(in, item, ','))
    {
        if (item.empty())
        {
            continue;
        }
        try
        {
            std::size_t used = 0;
            const int n = std::stoi(item, &used);
            if (used != item.size())
            {
                throw std::invalid_argument(item);
            }
            ids.push_back(mpeg4::FapId{n});
        }
        catch (const std::exception&)
        {
            const auto named = mpeg4::find_fap(item);
            if (!named)
            {
                throw Error("--faps: '" + item + "' is neither a FAP number nor a FAP name");
            }
            ids.push_back(*named);
        }
    }
    return ids;
}

int fap_plot(const FapPlotArgs& args)
{
    const auto read = mpeg4::read_fap_file(args.input);
    for (const auto& warning : read.warnings)
    {
        std::cerr << "warning: " << warning << "\n";
    }
    track::FapPlotOptions options;
    options.faps = parse_fap_list(args.faps);
    options.width_px = args.width;
    track::write_fap_plot(args.out, read.sequence, options);
    std::cout << "wrote " << args.out << " (" << read.sequence.frames.size() << " frames)\n";
    return 0;
}

const Registration registration{Subcommand{
    "fap-plot", "Plot FAP curves of a .fap file over time, grouped (jaw/lips, eyes, brows, head)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<FapPlotArgs>();
        app.add_option("input", args->input, "FAP file (.fap)")->required()->check(CLI::ExistingFile);
        app.add_option("--out", args->out, "Output image (.png)")->required();
        app.add_option("--faps", args->faps,
                       "FAPs to plot, numbers or names, comma-separated (default: all sent)");
        app.add_option("--width", args->width, "Image width in pixels")->check(CLI::Range(400, 8000));
        return std::function<int()>([args] { return fap_plot(*args); });
    },
    620}};
} // namespace
} // namespace facedrive::app
