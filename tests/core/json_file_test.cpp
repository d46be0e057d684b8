#include "core/error.hpp"
#include "core/json_file.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using namespace facedrive;

namespace
{
std::string error_of(const std::function<void()>& f)
{
    try
    {
        f();
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "(no error)";
}

fs::path write_temp(const std::string& name, const std::string& text)
{
    const auto dir = fs::temp_directory_path() / "facedrive_json_file_test";
    fs::create_directories(dir);
    std::ofstream(dir / name, std::ios::binary) << text;
    return dir / name;
}
} // namespace

TEST(JsonFile, ParsesObjectsAndArrays)
{
    const auto j = parse_json(R"({"a": [1, 2.5, "x"], "b": {"c": true}})", "inline.json");
    EXPECT_EQ(j.at("a").size(), 3u);
    EXPECT_TRUE(j.at("b").at("c").get<bool>());
}

TEST(JsonFile, SyntaxErrorNamesFileLineAndColumn)
{
    const auto message = error_of([] { (void)parse_json("{\n  \"a\": [1,\n  2,,]}", "rules.json"); });
    EXPECT_EQ(message.rfind("rules.json:3:5: not valid JSON: ", 0), 0u) << message;
    EXPECT_EQ(message.find("json.exception"), std::string::npos) << message;
}

// The json fuzz target's finding (tests/data/fuzz/json/number_beyond_double.json): a number too large for
// a double escaped as nlohmann's out_of_range instead of an Error naming the file.
TEST(JsonFile, NumberBeyondDoubleNamesFileLineAndColumn)
{
    const auto message =
        error_of([] { (void)parse_json("{\n  \"gain\": 0.281e3088717955155}", "rules.json"); });
    EXPECT_EQ(message, "rules.json:2:11: not valid JSON: number overflow parsing '0.281e3088717955155'");
    EXPECT_NE(error_of([] { (void)parse_json("[-1e309]", "a.json"); }).find("a.json:1:2: not valid JSON"),
              std::string::npos);
}

TEST(JsonFile, FirstLineOffsetsJsonLinesRecords)
{
    const auto message = error_of([] { (void)parse_json("{\"frame\": }", "points.jsonl", 17); });
    EXPECT_EQ(message.rfind("points.jsonl:17:11: not valid JSON", 0), 0u) << message;
}

TEST(JsonFile, CommentsAndTrailingCommasAreRefused)
{
    EXPECT_NE(error_of([] { (void)parse_json("{\"a\": 1 // one\n}", "c.json"); }).find("not valid JSON"),
              std::string::npos);
    EXPECT_NE(error_of([] { (void)parse_json("[1, 2,]", "c.json"); }).find("not valid JSON"),
              std::string::npos);
}

TEST(JsonFile, DeepNestingIsRefusedWithinTheLimit)
{
    const JsonLimits limits{1 << 20, 8};
    EXPECT_NO_THROW((void)parse_json(std::string(8, '[') + std::string(8, ']'), "deep.json", 1, limits));
    const auto message = error_of(
        [&] { (void)parse_json(std::string(9, '[') + std::string(9, ']'), "deep.json", 1, limits); });
    EXPECT_NE(message.find("deeper than 8 levels"), std::string::npos) << message;
    // The default limit refuses a million levels without exhausting the stack.
    const std::string hostile(1000000, '[');
    EXPECT_NE(error_of([&] { (void)parse_json(hostile, "deep.json"); }).find("deeper than"),
              std::string::npos);
}

TEST(JsonFile, LargeFileIsRefusedBeforeParsing)
{
    const auto file = write_temp("big.json", "[" + std::string(4096, ' ') + "]");
    const auto message = error_of([&] { (void)read_json_file(file, "test table", JsonLimits{1024, 64}); });
    EXPECT_NE(message.find("big.json: over the 1024-byte limit"), std::string::npos) << message;
    EXPECT_NO_THROW((void)read_json_file(file));
}

TEST(JsonFile, MissingFileSaysWhatItIs)
{
    const auto message = error_of([] { (void)read_json_file("/nonexistent/x.json", "head description"); });
    EXPECT_EQ(message, "/nonexistent/x.json: cannot open (head description): no such file");
}
