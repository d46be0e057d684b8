#include "app/progress_line.hpp"

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <unistd.h>

namespace facedrive::app
{
namespace
{
using Clock = std::chrono::steady_clock;

struct ProgressState
{
    std::string stage;
    Clock::time_point stage_start;
    Clock::time_point last_print;
    bool terminal = ::isatty(STDERR_FILENO) != 0;
};

std::string format_duration(double seconds)
{
    const auto s = static_cast<long>(seconds + 0.5);
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%ld:%02ld", s / 60, s % 60);
    return buffer;
}
} // namespace

ProgressCallback stderr_progress()
{
    auto state = std::make_shared<ProgressState>();
    return [state](std::string_view stage, std::size_t done, std::size_t total)
    {
        const auto now = Clock::now();
        if (stage != state->stage)
        {
            state->stage = std::string(stage);
            state->stage_start = now;
            state->last_print = Clock::time_point{};
        }
        const bool finished = total > 0 && done >= total;
        const double since_print = std::chrono::duration<double>(now - state->last_print).count();
        if (!finished && since_print < (state->terminal ? 0.1 : 5.0))
        {
            return;
        }
        state->last_print = now;
        const double elapsed = std::chrono::duration<double>(now - state->stage_start).count();
        std::string line = state->stage;
        if (total > 0)
        {
            const double fraction = static_cast<double>(done) / static_cast<double>(total);
            char buffer[96];
            std::snprintf(buffer, sizeof buffer, " %3.0f%% [%zu/%zu]", 100.0 * fraction, done, total);
            line += buffer;
            if (finished)
            {
                line += " done in " + format_duration(elapsed);
            }
            else if (done > 0)
            {
                line += "  ETA " + format_duration(elapsed * (1.0 - fraction) / fraction);
            }
        }
        else
        {
            line += " " + std::to_string(done) + "  " + format_duration(elapsed);
        }
        if (state->terminal)
        {
            std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), finished ? "\n" : "");
        }
        else
        {
            std::fprintf(stderr, "%s\n", line.c_str());
        }
        std::fflush(stderr);
    };
}

} // namespace facedrive::app
