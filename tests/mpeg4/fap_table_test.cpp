// Tests of the compiled FAP table against the standard's facts and data/mpeg4/faps.json.
#include "core/error.hpp"
#include "mpeg4/fap_table.hpp"
#include "mpeg4/fdp_table.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace facedrive::mpeg4
{
namespace
{
TEST(FapTable, OpenJawIsMnsUnidirectionalDownAtChin)
{
    const FapInfo& info = fap_info(FapId{3});
    EXPECT_EQ(info.name, "open_jaw");
    EXPECT_EQ(info.unit, FapuKind::MNS);
    EXPECT_FALSE(info.bidirectional);
    EXPECT_FALSE(info.is_rotation);
    EXPECT_EQ(info.direction, Eigen::Vector3d(0, -1, 0));
    EXPECT_EQ(info.feature_point, "2.1");
    EXPECT_EQ(info.quantiser_step, 4);
    EXPECT_EQ(info.group, FapGroup::JawChinInnerLips);
    EXPECT_EQ(info.positive_motion, "down");
}

TEST(FapTable, EntriesAreInOrderWithUnitDirections)
{
    const auto table = fap_table();
    ASSERT_EQ(table.size(), 68u);
    std::set<std::string_view> names;
    for (int i = 0; i < fap_count; ++i)
    {
        const FapInfo& info = table[static_cast<std::size_t>(i)];
        EXPECT_EQ(info.id.number, i + 1);
        EXPECT_TRUE(names.insert(info.name).second) << info.name;
        const bool directionless = info.unit == FapuKind::None || info.is_dilation;
        EXPECT_NEAR(info.direction.norm(), directionless ? 0.0 : 1.0, 1e-12) << info.name;
        EXPECT_EQ(info.is_rotation, info.unit == FapuKind::AU) << info.name;
    }
    EXPECT_TRUE(fap_info(FapId{29}).is_dilation);
    EXPECT_TRUE(fap_info(FapId{30}).is_dilation);
}

TEST(FapTable, EveryFeaturePointExistsInTheFdpTable)
{
    for (const FapInfo& info : fap_table())
    {
        if (info.unit == FapuKind::None)
        {
            EXPECT_TRUE(info.feature_point.empty());
            continue;
        }
        EXPECT_NE(find_fdp(info.feature_point), nullptr) << info.name << " " << info.feature_point;
        if (!info.second_feature_point.empty())
        {
            EXPECT_NE(find_fdp(info.second_feature_point), nullptr) << info.name;
        }
    }
    EXPECT_EQ(fap_info(FapId{47}).second_feature_point, "6.4");
}

TEST(FapTable, GroupsFollowTheMaskBoundaries)
{
    const int last_of_group[] = {2, 18, 30, 38, 42, 47, 50, 60, 64, 68};
    int group = 1;
    for (const FapInfo& info : fap_table())
    {
        if (info.id.number > last_of_group[group - 1])
        {
            ++group;
        }
        EXPECT_EQ(static_cast<int>(info.group), group) << info.name;
    }
}

TEST(FapTable, RotationAxesFollowTheFrameConvention)
{
    EXPECT_EQ(fap_info(FapId{48}).direction, Eigen::Vector3d(1, 0, 0)); // head_pitch: down about +X
    EXPECT_EQ(fap_info(FapId{49}).direction, Eigen::Vector3d(0, 1, 0)); // head_yaw: left about +Y
    EXPECT_EQ(fap_info(FapId{50}).direction, Eigen::Vector3d(0, 0, 1)); // head_roll: right about +Z
    EXPECT_EQ(fap_info(FapId{23}).direction, fap_info(FapId{24}).direction);
    EXPECT_EQ(fap_info(FapId{6}).direction, Eigen::Vector3d(1, 0, 0));   // stretch_l_cornerlip: +X
    EXPECT_EQ(fap_info(FapId{37}).direction, Eigen::Vector3d(-1, 0, 0)); // squeeze_l_eyebrow: right
}

TEST(FapTable, OutOfRangeNumberThrows)
{
    EXPECT_THROW((void)fap_info(FapId{0}), Error);
    EXPECT_THROW((void)fap_info(FapId{69}), Error);
}

TEST(FapTable, NameLookupIsTolerant)
{
    EXPECT_EQ(find_fap("open_jaw"), FapId{3});
    EXPECT_EQ(find_fap("  Open Jaw "), FapId{3});
    EXPECT_EQ(find_fap("OPEN-JAW"), FapId{3});
    EXPECT_EQ(find_fap("stretch_l_corner"), FapId{6}); // BIFS FAP node spelling
    EXPECT_EQ(find_fap("lower_b_lip_rm"), FapId{11});
    EXPECT_EQ(find_fap("thrust_r_eyebal"), FapId{28}); // visage typo
    EXPECT_EQ(find_fap("lower_t_lip_lm_o"), FapId{55});
    EXPECT_EQ(find_fap("fap49"), FapId{49});
    EXPECT_EQ(find_fap("68"), FapId{68});
    EXPECT_EQ(find_fap("69"), std::nullopt);
    EXPECT_EQ(find_fap("smile"), std::nullopt);
    EXPECT_EQ(find_fap(""), std::nullopt);
}

TEST(FapTable, MirrorPairsAreSymmetricAndMirrorTranslations)
{
    int pairs = 0;
    for (const FapInfo& info : fap_table())
    {
        const auto mirror = fap_mirror(info.id);
        if (!mirror)
        {
            continue;
        }
        ++pairs;
        EXPECT_EQ(fap_mirror(*mirror), info.id) << info.name;
        const FapInfo& other = fap_info(*mirror);
        EXPECT_EQ(other.unit, info.unit);
        const FdpInfo* fdp = find_fdp(info.feature_point);
        ASSERT_NE(fdp, nullptr);
        EXPECT_EQ(fdp->mirror, other.feature_point) << info.name;
        if (!info.is_rotation)
        {
            const Eigen::Vector3d mirrored(-info.direction.x(), info.direction.y(), info.direction.z());
            EXPECT_EQ(other.direction, mirrored) << info.name;
        }
    }
    EXPECT_EQ(pairs, 2 * 23);
    EXPECT_EQ(fap_mirror(FapId{8}), FapId{9});
    EXPECT_EQ(fap_mirror(FapId{3}), std::nullopt);
}

TEST(FapTable, VisemesAndExpressions)
{
    EXPECT_EQ(viseme_table()[0].name, "sil");
    EXPECT_EQ(viseme_table()[1].name, "PP");
    EXPECT_EQ(viseme_table()[14].name, "ou");
    EXPECT_EQ(expression_table()[1].name, "joy");
    EXPECT_EQ(expression_table()[6].name, "surprise");
    for (int i = 0; i < 15; ++i)
    {
        EXPECT_EQ(viseme_table()[static_cast<std::size_t>(i)].index, i);
    }
    for (int i = 0; i < 7; ++i)
    {
        EXPECT_EQ(expression_table()[static_cast<std::size_t>(i)].index, i);
    }
}

FapuKind unit_from_json(const std::string& unit)
{
    for (FapuKind kind :
         {FapuKind::IRISD, FapuKind::ES, FapuKind::ENS, FapuKind::MNS, FapuKind::MW, FapuKind::AU})
    {
        if (fapu_name(kind) == unit)
        {
            return kind;
        }
    }
    EXPECT_EQ(unit, "none");
    return FapuKind::None;
}

TEST(FapTable, MatchesDataFile)
{
    std::ifstream in(FACEDRIVE_SOURCE_DIR "/data/mpeg4/faps.json");
    ASSERT_TRUE(in) << "data/mpeg4/faps.json";
    const auto doc = nlohmann::json::parse(in);
    const auto& faps = doc.at("faps");
    ASSERT_EQ(faps.size(), 68u);
    for (const auto& record : faps)
    {
        const int number = record.at("number").get<int>();
        const FapInfo& info = fap_info(FapId{number});
        SCOPED_TRACE("FAP " + std::to_string(number));
        EXPECT_EQ(info.name, record.at("name").get<std::string>());
        EXPECT_EQ(info.description, record.at("description").get<std::string>());
        EXPECT_EQ(info.unit, unit_from_json(record.at("unit").get<std::string>()));
        EXPECT_EQ(info.bidirectional, record.at("bidirectional").get<bool>());
        EXPECT_EQ(info.is_rotation, record.at("rotation").get<bool>());
        const auto d = record.at("direction").get<std::vector<double>>();
        ASSERT_EQ(d.size(), 3u);
        EXPECT_EQ(info.direction, Eigen::Vector3d(d[0], d[1], d[2]));
        const auto points = record.at("feature_points").get<std::vector<std::string>>();
        EXPECT_EQ(info.feature_point, points.empty() ? "" : points[0]);
        EXPECT_EQ(info.second_feature_point, points.size() > 1 ? points[1] : "");
        EXPECT_EQ(info.quantiser_step, record.at("quantiser_step").get<int>());
        EXPECT_EQ(static_cast<int>(info.group), record.at("group").get<int>());
        const auto motion = record.at("positive_motion").get<std::string>();
        EXPECT_EQ(info.positive_motion, motion == "none" ? "" : motion);
    }
}
} // namespace
} // namespace facedrive::mpeg4
