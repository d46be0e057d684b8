#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace fs = std::filesystem;
using namespace facedrive;

namespace
{
fs::path fresh_dir(const char* name)
{
    const auto dir = fs::temp_directory_path() / ("facedrive_core_" + std::string(name));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}
} // namespace

TEST(Error, KeepsMessageAndThrowSite)
{
    try
    {
        throw Error("bad thing");
    }
    catch (const Error& e)
    {
        EXPECT_STREQ(e.what(), "bad thing");
        EXPECT_NE(e.thrown_at().find("core_test.cpp:"), std::string::npos) << e.thrown_at();
    }
}

TEST(Error, FileLineFormat)
{
    EXPECT_EQ(at_file_line("a/b.fap", 12, "expected 68 mask entries"),
              "a/b.fap:12: expected 68 mask entries");
    EXPECT_EQ(at_file_line("a/b.fap", 0, "empty"), "a/b.fap: empty");
}

TEST(Assets, MissingAssetNamesPathAndVariable)
{
    const auto dir = fresh_dir("assets");
    ::setenv("FACEDRIVE_ASSETS", dir.c_str(), 1);
    EXPECT_EQ(assets_root(), dir);
    try
    {
        (void)asset_path("candide/candide3.wfm");
        FAIL() << "expected an Error";
    }
    catch (const Error& e)
    {
        const std::string message = e.what();
        EXPECT_NE(message.find((dir / "candide/candide3.wfm").string()), std::string::npos) << message;
        EXPECT_NE(message.find("FACEDRIVE_ASSETS"), std::string::npos) << message;
    }
    std::ofstream(dir / "x.txt") << "x";
    EXPECT_EQ(asset_path("x.txt"), dir / "x.txt");
    ::unsetenv("FACEDRIVE_ASSETS");
}

TEST(AtomicOutput, CommitRenamesAndAbortLeavesNothing)
{
    const auto dir = fresh_dir("atomic");
    const auto target = dir / "out.txt";
    write_file_atomically(target, [](std::ostream& s) { s << "hello"; });
    std::ifstream in(target);
    std::string text;
    in >> text;
    EXPECT_EQ(text, "hello");

    const auto aborted = dir / "aborted.txt";
    EXPECT_THROW(write_file_atomically(aborted,
                                       [](std::ostream& s)
                                       {
                                           s << "partial";
                                           throw Error("writer failed");
                                       }),
                 Error);
    EXPECT_FALSE(fs::exists(aborted));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1) << "temp file left";
}

TEST(AtomicOutput, TempKeepsExtension)
{
    const auto dir = fresh_dir("ext");
    AtomicOutput out(dir / "video.mp4");
    EXPECT_EQ(out.temp_path().extension(), ".mp4");
    EXPECT_EQ(out.temp_path().parent_path(), dir);
    EXPECT_THROW(out.commit(), Error);
}

#include "core/stage_runner.hpp"

TEST(StageRunner, RunsOnceThenReusesUntilAnInputChanges)
{
    const auto dir = fresh_dir("stages");
    const auto input = dir / "in.txt";
    const auto output = dir / "out.txt";
    std::ofstream(input) << "one";
    const Stage stage{"copy", {"/bin/cp", input.string(), output.string()}, {input}, {output}};
    StageRunner runner(dir / "stamps", "v1");

    EXPECT_FALSE(runner.run(stage).reused);
    EXPECT_TRUE(fs::exists(output));
    EXPECT_TRUE(runner.run(stage).reused);

    std::ofstream(input) << "two";
    EXPECT_FALSE(runner.run(stage).reused) << "changed input must rerun";
    EXPECT_TRUE(runner.run(stage).reused);

    fs::remove(output);
    EXPECT_FALSE(runner.run(stage).reused) << "missing output must rerun";

    StageRunner rebuilt(dir / "stamps", "v2");
    EXPECT_FALSE(rebuilt.run(stage).reused) << "a different program identity must rerun";
}

TEST(StageRunner, FailingStageThrowsAndLeavesNoStamp)
{
    const auto dir = fresh_dir("stages_fail");
    StageRunner runner(dir / "stamps", "v1");
    const Stage failing{"fail", {"/bin/false"}, {}, {}};
    EXPECT_THROW((void)runner.run(failing), Error);
    EXPECT_FALSE(fs::exists(dir / "stamps" / "fail.stamp"));
    const Stage silent{"silent", {"/bin/true"}, {}, {dir / "never.txt"}};
    EXPECT_THROW((void)runner.run(silent), Error);
}

TEST(ContentHash, DependsOnBytesAndNames)
{
    const auto dir = fresh_dir("hash");
    std::ofstream(dir / "a") << "x";
    const auto first = content_hash(dir / "a");
    std::ofstream(dir / "a") << "y";
    EXPECT_NE(first, content_hash(dir / "a"));
    const auto folder = content_hash(dir);
    std::ofstream(dir / "b") << "";
    EXPECT_NE(folder, content_hash(dir));
    EXPECT_THROW((void)content_hash(dir / "missing"), Error);
}
