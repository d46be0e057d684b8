// A small HTTP + WebSocket server for watching a head in a browser: it serves files (the web player,
// the head, a .fap, a video: serve/http_routes.hpp) and /session.json, and pushes every published FAP
// frame to each client connected to ws://HOST:PORT/stream (messages: serve/fap_message.hpp,
// docs/fap-stream.md). Built on Boost.Beast (HTTP and WebSocket on one port, over Boost.Asio), kept
// inside the .cpp.
//
// Threads: one I/O thread of its own does all network work. publish() may be called from any thread (the
// tracker's): it encodes the frame into a ring of the last `client_queue_frames` messages under a short
// lock and wakes the I/O thread through an eventfd; it never waits for a client, and allocates nothing
// once the ring is warm. Each client sends from the ring at its own pace, one message at a time; a
// client that falls behind by more than the ring skips to the oldest frame still in it (counted as
// dropped), so a slow or closed tab costs the tracker nothing and shows the newest frames.
#pragma once

#include "serve/fap_message.hpp"
#include "serve/http_routes.hpp"

#include <cstdint>
#include <memory>
#include <string>

namespace facedrive::serve
{

struct StreamServerOptions
{
    std::string host = "127.0.0.1"; // the address to listen on (localhost only, by default)
    std::uint16_t port = 8080;      // 0: any free port (see StreamServer::port)
    Routes routes;                  // files served over HTTP GET/HEAD
    std::string root_redirect;      // where "/" redirects when no route serves it (e.g. "/web/index.html")
    std::string session_json;       // served at /session.json when not empty (what the page should load)
    StreamHello hello;              // sent to each client on connect (session filled in when empty)
    std::size_t client_queue_frames = 8; // messages a client may fall behind before old ones are dropped
    std::size_t max_clients = 64;        // WebSocket clients at once; more get HTTP 503
};

struct StreamServerStats
{
    std::size_t clients = 0;            // WebSocket clients connected now
    std::uint64_t frames_published = 0; // publish() calls
    std::uint64_t messages_sent = 0;    // over all clients (hello messages included)
    std::uint64_t bytes_sent = 0;       // WebSocket payload bytes over all clients
    std::uint64_t frames_dropped = 0;   // skipped for clients that fell behind
};

class StreamServer
{
public:
    // Listens and starts the I/O thread; throws Error when the address cannot be used (port taken, ...).
    explicit StreamServer(StreamServerOptions options);
    ~StreamServer(); // closes every connection and joins the I/O thread
    StreamServer(const StreamServer&) = delete;
    StreamServer& operator=(const StreamServer&) = delete;

    [[nodiscard]] std::uint16_t port() const noexcept;
    [[nodiscard]] const std::string& session() const noexcept;

    // Sends `faps` to every client (sequence numbers are assigned here). Thread-safe, never blocks on a
    // client.
    void publish(const mpeg4::FapFrame& faps, FrameSource source, double capture_time_ms);
    // Tells every client that the source has ended ({"type":"end"}).
    void publish_end();

    [[nodiscard]] StreamServerStats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Milliseconds since the Unix epoch now (the capture-time clock of the stream).
[[nodiscard]] double unix_time_ms();

} // namespace facedrive::serve
