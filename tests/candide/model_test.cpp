// Candide-3 .wfm reader: the real file's contents, small inline fixtures, file:line errors, and fuzzing
// with truncated and corrupted copies of the real file (must load or throw Error, never crash).
#include "candide/model.hpp"
#include "candide/pose.hpp"
#include "core/assets.hpp"
#include "core/error.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <random>
#include <sstream>

namespace facedrive::candide
{
namespace
{

const char* const tiny_model = R"(# a comment
# VERTEX LIST:
3
0 0 0
1 0 0
0 1 0

# FACE LIST:
1
0 1 2

# ANIMATION UNITS LIST:
2

# AUV11 Jaw drop (AU26/27)
1
2 0 -0.5 0

# FAP 3 open_jaw
# MNS
1
2 0 -1 0

# SHAPE UNITS LIST:
1
# Head height
2
0 0 0.2 0
1 0 0.2 0

# ANIMATION PARAMETERS:
0
# END OF FILE
)";

Model parse_text(const std::string& text)
{
    std::istringstream in(text);
    return parse_model(in, "tiny.wfm");
}

std::string error_of(const std::string& text)
{
    try
    {
        (void)parse_text(text);
    }
    catch (const Error& e)
    {
        return e.what();
    }
    return "";
}

TEST(CandideModel, ParsesTinyModel)
{
    const Model m = parse_text(tiny_model);
    ASSERT_EQ(m.vertex_count(), 3);
    ASSERT_EQ(m.triangles.size(), 1u);
    ASSERT_EQ(m.animation_units.size(), 2u);
    EXPECT_EQ(m.animation_units[0].label, "AUV11");
    EXPECT_EQ(m.animation_units[0].name, "Jaw drop (AU26/27)");
    EXPECT_FALSE(m.animation_units[0].fap.has_value());
    EXPECT_EQ(m.animation_units[1].label, "FAP3");
    EXPECT_EQ(m.animation_units[1].name, "open_jaw");
    ASSERT_TRUE(m.animation_units[1].fap.has_value());
    EXPECT_EQ(m.animation_units[1].fap->number, 3);
    EXPECT_EQ(m.animation_units[1].fapu, mpeg4::FapuKind::MNS);
    ASSERT_EQ(m.shape_units.size(), 1u);
    EXPECT_EQ(m.shape_units[0].name, "Head height");
    EXPECT_FLOAT_EQ(m.shape_units[0].displacements(1, 1), 0.2f);
    EXPECT_EQ(m.find_animation_unit("open_jaw"), 1);
    EXPECT_EQ(m.find_fap_unit(mpeg4::FapId{3}), 1);
    EXPECT_FALSE(m.find_fap_unit(mpeg4::FapId{4}).has_value());
}

TEST(CandideModel, CrlfBlankLinesAndLatin1CommentsAreAccepted)
{
    std::string text = "# J\xf6rgen Ahlberg, Link\xf6ping \xff\xfe\n";
    for (const char c : std::string(tiny_model))
    {
        text += c == '\n' ? std::string("\r\n\r\n") : std::string(1, c);
    }
    EXPECT_EQ(parse_text(text).vertex_count(), 3);
}

TEST(CandideModel, ErrorsNameFileAndLine)
{
    std::string bad = tiny_model;
    bad.replace(bad.find("1 0 0"), 5, "1 x 0");
    EXPECT_NE(error_of(bad).find("tiny.wfm:5:"), std::string::npos) << error_of(bad);

    std::string out_of_range = tiny_model;
    out_of_range.replace(out_of_range.find("0 1 2"), 5, "0 1 7");
    EXPECT_NE(error_of(out_of_range).find("tiny.wfm:10:"), std::string::npos) << error_of(out_of_range);
    EXPECT_NE(error_of(out_of_range).find("out of range"), std::string::npos);

    std::string no_header = tiny_model;
    no_header.replace(no_header.find("FACE LIST"), 9, "FACES");
    EXPECT_NE(error_of(no_header).find("FACE LIST"), std::string::npos);

    const std::string truncated = std::string(tiny_model).substr(0, std::string(tiny_model).find("# SHAPE"));
    EXPECT_NE(error_of(truncated).find("file ends early"), std::string::npos) << error_of(truncated);

    std::string huge = tiny_model;
    huge.replace(huge.find("\n3\n"), 3, "\n99999999999\n");
    EXPECT_NE(error_of(huge).find("out of range"), std::string::npos);

    // A coordinate a float cannot hold would become infinite.
    std::string beyond_float = tiny_model;
    beyond_float.replace(beyond_float.find("1 0 0"), 5, "1e39 0 0");
    EXPECT_NE(error_of(beyond_float).find("tiny.wfm:5: expected"), std::string::npos)
        << error_of(beyond_float);
    EXPECT_NE(error_of(beyond_float).find("got '1e39'"), std::string::npos) << error_of(beyond_float);
}

TEST(CandideModelIntegration, RealFile)
{
    const Model m = load_default_model();
    EXPECT_EQ(m.vertex_count(), 113);
    EXPECT_EQ(m.triangles.size(), 184u);
    EXPECT_EQ(m.animation_units.size(), 65u);
    EXPECT_EQ(m.shape_units.size(), 14u);
    int auvs = 0, faps = 0;
    for (const auto& u : m.animation_units)
    {
        auvs += u.label.starts_with("AUV") ? 1 : 0;
        faps += u.fap ? 1 : 0;
    }
    EXPECT_EQ(auvs, 11);
    EXPECT_EQ(faps, 54);
    const auto jaw = m.find_animation_unit("AUV11");
    ASSERT_TRUE(jaw);
    EXPECT_EQ(m.animation_units[static_cast<std::size_t>(*jaw)].name, "Jaw drop (AU26/27)");
    const auto open_jaw = m.find_fap_unit(mpeg4::FapId{3});
    ASSERT_TRUE(open_jaw);
    EXPECT_EQ(m.animation_units[static_cast<std::size_t>(*open_jaw)].fapu, mpeg4::FapuKind::MNS);
    const auto pupil = m.find_fap_unit(mpeg4::FapId{23});
    ASSERT_TRUE(pupil);
    EXPECT_FALSE(m.animation_units[static_cast<std::size_t>(*pupil)].fapu.has_value());
    EXPECT_FALSE(m.find_fap_unit(mpeg4::FapId{48}).has_value()); // head rotation is the global pose
    EXPECT_TRUE(m.find_shape_unit("Chin width"));
    // Every left vertex has a mirrored right partner: the model is symmetric in x.
    EXPECT_NEAR(m.vertices.row(0).sum(), 0.0f, 1e-3f);
}

std::string read_all(const std::filesystem::path& p)
{
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Loads or throws Error; anything else (a crash, another exception type) fails the test.
void expect_loads_or_error(const std::string& text, const std::string& what)
{
    try
    {
        const Model m = parse_text(text);
        EXPECT_TRUE(m.vertices.allFinite()) << what;
        for (const auto& t : m.triangles)
        {
            for (const int v : t)
            {
                ASSERT_LT(v, m.vertex_count()) << what;
            }
        }
    }
    catch (const Error&)
    {
    }
    catch (const std::exception& e)
    {
        ADD_FAILURE() << what << ": unexpected exception " << e.what();
    }
}

TEST(CandideModelIntegration, FuzzTruncatedAndCorruptedCopies)
{
    const std::string real = read_all(asset_path("candide/candide3.wfm"));
    ASSERT_GT(real.size(), 20000u);
    std::mt19937 rng(12345);
    // Truncation anywhere: inside the vertex list it must throw; at the end it loads.
    for (int i = 0; i < 150; ++i)
    {
        const std::size_t cut = std::uniform_int_distribution<std::size_t>(0, real.size())(rng);
        expect_loads_or_error(real.substr(0, cut), "truncated at " + std::to_string(cut));
    }
    EXPECT_THROW((void)parse_text(real.substr(0, real.size() / 2)), Error);
    // Random byte corruption, digit swaps and deleted lines.
    const std::string noise = "0123456789-.e# \n\t\xe9\xff";
    for (int i = 0; i < 250; ++i)
    {
        std::string copy = real;
        const int edits = std::uniform_int_distribution<int>(1, 4)(rng);
        for (int e = 0; e < edits; ++e)
        {
            const std::size_t at = std::uniform_int_distribution<std::size_t>(0, copy.size() - 1)(rng);
            if (e % 2 == 0)
            {
                copy[at] = noise[std::uniform_int_distribution<std::size_t>(0, noise.size() - 1)(rng)];
            }
            else
            {
                const std::size_t end = copy.find('\n', at);
                copy.erase(at, end == std::string::npos ? std::string::npos : end - at);
            }
        }
        expect_loads_or_error(copy, "corruption " + std::to_string(i));
    }
}

} // namespace
} // namespace facedrive::candide

TEST(PoseAngles, RoundTripThroughTheMatrix)
{
    for (const Eigen::Vector3d& a : {Eigen::Vector3d(0.3, -0.7, 0.4), Eigen::Vector3d(-0.5, 0.6, -0.5),
                                     Eigen::Vector3d(0, 0.8, 0), Eigen::Vector3d(0.2, 0, -0.3)})
    {
        EXPECT_LT((facedrive::candide::rotation_angles(facedrive::candide::rotation_matrix(a)) - a).norm(),
                  1e-12);
    }
}
