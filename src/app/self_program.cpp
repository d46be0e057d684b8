// The running binary's path and identity (self_program.hpp).
#include "app/self_program.hpp"

#include <sys/stat.h>

namespace facedrive::app
{

std::filesystem::path self_executable()
{
    return std::filesystem::read_symlink("/proc/self/exe");
}

std::string program_identity(const std::filesystem::path& exe)
{
    struct stat info
    {
    };
    if (::stat(exe.c_str(), &info) != 0)
    {
        return "unknown";
    }
    return std::to_string(info.st_size) + "-" + std::to_string(info.st_mtim.tv_sec) + "." +
           std::to_string(info.st_mtim.tv_nsec);
}

} // namespace facedrive::app
