#include "aam/shape_model.hpp"
#include "candide/deformation.hpp"
#include "candide/landmark_scheme.hpp"
#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "candide/refined_mesh.hpp"
#include "candide/visibility.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"
#include "pipeline/training_pipeline.hpp"
#include "pipeline/unit_augmentation.hpp"
#include "track/temp_dir.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <random>

using namespace facedrive;

namespace
{

std::filesystem::path write_file(const std::string& name, const std::string& text)
{
    const auto file = track::test_util::fresh_dir("unit_augmentation") / name;
    std::ofstream(file) << text;
    return file;
}

struct Fixture
{
    candide::Model model = candide::load_default_model();
    candide::Deformation deformation{model};
    candide::RefinedMesh mesh;

    Fixture()
    {
        std::vector<std::array<int, 3>> frontal;
        for (int t : candide::frontal_triangles(model))
        {
            frontal.push_back(model.triangles[static_cast<std::size_t>(t)]);
        }
        mesh = candide::refine_for_scheme(model.vertex_count(), model.triangles, frontal,
                                          candide::load_scheme("cootes58"));
    }

    // A fit as candide::LandmarkFitter writes it: the face at these units and this pose.
    [[nodiscard]] candide::FitResult fit(const Eigen::VectorXd& alpha,
                                         const Eigen::Vector3d& rotation_rad) const
    {
        candide::FitResult f;
        f.pose.rotation_rad = rotation_rad;
        f.pose.scale_px = 120;
        f.pose.translation_px = Eigen::Vector2d(320, 240);
        f.shape_params = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.shape_units.size()));
        f.animation_params = alpha;
        const Eigen::Matrix3Xd g = deformation.shape_3d(f.shape_params, f.animation_params);
        f.shape_3d = g.cast<float>();
        f.shape_2d = candide::project(f.pose, g).cast<float>();
        return f;
    }

    [[nodiscard]] Eigen::VectorXd neutral() const
    {
        return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.animation_units.size()));
    }

    [[nodiscard]] int action_unit_count() const
    {
        int n = 0;
        for (const auto& u : model.animation_units)
        {
            n += u.label.starts_with("AUV") ? 1 : 0;
        }
        return n;
    }
};

} // namespace

TEST(UnitAugmentation, DefaultsComeFromTheDataFile)
{
    const pipeline::UnitAugmentationOptions options = pipeline::load_unit_augmentation_options();
    EXPECT_GT(options.animation_delta, 0.0);
    EXPECT_GE(options.shape_delta, 0.0);
}

TEST(UnitAugmentation, BadEntriesAreErrorsNamingTheFile)
{
    for (const char* text :
         {R"({})", R"({"animation_delta": 0.3})", R"({"animation_delta": -1, "shape_delta": 0})",
          R"({"animation_delta": "x", "shape_delta": 0})", R"({"animation_delta": 0, "shape_delta": 5})"})
    {
        const auto file = write_file("bad.json", text);
        try
        {
            (void)pipeline::load_unit_augmentation_options(file);
            ADD_FAILURE() << "accepted " << text;
        }
        catch (const Error& e)
        {
            EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
        }
    }
}

TEST(UnitAugmentation, EachUnitGivesAPairAroundTheTrainingShapeAndAddedVerticesFollowTheirEdges)
{
    const Fixture fx;
    const candide::FitResult fit = fx.fit(fx.neutral(), Eigen::Vector3d(0.1, -0.2, 0.05));
    // A training shape off the Candide fit, as a correction onto landmarks leaves it.
    Eigen::Matrix2Xf shape = fx.mesh.extend(fit.shape_2d);
    shape.array() += 0.7f;
    const pipeline::UnitAugmentationOptions options{0.3, 0.1};
    const auto varied = pipeline::unit_varied_shapes(fx.model, fx.mesh, {fit}, {shape}, options);
    const auto units = static_cast<std::size_t>(fx.action_unit_count()) + fx.model.shape_units.size();
    ASSERT_EQ(varied.size(), 2 * units);
    for (std::size_t i = 0; i + 1 < varied.size(); i += 2)
    {
        EXPECT_LT((0.5f * (varied[i] + varied[i + 1]) - shape).cwiseAbs().maxCoeff(), 1e-3f) << i;
        EXPECT_GT((varied[i] - shape).cwiseAbs().maxCoeff(), 0.1f)
            << "unit pair " << i / 2 << " moves nothing";
        const Eigen::Matrix2Xf change = varied[i] - shape;
        for (std::size_t a = 0; a < fx.mesh.added.size(); ++a)
        {
            const candide::EdgeVertex& e = fx.mesh.added[a];
            const Eigen::Vector2f expected = (1 - e.t) * change.col(e.a) + e.t * change.col(e.b);
            EXPECT_LT(
                (change.col(fx.mesh.base_vertex_count + static_cast<Eigen::Index>(a)) - expected).norm(),
                1e-3f);
        }
    }
    EXPECT_TRUE(pipeline::unit_varied_shapes(fx.model, fx.mesh, {fit}, {shape}, {0, 0}).empty());
    EXPECT_THROW((void)pipeline::unit_varied_shapes(fx.model, fx.mesh, {fit, fit}, {shape}, options), Error);
    EXPECT_THROW((void)pipeline::unit_varied_shapes(fx.model, fx.mesh, {fit}, {fit.shape_2d}, options),
                 Error);
}

