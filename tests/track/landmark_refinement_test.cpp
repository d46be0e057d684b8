// track --refine without a refinement in the model (tracking_accuracy_test has the real one: accuracy,
// save/load and allocation).
#include "core/error.hpp"
#include "track/landmark_refinement.hpp"

#include <gtest/gtest.h>
#include <string>

namespace facedrive::track
{
namespace
{

TEST(LandmarkRefiner, AModelWithoutRefinementIsRefusedByName)
{
    const aam::AamModel model; // as a version 2 file or train --auto / --no-refinement loads
    try
    {
        LandmarkRefiner refiner(model, {}, "me.aam");
        FAIL() << "a model without a refinement must be refused";
    }
    catch (const Error& e)
    {
        const std::string message = e.what();
        EXPECT_NE(message.find("me.aam"), std::string::npos) << message;
        EXPECT_NE(message.find("no landmark refinement"), std::string::npos) << message;
    }
}

} // namespace
} // namespace facedrive::track
