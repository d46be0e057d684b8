#include "core/assets.hpp"
#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <gtest/gtest.h>
#include <iterator>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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

namespace
{
std::string read_text(const fs::path& file)
{
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::size_t file_count(const fs::path& dir)
{
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

// Runs `body` in a child process and returns its wait status.
int in_child(const std::function<void()>& body)
{
    const pid_t pid = ::fork();
    if (pid == 0)
    {
        body();
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
}
} // namespace

TEST(AtomicOutput, SignalDuringWritingKeepsTheOldFileAndLeavesNoTemporary)
{
    for (const int signal_number : {SIGINT, SIGTERM, SIGHUP})
    {
        const auto dir = fresh_dir("signal");
        const auto target = dir / "out.txt";
        write_file_atomically(target, [](std::ostream& s) { s << "old complete"; });
        const int status = in_child(
            [&]
            {
                remove_temporaries_on_signals();
                write_file_atomically(target,
                                      [&](std::ostream& s)
                                      {
                                          s << "new but partial" << std::flush;
                                          ::raise(signal_number);
                                      });
            });
        ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << signal_number;
        EXPECT_EQ(WTERMSIG(status), signal_number);
        EXPECT_EQ(read_text(target), "old complete");
        EXPECT_EQ(file_count(dir), 1u) << "a temporary file was left behind (signal " << signal_number << ")";
    }
}

TEST(AtomicOutput, FileSizeLimitGivesAClearErrorAndNoFile)
{
    const auto dir = fresh_dir("fsize");
    const auto target = dir / "big.bin";
    const int status = in_child(
        [&]
        {
            remove_temporaries_on_signals();
            const rlimit limit{64 * 1024, 64 * 1024};
            ::setrlimit(RLIMIT_FSIZE, &limit);
            try
            {
                write_file_atomically(target, [](std::ostream& s) { s << std::string(1 << 20, 'x'); });
            }
            catch (const Error& e)
            {
                const std::string message = e.what();
                ::_exit(message.find(target.string()) != std::string::npos &&
                                message.find("disk full") != std::string::npos
                            ? 3
                            : 4);
            }
            ::_exit(5);
        });
    ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << " (SIGXFSZ not ignored?)";
    EXPECT_EQ(WEXITSTATUS(status), 3) << "4: unclear message, 5: no error";
    EXPECT_EQ(file_count(dir), 0u) << "a partial file was left behind";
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

TEST(StageRunner, SignalDuringAStageStopsItCleanlyAndARerunResumes)
{
    const auto dir = fresh_dir("stages_signal");
    const auto first = dir / "first.txt";
    const auto second = dir / "second.txt";
    const auto slow = dir / "slow"; // while it exists, the second stage waits to be interrupted
    std::ofstream(slow) << "";
    // The second stage writes a temporary file, removes it on SIGTERM (as facedrive's subcommands do).
    const std::string script = "trap 'rm -f \"$2.tmp\"; exit 143' TERM; echo partial > \"$2.tmp\"; "
                               "if [ -f \"$1\" ]; then sleep 60 & wait $!; fi; mv \"$2.tmp\" \"$2\"";
    const std::vector<Stage> stages = {
        {"first", {"/bin/sh", "-c", "echo one > \"$1\"", "sh", first.string()}, {}, {first}},
        {"second", {"/bin/sh", "-c", script, "sh", slow.string(), second.string()}, {}, {second}}};

    const pid_t runner = ::fork();
    if (runner == 0)
    {
        remove_temporaries_on_signals();
        StageRunner stage_runner(dir / "stamps", "v1");
        for (const auto& stage : stages)
        {
            (void)stage_runner.run(stage);
        }
        ::_exit(0);
    }
    // Wait (bounded) for the second stage to be under way, then stop the runner alone.
    for (int i = 0; i < 6000 && !fs::exists(second.string() + ".tmp"); ++i)
    {
        ::usleep(10000);
    }
    ASSERT_TRUE(fs::exists(second.string() + ".tmp")) << "the second stage never started";
    ::kill(runner, SIGTERM);
    int status = 0;
    ::waitpid(runner, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "exit status " << WEXITSTATUS(status);
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_TRUE(fs::exists(first));
    EXPECT_FALSE(fs::exists(second));
    EXPECT_FALSE(fs::exists(second.string() + ".tmp")) << "the stage was not told to stop";
    EXPECT_TRUE(fs::exists(dir / "stamps" / "first.stamp"));
    EXPECT_FALSE(fs::exists(dir / "stamps" / "second.stamp"));

    fs::remove(slow);
    StageRunner rerun(dir / "stamps", "v1");
    EXPECT_TRUE(rerun.run(stages[0]).reused) << "the finished stage is resumed from its stamp";
    EXPECT_FALSE(rerun.run(stages[1]).reused);
    EXPECT_EQ(read_text(second), "partial\n");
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
