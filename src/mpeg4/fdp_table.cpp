// The 84 MPEG-4 feature points (ISO/IEC 14496-2 Annex C, FDP groups 2-11, as described in MPEG4_FBA.md
// section 3) with their side and mirror partner. Left and right are the face's own (+X is left).
#include "mpeg4/fdp_table.hpp"

#include <algorithm>
#include <array>

namespace facedrive::mpeg4
{
namespace
{
constexpr FaceSide M = FaceSide::Middle;
constexpr FaceSide L = FaceSide::Left;
constexpr FaceSide R = FaceSide::Right;

// Pairing follows the meaning of the points, not the odd = left habit: 3.7 (outer corner of the left eye)
// pairs with 3.12 (outer corner of the right eye), 8.10 (left) with 8.9 (right), 9.5 with 9.4, 9.7 with
// 9.6 and 11.3 with 11.2. Group 10 (ears) follows the best guess of MPEG4_FBA.md section 3 (odd = left),
// which the Candide-3 report contradicts for 10.7/10.8 (unverified).
constexpr std::array<FdpInfo, 84> fdps = {{
    {"2.1", "Bottom of the chin", M, ""},
    {"2.2", "Middle point of the inner upper lip contour", M, ""},
    {"2.3", "Middle point of the inner lower lip contour", M, ""},
    {"2.4", "Left corner of the inner lip contour", L, "2.5"},
    {"2.5", "Right corner of the inner lip contour", R, "2.4"},
    {"2.6", "Midpoint between 2.2 and 2.4 on the inner upper lip (left)", L, "2.7"},
    {"2.7", "Midpoint between 2.2 and 2.5 on the inner upper lip (right)", R, "2.6"},
    {"2.8", "Midpoint between 2.3 and 2.4 on the inner lower lip (left)", L, "2.9"},
    {"2.9", "Midpoint between 2.3 and 2.5 on the inner lower lip (right)", R, "2.8"},
    {"2.10", "Chin boss", M, ""},
    {"2.11", "Chin left corner", L, "2.12"},
    {"2.12", "Chin right corner", R, "2.11"},
    {"2.13", "Left corner of the jaw bone", L, "2.14"},
    {"2.14", "Right corner of the jaw bone", R, "2.13"},

    {"3.1", "Centre of the upper inner left eyelid (lid margin)", L, "3.2"},
    {"3.2", "Centre of the upper inner right eyelid", R, "3.1"},
    {"3.3", "Centre of the lower inner left eyelid", L, "3.4"},
    {"3.4", "Centre of the lower inner right eyelid", R, "3.3"},
    {"3.5", "Centre of the left pupil", L, "3.6"},
    {"3.6", "Centre of the right pupil", R, "3.5"},
    {"3.7", "Left (outer) corner of the left eye", L, "3.12"},
    {"3.8", "Left (inner) corner of the right eye", R, "3.11"},
    {"3.9", "Centre of the lower outer left eyelid", L, "3.10"},
    {"3.10", "Centre of the lower outer right eyelid", R, "3.9"},
    {"3.11", "Right (inner) corner of the left eye", L, "3.8"},
    {"3.12", "Right (outer) corner of the right eye", R, "3.7"},
    {"3.13", "Centre of the upper outer left eyelid", L, "3.14"},
    {"3.14", "Centre of the upper outer right eyelid", R, "3.13"},

    {"4.1", "Inner (right-hand) corner of the left eyebrow", L, "4.2"},
    {"4.2", "Inner (left-hand) corner of the right eyebrow", R, "4.1"},
    {"4.3", "Uppermost point of the left eyebrow", L, "4.4"},
    {"4.4", "Uppermost point of the right eyebrow", R, "4.3"},
    {"4.5", "Outer corner of the left eyebrow", L, "4.6"},
    {"4.6", "Outer corner of the right eyebrow", R, "4.5"},

    {"5.1", "Centre of the left cheek", L, "5.2"},
    {"5.2", "Centre of the right cheek", R, "5.1"},
    {"5.3", "Left cheek bone", L, "5.4"},
    {"5.4", "Right cheek bone", R, "5.3"},

    {"6.1", "Tip of the tongue", M, ""},
    {"6.2", "Centre of the tongue body", M, ""},
    {"6.3", "Left border of the tongue", L, "6.4"},
    {"6.4", "Right border of the tongue", R, "6.3"},

    {"7.1", "Top of the spine: centre of rotation for FAPs 48-50", M, ""},

    {"8.1", "Middle point of the outer upper lip contour", M, ""},
    {"8.2", "Middle point of the outer lower lip contour", M, ""},
    {"8.3", "Left corner of the outer lip contour", L, "8.4"},
    {"8.4", "Right corner of the outer lip contour", R, "8.3"},
    {"8.5", "Midpoint between 8.3 and 8.1 on the outer upper lip (left)", L, "8.6"},
    {"8.6", "Midpoint between 8.4 and 8.1 on the outer upper lip (right)", R, "8.5"},
    {"8.7", "Midpoint between 8.3 and 8.2 on the outer lower lip (left)", L, "8.8"},
    {"8.8", "Midpoint between 8.4 and 8.2 on the outer lower lip (right)", R, "8.7"},
    {"8.9", "Right high point of the Cupid's bow", R, "8.10"},
    {"8.10", "Left high point of the Cupid's bow", L, "8.9"},

    {"9.1", "Left nostril border", L, "9.2"},
    {"9.2", "Right nostril border", R, "9.1"},
    {"9.3", "Nose tip", M, ""},
    {"9.4", "Bottom right edge of the nose", R, "9.5"},
    {"9.5", "Bottom left edge of the nose", L, "9.4"},
    {"9.6", "Right upper edge of the nose bone", R, "9.7"},
    {"9.7", "Left upper edge of the nose bone", L, "9.6"},
    {"9.8", "Top of the upper teeth (unverified)", M, ""},
    {"9.9", "Bottom of the lower teeth (unverified)", M, ""},
    {"9.10", "Bottom of the upper teeth (unverified)", M, ""},
    {"9.11", "Top of the lower teeth (unverified)", M, ""},
    {"9.12", "Middle lower edge of the nose bone (nose bump)", M, ""},
    {"9.13", "Left lower edge of the nose bone", L, "9.14"},
    {"9.14", "Right lower edge of the nose bone", R, "9.13"},
    {"9.15", "Bottom middle edge of the nose (base of the septum)", M, ""},

    {"10.1", "Top of the left ear (unverified)", L, "10.2"},
    {"10.2", "Top of the right ear (unverified)", R, "10.1"},
    {"10.3", "Back of the left ear (unverified)", L, "10.4"},
    {"10.4", "Back of the right ear (unverified)", R, "10.3"},
    {"10.5", "Left ear lobe (unverified)", L, "10.6"},
    {"10.6", "Right ear lobe (unverified)", R, "10.5"},
    {"10.7", "Lower contact point between the left ear and the face (unverified)", L, "10.8"},
    {"10.8", "Lower contact point between the right ear and the face (unverified)", R, "10.7"},
    {"10.9", "Upper contact point between the left ear and the face (unverified)", L, "10.10"},
    {"10.10", "Upper contact point between the right ear and the face (unverified)", R, "10.9"},

    {"11.1", "Middle border between hair and forehead", M, ""},
    {"11.2", "Right border between hair and forehead", R, "11.3"},
    {"11.3", "Left border between hair and forehead", L, "11.2"},
    {"11.4", "Top of the skull", M, ""},
    {"11.5", "Hair thickness over 11.4", M, ""},
    {"11.6", "Back of the skull", M, ""},
}};
} // namespace

std::span<const FdpInfo> fdp_table()
{
    return fdps;
}

const FdpInfo* find_fdp(std::string_view name)
{
    const auto it =
        std::find_if(fdps.begin(), fdps.end(), [name](const FdpInfo& fdp) { return fdp.name == name; });
    return it == fdps.end() ? nullptr : &*it;
}

} // namespace facedrive::mpeg4
