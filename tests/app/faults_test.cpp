// Faults that must lose nothing, through the built CLI (`play` renders a small synthetic head, so no shared
// asset is needed): SIGINT or SIGTERM in the middle of writing leaves the previous video as it was and no
// temporary file; a file-size limit (ulimit -f, a full disk's stand-in) gives a clear error and no file.
#include "afm/gltf_io.hpp"
#include "afm/synthetic.hpp"
#include "cli_run.hpp"
#include "mpeg4/fap_file.hpp"

#include <csignal>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace facedrive
{
namespace
{
namespace fs = std::filesystem;

std::string read_bytes(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> temporaries(const fs::path& dir)
{
    std::vector<fs::path> out;
    for (const auto& entry : fs::directory_iterator(dir))
    {
        if (entry.path().filename().string().find(".tmp-") != std::string::npos)
        {
            out.push_back(entry.path());
        }
    }
    return out;
}

class PlayFaults : public ::testing::Test
{
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path() / ("facedrive_app_faults_" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
        afm::SyntheticModelOptions options;
        options.rings = 8;
        options.segments = 12;
        afm::write_face_model_glb(dir_ / "head.afm.glb", afm::make_synthetic_face_model(options));
        write_fap(dir_ / "short.fap", 5);
        write_fap(dir_ / "long.fap", 20000);
    }
    void TearDown() override { fs::remove_all(dir_); }

    static void write_fap(const fs::path& file, int frames)
    {
        mpeg4::FapSequence sequence;
        for (int i = 0; i < frames; ++i)
        {
            mpeg4::FapFrame frame;
            frame.frame_number = i;
            frame.set(mpeg4::FapId{3}, (i * 37) % 400);
            frame.set(mpeg4::FapId{19}, (i * 53) % 300);
            sequence.frames.push_back(frame);
        }
        mpeg4::write_fap_file(file, sequence);
    }

    [[nodiscard]] std::vector<std::string> play(const std::string& fap, const fs::path& out) const
    {
        return {FACEDRIVE_CLI, "play",
                "--head",      (dir_ / "head.afm.glb").string(),
                "--fap",       (dir_ / fap).string(),
                "--out",       out.string(),
                "--size",      "64x64"};
    }

    // Starts the CLI (output discarded), waits until it is writing `out` (its temporary file exists) and
    // sends `signal_number`; returns the wait status.
    static int interrupt_while_writing(const std::vector<std::string>& command, const fs::path& out,
                                       int signal_number)
    {
        std::vector<char*> argv;
        for (const auto& arg : command)
        {
            argv.push_back(const_cast<char*>(arg.c_str()));
        }
        argv.push_back(nullptr);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
        posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
        pid_t pid = 0;
        EXPECT_EQ(::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
        posix_spawn_file_actions_destroy(&actions);
        const fs::path temporary = out.parent_path() / ("." + out.stem().string() + ".tmp-" +
                                                        std::to_string(pid) + out.extension().string());
        int status = 0;
        // Bounded wait (up to 10 minutes under sanitizers on a loaded machine) for the writing to start.
        for (int i = 0; i < 60000 && !fs::exists(temporary); ++i)
        {
            if (::waitpid(pid, &status, WNOHANG) == pid)
            {
                ADD_FAILURE() << "the CLI ended before it started writing " << out;
                return status;
            }
            ::usleep(10000);
        }
        EXPECT_TRUE(fs::exists(temporary)) << "never started writing " << temporary;
        ::kill(pid, signal_number);
        ::waitpid(pid, &status, 0);
        return status;
    }

    fs::path dir_;
};

TEST_F(PlayFaults, SignalWhileWritingKeepsTheOldVideoAndLeavesNoTemporary)
{
    const auto out = dir_ / "out.mp4";
    const auto first =
        test_util::run_cli("play --head '" + (dir_ / "head.afm.glb").string() + "' --fap '" +
                           (dir_ / "short.fap").string() + "' --out '" + out.string() + "' --size 64x64");
    ASSERT_EQ(first.exit_code, 0) << first.output;
    const std::string old_video = read_bytes(out);
    ASSERT_FALSE(old_video.empty());
    for (const int signal_number : {SIGINT, SIGTERM})
    {
        const int status = interrupt_while_writing(play("long.fap", out), out, signal_number);
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal_number)
            << "signal " << signal_number << ": wait status " << status;
        EXPECT_EQ(read_bytes(out), old_video) << "the previous complete video must stay as it was";
        EXPECT_TRUE(temporaries(dir_).empty()) << temporaries(dir_).front();
    }
    // With no previous output, an interrupted run leaves none.
    const auto fresh = dir_ / "fresh.mp4";
    (void)interrupt_while_writing(play("long.fap", fresh), fresh, SIGTERM);
    EXPECT_FALSE(fs::exists(fresh));
    EXPECT_TRUE(temporaries(dir_).empty());
}

TEST_F(PlayFaults, FileSizeLimitFailsClearlyAndLeavesNoFile)
{
    const auto out = dir_ / "limited.mp4";
    // 16 blocks: the long stream's video is far larger. SIGXFSZ would kill the process; facedrive ignores
    // it so the write fails and says so.
    const auto result =
        test_util::run_cli("play --head '" + (dir_ / "head.afm.glb").string() + "' --fap '" +
                               (dir_ / "long.fap").string() + "' --out '" + out.string() + "' --size 64x64",
                           "ulimit -f 16;");
    EXPECT_NE(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("disk full"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find(out.string()), std::string::npos) << result.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(temporaries(dir_).empty());
}

} // namespace
} // namespace facedrive
