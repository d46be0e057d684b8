// facedrive fap-info: what an ASCII .fap file contains (rate, frames, FAPs sent and their ranges).
#include "app/subcommand.hpp"
#include "mpeg4/fap_file.hpp"
#include "mpeg4/fap_summary.hpp"

#include <iomanip>
#include <iostream>
#include <memory>

namespace facedrive::app
{
namespace
{
struct FapInfoOptions
{
    std::string path;
    bool strict = false;
};

// "FAP 1 viseme: sent in N frames, max blend B" and the selected entries of `table` with their counts.
void print_high_level(const std::string& title, std::size_t frames, const std::string& maximum,
                      const std::map<int, std::size_t>& counts, const auto& table)
{
    if (frames == 0)
    {
        return;
    }
    std::cout << title << ": sent in " << frames << " frames, " << maximum << "\n  used:";
    for (const auto& [index, count] : counts)
    {
        const bool known = index >= 0 && static_cast<std::size_t>(index) < table.size();
        std::cout << "  " << index << " "
                  << (known ? table[static_cast<std::size_t>(index)].name : "(invalid)") << " (" << count
                  << " frames)";
    }
    std::cout << "\n";
}

int fap_info(const FapInfoOptions& options)
{
    const auto result = mpeg4::read_fap_file(options.path, {.strict = options.strict});
    for (const auto& warning : result.warnings)
    {
        std::cerr << "facedrive: warning: " << warning << "\n";
    }
    const auto& sequence = result.sequence;
    const auto summary = mpeg4::summarize_fap_sequence(sequence);
    std::cout << "file:        " << options.path << "\n"
              << "name:        " << sequence.name << "\n"
              << "version:     " << sequence.version << "\n"
              << "frame rate:  " << summary.frame_rate << " fps\n"
              << "frames:      " << summary.frame_count;
    if (summary.frame_count > 0)
    {
        std::cout << " (numbers " << summary.first_frame_number << ".." << summary.last_frame_number << ", "
                  << summary.duration_s << " s)";
    }
    std::cout << "\n";

    print_high_level("FAP 1 viseme", summary.viseme_frames,
                     "max blend " + std::to_string(summary.max_viseme_blend), summary.visemes,
                     mpeg4::viseme_table());
    print_high_level("FAP 2 expression", summary.expression_frames,
                     "max intensity " + std::to_string(summary.max_expression_intensity), summary.expressions,
                     mpeg4::expression_table());

    std::cout << "low-level FAPs used: " << summary.low_level.size() << "\n";
    if (!summary.low_level.empty())
    {
        std::cout << "  FAP  name                   unit    frames        min        max\n";
    }
    for (const auto& usage : summary.low_level)
    {
        const auto& info = mpeg4::fap_info(usage.id);
        std::cout << "  " << std::setw(3) << usage.id.number << "  " << std::left << std::setw(22)
                  << info.name << " " << std::setw(5) << mpeg4::fapu_name(info.unit) << std::right << " "
                  << std::setw(8) << usage.frames_sent << " " << std::setw(10) << usage.min_fapu << " "
                  << std::setw(10) << usage.max_fapu << "\n";
    }
    return 0;
}

const Registration registration{Subcommand{
    "fap-info", "Summarise an MPEG-4 .fap file: frame rate, frames, FAPs used and their ranges",
    [](CLI::App& command)
    {
        auto options = std::make_shared<FapInfoOptions>();
        command.add_option("FILE.fap", options->path, "ASCII FAP file (MPEG-4 FBA)")->required();
        command.add_flag("--strict", options->strict,
                         "Reject a frame count that differs from the header and non-finite values");
        return std::function<int()>([options] { return fap_info(*options); });
    },
    700}};
} // namespace
} // namespace facedrive::app
