// End-to-end tests of `facedrive convert` through the built CLI: a Live Link Face take to .fap and back,
// and a bad take that must fail naming FILE:LINE and write nothing.
#include "cli_run.hpp"
#include "core/assets.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>

namespace facedrive
{
namespace
{
namespace fs = std::filesystem;

fs::path fresh(const std::string& name)
{
    const fs::path dir = fs::temp_directory_path() / ("facedrive_convert_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// The first `lines` lines of the shared Live Link take.
std::string head_of_take(int lines)
{
    std::ifstream in(asset_path("arkit/livelinkface_rom.csv"));
    std::string out;
    std::string line;
    for (int i = 0; i < lines && std::getline(in, line); ++i)
    {
        out += line + "\n";
    }
    return out;
}

TEST(ConvertCliIntegration, LiveLinkToFapAndBackWithCalibration)
{
    const fs::path dir = fresh("round_trip");
    std::ofstream(dir / "take.csv") << head_of_take(31);
    const auto to_fap =
        test_util::run_cli("convert '" + (dir / "take.csv").string() + "' '" + (dir / "take.fap").string() +
                           "' --calibration auto --save-calibration '" + (dir / "cal.json").string() + "'");
    ASSERT_EQ(to_fap.exit_code, 0) << to_fap.output;
    ASSERT_TRUE(fs::exists(dir / "cal.json"));
    // The saved calibration is of ARKit weights: reusing it on a FAP stream is refused.
    const auto wrong =
        test_util::run_cli("convert '" + (dir / "take.fap").string() + "' '" + (dir / "back.csv").string() +
                           "' --calibration '" + (dir / "cal.json").string() + "'");
    EXPECT_NE(wrong.exit_code, 0);
    EXPECT_NE(wrong.output.find("cal.json: a calibration of ARKit weights"), std::string::npos)
        << wrong.output;
    EXPECT_FALSE(fs::exists(dir / "back.csv"));
    const auto back = test_util::run_cli("convert '" + (dir / "take.fap").string() + "' '" +
                                         (dir / "back.csv").string() + "'");
    ASSERT_EQ(back.exit_code, 0) << back.output;
    std::ifstream a(asset_path("arkit/livelinkface_rom.csv")), b(dir / "back.csv");
    std::string ha, hb;
    std::getline(a, ha);
    std::getline(b, hb);
    EXPECT_EQ(hb, ha);
    fs::remove_all(dir);
}

TEST(ConvertCliIntegration, BadTakeFailsWithFileAndLineAndWritesNothing)
{
    const fs::path dir = fresh("bad");
    std::string take = head_of_take(6);
    take.replace(take.rfind(',') + 1, std::string::npos, "x\n"); // the last field of line 6 is not a number
    std::ofstream(dir / "bad.csv") << take;
    const auto r = test_util::run_cli("convert '" + (dir / "bad.csv").string() + "' '" +
                                      (dir / "out.fap").string() + "'");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("bad.csv:6: column 'RightEyeRoll': 'x' is not a finite number"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "out.fap"));
    const auto pair = test_util::run_cli("convert '" + (dir / "bad.csv").string() + "' '" +
                                         (dir / "out.mp4").string() + "'");
    EXPECT_NE(pair.exit_code, 0);
    EXPECT_NE(pair.output.find("expected IN.fap OUT.csv"), std::string::npos) << pair.output;
    fs::remove_all(dir);
}

} // namespace
} // namespace facedrive
