// FAP plot: panels per group, curves drawn, bad FAP choices rejected.
#include "core/error.hpp"
#include "track/fap_plot.hpp"

#include <gtest/gtest.h>

namespace facedrive::track
{
namespace
{

mpeg4::FapSequence ramp()
{
    mpeg4::FapSequence s;
    s.name = "ramp";
    for (int f = 0; f < 50; ++f)
    {
        mpeg4::FapFrame frame;
        frame.frame_number = f;
        frame.set(mpeg4::FapId{3}, 10.0 * f);
        if (f % 10 != 5) // a gap
        {
            frame.set(mpeg4::FapId{19}, -5.0 * f);
        }
        frame.set(mpeg4::FapId{50}, 1000.0);
        s.frames.push_back(frame);
    }
    return s;
}

TEST(FapPlot, DrawsOnePanelPerGroupWithCurves)
{
    FapPlotOptions options;
    options.width_px = 800;
    const cv::Mat all = render_fap_plot(ramp(), options);
    EXPECT_EQ(all.cols, 800);
    options.faps = {mpeg4::FapId{3}};
    const cv::Mat one = render_fap_plot(ramp(), options);
    EXPECT_LT(one.rows, all.rows); // one panel instead of three
    // Some pixels carry the first curve colour (not grey/white).
    int coloured = 0;
    for (int y = 0; y < one.rows; ++y)
    {
        for (int x = 0; x < one.cols; ++x)
        {
            const auto p = one.at<cv::Vec3b>(y, x);
            coloured += (p[0] > p[2] + 80) ? 1 : 0;
        }
    }
    EXPECT_GT(coloured, 200);
}

TEST(FapPlot, RejectsBadChoices)
{
    FapPlotOptions options;
    options.faps = {mpeg4::FapId{1}};
    EXPECT_THROW((void)render_fap_plot(ramp(), options), Error);
    EXPECT_THROW((void)render_fap_plot(mpeg4::FapSequence{}, FapPlotOptions{}), Error);
}

} // namespace
} // namespace facedrive::track
