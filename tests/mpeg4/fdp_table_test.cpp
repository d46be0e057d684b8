// Tests of the 84 FDP feature points and their left/right pairing.
#include "mpeg4/fdp_table.hpp"

#include <gtest/gtest.h>
#include <set>
#include <string>

namespace facedrive::mpeg4
{
namespace
{
TEST(FdpTable, Has84UniquePointsPerGroupCounts)
{
    const auto table = fdp_table();
    ASSERT_EQ(table.size(), 84u);
    std::set<std::string_view> names;
    int per_group[12] = {};
    for (const FdpInfo& fdp : table)
    {
        EXPECT_TRUE(names.insert(fdp.name).second) << fdp.name;
        EXPECT_FALSE(fdp.description.empty());
        ++per_group[std::stoi(std::string(fdp.name.substr(0, fdp.name.find('.'))))];
    }
    const int expected[12] = {0, 0, 14, 14, 6, 4, 4, 1, 10, 15, 10, 6};
    for (int g = 2; g <= 11; ++g)
    {
        EXPECT_EQ(per_group[g], expected[g]) << "group " << g;
    }
}

TEST(FdpTable, MirrorPairsAreSymmetricWithOppositeSides)
{
    for (const FdpInfo& fdp : fdp_table())
    {
        if (fdp.side == FaceSide::Middle)
        {
            EXPECT_TRUE(fdp.mirror.empty()) << fdp.name;
            continue;
        }
        const FdpInfo* other = find_fdp(fdp.mirror);
        ASSERT_NE(other, nullptr) << fdp.name;
        EXPECT_EQ(other->mirror, fdp.name);
        EXPECT_NE(other->side, fdp.side);
        EXPECT_NE(other->side, FaceSide::Middle);
    }
}

TEST(FdpTable, KnownExceptionsToOddIsLeft)
{
    EXPECT_EQ(find_fdp("8.9")->side, FaceSide::Right);
    EXPECT_EQ(find_fdp("8.10")->side, FaceSide::Left);
    EXPECT_EQ(find_fdp("3.7")->mirror, "3.12"); // outer eye corners
    EXPECT_EQ(find_fdp("3.11")->mirror, "3.8"); // inner eye corners
    EXPECT_EQ(find_fdp("2.4")->side, FaceSide::Left);
    EXPECT_EQ(find_fdp("9.15")->side, FaceSide::Middle);
    EXPECT_EQ(find_fdp("12.1"), nullptr);
    EXPECT_EQ(find_fdp("2"), nullptr);
}
} // namespace
} // namespace facedrive::mpeg4
