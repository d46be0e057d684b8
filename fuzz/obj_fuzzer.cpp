// Wavefront OBJ + MTL reader (head/mesh_io.hpp). An input may carry a material library after a line
// "#MTL": that part is written as m.mtl beside the (in-memory) OBJ, which its "mtllib m.mtl" then reads.
#include "fuzz_support.hpp"
#include "head/mesh_io.hpp"

#include <filesystem>
#include <fstream>
#include <unistd.h>

using namespace facedrive;

namespace
{
const std::filesystem::path& work_dir()
{
    static const std::filesystem::path dir = []
    {
        auto d =
            std::filesystem::temp_directory_path() / ("facedrive-fuzz-obj-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    std::string_view obj = fuzz::as_text(data, size);
    const auto mtl_file = work_dir() / "m.mtl";
    std::error_code ec;
    std::filesystem::remove(mtl_file, ec);
    if (const auto split = obj.find("\n#MTL\n"); split != std::string_view::npos)
    {
        const auto mtl = obj.substr(split + 6);
        std::ofstream(mtl_file, std::ios::binary).write(mtl.data(), static_cast<std::streamsize>(mtl.size()));
        obj = obj.substr(0, split + 1);
    }
    fuzz::accepts([&] { (void)head::parse_obj(obj, work_dir() / "m.obj"); });
    return 0;
}
