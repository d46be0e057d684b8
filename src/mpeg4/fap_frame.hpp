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
    // Sets the mask bit and the value; for FAP 1 and 2 only the mask bit (fill viseme / expression).
    // Throws Error when id is not 1..68.
    void set(FapId id, double fap_units);

    bool operator==(const FapFrame&) const = default;
};

struct FapSequence
{
    std::string name = "facedrive";
    double frame_rate = 25.0;
    std::vector<FapFrame> frames;
    std::vector<std::string> comments; // header comments (without '#'), written at the top
    std::string version = "2.1";       // header version token, kept as read (never rejected)

    bool operator==(const FapSequence&) const = default;
};

// The convention for FAPs whose mask bit is 0 in a frame, applied in file order: with hold = true they
// (and FAP 1/2's fields) take the previous frame's value, 0 in the first frame; with hold = false they are
// 0. read_fap_file applies it, write_fap_file ignores masked-out values, so read(write(x)) == x holds for
// every x that this function leaves unchanged.
void fill_masked_values(FapSequence& sequence, bool hold);

// Displacement in model units of FAP `id`'s feature point for `fap_units` (direction * value * unit
// size); for rotation FAPs the angle in radians times the axis. Zero for FAP 1 and 2 and for the pupil
// dilations 29/30 (radial, no single direction).
[[nodiscard]] Eigen::Vector3d fap_displacement(FapId id, double fap_units, const FapuSet& fapu);

// The FAP value (FAP units) that a displacement of the FAP's feature point represents: the projection
// on the FAP's direction divided by the unit size. Inverse of fap_displacement along the direction.
// Zero for FAPs without a direction; throws Error when the FAPU it needs is not positive.
[[nodiscard]] double fap_value_from_displacement(FapId id, const Eigen::Vector3d& displacement,
                                                 const FapuSet& fapu);

} // namespace facedrive::mpeg4
