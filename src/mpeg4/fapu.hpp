// FAP units measured on a neutral face (MPEG4_FBA.md section 2): IRISD0 (3.1-3.3), ES0 (3.5-3.6),
// ENS0 (3.5-9.15), MNS0 (9.15-2.2), MW0 (8.3-8.4). Each distance FAPU is its reference distance / 1024;
// AU is 1e-5 rad.
#pragma once

#include "mpeg4/fap_table.hpp"

#include <Eigen/Core>
#include <map>
#include <string>

namespace facedrive::mpeg4
{

// Reference distances in model units (not yet divided by 1024).
struct FapuSet
{
    double irisd0 = 0, es0 = 0, ens0 = 0, mns0 = 0, mw0 = 0;

    // Model units per FAP unit of the given kind (distance0 / 1024, or 1e-5 for AU: radians per unit).
    [[nodiscard]] double unit_size(FapuKind kind) const;
};

// Feature point name ("3.5") -> position in the MPEG-4 face frame (+Y up, +X face's left).
using FdpPositions = std::map<std::string, Eigen::Vector3d>;

// Measures the FAPUs. Distances are taken along the axis the standard uses (x for ES0/MW0, y for the
// others), averaging the two eyes for IRISD0 when both are present; ENS0 starts at the pupil line (the mean
// height of 3.5 and 3.6). Throws Error naming the missing
// point(s) or the degenerate (non-positive) distance.
[[nodiscard]] FapuSet measure_fapu(const FdpPositions& neutral);

} // namespace facedrive::mpeg4