TEST(UnitAugmentation, TheStepIsTheFitsOwnProjectionOfTheUnit)
{
    const Fixture fx;
    const int jaw = fx.model.find_animation_unit("AUV11").value();
    Eigen::VectorXd alpha = fx.neutral();
    const Eigen::Vector3d rotation(-0.15, 0.3, 0.1);
    const candide::FitResult fit = fx.fit(alpha, rotation);
    alpha(jaw) = 0.3;
    const Eigen::Matrix2Xf opened = fx.mesh.extend(fx.fit(alpha, rotation).shape_2d);
    const Eigen::Matrix2Xf shape = fx.mesh.extend(fit.shape_2d);
    const auto varied = pipeline::unit_varied_shapes(fx.model, fx.mesh, {fit}, {shape}, {0.3, 0});
    // AUV11 is the jaw drop: the + shape of its pair is the fitted face with the jaw dropped by 0.3.
    int auv = 0;
    for (int u = 0; u < jaw; ++u)
    {
        auv += fx.model.animation_units[static_cast<std::size_t>(u)].label.starts_with("AUV") ? 1 : 0;
    }
    ASSERT_LT(static_cast<std::size_t>(2 * auv), varied.size());
    EXPECT_LT((varied[static_cast<std::size_t>(2 * auv)] - opened).cwiseAbs().maxCoeff(), 1e-3f);
    EXPECT_GT((opened - shape).cwiseAbs().maxCoeff(), 3.0f); // the jaw moved visibly
}

TEST(UnitAugmentation, AShapeModelWithTheVariedShapesReachesAnUnseenExpression)
{
    // Five training expressions; the held-out face mixes units none of them shows. Its projection onto the
    // shape model must come much closer once the unit-varied shapes join the model.
    const Fixture fx;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> value(-0.4, 0.4), angle(-0.05, 0.05);
    const auto random_face = [&](int first_unit, int last_unit)
    {
        Eigen::VectorXd alpha = fx.neutral();
        for (int u = first_unit; u <= last_unit; ++u)
        {
            alpha(u) = value(rng);
        }
        return fx.fit(alpha, Eigen::Vector3d(angle(rng), angle(rng), angle(rng)));
    };
    std::vector<candide::FitResult> fits;
    std::vector<Eigen::Matrix2Xf> shapes;
    for (int i = 0; i < 5; ++i)
    {
        fits.push_back(random_face(0, 4));
        shapes.push_back(fx.mesh.extend(fits.back().shape_2d));
    }
    const Eigen::Matrix2Xf unseen = fx.mesh.extend(random_face(5, 10).shape_2d);
    const auto projection_error = [&](const std::vector<Eigen::Matrix2Xf>& training)
    {
        aam::ShapeModelOptions o;
        o.retained_variance = 0.999;
        o.max_modes = 40;
        const aam::ShapeModel m = aam::build_shape_model(training, {}, o);
        aam::Similarity pose;
        Eigen::VectorXf p;
        m.project(unseen, pose, p);
        return (m.instance(pose, p) - unseen).colwise().norm().mean();
    };
    std::vector<Eigen::Matrix2Xf> augmented = shapes;
    for (Eigen::Matrix2Xf& s : pipeline::unit_varied_shapes(fx.model, fx.mesh, fits, shapes, {0.3, 0}))
    {
        augmented.push_back(std::move(s));
    }
    const float plain = projection_error(shapes);
    const float with_units = projection_error(augmented);
    EXPECT_GT(plain, 0.5f);
    EXPECT_LT(with_units, 0.25f * plain)
        << "plain " << plain << " px, with the unit-varied shapes " << with_units << " px";
}

TEST(UnitAugmentation, AnnotatedTrainingGivesTheShapeModelTheUnitModes)
{
    // Three Cootes stills span at most two shape modes; with the unit-varied shapes the model has more,
    // and `--no-unit-augmentation` (nullopt) keeps the plain model.
    const auto dir = track::test_util::fresh_dir("unit_augmentation_train");
    int linked = 0;
    for (const auto& image : pipeline::list_images(asset_path("faces/cootes")))
    {
        const auto pts = pipeline::landmark_file_for(image, "cootes58");
        if (linked < 3 && std::filesystem::exists(pts))
        {
            std::filesystem::create_symlink(image, dir / image.filename());
            std::filesystem::create_symlink(pts, dir / pts.filename());
            ++linked;
        }
    }
    ASSERT_EQ(linked, 3);
    pipeline::PipelineOptions options;
    options.training.levels = 1;
    options.refinement.reset(); // not what this test is about
    ASSERT_TRUE(options.unit_augmentation.has_value());
    const int varied =
        pipeline::train_from_annotated_images(dir, "cootes58", options).levels[0].shape.mode_count();
    options.unit_augmentation.reset();
    const int plain =
        pipeline::train_from_annotated_images(dir, "cootes58", options).levels[0].shape.mode_count();
    EXPECT_LE(plain, 2);
    EXPECT_GT(varied, plain + 2);
}
