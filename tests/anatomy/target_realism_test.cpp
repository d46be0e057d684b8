// Scoring synthesised targets against scanned fields: a scan that is a scaled target scores 1 with its FAP
// value recovered; a combination of two targets is fitted term by term; a term of the wrong sign gets no
// weight; an orthogonal field scores 0; the shipped scan correspondences load and name real FAPs.
#include "anatomy/target_realism.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace facedrive::anatomy
{
namespace
{

afm::FaceModel two_target_model()
{
    afm::FaceModel m;
    const int n = 6;
    m.neutral.positions = Eigen::Matrix3Xf::Zero(3, n);
    afm::MorphTarget a; // FAP 33 (brow up) at 256: vertices 0, 1 up
    a.fap = 33;
    a.reference_value = 256;
    a.position_deltas = Eigen::Matrix3Xf::Zero(3, n);
    a.position_deltas.col(0) = Eigen::Vector3f(0, 1, 0);
    a.position_deltas.col(1) = Eigen::Vector3f(0, 0.5f, 0);
    afm::MorphTarget b = a; // FAP 37 (squeeze) at 256: vertices 1, 2 toward -x
    b.fap = 37;
    b.position_deltas.setZero();
    b.position_deltas.col(1) = Eigen::Vector3f(-1, 0, 0);
    b.position_deltas.col(2) = Eigen::Vector3f(-0.5f, 0, 0);
    m.targets = {a, b};
    return m;
}

const std::vector<std::uint32_t> all{0, 1, 2, 3, 4, 5};

TEST(TargetRealism, ScaledTargetScoresOneAndRecoversTheValue)
{
    const auto model = two_target_model();
    const Eigen::Matrix3Xf scan = -0.5f * model.targets[0].position_deltas; // brow down by 128
    const auto s = score_against_scan(model, {"browDown", {{33, -1}}, ""}, scan, all);
    EXPECT_NEAR(s.cosine, 1.0, 1e-6);
    ASSERT_EQ(s.fap_values.size(), 1U);
    EXPECT_NEAR(s.fap_values[0].second, -128.0, 1e-3);
    EXPECT_NEAR(s.peak_ratio, 1.0, 1e-5);
    EXPECT_NEAR(s.extent_ratio, 1.0, 1e-9);
}

TEST(TargetRealism, CombinationIsFittedTermByTerm)
{
    const auto model = two_target_model();
    const Eigen::Matrix3Xf scan =
        -0.25f * model.targets[0].position_deltas + 2.0f * model.targets[1].position_deltas;
    const auto s = score_against_scan(model, {"x", {{33, -1}, {37, 1}}, ""}, scan, all);
    EXPECT_NEAR(s.cosine, 1.0, 1e-6);
    EXPECT_NEAR(s.fap_values[0].second, -64.0, 1e-2);
    EXPECT_NEAR(s.fap_values[1].second, 512.0, 1e-2);
}

TEST(TargetRealism, WrongSignGetsNoWeightAndOrthogonalScoresZero)
{
    const auto model = two_target_model();
    const Eigen::Matrix3Xf up = model.targets[0].position_deltas;
    const auto wrong = score_against_scan(model, {"x", {{33, -1}}, ""}, up, all);
    EXPECT_EQ(wrong.fap_values[0].second, 0.0);
    EXPECT_EQ(wrong.cosine, 0.0);
    Eigen::Matrix3Xf sideways = Eigen::Matrix3Xf::Zero(3, 6);
    sideways.col(4) = Eigen::Vector3f(0, 0, 1);
    const auto orthogonal = score_against_scan(model, {"x", {{33, 1}, {37, 1}}, ""}, sideways, all);
    EXPECT_NEAR(orthogonal.cosine, 0.0, 1e-9);
    const auto missing = score_against_scan(model, {"x", {{33, 1}, {61, 1}}, ""}, up, all);
    EXPECT_EQ(missing.missing_faps, std::vector<int>{61});
    EXPECT_NEAR(missing.cosine, 1.0, 1e-6);
    EXPECT_THROW((void)score_against_scan(model, {"x", {{33, 1}}, ""}, Eigen::Matrix3Xf::Zero(3, 5), all),
                 Error);
}

TEST(TargetRealism, ShippedCorrespondencesLoad)
{
    const auto map = load_scan_correspondences(default_scan_correspondences_path());
    EXPECT_EQ(map.scans.size(), 16U);
    EXPECT_EQ(map.head, std::filesystem::path("heads/ict.head.json"));
    for (const auto& s : map.scans)
    {
        EXPECT_FALSE(s.terms.empty()) << s.scan;
    }
}

TEST(TargetRealism, BadCorrespondencesNameTheFile)
{
    const auto path = std::filesystem::temp_directory_path() / "facedrive_bad_scan_targets.json";
    std::ofstream(path) << R"({"scans": [{"scan": "x", "terms": [[99, 1]]}]})";
    try
    {
        (void)load_scan_correspondences(path);
        FAIL() << "no error";
    }
    catch (const Error& e)
    {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("3..68"), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
}

} // namespace
} // namespace facedrive::anatomy
