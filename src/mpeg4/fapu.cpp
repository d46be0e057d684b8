// FAPU measurement on a neutral face (MPEG4_FBA.md section 2). ES0 uses the pupils 3.5/3.6 and IRISD0 the
// lid margins 3.1/3.3 (and 3.2/3.4), as the section recommends over the Cal3D and Candide-3 variants.
#include "mpeg4/fapu.hpp"

#include "core/error.hpp"

#include <cmath>
#include <sstream>
#include <vector>

namespace facedrive::mpeg4
{
namespace
{
std::string format_distance(double value)
{
    std::ostringstream out;
    out << value;
    return out.str();
}

// A reference distance must be finite and positive; the message names the points, the axis and the sign
// convention so that a mirrored or upside-down face is recognisable.
double checked_distance(const char* fapu, const char* definition, double value)
{
    if (!std::isfinite(value) || value <= 0)
    {
        throw Error(
            std::string("cannot measure FAPU ") + fapu + ": " + definition + " = " + format_distance(value) +
            " is degenerate (expected a positive distance in the MPEG-4 frame: +X the face's left, +Y up)");
    }
    return value;
}
} // namespace

double FapuSet::unit_size(FapuKind kind) const
{
    switch (kind)
    {
    case FapuKind::IRISD:
        return irisd0 / 1024.0;
    case FapuKind::ES:
        return es0 / 1024.0;
    case FapuKind::ENS:
        return ens0 / 1024.0;
    case FapuKind::MNS:
        return mns0 / 1024.0;
    case FapuKind::MW:
        return mw0 / 1024.0;
    case FapuKind::AU:
        return 1e-5;
    case FapuKind::None:
        break;
    }
    return 0.0;
}

FapuSet measure_fapu(const FdpPositions& neutral)
{
    const bool left_lids = neutral.contains("3.1") && neutral.contains("3.3");
    const bool right_lids = neutral.contains("3.2") && neutral.contains("3.4");
    std::vector<std::string> missing;
    for (const char* point : {"3.5", "3.6", "9.15", "2.2", "8.3", "8.4"})
    {
        if (!neutral.contains(point))
        {
            missing.emplace_back(point);
        }
    }
    if (!left_lids && !right_lids)
    {
        for (const char* point : {"3.1", "3.3"})
        {
            if (!neutral.contains(point))
            {
                missing.emplace_back(point);
            }
        }
        missing.emplace_back("(or 3.2 and 3.4)");
    }
    if (!missing.empty())
    {
        std::string list;
        for (const auto& point : missing)
        {
            list += (list.empty() ? "" : ", ") + point;
        }
        throw Error("cannot measure FAPUs: missing feature point(s) " + list +
                    " (IRISD0 needs 3.1/3.3 or 3.2/3.4, ES0 3.5/3.6, ENS0 3.5/3.6/9.15, MNS0 9.15/2.2, "
                    "MW0 8.3/8.4)");
    }
    const auto& p = [&neutral](const char* name) -> const Eigen::Vector3d& { return neutral.at(name); };

    FapuSet fapu;
    double irisd_sum = 0;
    int eyes = 0;
    if (left_lids)
    {
        irisd_sum += checked_distance("IRISD0", "3.1.y - 3.3.y", p("3.1").y() - p("3.3").y());
        ++eyes;
    }
    if (right_lids)
    {
        irisd_sum += checked_distance("IRISD0", "3.2.y - 3.4.y", p("3.2").y() - p("3.4").y());
        ++eyes;
    }
    fapu.irisd0 = irisd_sum / eyes;
    fapu.es0 = checked_distance("ES0", "3.5.x - 3.6.x", p("3.5").x() - p("3.6").x());
    const double pupil_line_y = 0.5 * (p("3.5").y() + p("3.6").y());
    fapu.ens0 = checked_distance("ENS0", "pupil line y (3.5, 3.6) - 9.15.y", pupil_line_y - p("9.15").y());
    fapu.mns0 = checked_distance("MNS0", "9.15.y - 2.2.y", p("9.15").y() - p("2.2").y());
    fapu.mw0 = checked_distance("MW0", "8.3.x - 8.4.x", p("8.3").x() - p("8.4").x());
    return fapu;
}

} // namespace facedrive::mpeg4
