// The Live Link Face CSV reader and writer: the exact layout, the three name spellings, bad input with
// FILE:LINE, and (Integration) the real take ../shared/assets/arkit/livelinkface_rom.csv through FAPs and
// back, with the Pearson r per channel printed.
#include "core/assets.hpp"
#include "core/error.hpp"
#include "interop/arkit_retarget.hpp"
#include "interop/live_link_csv.hpp"
#include "interop/stream_conversion.hpp"
#include "mpeg4/fap_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <numeric>
#include <set>
#include <sstream>

namespace facedrive::interop
{
namespace
{
namespace fs = std::filesystem;

std::string row(const std::string& timecode, int count, double value)
{
    std::string r = timecode + "," + std::to_string(count);
    for (int i = 0; i < count; ++i)
    {
        r += "," + std::to_string(value);
    }
    return r + "\n";
}

std::string small_take()
{
    return live_link_header() + "\n" + row("01:02:03:00.000", 61, 0.25) + row("01:02:03:02.000", 61, 0.5) +
           row("01:02:03:04.000", 61, 0.75);
}

// The message of the Error the text raises, or "" when it parses.
std::string error_of(const std::string& text)
{
    try
    {
        (void)parse_live_link_csv(text, "take.csv");
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(LiveLinkCsv, HeaderIsTheAppsLayout)
{
    const std::string h = live_link_header();
    EXPECT_EQ(h.rfind("Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,", 0), 0u);
    EXPECT_NE(h.find(",JawForward,JawRight,JawLeft,JawOpen,"), std::string::npos);
    EXPECT_NE(h.find(",TongueOut,HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,"
                     "RightEyePitch,RightEyeRoll"),
              std::string::npos);
    EXPECT_EQ(std::count(h.begin(), h.end(), ','), 62);
}

TEST(LiveLinkCsv, ParsesTimecodesRateAndValues)
{
    const LiveLinkTake take = parse_live_link_csv(small_take(), "take.csv");
    ASSERT_EQ(take.frames.size(), 3u);
    EXPECT_EQ(take.timecode_rate, 30); // FF never reaches 30
    EXPECT_EQ(take.frame_rate, 15);    // two timecode frames per row
    EXPECT_NEAR(take.times_s[0], 3723.0, 1e-9);
    EXPECT_FLOAT_EQ(take.frames[1].weights[17], 0.5f);
    EXPECT_TRUE(take.frames[0].has_head_pose && take.frames[0].has_eye_pose);
}

TEST(LiveLinkCsv, WriteThenReadIsTheSameTake)
{
    LiveLinkTake take = parse_live_link_csv(small_take(), "take.csv");
    take.frames[2].pose[3] = -0.125f;
    std::ostringstream out;
    write_live_link_stream(out, take);
    const std::string text = out.str();
    EXPECT_EQ(text.substr(0, text.find('\n')), live_link_header());
    EXPECT_NE(text.find("\n01:02:03:02.000,61,0.5000000000,"), std::string::npos) << text.substr(0, 1200);
    const LiveLinkTake back = parse_live_link_csv(text, "again.csv");
    EXPECT_EQ(back.frames, take.frames);
    EXPECT_EQ(back.times_s, take.times_s);
}

TEST(LiveLinkCsv, ReadsAnyOrderAndSpellingCaseInsensitively)
{
    std::string header = "timecode,blendshapecount";
    std::string values = "00:00:00:00.000,52";
    for (int k = arkit_shape_count - 1; k >= 0; --k) // reversed order, raw-key spelling where it has one
    {
        std::string name(arkit_shape_names()[static_cast<std::size_t>(k)]);
        if (name.size() > 4 && name.ends_with("Left"))
        {
            name = name.substr(0, name.size() - 4) + "_L";
        }
        header += "," + name;
        values += "," + std::to_string(k / 100.0);
    }
    const LiveLinkTake take = parse_live_link_csv(header + "\r\n" + values + "\r\n", "mixed.csv");
    EXPECT_FLOAT_EQ(take.frames[0].weights[0], 0.0f);
    EXPECT_FLOAT_EQ(take.frames[0].weights[51], 0.51f);
    EXPECT_FALSE(take.frames[0].has_head_pose);
}

TEST(LiveLinkCsv, BadInputNamesFileAndLine)
{
    const std::string good = small_take();
    // A missing column.
    std::string missing = good;
    missing.replace(missing.find(",JawOpen"), 8, "");
    EXPECT_NE(error_of(missing).find("take.csv:1: missing column 'JawOpen'"), std::string::npos)
        << error_of(missing);
    // A wrong BlendShapeCount.
    std::string count = good;
    count.replace(count.find("01:02:03:02.000,61"), 18, "01:02:03:02.000,52");
    EXPECT_NE(error_of(count).find("take.csv:3: BlendShapeCount '52'"), std::string::npos) << error_of(count);
    // A value that is not a number.
    std::string nan = good;
    nan.replace(nan.find(",0.750000"), 9, ",zero");
    EXPECT_NE(error_of(nan).find("take.csv:4: column 'EyeBlinkLeft': 'zero' is not a finite number"),
              std::string::npos)
        << error_of(nan);
    // A number a float cannot hold (it would be read as infinite and written back as "inf").
    std::string huge = good;
    huge.replace(huge.find(",0.750000"), 9, ",1e39");
    EXPECT_NE(error_of(huge).find("take.csv:4: column 'EyeBlinkLeft': '1e39' is beyond single precision"),
              std::string::npos)
        << error_of(huge);
    // A truncated last row.
    const std::string truncated = good.substr(0, good.size() - 40);
    EXPECT_NE(error_of(truncated).find("take.csv:4: truncated row"), std::string::npos)
        << error_of(truncated);
    // Others: unknown and repeated columns, a bad timecode, no frames, nothing at all.
    EXPECT_NE(error_of("Timecode,BlendShapeCount,Smile\n").find("take.csv:1: column 3 'Smile'"),
              std::string::npos);
    EXPECT_NE(error_of(live_link_header() + ",jawopen\n").find("appears twice"), std::string::npos);
    std::string timecode = good;
    timecode.replace(timecode.find("01:02:03:02.000"), 15, "01:02:03.02.000");
    EXPECT_NE(error_of(timecode).find("take.csv:3: timecode"), std::string::npos);
    EXPECT_NE(error_of(live_link_header() + "\n").find("no frames"), std::string::npos);
    EXPECT_NE(error_of("").find("take.csv:1: empty file"), std::string::npos);
}

TEST(LiveLinkCsv, TimecodeFormatCarriesRounding)
{
    EXPECT_EQ(format_timecode(3723.0 + 31.652 / 60.0, 60), "01:02:03:31.652");
    EXPECT_EQ(format_timecode(59.99999999, 60), "00:01:00:00.000");
    EXPECT_THROW((void)format_timecode(-1, 60), Error);
}

double pearson(const std::vector<double>& a, const std::vector<double>& b)
{
    const double n = static_cast<double>(a.size());
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
    const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
    {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

TEST(LiveLinkRoundTripIntegration, RealTakeThroughFapsAndBack)
{
    const fs::path source = asset_path("arkit/livelinkface_rom.csv");
    const fs::path dir = fs::temp_directory_path() / "facedrive_interop_round_trip";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ArkitRetarget retarget = ArkitRetarget::load_default();
    const LiveLinkTake take = read_live_link_csv(source);
    ASSERT_EQ(take.frames.size(), 4030u);
    EXPECT_EQ(take.frame_rate, 30);
    EXPECT_EQ(take.timecode_rate, 60);

    // CSV -> .fap: the FAPs follow their source shapes.
    convert_file(source, dir / "rom.fap", retarget);
    const mpeg4::FapSequence faps = mpeg4::read_fap_file(dir / "rom.fap").sequence;
    ASSERT_EQ(faps.frames.size(), take.frames.size());
    EXPECT_EQ(faps.frame_rate, 30);
    auto shape_series = [&](const LiveLinkTake& t, const char* name)
    {
        std::vector<double> v;
        const auto k = static_cast<std::size_t>(*find_arkit_shape(name));
        for (const auto& f : t.frames)
        {
            v.push_back(f.weights[k]);
        }
        return v;
    };
    auto fap_series = [&](int fap)
    {
        std::vector<double> v;
        for (const auto& f : faps.frames)
        {
            v.push_back(f.value(mpeg4::FapId{fap}));
        }
        return v;
    };
    struct Pair
    {
        const char* shape;
        int fap;
        double sign, min_r;
    };
    const Pair pairs[] = {{"jawOpen", 3, 1, 0.95},         {"eyeBlinkLeft", 19, 1, 0.9},
                          {"eyeBlinkRight", 20, 1, 0.9},   {"mouthSmileLeft", 12, 1, 0.6},
                          {"mouthSmileRight", 13, 1, 0.6}, {"browInnerUp", 31, 1, 0.6},
                          {"browDownLeft", 33, -1, 0.6},   {"browOuterUpLeft", 35, 1, 0.6}};
    std::printf("ARKit shape -> FAP (Pearson r over %zu frames):\n", take.frames.size());
    for (const Pair& p : pairs)
    {
        std::vector<double> f = fap_series(p.fap);
        for (double& x : f)
        {
            x *= p.sign;
        }
        const double r = pearson(shape_series(take, p.shape), f);
        std::printf("  %-18s -> %s%-22s r = %.3f\n", p.shape, p.sign < 0 ? "-" : "",
                    std::string(mpeg4::fap_info({p.fap}).name).c_str(), r);
        EXPECT_GT(r, p.min_r) << p.shape;
    }

    // .fap -> CSV: the same layout, header byte for byte, the same timecodes, values that follow.
    convert_file(dir / "rom.fap", dir / "back.csv", retarget);
    std::ifstream a(source), b(dir / "back.csv");
    std::string header_a, header_b;
    std::getline(a, header_a);
    std::getline(b, header_b);
    EXPECT_EQ(header_b, header_a);
    std::string first_a, first_b;
    std::getline(a, first_a);
    std::getline(b, first_b);
    EXPECT_EQ(first_b.substr(0, 19), first_a.substr(0, 19)); // "13:13:04:31.652,61,"
    const LiveLinkTake back = read_live_link_csv(dir / "back.csv");
    ASSERT_EQ(back.frames.size(), take.frames.size());
    std::printf("ARKit -> FAP -> ARKit round trip, Pearson r per channel:\n");
    // What FAPs cannot express (docs/interop.md): mouthDimple is the outward corner motion that smile and
    // stretch also contain (its backward pull has no FAP), so the solve gives much of it to them and
    // stretch loses some to dimple; the eyeLook shapes travel as the eye angles (which replace them on the
    // way in), so an eye looking out comes back from the angle, not from the source's own eyeLookOut.
    const std::set<std::string> partial = {"mouthDimpleLeft",   "mouthDimpleRight", "mouthStretchLeft",
                                           "mouthStretchRight", "eyeLookOutLeft",   "eyeLookOutRight"};
    for (int k = 0; k < arkit_shape_count; ++k)
    {
        const std::string name(arkit_shape_names()[static_cast<std::size_t>(k)]);
        const double r = pearson(shape_series(take, name.c_str()), shape_series(back, name.c_str()));
        std::printf("  %-20s r = %.3f%s\n", name.c_str(), r,
                    partial.count(name) ? "  (partly expressible)" : "");
        EXPECT_GT(r, partial.count(name) ? 0.2 : 0.95) << name;
    }
    fs::remove_all(dir);
}

TEST(LiveLinkCsv, ConvertWritesNothingForABadTake)
{
    const fs::path dir = fs::temp_directory_path() / "facedrive_interop_bad_take";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::string text = small_take();
    text.resize(text.size() - 30); // truncated
    std::ofstream(dir / "bad.csv") << text;
    EXPECT_THROW(convert_file(dir / "bad.csv", dir / "out.fap", ArkitRetarget::load_default()), Error);
    EXPECT_FALSE(fs::exists(dir / "out.fap"));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1); // only bad.csv
    fs::remove_all(dir);
}

} // namespace
} // namespace facedrive::interop
