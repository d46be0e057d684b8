// The 68-FAP table of MPEG-4 FBA (ISO/IEC 14496-2 Annex C, as copied in MPEG4_FBA.md section 1.2), the
// visemes and expressions (sections 1.3, 1.4) and name lookup. The standard fixes these facts, so they are
// compiled in; tests/mpeg4/fap_table_test.cpp checks the table against data/mpeg4/faps.json.
#include "mpeg4/fap_table.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace facedrive::mpeg4
{
namespace
{
using U = FapuKind;
using G = FapGroup;

struct RawFap
{
    int number;
    const char* name;
    const char* description;
    FapuKind unit;
    bool bidirectional;
    double direction[3]; // unit vector, or rotation axis
    bool is_rotation;
    const char* feature_point;
    const char* second_feature_point;
    int quantiser_step;
    FapGroup group;
    const char* positive_motion;
};

// number, name, description, unit, bidirectional, +direction (or axis), rotation, FP, second FP, QP, group,
// positive motion. Rotation axes follow MPEG4_FBA.md section 0: pitch about +X (down), yaw about +Y
// (toward the face's left), roll about +Z (top of the head toward -X); tongue_roll lifts the left border
// 6.3 about +Z.
// clang-format off
constexpr RawFap raw_faps[fap_count] = {
    {1, "viseme", "Blend of two visemes (see §1.3)",
     U::None, false, {0, 0, 0}, false, "", "", 1, G::VisemeExpression, ""},
    {2, "expression", "Two expressions with intensities (see §1.4)",
     U::None, false, {0, 0, 0}, false, "", "", 1, G::VisemeExpression, ""},
    {3, "open_jaw", "Vertical jaw displacement (does not itself open the lips)",
     U::MNS, false, {0, -1, 0}, false, "2.1", "", 4, G::JawChinInnerLips, "down"},
    {4, "lower_t_midlip", "Vertical displacement, top middle inner lip",
     U::MNS, true, {0, -1, 0}, false, "2.2", "", 2, G::JawChinInnerLips, "down"},
    {5, "raise_b_midlip", "Vertical displacement, bottom middle inner lip",
     U::MNS, true, {0, 1, 0}, false, "2.3", "", 2, G::JawChinInnerLips, "up"},
    {6, "stretch_l_cornerlip", "Horizontal displacement, left inner lip corner",
     U::MW, true, {1, 0, 0}, false, "2.4", "", 2, G::JawChinInnerLips, "left"},
    {7, "stretch_r_cornerlip", "Horizontal displacement, right inner lip corner",
     U::MW, true, {-1, 0, 0}, false, "2.5", "", 2, G::JawChinInnerLips, "right"},
    {8, "lower_t_lip_lm", "Vertical displacement, midpoint between the left corner and the middle of the top inner lip",
     U::MNS, true, {0, -1, 0}, false, "2.6", "", 2, G::JawChinInnerLips, "down"},
    {9, "lower_t_lip_rm", "Vertical displacement, midpoint between the right corner and the middle of the top inner lip",
     U::MNS, true, {0, -1, 0}, false, "2.7", "", 2, G::JawChinInnerLips, "down"},
    {10, "raise_b_lip_lm", "Vertical displacement, midpoint between the left corner and the middle of the bottom inner lip",
     U::MNS, true, {0, 1, 0}, false, "2.8", "", 2, G::JawChinInnerLips, "up"},
    {11, "raise_b_lip_rm", "Vertical displacement, midpoint between the right corner and the middle of the bottom inner lip",
     U::MNS, true, {0, 1, 0}, false, "2.9", "", 2, G::JawChinInnerLips, "up"},
    {12, "raise_l_cornerlip", "Vertical displacement, left inner lip corner",
     U::MNS, true, {0, 1, 0}, false, "2.4", "", 2, G::JawChinInnerLips, "up"},
    {13, "raise_r_cornerlip", "Vertical displacement, right inner lip corner",
     U::MNS, true, {0, 1, 0}, false, "2.5", "", 2, G::JawChinInnerLips, "up"},
    {14, "thrust_jaw", "Depth displacement of the jaw",
     U::MNS, false, {0, 0, 1}, false, "2.1", "", 1, G::JawChinInnerLips, "forward"},
    {15, "shift_jaw", "Side-to-side displacement of the jaw",
     U::MW, true, {-1, 0, 0}, false, "2.1", "", 1, G::JawChinInnerLips, "right"},
    {16, "push_b_lip", "Depth displacement, bottom middle lip",
     U::MNS, true, {0, 0, 1}, false, "2.3", "", 1, G::JawChinInnerLips, "forward"},
    {17, "push_t_lip", "Depth displacement, top middle lip",
     U::MNS, true, {0, 0, 1}, false, "2.2", "", 1, G::JawChinInnerLips, "forward"},
    {18, "depress_chin", "Upward, compressing movement of the chin (as in sadness)",
     U::MNS, true, {0, 1, 0}, false, "2.10", "", 1, G::JawChinInnerLips, "up"},
    {19, "close_t_l_eyelid", "Vertical displacement, top left eyelid",
     U::IRISD, true, {0, -1, 0}, false, "3.1", "", 1, G::Eyes, "down"},
    {20, "close_t_r_eyelid", "Vertical displacement, top right eyelid",
     U::IRISD, true, {0, -1, 0}, false, "3.2", "", 1, G::Eyes, "down"},
    {21, "close_b_l_eyelid", "Vertical displacement, bottom left eyelid",
     U::IRISD, true, {0, 1, 0}, false, "3.3", "", 1, G::Eyes, "up"},
    {22, "close_b_r_eyelid", "Vertical displacement, bottom right eyelid",
     U::IRISD, true, {0, 1, 0}, false, "3.4", "", 1, G::Eyes, "up"},
    {23, "yaw_l_eyeball", "Horizontal orientation, left eyeball",
     U::AU, true, {0, 1, 0}, true, "3.5", "", 128, G::Eyes, "left"},
    {24, "yaw_r_eyeball", "Horizontal orientation, right eyeball",
     U::AU, true, {0, 1, 0}, true, "3.6", "", 128, G::Eyes, "left"},
    {25, "pitch_l_eyeball", "Vertical orientation, left eyeball",
     U::AU, true, {1, 0, 0}, true, "3.5", "", 128, G::Eyes, "down"},
    {26, "pitch_r_eyeball", "Vertical orientation, right eyeball",
     U::AU, true, {1, 0, 0}, true, "3.6", "", 128, G::Eyes, "down"},
    {27, "thrust_l_eyeball", "Depth displacement, left eyeball",
     U::ES, true, {0, 0, 1}, false, "3.5", "", 1, G::Eyes, "forward"},
    {28, "thrust_r_eyeball", "Depth displacement, right eyeball",
     U::ES, true, {0, 0, 1}, false, "3.6", "", 1, G::Eyes, "forward"},
    {29, "dilate_l_pupil", "Dilation of the left pupil",
     U::IRISD, true, {0, 0, 0}, false, "3.5", "", 1, G::Eyes, "growing"},
    {30, "dilate_r_pupil", "Dilation of the right pupil",
     U::IRISD, true, {0, 0, 0}, false, "3.6", "", 1, G::Eyes, "growing"},
    {31, "raise_l_i_eyebrow", "Vertical displacement, left inner eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.1", "", 2, G::Eyebrows, "up"},
    {32, "raise_r_i_eyebrow", "Vertical displacement, right inner eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.2", "", 2, G::Eyebrows, "up"},
    {33, "raise_l_m_eyebrow", "Vertical displacement, left middle eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.3", "", 2, G::Eyebrows, "up"},
    {34, "raise_r_m_eyebrow", "Vertical displacement, right middle eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.4", "", 2, G::Eyebrows, "up"},
    {35, "raise_l_o_eyebrow", "Vertical displacement, left outer eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.5", "", 2, G::Eyebrows, "up"},
    {36, "raise_r_o_eyebrow", "Vertical displacement, right outer eyebrow",
     U::ENS, true, {0, 1, 0}, false, "4.6", "", 2, G::Eyebrows, "up"},
    {37, "squeeze_l_eyebrow", "Horizontal displacement, left eyebrow",
     U::ES, true, {-1, 0, 0}, false, "4.1", "", 1, G::Eyebrows, "right"},
    {38, "squeeze_r_eyebrow", "Horizontal displacement, right eyebrow",
     U::ES, true, {1, 0, 0}, false, "4.2", "", 1, G::Eyebrows, "left"},
    {39, "puff_l_cheek", "Horizontal displacement, left cheek",
     U::ES, true, {1, 0, 0}, false, "5.1", "", 2, G::Cheeks, "left"},
    {40, "puff_r_cheek", "Horizontal displacement, right cheek",
     U::ES, true, {-1, 0, 0}, false, "5.2", "", 2, G::Cheeks, "right"},
    {41, "lift_l_cheek", "Vertical displacement, left cheek",
     U::ENS, false, {0, 1, 0}, false, "5.3", "", 2, G::Cheeks, "up"},
    {42, "lift_r_cheek", "Vertical displacement, right cheek",
     U::ENS, false, {0, 1, 0}, false, "5.4", "", 2, G::Cheeks, "up"},
    {43, "shift_tongue_tip", "Horizontal displacement, tongue tip",
     U::MW, true, {-1, 0, 0}, false, "6.1", "", 1, G::Tongue, "right"},
    {44, "raise_tongue_tip", "Vertical displacement, tongue tip",
     U::MNS, true, {0, 1, 0}, false, "6.1", "", 1, G::Tongue, "up"},
    {45, "thrust_tongue_tip", "Depth displacement, tongue tip",
     U::MW, true, {0, 0, 1}, false, "6.1", "", 1, G::Tongue, "forward"},
    {46, "raise_tongue", "Vertical displacement, tongue body",
     U::MNS, true, {0, 1, 0}, false, "6.2", "", 1, G::Tongue, "up"},
    {47, "tongue_roll", "Rolling of the tongue into a U shape",
     U::AU, false, {0, 0, 1}, true, "6.3", "6.4", 512, G::Tongue, "concave upward"},
    {48, "head_pitch", "Head pitch angle, about the top of the spine",
     U::AU, true, {1, 0, 0}, true, "7.1", "", 170, G::HeadRotation, "down"},
    {49, "head_yaw", "Head yaw angle, about the top of the spine",
     U::AU, true, {0, 1, 0}, true, "7.1", "", 170, G::HeadRotation, "left"},
    {50, "head_roll", "Head roll angle, about the top of the spine",
     U::AU, true, {0, 0, 1}, true, "7.1", "", 170, G::HeadRotation, "right"},
    {51, "lower_t_midlip_o", "Vertical displacement, top middle outer lip",
     U::MNS, true, {0, -1, 0}, false, "8.1", "", 2, G::OuterLips, "down"},
    {52, "raise_b_midlip_o", "Vertical displacement, bottom middle outer lip",
     U::MNS, true, {0, 1, 0}, false, "8.2", "", 2, G::OuterLips, "up"},
    {53, "stretch_l_cornerlip_o", "Horizontal displacement, left outer lip corner",
     U::MW, true, {1, 0, 0}, false, "8.3", "", 2, G::OuterLips, "left"},
    {54, "stretch_r_cornerlip_o", "Horizontal displacement, right outer lip corner",
     U::MW, true, {-1, 0, 0}, false, "8.4", "", 2, G::OuterLips, "right"},
    {55, "lower_t_lip_lm_o", "Vertical displacement, midpoint between the left corner and the middle of the top outer lip",
     U::MNS, true, {0, -1, 0}, false, "8.5", "", 2, G::OuterLips, "down"},
    {56, "lower_t_lip_rm_o", "Vertical displacement, midpoint between the right corner and the middle of the top outer lip",
     U::MNS, true, {0, -1, 0}, false, "8.6", "", 2, G::OuterLips, "down"},
    {57, "raise_b_lip_lm_o", "Vertical displacement, midpoint between the left corner and the middle of the bottom outer lip",
     U::MNS, true, {0, 1, 0}, false, "8.7", "", 2, G::OuterLips, "up"},
    {58, "raise_b_lip_rm_o", "Vertical displacement, midpoint between the right corner and the middle of the bottom outer lip",
     U::MNS, true, {0, 1, 0}, false, "8.8", "", 2, G::OuterLips, "up"},
    {59, "raise_l_cornerlip_o", "Vertical displacement, left outer lip corner",
     U::MNS, true, {0, 1, 0}, false, "8.3", "", 2, G::OuterLips, "up"},
    {60, "raise_r_cornerlip_o", "Vertical displacement, right outer lip corner",
     U::MNS, true, {0, 1, 0}, false, "8.4", "", 2, G::OuterLips, "up"},
    {61, "stretch_l_nose", "Horizontal displacement, left side of the nose",
     U::ENS, true, {1, 0, 0}, false, "9.1", "", 1, G::Nose, "left"},
    {62, "stretch_r_nose", "Horizontal displacement, right side of the nose",
     U::ENS, true, {-1, 0, 0}, false, "9.2", "", 1, G::Nose, "right"},
    {63, "raise_nose", "Vertical displacement, nose tip",
     U::ENS, true, {0, 1, 0}, false, "9.3", "", 1, G::Nose, "up"},
    {64, "bend_nose", "Horizontal displacement, nose tip",
     U::ENS, true, {-1, 0, 0}, false, "9.3", "", 1, G::Nose, "right"},
    {65, "raise_l_ear", "Vertical displacement, left ear",
     U::ENS, true, {0, 1, 0}, false, "10.1", "", 1, G::Ears, "up"},
    {66, "raise_r_ear", "Vertical displacement, right ear",
     U::ENS, true, {0, 1, 0}, false, "10.2", "", 1, G::Ears, "up"},
    {67, "pull_l_ear", "Horizontal displacement, left ear",
     U::ENS, true, {1, 0, 0}, false, "10.3", "", 1, G::Ears, "left"},
    {68, "pull_r_ear", "Horizontal displacement, right ear",
     U::ENS, true, {-1, 0, 0}, false, "10.4", "", 1, G::Ears, "right"},
};
// clang-format on

std::array<FapInfo, fap_count> build_table()
{
    std::array<FapInfo, fap_count> table{};
    for (int i = 0; i < fap_count; ++i)
    {
        const RawFap& raw = raw_faps[i];
        FapInfo& info = table[static_cast<std::size_t>(i)];
        info.id = FapId{raw.number};
        info.name = raw.name;
        info.description = raw.description;
        info.unit = raw.unit;
        info.bidirectional = raw.bidirectional;
        info.direction = Eigen::Vector3d(raw.direction[0], raw.direction[1], raw.direction[2]);
        info.is_rotation = raw.is_rotation;
        info.feature_point = raw.feature_point;
        info.quantiser_step = raw.quantiser_step;
        info.group = raw.group;
        info.positive_motion = raw.positive_motion;
        info.second_feature_point = raw.second_feature_point;
        info.is_dilation = info.positive_motion == "growing";
    }
    return table;
}

const std::array<FapInfo, fap_count>& table()
{
    static const std::array<FapInfo, fap_count> faps = build_table();
    return faps;
}

// Lower case, ' ' and '-' as '_', surrounding blanks removed.
std::string normalised(std::string_view name)
{
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.front())))
    {
        name.remove_prefix(1);
    }
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back())))
    {
        name.remove_suffix(1);
    }
    std::string out;
    out.reserve(name.size());
    for (const char c : name)
    {
        out += (c == ' ' || c == '-') ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return out;
}

