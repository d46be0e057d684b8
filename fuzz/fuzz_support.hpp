// Shared by the fuzz targets: what counts as a clean refusal (a facedrive::Error, the library's one
// exception type for bad input) and what is a finding (any other exception escaping a reader, a broken
// round trip): those abort, so libFuzzer records the input as a crash.
#pragma once

#include "core/error.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>
#include <typeinfo>

namespace facedrive::fuzz
{

[[noreturn]] inline void finding(const std::string& what)
{
    std::fprintf(stderr, "facedrive fuzz finding: %s\n", what.c_str());
    std::abort();
}

// Runs `read`; true when it returned, false when it refused the input with facedrive::Error.
template <typename Read>
bool accepts(Read&& read)
{
    try
    {
        read();
        return true;
    }
    catch (const Error&)
    {
        return false;
    }
    catch (const std::exception& e)
    {
        finding(std::string("a ") + typeid(e).name() +
                " escaped the reader instead of facedrive::Error: " + e.what());
    }
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size)
{
    return {reinterpret_cast<const char*>(data), size};
}

} // namespace facedrive::fuzz
