// Routing GETs onto files: exact routes, the longest mounted prefix, index.html for folders, and no way
// out of a mounted folder (.., encoded .., links); content types; byte ranges.
#include "serve/http_routes.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace facedrive::serve
{
namespace
{
namespace fs = std::filesystem;

class HttpRoutes : public ::testing::Test
{
protected:
    void SetUp() override
    {
        root_ = fs::temp_directory_path() / ("facedrive_routes_" + std::to_string(::getpid()));
        fs::remove_all(root_);
        fs::create_directories(root_ / "site/web/js");
        fs::create_directories(root_ / "secret");
        for (const auto* name :
             {"site/index.html", "site/web/index.html", "site/web/js/a.js", "secret/key.txt", "head.glb"})
        {
            std::ofstream(root_ / name) << name;
        }
        fs::create_symlink(root_ / "secret", root_ / "site/web/escape");
        routes_.files.push_back({"/head.afm.glb", root_ / "head.glb"});
        routes_.folders.push_back({"/", root_ / "site"});
        routes_.folders.push_back({"/web/", root_ / "site/web"});
    }
    void TearDown() override { fs::remove_all(root_); }

    fs::path root_;
    Routes routes_;
};

TEST_F(HttpRoutes, MapsTargetsOntoFiles)
{
    EXPECT_EQ(resolve_target(routes_, "/head.afm.glb"), root_ / "head.glb");
    EXPECT_EQ(resolve_target(routes_, "/web/js/a.js?v=1"), root_ / "site/web/js/a.js");
    EXPECT_EQ(resolve_target(routes_, "/web/js/%61.js"), root_ / "site/web/js/a.js");
    EXPECT_EQ(resolve_target(routes_, "/web/"), root_ / "site/web/index.html");
    EXPECT_EQ(resolve_target(routes_, "/web"), root_ / "site/web/index.html");
    EXPECT_EQ(resolve_target(routes_, "/"), root_ / "site/index.html");
    EXPECT_FALSE(resolve_target(routes_, "/missing.js"));
}

TEST_F(HttpRoutes, RefusesToLeaveAMountedFolder)
{
    EXPECT_FALSE(resolve_target(routes_, "/../secret/key.txt"));
    EXPECT_FALSE(resolve_target(routes_, "/web/../../secret/key.txt"));
    EXPECT_FALSE(resolve_target(routes_, "/web/%2e%2e/%2e%2e/secret/key.txt"));
    EXPECT_FALSE(resolve_target(routes_, "/web/escape/key.txt")); // a link out of the folder
    EXPECT_FALSE(resolve_target(routes_, "/web/js%00/a.js"));
    EXPECT_FALSE(resolve_target(routes_, "/web/js/a.js%"));
    EXPECT_FALSE(resolve_target(routes_, "relative"));
}

TEST(HttpContentType, FromTheExtension)
{
    EXPECT_EQ(content_type("a/index.HTML"), "text/html; charset=utf-8");
    EXPECT_EQ(content_type("main.js"), "text/javascript; charset=utf-8");
    EXPECT_EQ(content_type("ict.afm.glb"), "model/gltf-binary");
    EXPECT_EQ(content_type("tracking.mp4"), "video/mp4");
    EXPECT_EQ(content_type("x.unknown"), "application/octet-stream");
}

TEST(HttpByteRange, SingleRangesOnly)
{
    const auto r = parse_byte_range("bytes=10-19", 100);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->first, 10u);
    EXPECT_EQ(r->last, 19u);
    EXPECT_EQ(parse_byte_range("bytes=90-", 100)->last, 99u);
    EXPECT_EQ(parse_byte_range("bytes=50-500", 100)->last, 99u);
    EXPECT_EQ(parse_byte_range("bytes=-10", 100)->first, 90u);
    EXPECT_EQ(parse_byte_range("bytes=-500", 100)->first, 0u);
    EXPECT_FALSE(parse_byte_range("bytes=100-", 100));
    EXPECT_FALSE(parse_byte_range("bytes=20-10", 100));
    EXPECT_FALSE(parse_byte_range("bytes=0-1,5-6", 100));
    EXPECT_FALSE(parse_byte_range("items=0-1", 100));
    EXPECT_FALSE(parse_byte_range("bytes=x-1", 100));
    EXPECT_FALSE(parse_byte_range("bytes=-0", 100));
}

} // namespace
} // namespace facedrive::serve
