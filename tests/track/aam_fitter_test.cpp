// The tracker's fitter options: --fitter names map onto the AAM fitting algorithm for both kinds of start.
#include "core/error.hpp"
#include "track/aam_fitter.hpp"

#include <gtest/gtest.h>

namespace facedrive::track
{
namespace
{

TEST(AamFitterOptions, FitterNamesSelectTheAlgorithm)
{
    AamFitterOptions o;
    EXPECT_EQ(o.from_shape.algorithm, aam::FitAlgorithm::ProjectOut); // the default stays POIC
    o.set_algorithm("sic-huber");
    EXPECT_EQ(o.from_shape.algorithm, aam::FitAlgorithm::Simultaneous);
    EXPECT_EQ(o.from_box.algorithm, aam::FitAlgorithm::Simultaneous);
    EXPECT_GT(o.from_box.huber, 1.0f);
    o.set_algorithm("sic");
    EXPECT_EQ(o.from_box.huber, 0.0f);
    o.set_algorithm("poic");
    EXPECT_EQ(o.from_box.algorithm, aam::FitAlgorithm::ProjectOut);
    EXPECT_THROW(o.set_algorithm("aic"), Error);
}

} // namespace
} // namespace facedrive::track
