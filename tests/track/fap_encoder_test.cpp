// FAP encoder: Candide-3 shapes built from known FAP values through the model's own MPEG-4 FAP units,
// projected with a random in-plane pose (roll, scale, translation), encoded and compared.
//
// Tolerance: 0.05 FAP units for the translation FAPs and 1 AU (1e-5 rad) for head roll. The shapes reach
// the encoder as float pixel coordinates (~5e-5 px rounding at 500 px) and one FAP unit is at least
// IRISD0/1024 = 8e-5 model units = 0.012 px at 150 px per model unit, so rounding alone is below 0.005
// units; the pose is fitted to the rigid vertices, which the FAP units never move, so it is exact up to
// the same rounding. Anything larger is a bug (sign, axis, FAPU or left/right mix-up), not noise.
//
// One FAP unit of candide3.wfm disagrees with the standard: FAP 18 depress_chin moves the chin boss (2.10)
// down, while MPEG-4's positive depress_chin moves it up. The encoder measures geometry, so it reports
// -v for that unit driven with +v; the test expects exactly that and checks that 18 is the only such unit.
#include "candide/deformation.hpp"
#include "candide/face_depth.hpp"
#include "candide/fdp_map.hpp"
#include "candide/model.hpp"
#include "core/error.hpp"
#include "mpeg4/fapu.hpp"
#include "mpeg4/rotation_faps.hpp"
#include "support/allocation_counter.hpp"
#include "track/fap_encoder.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <random>
#include <set>

