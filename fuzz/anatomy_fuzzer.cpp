// Anatomy data reader (anatomy/anatomy_config.hpp): the five data/anatomy/*.json files are copied into a
// scratch folder once; each input replaces one of them (chosen by its first byte) and the whole
// configuration is loaded, so cross-file references (muscles named by targets) are exercised too.
#include "anatomy/anatomy_config.hpp"
#include "fuzz_support.hpp"

#include <array>
#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace facedrive;
namespace fs = std::filesystem;

namespace
{
constexpr std::array<const char*, 5> files = {"tissue_layers.json", "muscles.json", "fap_targets.json",
                                              "visemes.json", "expressions.json"};

const fs::path& work_dir()
{
    static const fs::path dir = []
    {
        auto d = fs::temp_directory_path() / ("facedrive-fuzz-anatomy-" + std::to_string(::getpid()));
        fs::create_directories(d);
        for (const char* name : files)
        {
            fs::copy_file(anatomy::default_anatomy_data_dir() / name, d / name,
                          fs::copy_options::overwrite_existing);
        }
        return d;
    }();
    return dir;
}

void write(const fs::path& file, std::string_view bytes)
{
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size == 0)
    {
        return 0;
    }
    const fs::path file = work_dir() / files[data[0] % files.size()];
    write(file, fuzz::as_text(data + 1, size - 1));
    fuzz::accepts([&] { (void)anatomy::load_anatomy_config(work_dir()); });
    fs::copy_file(anatomy::default_anatomy_data_dir() / file.filename(), file,
                  fs::copy_options::overwrite_existing);
    return 0;
}
