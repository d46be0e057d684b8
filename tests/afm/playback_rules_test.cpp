// The playback rules as data: every AFM carries them (extras.facedrive.playback) exactly as the blender
// runs them, so that other players (web/) can follow the file; and the blender honours every fill.
#include "afm/blend.hpp"
#include "afm/gltf_io.hpp"
#include "afm/playback_rules.hpp"
#include "afm/synthetic.hpp"
#include "mpeg4/fap_table.hpp"
#include "temp_file.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <nlohmann/json.hpp>

namespace facedrive::afm
{
namespace
{

// The JSON chunk of a GLB file.
nlohmann::json glb_json(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    return nlohmann::json::parse(bytes.substr(20, length));
}

TEST(AfmPlaybackRules, EveryAfmCarriesThemAsTheBlenderRunsThem)
{
    const auto path = temp_file("playback.afm.glb");
    write_face_model_glb(path, make_synthetic_face_model());
    const auto playback = glb_json(path)["meshes"][0]["extras"]["facedrive"]["playback"];
    ASSERT_TRUE(playback.is_object());
    EXPECT_DOUBLE_EQ(playback["radians_per_unit"].get<double>(), 1e-5);
    const auto fills = lip_pair_fills();
    ASSERT_EQ(playback["lip_pair_fills"].size(), fills.size());
    for (std::size_t i = 0; i < fills.size(); ++i)
    {
        EXPECT_EQ(playback["lip_pair_fills"][i][0].get<int>(), fills[i].from_fap);
        EXPECT_EQ(playback["lip_pair_fills"][i][1].get<int>(), fills[i].to_fap);
    }
    const auto rigid = rigid_rotations();
    ASSERT_EQ(playback["rigid"].size(), rigid.size());
    for (std::size_t i = 0; i < rigid.size(); ++i)
    {
        const auto& entry = playback["rigid"][i];
        EXPECT_EQ(entry["part"].get<std::string>(), rigid[i].name);
        std::size_t k = 0;
        for (const int fap : rigid[i].faps)
        {
            if (fap == 0)
            {
                continue;
            }
            EXPECT_EQ(entry["faps"][k].get<int>(), fap);
            const Eigen::Vector3d axis = mpeg4::fap_info(mpeg4::FapId{fap}).direction;
            for (int c = 0; c < 3; ++c)
            {
                EXPECT_EQ(entry["axes"][k][static_cast<std::size_t>(c)].get<double>(), axis[c]);
            }
            ++k;
        }
        EXPECT_EQ(entry["faps"].size(), k);
    }
}

TEST(AfmPlaybackRules, TheBlenderFollowsEveryFill)
{
    SyntheticModelOptions options;
    options.faps = {12}; // for the check that 59 does not fill 12
    for (const auto& fill : lip_pair_fills())
    {
        options.faps.push_back(fill.to_fap);
    }
    std::sort(options.faps.begin(), options.faps.end());
    options.faps.erase(std::unique(options.faps.begin(), options.faps.end()), options.faps.end());
    options.negative_faps.clear();
    const FaceModel model = make_synthetic_face_model(options);
    FapBlender blender(model);
    for (const auto& fill : lip_pair_fills())
    {
        mpeg4::FapFrame frame;
        frame.set(mpeg4::FapId{fill.from_fap}, 256.0);
        const FramePose pose = blender.pose(frame);
        const int to = model.find_target(fill.to_fap);
        ASSERT_GE(to, 0);
        EXPECT_FLOAT_EQ(pose.weights[static_cast<std::size_t>(to)], 0.5f)
            << fill.from_fap << " -> " << fill.to_fap;
    }
    // 59 -> 12 is not a fill: the outer corner does not move the inner one.
    mpeg4::FapFrame frame;
    frame.set(mpeg4::FapId{59}, 256.0);
    EXPECT_EQ(blender.pose(frame).weights[static_cast<std::size_t>(model.find_target(12))], 0.0f);
}

} // namespace
} // namespace facedrive::afm
