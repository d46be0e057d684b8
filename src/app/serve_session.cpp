#include "app/serve_session.hpp"

#include "core/error.hpp"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace facedrive::app
{
namespace fs = std::filesystem;

serve::StreamServerOptions stream_server_options(const ServeSession& session, const std::string& host,
                                                 int port)
{
    const fs::path web = serve::web_root();
    if (!fs::is_regular_file(web / "index.html"))
    {
        throw Error("serve: the web player is not at " + web.string() + " (set FACEDRIVE_WEB to its folder)");
    }
    if (!fs::is_regular_file(web / "node_modules/three/build/three.module.js"))
    {
        throw Error("serve: three.js is not installed in " + (web / "node_modules").string() +
                    "; run ./facedrive once (it installs it) or `npm ci` in " + web.string());
    }
    serve::StreamServerOptions options;
    options.host = host;
    options.port = static_cast<std::uint16_t>(port);
    options.routes.folders.push_back({"/web/", web});
    nlohmann::json json = {{"frame_rate", session.frame_rate}};
    // Each file at its URL; the page is told to load it unless `quiet` (a .fap that is streamed live).
    auto add_file = [&](const std::string& file, const std::string& url, const char* key, bool quiet = false)
    {
        if (!file.empty())
        {
            options.routes.files.push_back({url, file});
            if (!quiet)
            {
                json[key] = url;
            }
        }
    };
    add_file(session.head, "/head.afm.glb", "head");
    add_file(session.fap, "/stream.fap", "fap", session.live);
    add_file(session.video, "/video" + fs::path(session.video).extension().string(), "video");
    if (session.live)
    {
        json["live"] = "/stream";
    }
    if (!session.root.empty())
    {
        options.routes.folders.push_back({"/", session.root});
    }
    options.root_redirect = "/web/index.html";
    options.session_json = json.dump();
    options.hello.frame_rate = session.frame_rate;
    options.hello.source = session.fap.empty() ? "live" : "file";
    options.hello.head = session.head.empty() ? "" : "/head.afm.glb";
    return options;
}

void print_serving(const serve::StreamServer& server, const std::string& host)
{
    std::printf("facedrive: watch the head at http://%s:%u/ (Ctrl-C stops)\n", host.c_str(),
                static_cast<unsigned>(server.port()));
    std::fflush(stdout);
}

void print_stream_stats(const serve::StreamServer& server, const char* who)
{
    const auto stats = server.stats();
    std::fprintf(stderr, "%s: %llu frames published, %llu messages (%llu bytes) sent, %llu dropped\n", who,
                 static_cast<unsigned long long>(stats.frames_published),
                 static_cast<unsigned long long>(stats.messages_sent),
                 static_cast<unsigned long long>(stats.bytes_sent),
                 static_cast<unsigned long long>(stats.frames_dropped));
}

} // namespace facedrive::app
