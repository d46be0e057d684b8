// The one warning `play` and `live` print when a stream drives FAPs the head has no morph target for.
#pragma once

#include "mpeg4/fap_table.hpp"

#include <iostream>
#include <vector>

namespace facedrive::app
{

inline void warn_missing_faps(const std::vector<int>& missing_faps)
{
    if (missing_faps.empty())
    {
        return;
    }
    std::cerr << "facedrive: warning: the head has no target for FAP";
    for (const int f : missing_faps)
    {
        std::cerr << " " << f << " (" << mpeg4::fap_info(mpeg4::FapId{f}).name << ")";
    }
    std::cerr << "; those values were ignored\n";
}

} // namespace facedrive::app