struct Alias
{
    std::string_view spelling;
    int number;
};

// Spellings in circulation that differ from the standard's names (MPEG4_FBA.md section 1.2, "Known
// discrepancies"): the BIFS FAP node fields (GPAC nodes_mpeg4.h) and visage's typo for FAP 28.
constexpr Alias aliases[] = {
    {"stretch_l_corner", 6},    {"stretch_r_corner", 7},    {"lower_b_lip_lm", 10},
    {"lower_b_lip_rm", 11},     {"thrust_r_eyebal", 28},    {"thrust_l_eyebal", 27},
    {"stretch_l_corner_o", 53}, {"stretch_r_corner_o", 54}, {"lower_b_lip_lm_o", 57},
    {"lower_b_lip_rm_o", 58},
};

// Swaps the side markers of a FAP name: "_l_" <-> "_r_", "_lm" <-> "_rm", "_l" <-> "_r" at the end.
std::string swapped_side(std::string_view name)
{
    std::string out(name);
    for (std::size_t i = 0; i + 1 < out.size(); ++i)
    {
        const bool starts_part = out[i] == '_';
        const char c = out[i + 1];
        const bool side_letter = c == 'l' || c == 'r';
        const bool ends_part = i + 2 == out.size() || out[i + 2] == '_' || out[i + 2] == 'm';
        if (starts_part && side_letter && ends_part)
        {
            out[i + 1] = c == 'l' ? 'r' : 'l';
            return out;
        }
    }
    return out;
}
} // namespace

