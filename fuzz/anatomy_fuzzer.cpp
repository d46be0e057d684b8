// Anatomy data reader (anatomy/anatomy_config.hpp): the five data/anatomy/*.json files are copied into a
// scratch folder once; each input replaces one of them (chosen by its first byte) and the whole
// configuration is loaded, so cross-file references (muscles named by targets) are exercised too.
#include "anatomy/anatomy_config.hpp"
#include "fuzz_support.hpp"

#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <unistd.h>

using namespace facedrive;
namespace fs = std::filesystem;

namespace
{
constexpr std::array<const char*, 5> files = {"tissue_layers.json", "muscles.json", "fap_targets.json",
                                              "visemes.json", "expressions.json"};

std::string read(const fs::path& file)
{
    std::ifstream in(file, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write(const fs::path& file, std::string_view bytes)
{
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The shipped files, read once: each input's file is put back from memory (fs::copy_file may fail with
// EINTR when libFuzzer's timers interrupt it, which once ended a campaign outside the reader).
const std::array<std::string, files.size()>& shipped()
{
    static const auto texts = []
    {
        std::array<std::string, files.size()> t;
        for (std::size_t i = 0; i < files.size(); ++i)
        {
            t[i] = read(anatomy::default_anatomy_data_dir() / files[i]);
        }
        return t;
    }();
    return texts;
}

const fs::path& work_dir()
{
    static const fs::path dir = []
    {
        auto d = fs::temp_directory_path() / ("facedrive-fuzz-anatomy-" + std::to_string(::getpid()));
        fs::create_directories(d);
        for (std::size_t i = 0; i < files.size(); ++i)
        {
            write(d / files[i], shipped()[i]);
        }
        return d;
    }();
    return dir;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0)
    {
        return 0;
    }
    const std::size_t which = data[0] % files.size();
    const fs::path file = work_dir() / files[which];
    write(file, fuzz::as_text(data + 1, size - 1));
    fuzz::accepts([&] { (void)anatomy::load_anatomy_config(work_dir()); });
    write(file, shipped()[which]);
    return 0;
}