namespace facedrive::track
{
namespace
{

struct Scene
{
    candide::Model model = candide::load_default_model();
    candide::FdpMap fdp = candide::load_default_fdp_map();
    candide::Deformation deformation{model};
    mpeg4::FapuSet fapu = mpeg4::measure_fapu(fdp.positions(model.vertices));
};

// Model-frame shape for FAP values (index i = FAP i+1) through the model's FAP units, plus shape units.
Eigen::Matrix3Xd shape_from_faps(const Scene& s, const std::array<double, mpeg4::fap_count>& values,
                                 const Eigen::VectorXd& sigma)
{
    Eigen::VectorXd alpha = Eigen::VectorXd::Zero(s.deformation.animation_unit_count());
    for (int n = 3; n <= mpeg4::fap_count; ++n)
    {
        const mpeg4::FapId id{n};
        if (values[static_cast<std::size_t>(id.index())] == 0)
        {
            continue;
        }
        const auto unit = s.model.find_fap_unit(id);
        if (unit)
        {
            // A Candide FAP unit vector moves its vertices by one FAPU distance (e.g. MNS0) per unit value.
            alpha(*unit) =
                values[static_cast<std::size_t>(id.index())] * s.fapu.unit_size(mpeg4::fap_info(id).unit);
        }
    }
    return s.deformation.shape_3d(sigma, alpha);
}

// +1 when the model's FAP unit moves the FAP's feature point along the standard's positive direction.
double unit_sign(const Scene& s, mpeg4::FapId id)
{
    const auto& info = mpeg4::fap_info(id);
    const auto unit = s.model.find_fap_unit(id);
    const candide::SurfacePoint* point = s.fdp.find(info.feature_point);
    if (!unit || point == nullptr)
    {
        return 1.0;
    }
    const Eigen::VectorXd column = s.deformation.animation_basis().col(*unit);
    const Eigen::Matrix3Xd field =
        Eigen::Map<const Eigen::Matrix3Xd>(column.data(), 3, s.model.vertex_count());
    return info.direction.dot(point->on(field)) < 0 ? -1.0 : 1.0;
}

candide::Pose random_in_plane_pose(std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(0, 1);
    candide::Pose pose;
    pose.rotation_rad = Eigen::Vector3d(0, 0, (u(rng) - 0.5) * 0.8);
    pose.scale_px = 150 + 150 * u(rng);
    pose.translation_px = Eigen::Vector2d(200 + 200 * u(rng), 150 + 200 * u(rng));
    return pose;
}

std::array<double, mpeg4::fap_count> random_faps(const FapEncoder& encoder, std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(-1, 1);
    std::array<double, mpeg4::fap_count> values{};
    for (const auto& info : mpeg4::fap_table())
    {
        if (encoder.observable_faps().test(static_cast<std::size_t>(info.id.index())))
        {
            const double v = 250 * u(rng);
            values[static_cast<std::size_t>(info.id.index())] = info.bidirectional ? v : std::abs(v);
        }
    }
    return values;
}

TEST(FapEncoderIntegration, RecoversKnownFapsUnderRandomInPlanePose)
{
    const Scene s;
    FapEncoderOptions options;
    options.round_to_integers = false;
    FapEncoder encoder(s.model, s.fdp, options);
    // The FAPs a 2D Candide shape can show: jaw, lips, eyelids, brows, cheeks, nose (not
    // thrust/push/eyeballs).
    for (const int n :
         {3,  4,  5,  6,  7,  8,  9,  10, 11, 12, 13, 15, 18, 19, 20, 21, 22, 31, 32, 33, 34, 35,
          36, 37, 38, 39, 40, 41, 42, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64})
    {
        EXPECT_TRUE(encoder.observable_faps().test(static_cast<std::size_t>(n - 1))) << "FAP " << n;
    }
    for (const int n : {14, 16, 17, 23, 27, 29, 43, 48})
    {
        EXPECT_FALSE(encoder.observable_faps().test(static_cast<std::size_t>(n - 1))) << "FAP " << n;
    }

    std::vector<int> reversed;
    for (const auto& info : mpeg4::fap_table())
    {
        if (encoder.observable_faps().test(static_cast<std::size_t>(info.id.index())) &&
            unit_sign(s, info.id) < 0)
        {
            reversed.push_back(info.id.number);
        }
    }
    EXPECT_EQ(reversed, std::vector<int>{18});

    std::mt19937 rng(2024);
    const Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    for (int trial = 0; trial < 20; ++trial)
    {
        const auto values = random_faps(encoder, rng);
        const candide::Pose pose = random_in_plane_pose(rng);
        const Eigen::Matrix2Xf shape_2d =
            candide::project(pose, shape_from_faps(s, values, sigma)).cast<float>();
        const mpeg4::FapFrame frame = encoder.encode(shape_2d, trial);
        EXPECT_EQ(frame.frame_number, trial);
        for (const auto& info : mpeg4::fap_table())
        {
            const auto i = static_cast<std::size_t>(info.id.index());
            if (encoder.observable_faps().test(i))
            {
                ASSERT_TRUE(frame.has(info.id));
                EXPECT_NEAR(frame.value(info.id), values[i] * unit_sign(s, info.id), 0.05)
                    << "FAP " << info.id.number << " " << info.name;
            }
        }
        EXPECT_NEAR(frame.value(mpeg4::FapId{50}), pose.rotation_rad.z() / 1e-5, 1.0);
        EXPECT_NEAR(frame.value(mpeg4::FapId{48}), 0.0, 1.0);
        EXPECT_NEAR(frame.value(mpeg4::FapId{49}), 0.0, 1.0);
    }
}

TEST(FapEncoderIntegration, FaceLeftIsImageRight)
{
    const Scene s;
    FapEncoder encoder(s.model, s.fdp);
    std::array<double, mpeg4::fap_count> values{};
    values[5] = 200; // FAP 6 stretch_l_cornerlip: the face's left inner lip corner moves to its left
    candide::Pose pose;
    pose.scale_px = 200;
    pose.translation_px = Eigen::Vector2d(320, 240);
    const Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    const Eigen::Matrix2Xf moved = candide::project(pose, shape_from_faps(s, values, sigma)).cast<float>();
    const Eigen::Matrix2Xf rest = candide::project(pose, s.deformation.base()).cast<float>();
    const int corner = s.fdp.find("2.4")->vertices[0];
    EXPECT_GT(moved(0, corner), rest(0, corner) + 1.0f); // to the image's right
    const mpeg4::FapFrame frame = encoder.encode(moved, 0);
    EXPECT_NEAR(frame.value(mpeg4::FapId{6}), 200, 0.5);
    EXPECT_NEAR(frame.value(mpeg4::FapId{7}), 0, 0.5);
}

TEST(FapEncoderIntegration, ChosenNeutralFrame)
{
    const Scene s;
    FapEncoderOptions options;
    options.round_to_integers = false;
    FapEncoder encoder(s.model, s.fdp, options);
    std::mt19937 rng(99);
    // A person who is not the mean shape, with a slight expression in the neutral frame.
    Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    sigma(*s.model.find_shape_unit("Mouth width")) = 0.4;
    sigma(*s.model.find_shape_unit("Eyes vertical position")) = -0.3;
    std::array<double, mpeg4::fap_count> rest{};
    rest[30] = 60; // raise_l_i_eyebrow
    const auto expression = random_faps(encoder, rng);
    std::array<double, mpeg4::fap_count> both = rest;
    for (std::size_t i = 0; i < both.size(); ++i)
    {
        both[i] += expression[i];
    }
    const candide::Pose neutral_pose = random_in_plane_pose(rng);
    const candide::Pose pose = random_in_plane_pose(rng);
    encoder.set_neutral(candide::project(neutral_pose, shape_from_faps(s, rest, sigma)).cast<float>());
    const mpeg4::FapFrame frame =
        encoder.encode(candide::project(pose, shape_from_faps(s, both, sigma)).cast<float>(), 1);
    for (const auto& info : mpeg4::fap_table())
    {
        const auto i = static_cast<std::size_t>(info.id.index());
        if (encoder.observable_faps().test(i))
        {
            // Measured against the neutral frame, in FAPUs of the person's own face: the FAPU ratio to
            // the mean face scales the value, so compare displacements.
            const double scale = s.fapu.unit_size(info.unit) / encoder.fapu().unit_size(info.unit);
            EXPECT_NEAR(frame.value(info.id), expression[i] * scale * unit_sign(s, info.id), 0.5)
                << "FAP " << info.id.number;
        }
    }
    EXPECT_NEAR(frame.value(mpeg4::FapId{50}), (pose.rotation_rad.z() - neutral_pose.rotation_rad.z()) / 1e-5,
                2.0);
}

// The head pose ignores the mesh's outline (docs/head-pose.md): the tracked outline rides the face's
// silhouette, which slides across the turned head, so a turned face whose outline vertices sit 8 px beside
// the turned model's (the slide a far cheek's silhouette makes) still gets the turn the inner face shows.
// With the outline in the fit, that shift of the face's deepest-set points reads as several degrees of yaw.
TEST(FapEncoderIntegration, OutlineDoesNotPullThePose)
{
    const Scene s;
    FapEncoderOptions options;
    options.round_to_integers = false;
    options.yaw_depth_scale = 1.0; // the turned face is Candide itself, at Candide's depth
    FapEncoder encoder(s.model, s.fdp, options);
    const std::array<double, mpeg4::fap_count> none{};
    const Eigen::Matrix3Xd face =
        shape_from_faps(s, none, Eigen::VectorXd::Zero(s.deformation.shape_unit_count()));
    candide::Pose frontal;
    frontal.scale_px = 200;
    frontal.translation_px = Eigen::Vector2d(320, 240);
    encoder.set_neutral(candide::project(frontal, face).cast<float>());
    candide::Pose turned = frontal;
    turned.rotation_rad = Eigen::Vector3d(0, 0.3, 0);
    Eigen::Matrix2Xf shape = candide::project(turned, face).cast<float>();
    std::map<std::pair<int, int>, int> edge_use;
    for (const auto& t : s.model.triangles)
    {
        for (int k = 0; k < 3; ++k)
        {
            const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
            ++edge_use[{std::min(a, b), std::max(a, b)}];
        }
    }
    std::set<int> outline;
    for (const auto& [edge, uses] : edge_use)
    {
        if (uses == 1)
        {
            outline.insert({edge.first, edge.second});
        }
    }
    ASSERT_GT(outline.size(), 10u);
    for (int v : outline)
    {
        shape(0, v) += 8.0f;
    }
    const mpeg4::FapFrame frame = encoder.encode(shape, 1);
    EXPECT_NEAR(frame.value(mpeg4::FapId{49}) * 1e-5, 0.3, 0.005);
    EXPECT_NEAR(frame.value(mpeg4::FapId{48}) * 1e-5, 0.0, 0.005);
}

TEST(FapEncoderIntegration, AutoNeutralPicksTheRelaxedFrame)
{
    const Scene s;
    FapEncoder probe(s.model, s.fdp);
    std::mt19937 rng(5);
    const auto expression = random_faps(probe, rng);
    const Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    std::vector<Eigen::Matrix2Xf> shapes;
    for (int f = 0; f < 15; ++f)
    {
        std::array<double, mpeg4::fap_count> v{};
        const double k = std::abs(f - 9) / 6.0 + 0.1 * (f % 2); // frame 9 is the most relaxed
        for (std::size_t i = 0; i < v.size(); ++i)
        {
            v[i] = expression[i] * k;
        }
        shapes.push_back(
            candide::project(random_in_plane_pose(rng), shape_from_faps(s, v, sigma)).cast<float>());
    }
    EXPECT_EQ(choose_neutral_frame(s.model, s.fdp, shapes), 9u);
    EXPECT_FALSE(choose_neutral_frame(s.model, s.fdp, {}).has_value());
}

// `--neutral auto` over a talking sequence. The person (non-mean shape units) rests with a slightly open
// jaw, lowered lids and raised brows (the "rest" FAPs, which the neutral must absorb); on top, each frame
// adds speech (jaw and lips open on 3 frames out of 4, never closing them further), blinks (3 frames in
// 40, lids to +900), brow raises and frowns and lip-corner stretches in both directions, each on well under
// half of the frames, and 0.1 px Gaussian tracking noise on every point. Frame 7 (a blink) is "lost" and
// carries a wide-open jaw: the caller passes only good frames. Expected: noise-free frames encode to their
// own expression (minus rest) in the person's FAPUs. Tolerance 4 FAP units: the noise is 0.1 px on
// ~200 px faces, i.e. ~1.5 units of MNS0/1024 and ~5 of IRISD0/1024 per point per frame; the neutral is a
// median over >= 30 frames per point (error ~1.25 sigma / sqrt(n) < 1.5 units) and the pose fit on the
// noise-free frame is exact, so 4 units leaves margin while a mean-shape or mid-speech neutral is off by
// 40-300 units.
TEST(FapEncoderIntegration, SequenceNeutralRecoversTheRelaxedFace)
{
    const Scene s;
    FapEncoderOptions options;
    options.round_to_integers = false;
    FapEncoder encoder(s.model, s.fdp, options);
    Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    sigma(*s.model.find_shape_unit("Mouth width")) = 0.3;
    sigma(*s.model.find_shape_unit("Eyebrows vertical position")) = 0.2;
    const auto at = [](int fap) { return static_cast<std::size_t>(fap - 1); };
    std::array<double, mpeg4::fap_count> rest{};
    rest[at(3)] = 40;
    rest[at(19)] = rest[at(20)] = 150;
    rest[at(31)] = rest[at(32)] = 80;

    const int n = 240;
    std::mt19937 rng(11);
    std::normal_distribution<float> noise(0.0f, 0.1f);
    std::vector<std::array<double, mpeg4::fap_count>> expressions(n);
    std::vector<Eigen::Matrix2Xf> clean, noisy;
    for (int f = 0; f < n; ++f)
    {
        auto& e = expressions[static_cast<std::size_t>(f)];
        if (f % 4 != 0) // speech
        {
            const double open = 150 + 150 * std::sin(0.7 * f);
            e[at(3)] = open;
            e[at(4)] = -0.2 * open; // the upper lip rises a little (negative: up)
            e[at(5)] = -0.3 * open; // the lower lip drops with the jaw
        }
        if (f % 40 < 3) // blinks
        {
            e[at(19)] = e[at(20)] = 900;
        }
        const double brow = f % 10 == 3 ? 200 : f % 10 == 6 ? -120 : 0; // raises and frowns
        for (const int b : {31, 32, 33, 34, 35, 36})
        {
            e[at(b)] = brow;
        }
        const double corner = f % 5 == 1 ? 120 : f % 5 == 2 ? -60 : 0;
        e[at(6)] = e[at(7)] = corner;
        std::array<double, mpeg4::fap_count> total = rest;
        for (std::size_t i = 0; i < total.size(); ++i)
        {
            total[i] += e[i];
        }
        const Eigen::Matrix2Xf shape =
            candide::project(random_in_plane_pose(rng), shape_from_faps(s, total, sigma)).cast<float>();
        clean.push_back(shape);
        Eigen::Matrix2Xf jittered = shape;
        for (Eigen::Index k = 0; k < jittered.size(); ++k)
        {
            jittered.data()[k] += noise(rng);
        }
        if (f != 7)
        {
            noisy.push_back(jittered);
        }
    }
    const SequenceNeutralSummary summary = encoder.set_neutral_from_sequence(noisy);
    EXPECT_EQ(summary.frames, static_cast<std::size_t>(n - 1));
    EXPECT_GE(summary.closed_mouth_frames, 20u);
    EXPECT_GT(summary.mouth_vertices, 10u);

    double worst = 0;
    for (int f = 0; f < n; ++f)
    {
        const mpeg4::FapFrame frame = encoder.encode(clean[static_cast<std::size_t>(f)], f);
        for (const auto& info : mpeg4::fap_table())
        {
            const auto i = static_cast<std::size_t>(info.id.index());
            if (!encoder.observable_faps().test(i))
            {
                continue;
            }
            const double scale = s.fapu.unit_size(info.unit) / encoder.fapu().unit_size(info.unit);
            const double expected =
                expressions[static_cast<std::size_t>(f)][i] * scale * unit_sign(s, info.id);
            const double error = std::abs(frame.value(info.id) - expected);
            worst = std::max(worst, error);
            ASSERT_LT(error, 4.0) << "frame " << f << " FAP " << info.id.number << " " << info.name;
        }
    }
    RecordProperty("worst_error_fap_units", std::to_string(worst));
    EXPECT_THROW(encoder.set_neutral_from_sequence({}), Error);
}

TEST(FapEncoderIntegration, FilterKeepsAStillFaceStill)
{
    const Scene s;
    FapEncoderOptions options;
    options.filter = true;
    FapEncoder encoder(s.model, s.fdp, options);
    std::mt19937 rng(3);
    const auto values = random_faps(encoder, rng);
    const Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    const Eigen::Matrix2Xf shape =
        candide::project(random_in_plane_pose(rng), shape_from_faps(s, values, sigma)).cast<float>();
    mpeg4::FapFrame first = encoder.encode(shape, 0), later;
    for (int f = 1; f < 10; ++f)
    {
        later = encoder.encode(shape, f);
    }
    EXPECT_EQ(first.values, later.values);
    EXPECT_NEAR(later.value(mpeg4::FapId{3}), values[2], 1.0);
}

} // namespace

// A head 1.5 times as deep as Candide at rest (frontal) and turned by `turned`.
struct DeepHeadViews
{
    candide::Pose turned;
    Eigen::Matrix2Xf rest, shape;
};

DeepHeadViews deep_head_views(const Scene& s)
{
    const std::array<double, mpeg4::fap_count> none{};
    Eigen::Matrix3Xd face = shape_from_faps(s, none, Eigen::VectorXd::Zero(s.deformation.shape_unit_count()));
    face.row(2) *= 1.5;
    candide::Pose frontal;
    frontal.scale_px = 200;
    frontal.translation_px = Eigen::Vector2d(320, 240);
    DeepHeadViews v;
    v.turned = frontal;
    v.turned.rotation_rad = Eigen::Vector3d(0.1, 0.3, 0.05);
    v.rest = candide::project(frontal, face).cast<float>();
    v.shape = candide::project(v.turned, face).cast<float>();
    return v;
}

// FapEncoderOptions::yaw_depth_scale: a head whose depth is 1.5 times Candide's, turned by 0.3 rad, reads
// its yaw with the matching scale, and larger with Candide's own depth (the nose's sideways shift is put
// down to a larger turn of a flatter face); pitch and roll come from Candide's fit either way.
TEST(FapEncoderIntegration, YawDepthScaleReadsADeeperHeadsTurn)
{
    const Scene s;
    const DeepHeadViews views = deep_head_views(s);
    const candide::Pose& turned = views.turned;
    const Eigen::Matrix2Xf &rest = views.rest, &shape = views.shape;
    const auto read = [&](double yaw_depth_scale)
    {
        FapEncoderOptions options;
        options.round_to_integers = false;
        options.yaw_depth_scale = yaw_depth_scale;
        FapEncoder encoder(s.model, s.fdp, options);
        encoder.set_neutral(rest);
        return encoder.encode(shape, 1);
    };
    const mpeg4::FapFrame deep = read(1.5);
    const mpeg4::FapFrame flat = read(1.0);
    const double true_yaw = mpeg4::head_rotation_angles(candide::rotation_matrix(turned.rotation_rad)).y();
    EXPECT_NEAR(deep.value(mpeg4::FapId{49}) * 1e-5, true_yaw, 0.005);
    EXPECT_GT(flat.value(mpeg4::FapId{49}) * 1e-5, true_yaw + 0.05);
    EXPECT_DOUBLE_EQ(deep.value(mpeg4::FapId{48}), flat.value(mpeg4::FapId{48}));
    EXPECT_DOUBLE_EQ(deep.value(mpeg4::FapId{50}), flat.value(mpeg4::FapId{50}));
}

// last_head_pose(): the rotation FAPs 48-50 report, composed with the neutral's (so the deepened fit's yaw),
// with last_pose()'s scale and translation; without the second fit it is last_pose().
TEST(FapEncoderIntegration, HeadPoseCarriesTheReportedRotation)
{
    const Scene s;
    const DeepHeadViews views = deep_head_views(s);
    const Eigen::Matrix2Xf &rest = views.rest, &shape = views.shape;
    for (const double scale : {1.5, 1.0})
    {
        FapEncoderOptions options;
        options.round_to_integers = false;
        options.yaw_depth_scale = scale;
        FapEncoder encoder(s.model, s.fdp, options);
        encoder.set_neutral(rest);
        const mpeg4::FapFrame frame = encoder.encode(shape, 1);
        FapEncoder neutral_pose(s.model, s.fdp, options);
        neutral_pose.set_neutral(rest);
        (void)neutral_pose.encode(rest, 0);
        const Eigen::Matrix3d r0 = candide::rotation_matrix(neutral_pose.last_head_pose().rotation_rad);
        const Eigen::Vector3d reported = mpeg4::head_rotation_angles(
            r0.transpose() * candide::rotation_matrix(encoder.last_head_pose().rotation_rad));
        for (int k = 0; k < 3; ++k)
        {
            EXPECT_NEAR(reported(k), frame.value(mpeg4::FapId{48 + k}) * 1e-5, 1e-6) << "scale " << scale;
        }
        EXPECT_DOUBLE_EQ(encoder.last_head_pose().scale_px, encoder.last_pose().scale_px);
        EXPECT_EQ(encoder.last_head_pose().translation_px, encoder.last_pose().translation_px);
        if (scale == 1.0)
        {
            EXPECT_LT((encoder.last_head_pose().rotation_rad - encoder.last_pose().rotation_rad).norm(),
                      1e-12);
        }
        else
        {
            EXPECT_GT((encoder.last_head_pose().rotation_rad - encoder.last_pose().rotation_rad).norm(),
                      0.05);
        }
    }
}

TEST(FapEncoderIntegration, NonPositiveYawDepthScaleIsAnError)
{
    const Scene s;
    FapEncoderOptions options = load_fap_encoder_options();
    // The data's figure is the face depth the turned training views are synthesised with.
    EXPECT_DOUBLE_EQ(options.yaw_depth_scale, candide::load_face_depth_scale());
    options.yaw_depth_scale = 0;
    EXPECT_THROW(FapEncoder(s.model, s.fdp, options), Error);
}

TEST(FapEncoderTuning, LoadsFromDataAndBadEntriesNameTheFile)
{
    const FapEncoderOptions options = load_fap_encoder_options();
    EXPECT_GT(options.filter_options.min_cutoff_hz, 0.0);
    EXPECT_GT(options.yaw_depth_scale, 1.0);
    const SequenceNeutralOptions neutral = load_sequence_neutral_options();
    EXPECT_GT(neutral.closed_mouth_percentile, 0.0);
    EXPECT_GT(neutral.max_shape_fits, 0u);
    const auto path = std::filesystem::temp_directory_path() / "facedrive_fap_encoder_bad.json";
    const auto error_of = [&](const char* json, bool sequence)
    {
        std::ofstream(path) << json;
        std::string message;
        try
        {
            if (sequence)
                (void)load_sequence_neutral_options(path);
            else
                (void)load_fap_encoder_options(path);
        }
        catch (const Error& e)
        {
            message = e.what();
        }
        return message;
    };
    const std::string no_filter =
        error_of(R"({"closed_mouth_percentile": 10, "sequence_shape_fits": 60})", false);
    EXPECT_NE(no_filter.find(path.string()), std::string::npos) << no_filter;
    EXPECT_NE(no_filter.find("filter"), std::string::npos) << no_filter;
    const std::string bad_beta =
        error_of(R"({"filter": {"min_cutoff_hz": 1, "beta": -1, "derivative_cutoff_hz": 1}})", false);
    EXPECT_NE(bad_beta.find("beta"), std::string::npos) << bad_beta;
    const std::string fractional =
        error_of(R"({"closed_mouth_percentile": 10, "sequence_shape_fits": 2.5})", true);
    EXPECT_NE(fractional.find("sequence_shape_fits"), std::string::npos) << fractional;
    const std::string missing = error_of(R"({"sequence_shape_fits": 60})", true);
    EXPECT_NE(missing.find("closed_mouth_percentile"), std::string::npos) << missing;
    std::filesystem::remove(path);
}

TEST(FapEncoderIntegration, EncodeAllocatesNothingPerFrame)
{
    // The tracker encodes every frame: the pose fits (Candide's and the deepened one for yaw), the lift,
    // the head rotation and the One Euro filter run in the encoder's own storage.
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    const Scene s;
    FapEncoderOptions options = load_fap_encoder_options(); // with the deepened fit for yaw
    options.filter = true;
    FapEncoder encoder(s.model, s.fdp, options);
    std::mt19937 rng(7);
    const Eigen::VectorXd sigma = Eigen::VectorXd::Zero(s.deformation.shape_unit_count());
    std::vector<Eigen::Matrix2Xf> shapes;
    for (int f = 0; f < 4; ++f)
    {
        candide::Pose pose = random_in_plane_pose(rng);
        pose.rotation_rad += Eigen::Vector3d(0.1 * f, -0.15 * f, 0);
        shapes.push_back(
            candide::project(pose, shape_from_faps(s, random_faps(encoder, rng), sigma)).cast<float>());
    }
    encoder.set_neutral(shapes[0]);
    static_cast<void>(encoder.encode(shapes[0], 0)); // first frame: the filter's state
    const facedrive::testing::AllocationCounter counter;
    for (int f = 1; f < 4; ++f)
    {
        static_cast<void>(encoder.encode(shapes[static_cast<std::size_t>(f)], f));
    }
    EXPECT_EQ(counter.count(), 0u);
}

} // namespace facedrive::track