std::span<const FapInfo, fap_count> fap_table()
{
    return std::span<const FapInfo, fap_count>(table());
}

const FapInfo& fap_info(FapId id)
{
    if (id.number < 1 || id.number > fap_count)
    {
        throw Error("FAP number " + std::to_string(id.number) + " is out of range (expected 1..68)");
    }
    return table()[static_cast<std::size_t>(id.index())];
}

std::optional<FapId> find_fap(std::string_view name)
{
    std::string key = normalised(name);
    // "fap3", "fap_3" and a bare "3" name the FAP by number.
    std::string_view digits = key;
    if (digits.starts_with("fap"))
    {
        digits.remove_prefix(digits.size() > 3 && digits[3] == '_' ? 4 : 3);
    }
    if (!digits.empty() && digits.size() <= 2 &&
        std::all_of(digits.begin(), digits.end(),
                    [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    {
        const int number = std::stoi(std::string(digits));
        if (number >= 1 && number <= fap_count)
        {
            return FapId{number};
        }
        return std::nullopt;
    }
    for (const FapInfo& info : table())
    {
        if (info.name == key)
        {
            return info.id;
        }
    }
    for (const Alias& alias : aliases)
    {
        if (alias.spelling == key)
        {
            return FapId{alias.number};
        }
    }
    return std::nullopt;
}

std::string_view fapu_name(FapuKind unit)
{
    switch (unit)
    {
    case FapuKind::IRISD:
        return "IRISD";
    case FapuKind::ES:
        return "ES";
    case FapuKind::ENS:
        return "ENS";
    case FapuKind::MNS:
        return "MNS";
    case FapuKind::MW:
        return "MW";
    case FapuKind::AU:
        return "AU";
    case FapuKind::None:
        break;
    }
    return "none";
}

std::optional<FapId> fap_mirror(FapId id)
{
    const FapInfo& info = fap_info(id);
    const std::string other = swapped_side(info.name);
    if (other == info.name)
    {
        return std::nullopt;
    }
    for (const FapInfo& candidate : table())
    {
        if (candidate.name == other)
        {
            return candidate.id;
        }
    }
    return std::nullopt;
}

std::span<const VisemeInfo, 15> viseme_table()
{
    // MPEG4_FBA.md section 1.3 (visage names, which avatar rigs reuse as viseme_* morph targets).
    static constexpr VisemeInfo visemes[15] = {
        {0, "sil", "none (neutral)"},
        {1, "PP", "p, b, m"},
        {2, "FF", "f, v"},
        {3, "TH", "T, D"},
        {4, "DD", "t, d"},
        {5, "kk", "k, g"},
        {6, "CH", "tS, dZ, S"},
        {7, "SS", "s, z"},
        {8, "nn", "n, l"},
        {9, "RR", "r"},
        {10, "aa", "A:"},
        {11, "E", "e"},
        {12, "ih", "I"},
        {13, "oh", "Q"},
        {14, "ou", "U"},
    };
    return std::span<const VisemeInfo, 15>(visemes);
}

std::span<const ExpressionInfo, 7> expression_table()
{
    // MPEG4_FBA.md section 1.4 (textual definitions paraphrased from the standard's table).
    static constexpr ExpressionInfo expressions[7] = {
        {0, "neutral", "no expression"},
        {1, "joy", "eyebrows relaxed; mouth open, corners pulled back toward the ears"},
        {2, "sadness", "inner eyebrows bent upward; eyes slightly closed; mouth relaxed"},
        {3, "anger", "inner eyebrows pulled down and together; eyes wide open; lips pressed or opened"},
        {4, "fear", "eyebrows raised and pulled together; inner eyebrows bent upward; eyes tense"},
        {5, "disgust", "eyebrows and eyelids relaxed; upper lip raised and curled"},
        {6, "surprise", "eyebrows raised; upper eyelids wide open, lower relaxed; jaw open"},
    };
    return std::span<const ExpressionInfo, 7>(expressions);
}

} // namespace facedrive::mpeg4
