// One frame of FAP values and whole sequences. Low-level values (FAP 3-68) are in FAP units; FAP 1 and 2
// carry their multi-field viseme/expression values.
#pragma once

#include "mpeg4/fap_table.hpp"
#include "mpeg4/fapu.hpp"

#include <Eigen/Core>

#include <array>
#include <bitset>
#include <map>
#include <string>
#include <vector>

namespace facedrive::mpeg4
{

struct VisemeValue // FAP 1
{
    int select1 = 0, select2 = 0, blend = 0, def = 0;
    auto operator<=>(const VisemeValue&) const = default;
};

struct ExpressionValue // FAP 2
{
    int select1 = 0, intensity1 = 0, select2 = 0, intensity2 = 0, init_face = 0, def = 0;
    auto operator<=>(const ExpressionValue&) const = default;
};

struct FapFrame
{
    int frame_number = 0;
    std::bitset<fap_count> mask;            // bit i: FAP i+1 is set in this frame
    std::array<double, fap_count> values{}; // index i: FAP i+1 in FAP units (entries 0, 1 unused)
    VisemeValue viseme;
    ExpressionValue expression;

    [[nodiscard]] bool has(FapId id) const { return mask.test(static_cast<std::size_t>(id.index())); }
    [[nodiscard]] double value(FapId id) const { return values[static_cast<std::size_t>(id.index())]; }
    void set(FapId id, double fap_units);
};

struct FapSequence
{
    std::string name = "facedrive";
    double frame_rate = 25.0;
    std::vector<FapFrame> frames;
    std::vector<std::string> comments; // header comments (without '#'), written at the top
};

// Displacement in model units of FAP `id`'s feature point for `fap_units` (direction * value * unit
// size); for rotation FAPs the angle in radians times the axis. Zero for FAP 1 and 2.
[[nodiscard]] Eigen::Vector3d fap_displacement(FapId id, double fap_units, const FapuSet& fapu);

// The FAP value (FAP units) that a displacement of the FAP's feature point represents: the projection
// on the FAP's direction divided by the unit size. Inverse of fap_displacement along the direction.
[[nodiscard]] double fap_value_from_displacement(FapId id, const Eigen::Vector3d& displacement,
                                                 const FapuSet& fapu);

} // namespace facedrive::mpeg4
