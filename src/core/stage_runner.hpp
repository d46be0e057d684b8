// Runs a pipeline of external commands as cached stages, the way `make` would but keyed on content: a
// stage is skipped when its command line, the content of its input files and its outputs' presence are
// what they were when it last succeeded (a stamp file per stage records that). Used by `facedrive demo`,
// whose stages are facedrive subcommands run as child processes, so each stays a plain CLI call a user
// could type.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace facedrive
{

struct Stage
{
    std::string name;                           // "track", also the stamp file name
    std::vector<std::string> command;           // argv; command[0] is the program
    std::vector<std::filesystem::path> inputs;  // files (or folders, hashed recursively) it reads
    std::vector<std::filesystem::path> outputs; // files it writes; all must exist after success
};

struct StageOutcome
{
    std::string name;
    bool reused = false;
    double seconds = 0; // run time now, or the recorded run time when reused
};

// 64-bit FNV-1a of a file's bytes (a folder: of its files' relative names and bytes, in sorted order).
// Throws Error when the path does not exist.
[[nodiscard]] std::uint64_t content_hash(const std::filesystem::path& path);

class StageRunner
{
public:
    // stamp_dir holds one stamp per stage; extra_key is mixed into every stage's key (e.g. the
    // identity of the program that runs the stages, so a rebuilt facedrive recomputes).
    StageRunner(std::filesystem::path stamp_dir, std::string extra_key);

    // Runs the stage unless its stamp matches; throws Error (naming the stage and its exit status, and
    // removing the stamp) when the command fails or an output is missing afterwards. Child stdout/stderr
    // pass through.
    StageOutcome run(const Stage& stage);

private:
    [[nodiscard]] std::string stage_key(const Stage& stage) const;

    std::filesystem::path stamp_dir_;
    std::string extra_key_;
};

} // namespace facedrive
