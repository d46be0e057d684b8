// The 68 FAPs of MPEG-4 FBA (MPEG4_FBA.md section 1), as compiled-in constants (the standard fixes them).
// FAP numbers are 1-based as the standard counts them; FapId wraps that number so it cannot be confused
// with a 0-based index.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace facedrive::mpeg4
{

inline constexpr int fap_count = 68;

// A FAP number, 1..68.
struct FapId
{
    int number = 0;
    [[nodiscard]] constexpr int index() const noexcept { return number - 1; } // 0-based
    constexpr auto operator<=>(const FapId&) const = default;
};

enum class FapuKind
{
    None,  // FAP 1 and 2 (viseme, expression)
    IRISD, // iris diameter
    ES,    // eye separation
    ENS,   // eye-nose separation
    MNS,   // mouth-nose separation
    MW,    // mouth width
    AU     // angle unit, 1e-5 rad
};

enum class FapGroup
{
    VisemeExpression = 1, // 1-2
    JawChinInnerLips,     // 3-18
    Eyes,                 // 19-30
    Eyebrows,             // 31-38
    Cheeks,               // 39-42
    Tongue,               // 43-47
    HeadRotation,         // 48-50
    OuterLips,            // 51-60
    Nose,                 // 61-64
    Ears                  // 65-68
};

struct FapInfo
{
    FapId id;
    std::string_view name; // e.g. "open_jaw"
    std::string_view description;
    FapuKind unit = FapuKind::None;
    bool bidirectional = false;
    // Positive motion as a unit vector in the MPEG-4 face frame (+X face's left, +Y up, +Z gaze); for
    // rotation FAPs the rotation axis (right-hand rule); zero for FAP 1 and 2.
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    bool is_rotation = false;
    std::string_view feature_point; // FDP "group.index" the FAP moves, e.g. "2.1"; empty for FAP 1, 2
    int quantiser_step = 1;
    FapGroup group = FapGroup::VisemeExpression;
    std::string_view positive_motion;      // the standard's word: "down", "left", "growing", ...
    std::string_view second_feature_point; // FAP 47 (tongue_roll) moves 6.3 and 6.4; empty otherwise
    bool is_dilation = false;              // FAP 29, 30: radial pupil growth, direction zero
};

// All 68 FAPs in order (entry i is FAP i+1).
[[nodiscard]] std::span<const FapInfo, fap_count> fap_table();

// Throws Error when number is not 1..68.
[[nodiscard]] const FapInfo& fap_info(FapId id);

// By name; tolerant of the spelling variants in circulation (case, "_" vs " ", known misspellings such as
// "lower_t_lip_lm" / "lower_t_lip_lm_o"). nullopt when unknown.
[[nodiscard]] std::optional<FapId> find_fap(std::string_view name);

[[nodiscard]] std::string_view fapu_name(FapuKind unit); // "MNS", ...

// The FAP of the same motion on the other side of the face (stretch_l_cornerlip <-> stretch_r_cornerlip,
// found by swapping the l/r name parts); nullopt for midline FAPs. Note that mirrored FAPs need not have
// mirrored directions: yaw_l_eyeball and yaw_r_eyeball both turn the gaze toward +X.
[[nodiscard]] std::optional<FapId> fap_mirror(FapId id);

// Visemes (FAP 1, 0..14) and expressions (FAP 2, 0..6) of section 1.3/1.4.
struct VisemeInfo
{
    int index;
    std::string_view name;     // "sil", "PP", ...
    std::string_view phonemes; // "p, b, m"
};
struct ExpressionInfo
{
    int index;
    std::string_view name; // "neutral", "joy", ...
    std::string_view description;
};
[[nodiscard]] std::span<const VisemeInfo, 15> viseme_table();
[[nodiscard]] std::span<const ExpressionInfo, 7> expression_table();

} // namespace facedrive::mpeg4
