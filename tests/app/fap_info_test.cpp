// End-to-end test of `facedrive fap-info` through the built CLI.
#include "cli_run.hpp"
#include "core/assets.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

namespace facedrive
{
namespace
{
using test_util::CliResult;

CliResult run_fap_info(const std::string& arguments)
{
    return test_util::run_cli("fap-info " + arguments);
}

TEST(FapInfoCliIntegration, SummarisesJoy)
{
    const auto path = asset_path("fap/joy.fap");
    const auto result = run_fap_info("'" + path.string() + "'");
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("frame rate:  25 fps"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("frames:      108 (numbers 0..107, 4.32 s)"), std::string::npos);
    EXPECT_NE(result.output.find("low-level FAPs used: 42"), std::string::npos);
    // From the file text: open_jaw ranges over -6..315 and head_roll over -3622..0 in all 108 frames.
    EXPECT_NE(result.output.find("    3  open_jaw               MNS        108         -6        315"),
              std::string::npos)
        << result.output;
    EXPECT_NE(result.output.find("   50  head_roll              AU         108      -3622          0"),
              std::string::npos);
    EXPECT_EQ(result.output.find("raise_l_i_eyebrow"), std::string::npos); // not sent in joy.fap
}

TEST(FapInfoCli, ReportsVisemesAndExpressions)
{
    const auto result = run_fap_info(FACEDRIVE_TEST_DATA_DIR "/mpeg4/visemes.fap");
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("used:  1 PP (1 frames)  10 aa (1 frames)"), std::string::npos)
        << result.output;
    EXPECT_NE(result.output.find("used:  1 joy (1 frames)\n"), std::string::npos) << result.output;
}

TEST(FapInfoCli, MalformedFileFailsNamingFileAndLine)
{
    const auto dir =
        std::filesystem::temp_directory_path() / ("facedrive_fap_info_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto path = dir / "broken.fap";
    {
        std::ofstream out(path);
        out << "2.1 broken 25 1\n0 0 1\n0 5\n";
    }
    const auto result = run_fap_info("'" + path.string() + "'");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find(path.string() + ":2: expected a mask line of 68 entries"), std::string::npos)
        << result.output;

    const auto strict = run_fap_info("--strict " FACEDRIVE_TEST_DATA_DIR "/mpeg4/tiny.fap");
    EXPECT_EQ(strict.exit_code, 0) << strict.output;
    const auto missing = run_fap_info("'" + (dir / "missing.fap").string() + "'");
    EXPECT_NE(missing.exit_code, 0);
    EXPECT_NE(missing.output.find("missing.fap"), std::string::npos) << missing.output;
    std::filesystem::remove_all(dir);
}
} // namespace
} // namespace facedrive
