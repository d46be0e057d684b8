// FAP frames: the masked-value convention and the conversion between FAP units and model-space
// displacements (MPEG4_FBA.md sections 0 and 2: value x FAPU along the FAP's positive direction).
#include "mpeg4/fap_frame.hpp"

#include "core/error.hpp"

#include <cmath>

namespace facedrive::mpeg4
{

void FapFrame::set(FapId id, double fap_units)
{
    const FapInfo& info = fap_info(id); // validates the number
    mask.set(static_cast<std::size_t>(id.index()));
    if (info.unit != FapuKind::None)
    {
        values[static_cast<std::size_t>(id.index())] = fap_units;
    }
}

void fill_masked_values(FapSequence& sequence, bool hold)
{
    const FapFrame* previous = nullptr;
    for (FapFrame& frame : sequence.frames)
    {
        const bool from_previous = hold && previous != nullptr;
        for (std::size_t i = 0; i < static_cast<std::size_t>(fap_count); ++i)
        {
            if (!frame.mask.test(i))
            {
                frame.values[i] = from_previous ? previous->values[i] : 0.0;
            }
        }
        // Entries 0 and 1 are never used: FAP 1 and 2 live in the viseme / expression fields.
        frame.values[0] = frame.values[1] = 0.0;
        if (!frame.mask.test(0))
        {
            frame.viseme = from_previous ? previous->viseme : VisemeValue{};
        }
        if (!frame.mask.test(1))
        {
            frame.expression = from_previous ? previous->expression : ExpressionValue{};
        }
        previous = &frame;
    }
}

Eigen::Vector3d fap_displacement(FapId id, double fap_units, const FapuSet& fapu)
{
    const FapInfo& info = fap_info(id);
    // For rotations unit_size(AU) is radians per unit, so this is angle times axis.
    return info.direction * (fap_units * fapu.unit_size(info.unit));
}

double fap_value_from_displacement(FapId id, const Eigen::Vector3d& displacement, const FapuSet& fapu)
{
    const FapInfo& info = fap_info(id);
    const double unit = fapu.unit_size(info.unit);
    if (info.direction.isZero())
    {
        return 0.0; // FAP 1, 2 and the pupil dilations have no direction
    }
    if (!(unit > 0.0) || !std::isfinite(unit))
    {
        throw Error("FAP " + std::to_string(id.number) + " (" + std::string(info.name) + "): FAPU " +
                    std::string(fapu_name(info.unit)) + " is not positive; measure the FAPUs first");
    }
    return info.direction.dot(displacement) / unit;
}

} // namespace facedrive::mpeg4
