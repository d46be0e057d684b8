// Tests of the .fap reader and writer: fixtures, the real Xface files, round trips and malformed input.
#include "core/assets.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_file.hpp"
#include "mpeg4/fap_summary.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <sstream>
#include <unistd.h>

namespace facedrive::mpeg4
{
namespace
{
namespace fs = std::filesystem;

std::string mask_line(std::initializer_list<int> faps)
{
    std::string line;
    for (int i = 1; i <= fap_count; ++i)
    {
        line += (i == 1 ? "" : " ");
        line += std::find(faps.begin(), faps.end(), i) != faps.end() ? '1' : '0';
    }
    return line;
}

FapReadResult read_text(const std::string& text, FapReadOptions options = {})
{
    std::istringstream in(text);
    return read_fap_stream(in, "bad.fap", options);
}

std::string write_text(const FapSequence& sequence)
{
    std::ostringstream out;
    write_fap_stream(out, sequence);
    return out.str();
}

std::string file_bytes(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The message must start with "bad.fap:LINE: " and contain `what`.
void expect_error(const std::string& text, int line, const std::string& what, FapReadOptions options = {})
{
    try
    {
        (void)read_text(text, options);
        ADD_FAILURE() << "no error for:\n" << text;
    }
    catch (const Error& e)
    {
        const std::string message = e.what();
        const std::string prefix = "bad.fap:" + std::to_string(line) + ": ";
        EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
        EXPECT_NE(message.find(what), std::string::npos) << message;
    }
}

fs::path scratch_dir()
{
    const fs::path dir = fs::temp_directory_path() / ("facedrive_mpeg4_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir;
}

const std::string header = "2.1 test 25 1\n";
const std::string jaw_mask = mask_line({3}) + "\n";

TEST(FapFile, ReadsTinyExample)
{
    const auto result = read_fap_file(FACEDRIVE_TEST_DATA_DIR "/mpeg4/tiny.fap", {.strict = true});
    const FapSequence& s = result.sequence;
    EXPECT_TRUE(result.warnings.empty());
    EXPECT_EQ(s.version, "2.1");
    EXPECT_EQ(s.name, "example");
    EXPECT_EQ(s.frame_rate, 25);
    ASSERT_EQ(s.frames.size(), 3u);
    ASSERT_EQ(s.comments.size(), 1u);
    EXPECT_EQ(s.comments[0], "tiny example (MPEG4_FBA.md section 4.1)");
    EXPECT_EQ(s.frames[2].frame_number, 2);
    EXPECT_EQ(s.frames[2].value(FapId{3}), 800);
    EXPECT_EQ(s.frames[2].value(FapId{7}), -120);
    EXPECT_EQ(s.frames[1].value(FapId{49}), 8700);
    EXPECT_TRUE(s.frames[1].has(FapId{6}));
    EXPECT_FALSE(s.frames[1].has(FapId{4}));
}

TEST(FapFile, VisemesOneLineLayoutCrlfAndHeldValues)
{
    const fs::path path = FACEDRIVE_TEST_DATA_DIR "/mpeg4/visemes.fap";
    const FapSequence s = read_fap_file(path).sequence;
    ASSERT_EQ(s.frames.size(), 3u);
    EXPECT_EQ(s.frame_rate, 30);
    EXPECT_EQ(s.frames[0].viseme, (VisemeValue{1, 10, 40, 0}));
    EXPECT_EQ(s.frames[0].expression, (ExpressionValue{1, 63, 0, 0, 0, 0}));
    EXPECT_EQ(s.frames[0].value(FapId{20}), 1024);
    // Frame 6 sends only FAP 19 (on the mask's line); the rest is held.
    EXPECT_EQ(s.frames[1].frame_number, 6);
    EXPECT_EQ(s.frames[1].value(FapId{19}), 512);
    EXPECT_EQ(s.frames[1].value(FapId{20}), 1024);
    EXPECT_FALSE(s.frames[1].has(FapId{20}));
    EXPECT_EQ(s.frames[1].viseme, (VisemeValue{1, 10, 40, 0}));
    EXPECT_EQ(s.frames[2].value(FapId{19}), 512);

    const FapSequence reset = read_fap_file(path, {.hold_masked_values = false}).sequence;
    EXPECT_EQ(reset.frames[1].value(FapId{20}), 0);
    EXPECT_EQ(reset.frames[1].viseme, VisemeValue{});
    EXPECT_EQ(reset.frames[2].value(FapId{19}), 0);

    const auto summary = summarize_fap_sequence(s);
    EXPECT_EQ(summary.viseme_frames, 1u);
    EXPECT_EQ(summary.visemes.at(10), 1u);
    EXPECT_EQ(summary.expressions.at(1), 1u);
    ASSERT_EQ(summary.low_level.size(), 2u);
    EXPECT_EQ(summary.low_level[0].min_fapu, 512);
    EXPECT_EQ(summary.low_level[0].frames_sent, 2u);
}

TEST(FapFileIntegration, ReadsXfaceJoy)
{
    const auto result = read_fap_file(asset_path("fap/joy.fap"), {.strict = true});
    const FapSequence& s = result.sequence;
    EXPECT_EQ(s.name, "C:\\Users\\balci\\Work\\FACE\\exml2fap\\files\\TempFile");
    EXPECT_EQ(s.frame_rate, 25);
    ASSERT_EQ(s.frames.size(), 108u);
    EXPECT_EQ(s.frames.front().frame_number, 0);
    EXPECT_EQ(s.frames.back().frame_number, 107);
    // Line 9 of the file: frame 3.
    const FapFrame& f3 = s.frames[3];
    EXPECT_EQ(f3.frame_number, 3);
    EXPECT_EQ(f3.value(FapId{4}), -10);
    EXPECT_EQ(f3.value(FapId{6}), 10);
    EXPECT_EQ(f3.value(FapId{12}), 30);
    EXPECT_EQ(f3.value(FapId{19}), 26);
    EXPECT_EQ(f3.value(FapId{41}), 20);
    EXPECT_EQ(f3.value(FapId{50}), -27);
    EXPECT_EQ(f3.value(FapId{59}), 30);
    // Line 215: frame 106.
    EXPECT_EQ(s.frames[106].value(FapId{48}), 4);
    EXPECT_EQ(s.frames[106].value(FapId{49}), -7);
    EXPECT_FALSE(f3.has(FapId{1}));
    EXPECT_FALSE(f3.has(FapId{31}));
    EXPECT_TRUE(f3.has(FapId{63}));

    const auto summary = summarize_fap_sequence(s);
    EXPECT_EQ(summary.low_level.size(), 42u);
    EXPECT_EQ(summary.low_level[0].id, FapId{3});
    EXPECT_EQ(summary.low_level[0].min_fapu, -6);
    EXPECT_EQ(summary.low_level[0].max_fapu, 315);
    EXPECT_DOUBLE_EQ(summary.duration_s, 108.0 / 25.0);
}

TEST(FapFileIntegration, ReadsXfaceAngerAndRoundTrips)
{
    const FapSequence s = read_fap_file(asset_path("fap/anger.fap"), {.strict = true}).sequence;
    ASSERT_EQ(s.frames.size(), 108u);
    const FapFrame& f3 = s.frames[3];
    EXPECT_EQ(f3.value(FapId{19}), -20);
    EXPECT_EQ(f3.value(FapId{48}), 24);
    EXPECT_EQ(f3.value(FapId{49}), -52);
    EXPECT_TRUE(f3.has(FapId{31}));
    EXPECT_FALSE(f3.has(FapId{21}));
    const auto summary = summarize_fap_sequence(s);
    EXPECT_EQ(summary.low_level.size(), 48u);
    // facedrive's rewrite of an Xface file reads back identically.
    EXPECT_EQ(read_text(write_text(s)).sequence, s);
}

TEST(FapFile, WriteOfReadReproducesFacedriveFiles)
{
    const fs::path path = FACEDRIVE_TEST_DATA_DIR "/mpeg4/tiny.fap";
    EXPECT_EQ(write_text(read_fap_file(path).sequence), file_bytes(path));
}

FapSequence random_sequence(unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> coin(0, 3);
    std::uniform_int_distribution<int> small(0, 14);
    std::uniform_real_distribution<double> real(-2000, 2000);
    FapSequence s;
    s.name = "random_" + std::to_string(seed);
    s.frame_rate = 29.97;
    s.comments = {"written by a test", "", "  indented"};
    for (int f = 0; f < 20; ++f)
    {
        FapFrame frame;
        frame.frame_number = 2 * f;
        for (int n = 1; n <= fap_count; ++n)
        {
            if (coin(rng) == 0)
            {
                continue;
            }
            const int kind = coin(rng);
            const double value = kind == 0   ? std::round(real(rng))
                                 : kind == 1 ? real(rng)
                                 : kind == 2 ? -0.0
                                             : 1e-7 / 3;
            frame.set(FapId{n}, value);
        }
        frame.viseme = {small(rng), small(rng), 40, 1};
        frame.expression = {small(rng) % 7, 63, 0, 0, 1, 0};
        s.frames.push_back(frame);
    }
    fill_masked_values(s, true);
    return s;
}

TEST(FapFile, RoundTripsBitIdentically)
{
    for (unsigned seed : {1u, 2u, 3u})
    {
        const FapSequence s = random_sequence(seed);
        const std::string text = write_text(s);
        const FapSequence back = read_text(text, {.strict = true}).sequence;
        EXPECT_EQ(back, s) << "seed " << seed;
        EXPECT_EQ(write_text(back), text);
        for (std::size_t f = 0; f < s.frames.size(); ++f)
        {
            for (std::size_t i = 2; i < s.frames[f].values.size(); ++i)
            {
                EXPECT_EQ(std::signbit(back.frames[f].values[i]), std::signbit(s.frames[f].values[i]));
            }
        }
    }
}

TEST(FapFile, WritesFilesAtomically)
{
    const fs::path dir = scratch_dir();
    const fs::path path = dir / "out.fap";
    const FapSequence s = random_sequence(7);
    write_fap_file(path, s);
    EXPECT_EQ(read_fap_file(path).sequence, s);

    FapSequence bad = s;
    bad.name = "two words";
    EXPECT_THROW(write_fap_file(dir / "bad.fap", bad), Error);
    bad = s;
    bad.frames[3].set(FapId{5}, std::nan(""));
    EXPECT_THROW(write_fap_file(dir / "bad.fap", bad), Error);
    EXPECT_FALSE(fs::exists(dir / "bad.fap"));
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir))
    {
        ++entries;
    }
    EXPECT_EQ(entries, 1u); // no temporary files left behind
    fs::remove_all(dir);
}

TEST(FapFileMalformed, EmptyAndCommentOnlyFiles)
{
    expect_error("", 1, "expected the header 'VERSION NAME FPS NFRAMES', got end of file");
    expect_error("# only\n# comments\n", 2, "got end of file");
}

TEST(FapFileMalformed, BadHeader)
{
    expect_error("2.1 name 25\n", 1, "(4 fields), got 3 field(s)");
    expect_error("# c\n2.1 name fast 10\n", 2, "expected a positive frame rate FPS");
    expect_error("2.1 name 25 -3\n", 1, "non-negative integer NFRAMES");
    expect_error("2.1 name 25 ten\n", 1, "got 'ten'");
    expect_error("v2 name 25 1\n", 1, "numeric VERSION");
}

TEST(FapFileMalformed, WrongMaskLength)
{
    const std::string short_mask = mask_line({3}).substr(2) + "\n"; // 67 entries
    expect_error(header + short_mask + "0 5\n", 2, "expected a mask line of 68 entries");
    expect_error(header + mask_line({3}) + " 0\n0 5\n", 2, "expected 68 mask entries, optionally followed");
}

TEST(FapFileMalformed, MaskEntryNotZeroOrOne)
{
    std::string mask = mask_line({3});
    mask[8] = '2'; // FAP 5
    expect_error(header + mask + "\n0 5\n", 2,
                 "expected mask entry 0 or 1 for FAP 5 (raise_b_midlip), got '2'");
}

TEST(FapFileMalformed, MissingAndExtraValues)
{
    const std::string mask = mask_line({3, 4, 5}) + "\n";
    expect_error(header + mask + "0 5 6\n", 3, "expected 4 values");
    expect_error(header + mask + "0 5 6\n", 3, "missing values");
    expect_error(header + mask + "0 5 6 7 8\n", 3, "too many values");
    expect_error(header + mask_line({1}) + "\n0 1 2 3\n", 3, "expected 5 values");
}

TEST(FapFileMalformed, NonNumbers)
{
    expect_error(header + jaw_mask + "0 abc\n", 3, "expected a number for FAP 3 (open_jaw), got 'abc'");
    expect_error(header + jaw_mask + "0 12x\n", 3, "got '12x'");
    expect_error(header + jaw_mask + "zero 5\n", 3, "expected an integer frame number, got 'zero'");
    expect_error(header + mask_line({1}) + "\n0 1 2.5 3 0\n", 3, "expected an integer viseme_select2");
}

TEST(FapFileMalformed, TruncatedFile)
{
    expect_error("2.1 test 25 2\n" + jaw_mask + "0 5\n" + jaw_mask, 4,
                 "expected the value line of frame #1 (mask on line 4), got end of file");
    const std::string cut = header + jaw_mask + "0 5\n";
    expect_error(cut.substr(0, cut.size() - 3), 3, "missing values");
}

TEST(FapFileMalformed, FrameCountMismatchStrictOnly)
{
    const std::string text = "# c\n2.1 test 25 3\n" + jaw_mask + "0 5\n" + jaw_mask + "1 6\n";
    expect_error(text, 2, "expected 3 frames as NFRAMES says, got 2", {.strict = true});
    const auto lenient = read_text(text);
    EXPECT_EQ(lenient.sequence.frames.size(), 2u);
    ASSERT_EQ(lenient.warnings.size(), 1u);
    EXPECT_EQ(lenient.warnings[0].rfind("bad.fap:2: ", 0), 0u) << lenient.warnings[0];
}

TEST(FapFileMalformed, NonFiniteValues)
{
    expect_error(header + jaw_mask + "0 nan\n", 3, "expected a finite number for FAP 3 (open_jaw), got 'nan'",
                 {.strict = true});
    expect_error(header + jaw_mask + "0 -inf\n", 3, "got '-inf'", {.strict = true});
    const auto lenient = read_text(header + jaw_mask + "0 inf\n");
    EXPECT_EQ(lenient.sequence.frames[0].value(FapId{3}), 0.0);
    ASSERT_EQ(lenient.warnings.size(), 1u);
    EXPECT_EQ(lenient.warnings[0].rfind("bad.fap:3: ", 0), 0u);
}

TEST(FapFileMalformed, StrictFrameNumbersAndRanges)
{
    const std::string text = "2.1 test 25 2\n" + jaw_mask + "4 5\n" + jaw_mask + "4 6\n";
    expect_error(text, 5, "expected a frame number greater than 4", {.strict = true});
    EXPECT_EQ(read_text(text).sequence.frames.size(), 2u);
    expect_error(header + mask_line({1}) + "\n0 15 0 0 0\n", 3, "viseme_select1 in 0..14", {.strict = true});
}

TEST(FapFileMalformed, MessageNamesTheRealFile)
{
    const fs::path dir = scratch_dir();
    const fs::path path = dir / "broken.fap";
    {
        std::ofstream out(path);
        out << header << "0 0 1\n0 5\n";
    }
    try
    {
        (void)read_fap_file(path);
        ADD_FAILURE() << "no error";
    }
    catch (const Error& e)
    {
        EXPECT_EQ(std::string(e.what()).rfind(path.string() + ":2: expected a mask line", 0), 0u) << e.what();
    }
    EXPECT_THROW((void)read_fap_file(dir / "missing.fap"), Error);
    fs::remove_all(dir);
}
} // namespace
} // namespace facedrive::mpeg4
