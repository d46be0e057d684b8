#include "aam/model_file.hpp"
#include "aam/train.hpp"
#include "aam/warp_table.hpp"
#include "core/error.hpp"
#include "synthetic_face.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>

namespace facedrive::aam
{
namespace
{

using testing::GridMesh;

constexpr float half_size = 40.0f; // the grid's half width in its own units

struct Fixture
{
    GridMesh mesh = testing::grid_mesh(6, 6, 16.0f);
    std::vector<TrainingSample> samples;
    std::vector<Similarity> poses;
};

// 12 images of the synthetic face under varied similarity, jaw, shear and texture detail.
const Fixture& fixture()
{
    static const Fixture f = []
    {
        Fixture out;
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
        for (int i = 0; i < 12; ++i)
        {
            const Similarity pose = Similarity::from_scale_angle(1.05f + 0.15f * unit(rng), 0.15f * unit(rng),
                                                                 80 + 8 * unit(rng), 80 + 8 * unit(rng));
            const Eigen::Matrix2Xf local = testing::deformed(out.mesh, 10 * unit(rng), 7 * unit(rng));
            TrainingSample sample;
            sample.shape = pose.apply(local);
            sample.image = testing::render(out.mesh.vertices, sample.shape, out.mesh.triangles,
                                           cv::Size(160, 160), half_size, 0.5f * unit(rng));
            // A "detector" box around the face, slightly off.
            sample.face_box =
                cv::Rect(static_cast<int>(pose.tx - 45), static_cast<int>(pose.ty - 42), 90, 90);
            out.samples.push_back(sample);
            out.poses.push_back(pose);
        }
        return out;
    }();
    return f;
}

TrainingOptions small_options()
{
    TrainingOptions options;
    options.shape.mean_width_px = 60;
    options.shape.retained_variance = 0.98;
    options.appearance.retained_variance = 0.98;
    options.levels = 2;
    return options;
}

const AamModel& trained()
{
    static const AamModel model = train_model(fixture().samples, fixture().mesh.triangles, small_options());
    return model;
}

TEST(WarpTable, ReproducesAKnownAffineTransform)
{
    const GridMesh mesh = testing::grid_mesh(5, 5, 12.0f);
    const WarpTable table = build_warp_table(mesh.vertices, mesh.triangles);
    // The mesh covers a 48 x 48 square: (48 + 1)^2 pixel centres inside.
    EXPECT_EQ(table.pixel_count(), 49 * 49);
    Eigen::Matrix2f a;
    a << 1.3f, 0.25f, -0.2f, 0.9f;
    const Eigen::Vector2f b(70.3f, 64.8f);
    const Eigen::Matrix2Xf shape = (a * mesh.vertices).colwise() + b;
    // A smooth image g(x, y); warping it by an affine map must give g(A (p - origin) + b).
    cv::Mat image(140, 140, CV_32FC1);
    auto g = [](float x, float y)
    { return 100.0f + 40.0f * std::sin(0.11f * x) * std::cos(0.07f * y) + 0.3f * x; };
    for (int y = 0; y < image.rows; ++y)
    {
        for (int x = 0; x < image.cols; ++x)
        {
            image.at<float>(y, x) = g(static_cast<float>(x), static_cast<float>(y));
        }
    }
    std::vector<float> out(static_cast<std::size_t>(table.pixel_count()));
    warp_image(image, shape, table, out.data());
    const Eigen::Matrix2Xf positions = warp_positions(shape, table);
    double max_position_err = 0;
    double max_value_err = 0;
    for (int i = 0; i < table.pixel_count(); ++i)
    {
        const Eigen::Vector2f p(static_cast<float>(table.pixel[i] % table.width),
                                static_cast<float>(table.pixel[i] / table.width));
        const Eigen::Vector2f expected = a * (p - table.origin) + b;
        max_position_err =
            std::max(max_position_err, static_cast<double>((positions.col(i) - expected).norm()));
        max_value_err =
            std::max(max_value_err, static_cast<double>(std::abs(out[i] - g(expected.x(), expected.y()))));
    }
    EXPECT_LT(max_position_err, 1e-3);
    EXPECT_LT(max_value_err, 0.2); // bilinear interpolation error of a smooth 100 +- 40 image
}

// A turn foreshortens the far side of the face and folds part of it over: those triangles weigh by how
// much of them still faces the camera, scale aside, and a folded one not at all.
TEST(WarpTable, TriangleVisibilityWeighsForeshortenedAndFoldedTriangles)
{
    const GridMesh mesh = testing::grid_mesh(5, 5, 12.0f);
    const WarpTable table = build_warp_table(mesh.vertices, mesh.triangles);
    const float last_x = mesh.vertices.row(0).maxCoeff();
    const float step = 12.0f;
    auto in_last_column = [&](const Triangle& t) {
        return std::max({mesh.vertices(0, t[0]), mesh.vertices(0, t[1]), mesh.vertices(0, t[2])}) == last_x;
    };
    // Values 1 on the last column of triangles, 0 elsewhere.
    std::vector<float> values(static_cast<std::size_t>(table.pixel_count()));
    double last_pixels = 0;
    for (std::size_t i = 0; i < values.size(); ++i)
    {
        values[i] = in_last_column(table.triangles[table.triangle[i]]) ? 1.0f : 0.0f;
        last_pixels += values[i];
    }
    for (const float moved : {0.2f, -0.3f}) // the last column squeezed to 20%, then folded over
    {
        Eigen::Matrix2Xf shape = 2.0f * mesh.vertices; // scale alone must not count
        for (Eigen::Index v = 0; v < shape.cols(); ++v)
        {
            if (mesh.vertices(0, v) == last_x)
            {
                shape(0, v) = 2.0f * (last_x - step + moved * step);
            }
        }
        std::vector<float> weights;
        triangle_visibility(mesh.vertices, shape, table, weights);
        ASSERT_EQ(weights.size(), table.triangles.size());
        const float mesh_ratio = moved > 0 ? (3 + moved) / 4 : 0.75f;
        for (std::size_t t = 0; t < weights.size(); ++t)
        {
            const float expected =
                in_last_column(table.triangles[t]) ? std::max(0.0f, moved) / mesh_ratio : 1.0f;
            EXPECT_NEAR(weights[t], expected, 1e-4f) << "triangle " << t << ", moved " << moved;
        }
        const double w_last = std::max(0.0f, moved) / mesh_ratio;
        const double n = static_cast<double>(values.size());
        EXPECT_NEAR(triangle_weighted_rms(table, values.data(), weights),
                    std::sqrt(w_last * last_pixels / (n - last_pixels + w_last * last_pixels)), 1e-4);
    }
    const std::vector<float> none(table.triangles.size(), 0.0f);
    EXPECT_TRUE(std::isinf(triangle_weighted_rms(table, values.data(), none)));
}

TEST(ShapeModel, BasesAreOrthonormalAndProjectionInvertsInstance)
{
    const ShapeModel& shape = trained().levels[0].shape;
    ASSERT_GE(shape.mode_count(), 2);
    Eigen::MatrixXf all(shape.modes.rows(), 4 + shape.mode_count());
    all << shape.similarity_basis, shape.modes;
    const Eigen::MatrixXf gram = all.transpose() * all;
    EXPECT_LT((gram - Eigen::MatrixXf::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(), 1e-4f);
    EXPECT_NEAR(shape.mean.row(0).maxCoeff() - shape.mean.row(0).minCoeff(), 60.0f, 1e-3f);

    Eigen::VectorXf p = Eigen::VectorXf::Zero(shape.mode_count());
    p(0) = 2.0f * std::sqrt(shape.variances(0));
    p(1) = -1.5f * std::sqrt(shape.variances(1));
    const Similarity pose = Similarity::from_scale_angle(1.7f, 0.3f, 50, 60);
    Similarity pose_back;
    Eigen::VectorXf p_back;
    shape.project(shape.instance(pose, p), pose_back, p_back);
    EXPECT_NEAR(pose_back.scale(), 1.7f, 1e-4f);
    EXPECT_NEAR(pose_back.angle_rad(), 0.3f, 1e-4f);
    EXPECT_NEAR(pose_back.tx, 50, 1e-3f);
    EXPECT_LT((p_back - p).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(ShapeModel, TwoTrueModesExplainTheTrainingShapes)
{
    // The fixture deforms the grid along two directions only.
    const ShapeModel& shape = trained().levels[0].shape;
    EXPECT_LE(shape.mode_count(), 3);
    EXPECT_GT(shape.retained_variance, 0.98f);
}

TEST(Training, OwnShapeTextureIsReconstructedByTheAppearanceModel)
{
    const AamModel& model = trained();
    ASSERT_EQ(model.levels.size(), 2u);
    EXPECT_NEAR(model.levels[1].frame_scale, 0.5f, 1e-6f);
    EXPECT_LT(model.levels[1].warp.pixel_count(), model.levels[0].warp.pixel_count() / 3);
    ImagePyramid pyramid;
    for (const int i : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11})
    {
        const TrainingSample& sample = fixture().samples[static_cast<std::size_t>(i)];
        pyramid.build(sample.image, 3);
        for (const AamLevel& level : model.levels)
        {
            const Eigen::VectorXf texture = level_texture(level, pyramid, sample.shape);
            const Eigen::VectorXf back =
                reconstruct_appearance(level.appearance, project_appearance(level.appearance, texture));
            const float relative = (back - texture).norm() / (texture - level.appearance.mean).norm();
            // rms error in units of the texture's standard deviation; the coarse level (a 30 px wide frame)
            // is allowed more interpolation noise.
            const float rms = (back - texture).norm() / std::sqrt(static_cast<float>(texture.size()));
            const bool fine = level.frame_scale == 1.0f;
            EXPECT_LT(rms, fine ? 0.05f : 0.08f) << "image " << i << " level scale " << level.frame_scale;
            EXPECT_LT(relative, 0.5f) << "image " << i << " level scale " << level.frame_scale;
        }
    }
}

TEST(Training, UpdateMatrixAnnihilatesConstantAndMeanAppearance)
{
    const AamLevel& level = trained().levels[0];
    EXPECT_EQ(level.update.rows(), 4 + level.shape.mode_count());
    const Eigen::VectorXf ones = Eigen::VectorXf::Ones(level.warp.pixel_count());
    const float scale = level.update.cwiseAbs().rowwise().sum().maxCoeff();
    EXPECT_LT((level.update * ones).cwiseAbs().maxCoeff(), 1e-4f * scale);
    EXPECT_LT((level.update * level.appearance.mean).cwiseAbs().maxCoeff(), 1e-4f * scale);
}

TEST(Training, BoxToShapeRelationReproducesTheTrainingPoses)
{
    const AamModel& model = trained();
    EXPECT_EQ(model.box_to_shape.samples, 12);
    const auto& f = fixture();
    const Similarity predicted = model.box_to_shape.pose_for_box(*f.samples[3].face_box);
    const Similarity actual = align_similarity(model.levels[0].shape.mean, f.samples[3].shape);
    EXPECT_NEAR(predicted.scale(), actual.scale(), 0.2f * actual.scale());
    EXPECT_NEAR(predicted.tx, actual.tx, 6.0f);
    EXPECT_NEAR(predicted.ty, actual.ty, 6.0f);
}

TEST(Training, RejectsTooFewSamples)
{
    std::vector<TrainingSample> one(fixture().samples.begin(), fixture().samples.begin() + 1);
    EXPECT_THROW((void)train_model(one, fixture().mesh.triangles, small_options()), Error);
}

TEST(ModelFile, SaveLoadRoundTripIsExact)
{
    AamModel model = trained();
    model.settings.source = "synthetic grid";
    model.settings.scheme = "grid36";
    const auto path = std::filesystem::temp_directory_path() /
                      ("facedrive_aam_roundtrip_" + std::to_string(::getpid()) + ".aam");
    save_model(model, path);
    const AamModel back = load_model(path);
    std::filesystem::remove(path);
    EXPECT_EQ(serialise_model(back), serialise_model(model));
    EXPECT_EQ(back.settings.source, "synthetic grid");
    ASSERT_EQ(back.levels.size(), model.levels.size());
    EXPECT_EQ(back.levels[1].update, model.levels[1].update);
    EXPECT_EQ(back.levels[0].shape.triangles, model.levels[0].shape.triangles);
    EXPECT_EQ(back.levels[0].warp.pixel, model.levels[0].warp.pixel);
    EXPECT_EQ(back.levels[0].appearance.modes, model.levels[0].appearance.modes);
    EXPECT_EQ(back.box_to_shape.offset_y, model.box_to_shape.offset_y);
}

std::string load_error(const std::string& bytes);

// The fixture's model with a small landmark refinement: the grid's vertices as landmarks, trained on the
// synthetic images.
const AamModel& trained_with_refinement()
{
    static const AamModel model = []
    {
        AamModel out = trained();
        std::vector<cv::Mat> images;
        std::vector<Eigen::Matrix2Xf> points;
        for (const TrainingSample& s : fixture().samples)
        {
            cv::Mat f;
            s.image.convertTo(f, CV_32F);
            images.push_back(f);
            points.push_back(s.shape);
        }
        LandmarkRegressorOptions options;
        options.stages = 2;
        options.starts_per_image = 4;
        LandmarkRefinement refinement;
        refinement.regressor = train_landmark_regressor(images, points, options);
        refinement.landmark_count = static_cast<int>(fixture().samples.front().shape.cols());
        for (int column : refinement.regressor.columns())
        {
            refinement.points.push_back(candide::SurfacePoint::vertex(column));
        }
        refinement.mesh = fixture().mesh.triangles;
        out.refinement = std::move(refinement);
        return out;
    }();
    return model;
}

// `payload` framed as a whole .aam file of format `version` (valid size and checksum).
std::string framed(const std::string& payload, std::uint32_t version)
{
    std::string out = serialise_model(trained()).substr(0, 16);
    std::memcpy(out.data() + 8, &version, 4);
    const auto size = static_cast<std::uint64_t>(payload.size());
    out.append(reinterpret_cast<const char*>(&size), 8);
    out += payload;
    std::uint64_t hash = 1469598103934665603ull;
    for (const char c : payload)
    {
        hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
    out.append(reinterpret_cast<const char*>(&hash), 8);
    return out;
}

std::string payload_of(const std::string& file)
{
    return file.substr(24, file.size() - 32);
}

TEST(ModelFile, RefinementRoundTripKeepsTheRefinementsOutput)
{
    const AamModel& model = trained_with_refinement();
    ASSERT_TRUE(model.refinement);
    const std::string bytes = serialise_model(model);
    AamModel back = deserialise_model(bytes, "model.aam");
    EXPECT_EQ(serialise_model(back), bytes);
    ASSERT_TRUE(back.refinement);
    EXPECT_EQ(back.refinement->regressor.columns(), model.refinement->regressor.columns());
    EXPECT_EQ(back.refinement->mesh, model.refinement->mesh);
    // The same moves on a still from a perturbed start.
    cv::Mat image;
    fixture().samples[3].image.convertTo(image, CV_32F);
    const Eigen::Matrix2Xf start = fixture().samples[3].shape.array() + 1.5f;
    Eigen::Matrix2Xf a = start, b = start;
    LandmarkRegressor original = model.refinement->regressor;
    original.refine(image, a);
    back.refinement->regressor.refine(image, b);
    EXPECT_GT((a - start).norm(), 0.1f) << "the refinement must move the points";
    EXPECT_EQ(a, b);
}

TEST(ModelFile, Version2FilesLoadWithoutRefinement)
{
    // A version 2 file is a version 3 payload without the refinement flag (its last 4 bytes, 0).
    const std::string v3 = serialise_model(trained());
    const std::string payload = payload_of(v3);
    ASSERT_EQ(payload.substr(payload.size() - 4), std::string(4, '\0'));
    const AamModel old = deserialise_model(framed(payload.substr(0, payload.size() - 4), 2), "old.aam");
    EXPECT_FALSE(old.refinement);
    EXPECT_EQ(old.levels.size(), trained().levels.size());
    EXPECT_EQ(old.levels[0].update, trained().levels[0].update);
    // A version 2 file with a refinement section has bytes after its last level.
    EXPECT_NE(load_error(framed(payload, 2)).find("after the last level"), std::string::npos);
}

TEST(ModelFile, TruncatedOrDamagedRefinementSectionIsNamed)
{
    const std::string payload = payload_of(serialise_model(trained_with_refinement()));
    const std::size_t levels_end = payload_of(serialise_model(trained())).size() - 4;
    // Cut inside the refinement's regression matrices, checksum and size made valid again.
    const std::string cut = load_error(framed(payload.substr(0, payload.size() - 100), 3));
    EXPECT_NE(cut.find("model.aam"), std::string::npos) << cut;
    EXPECT_NE(cut.find("truncated"), std::string::npos) << cut;
    EXPECT_NE(cut.find("refinement"), std::string::npos) << cut;
    // A landmark naming a vertex the model does not have.
    std::string damaged = payload;
    const std::int32_t landmark_count = 0;
    std::memcpy(&damaged[levels_end + 4], &landmark_count, 4);
    const std::string bad = load_error(framed(damaged, 3));
    EXPECT_NE(bad.find("refinement landmark count"), std::string::npos) << bad;
}

std::string load_error(const std::string& bytes)
{
    try
    {
        (void)deserialise_model(bytes, "model.aam");
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(ModelFile, CorruptedTruncatedAndWrongVersionFilesAreRejected)
{
    const std::string good = serialise_model(trained());
    EXPECT_EQ(load_error(good), "");

    std::string flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    EXPECT_NE(load_error(flipped).find("checksum"), std::string::npos) << load_error(flipped);

    EXPECT_NE(load_error(good.substr(0, good.size() - 100)).find("truncated"), std::string::npos);
    EXPECT_NE(load_error(good.substr(0, 12)).find("truncated"), std::string::npos);

    std::string version = good;
    version[8] = 9;
    EXPECT_NE(load_error(version).find("version 9"), std::string::npos) << load_error(version);

    std::string magic = good;
    magic[0] = 'X';
    EXPECT_NE(load_error(magic).find("magic"), std::string::npos);
    EXPECT_NE(load_error("").find("magic"), std::string::npos);

    const auto missing = std::filesystem::temp_directory_path() / "facedrive_no_such_model.aam";
    EXPECT_THROW((void)load_model(missing), Error);
}

// A payload framed as a whole .aam file (valid header and checksum), as the aam fuzz target does.
std::string framed_payload(const std::string& payload)
{
    return framed(payload, aam_format_version);
}

TEST(ModelFile, ClaimedSizesAreCheckedAgainstTheFileBeforeAllocating)
{
    // Reproducer (tests/data/fuzz/aam/): a 240-byte payload (format 2) whose level claims a 16384 x 16384
    // frame with every pixel in the mask; the reader allocated about 4.5 GB for the pixel table before
    // noticing.
    std::ifstream in(FACEDRIVE_TEST_DATA_DIR "/fuzz/aam/claims_268m_pixels.bin", std::ios::binary);
    const std::string input{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    ASSERT_EQ(input.size(), 241u);
    const std::string message = load_error(framed_payload(input.substr(1)));
    EXPECT_NE(message.find("truncated: the pixel table would need 268435456 x 18 bytes"), std::string::npos)
        << message;
}

} // namespace
} // namespace facedrive::aam
