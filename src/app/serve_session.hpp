// What `facedrive serve` and `facedrive live --serve` put on their server: the web player at /web/, the
// head at /head.afm.glb, a .fap at /stream.fap, a video at /video.EXT, a folder at / (e.g. the demo's
// output), and /session.json telling the page what to load (docs/web-player.md).
#pragma once

#include "serve/stream_server.hpp"

#include <string>

namespace facedrive::app
{

struct ServeSession
{
    std::string head, fap, video, root; // files / folder to serve (empty: none)
    bool live = false;                  // frames arrive on /stream (else the page plays the .fap itself)
    double frame_rate = 25;             // of the stream
};

// Throws Error when the web player or three.js is not where it should be (naming what to run).
[[nodiscard]] serve::StreamServerOptions stream_server_options(const ServeSession& session,
                                                               const std::string& host, int port);

// "facedrive: watch the head at http://HOST:PORT/ (Ctrl-C stops)" on stdout, flushed (tests read it).
void print_serving(const serve::StreamServer& server, const std::string& host);

// "WHO: N frames published, M messages (B bytes) sent, D dropped" on stderr.
void print_stream_stats(const serve::StreamServer& server, const char* who);

} // namespace facedrive::app
