#include "candide/fit.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "track/fdp_accuracy.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

using namespace facedrive;
using namespace facedrive::track;

TEST(FdpAccuracy, NormalisedErrorOfKnownOffsets)
{
    std::map<std::string, candide::SurfacePoint> points;
    points["3.12"] = candide::SurfacePoint::vertex(0);
    points["3.7"] = candide::SurfacePoint::vertex(1);
    points["2.1"] = candide::SurfacePoint::vertex(2);
    const candide::FdpMap fdp(points);
    FdpLandmarkTable table{"toy", {{"3.12", 2}, {"3.7", 0}, {"2.1", 1}}, "3.12", "3.7"};

    Eigen::Matrix2Xf landmarks(2, 3);
    landmarks << 100, 0, 0, 0, 50, 0; // 3.7 at (100,0), 2.1 at (0,50), 3.12 at (0,0): reference 100 px
    Eigen::Matrix2Xf shape(2, 3);
    shape << 0, 110, 0, 0, 0, 55; // 3.12 exact, 3.7 10 px off, 2.1 5 px off
    const FdpError e = fdp_error(shape, landmarks, table, fdp);
    EXPECT_DOUBLE_EQ(e.reference_px, 100.0);
    EXPECT_NEAR(e.mean, (0.0 + 0.1 + 0.05) / 3, 1e-6);
    EXPECT_NEAR(e.max, 0.1, 1e-6);

    table.points[1].landmark = 7;
    EXPECT_THROW((void)fdp_error(shape, landmarks, table, fdp), Error);
}

TEST(FdpAccuracy, TableRejectsUnknownFeaturePoints)
{
    const auto path = std::filesystem::temp_directory_path() / "facedrive_track_bad_fdp.json";
    std::ofstream(path) << R"({"scheme":"x","normaliser":["3.12","3.7"],"points":[{"fdp":"3.12","landmark":1},
                              {"fdp":"3.7","landmark":2},{"fdp":"99.9","landmark":3}]})";
    const auto fdp = candide::load_default_fdp_map();
    try
    {
        (void)load_fdp_landmark_table(path, fdp);
        FAIL();
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find("entry 2"), std::string::npos) << e.what();
    }
}

// The floor under any tracker's error: Candide-3 fitted straight to the hand-placed landmarks (what the
// AAM's training shapes are) against the same landmarks.
TEST(FdpAccuracy, IntegrationCandideFitToMarkupIsTheFloor)
{
    const auto model = candide::load_default_model();
    const auto fdp = candide::load_default_fdp_map();
    const auto scheme = candide::load_scheme("cootes58");
    const auto table = load_scheme_fdp_table("cootes58", fdp);
    ASSERT_EQ(table.points.size(), 13u);
    candide::LandmarkFitter fitter(model, scheme);
    double sum = 0;
    int n = 0;
    for (const auto& entry : std::filesystem::directory_iterator(asset_path("faces/cootes")))
    {
        const auto p = entry.path();
        if (p.extension() != ".pts" || p.stem().extension() != ".58")
        {
            continue;
        }
        const auto landmarks = facedrive::read_pts(p);
        const auto fit = fitter.fit(landmarks);
        const FdpError e = fdp_error(fit.shape_2d, landmarks, table, fdp);
        EXPECT_LT(e.mean, 0.08) << p;
        sum += e.mean;
        ++n;
    }
    EXPECT_EQ(n, 19);
    std::printf("Candide-3 fit to the 58-point markup: mean FDP error %.4f of the outer-eye distance\n",
                sum / n);
}
