// Per-FAP agreement of two FAP streams: r, lag and gain on streams built to have known answers.
#include "core/error.hpp"
#include "mpeg4/fap_comparison.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace facedrive::mpeg4
{
namespace
{

// FAP `fap` follows f(frame) in a stream of n frames.
template <typename F>
FapSequence stream(int n, int fap, F f)
{
    FapSequence s;
    for (int i = 0; i < n; ++i)
    {
        FapFrame frame;
        frame.frame_number = i;
        frame.set(FapId{fap}, f(i));
        s.frames.push_back(frame);
    }
    return s;
}

double wave(int i)
{
    return 100 * std::sin(0.3 * i) + 40 * std::sin(0.11 * i + 1);
}

TEST(FapComparison, FindsTheGainAndTheLagOfADelayedScaledCopy)
{
    const auto played = stream(120, 3, wave);
    const auto measured = stream(120, 3, [](int i) { return 7 + 0.5 * wave(i - 2); });
    const auto rows = compare_fap_sequences(played, measured);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_EQ(rows[0].fap, 3);
    EXPECT_EQ(rows[0].lag, 2);
    EXPECT_NEAR(rows[0].r, 1.0, 1e-9);
    EXPECT_NEAR(rows[0].gain, 0.5, 1e-9);
    EXPECT_LT(rows[0].r_at_zero_lag, 0.99);
    EXPECT_EQ(rows[0].frames, 118);
}

TEST(FapComparison, AnInvertedCopyHasNegativeCorrelationAndGain)
{
    const auto rows =
        compare_fap_sequences(stream(60, 31, wave), stream(60, 31, [](int i) { return -2 * wave(i); }), {0});
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_NEAR(rows[0].r, -1.0, 1e-9);
    EXPECT_NEAR(rows[0].gain, -2.0, 1e-9);
    EXPECT_EQ(rows[0].lag, 0);
}

TEST(FapComparison, AMissingOrConstantMeasuredFapHasNoCorrelation)
{
    FapSequence empty;
    empty.frames.resize(60);
    const auto rows = compare_fap_sequences(stream(60, 12, wave), empty);
    ASSERT_EQ(rows.size(), 1u);
    EXPECT_TRUE(std::isnan(rows[0].r));
    EXPECT_DOUBLE_EQ(rows[0].gain, 0.0);
    EXPECT_DOUBLE_EQ(rows[0].measured_std, 0.0);
}

TEST(FapComparison, SkipsFapsThePlayedStreamHoldsStillAndRefusesANegativeLag)
{
    const auto still = stream(30, 5, [](int) { return 80.0; });
    EXPECT_TRUE(compare_fap_sequences(still, still).empty());
    EXPECT_THROW((void)compare_fap_sequences(still, still, {-1}), Error);
}

} // namespace
} // namespace facedrive::mpeg4
