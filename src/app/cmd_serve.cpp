// facedrive serve: the web player on http://127.0.0.1:PORT/ with a head, a .fap and a video to show, a
// folder (e.g. out/demo, whose index.html embeds the player), and with --stream the .fap pushed over the
// WebSocket /stream at its frame rate as if it were tracked live (looping), for watching and testing the
// live path without a camera.
#include "app/serve_session.hpp"
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "mpeg4/fap_file.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <thread>

namespace facedrive::app
{
namespace
{
struct ServeArgs
{
    ServeSession session;
    std::string host = "127.0.0.1";
    int port = 8080;
    bool stream = false;
    double seconds = 0; // 0: until interrupted
};

std::atomic<bool> stop_serving{false};

void on_signal(int)
{
    stop_serving.store(true);
}

// Publishes the sequence's frames at its frame rate, looping, until stopped or `seconds` have passed.
void stream_frames(serve::StreamServer& server, const mpeg4::FapSequence& sequence, double seconds)
{
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    const auto period = std::chrono::duration<double>(1.0 / sequence.frame_rate);
    for (std::size_t k = 0; !stop_serving.load(); ++k)
    {
        const auto due = start + std::chrono::duration_cast<Clock::duration>(period * static_cast<double>(k));
        if (seconds > 0 && due - start > std::chrono::duration<double>(seconds))
        {
            return;
        }
        std::this_thread::sleep_until(due);
        server.publish(sequence.frames[k % sequence.frames.size()], serve::FrameSource::File,
                       serve::unix_time_ms());
    }
}

int run_serve(ServeArgs args)
{
    if (args.stream && args.session.fap.empty())
    {
        throw Error("--stream needs --fap FILE.fap (the frames to stream)");
    }
    mpeg4::FapSequence sequence;
    if (!args.session.fap.empty())
    {
        const auto read = mpeg4::read_fap_file(args.session.fap); // a bad file fails before serving
        for (const auto& warning : read.warnings)
        {
            std::cerr << "facedrive: warning: " << warning << "\n";
        }
        if (read.sequence.frames.empty() && args.stream)
        {
            throw Error(args.session.fap + ": no frames to stream");
        }
        sequence = read.sequence;
        args.session.frame_rate = sequence.frame_rate;
    }
    args.session.live = args.stream;
    serve::StreamServer server(stream_server_options(args.session, args.host, args.port));
    stop_serving.store(false);
    const auto previous_int = std::signal(SIGINT, on_signal);
    const auto previous_term = std::signal(SIGTERM, on_signal);
    print_serving(server, args.host);
    if (args.stream)
    {
        stream_frames(server, sequence, args.seconds);
    }
    else
    {
        const auto start = std::chrono::steady_clock::now();
        while (!stop_serving.load() && (args.seconds <= 0 || std::chrono::steady_clock::now() - start <
                                                                 std::chrono::duration<double>(args.seconds)))
        {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    std::signal(SIGINT, previous_int);
    std::signal(SIGTERM, previous_term);
    print_stream_stats(server, "serve");
    return 0;
}

const Registration registration{Subcommand{
    "serve",
    "Serve the web player with a head, a .fap and a video (or a folder such as out/demo) on localhost; "
    "--stream pushes the .fap live over WebSocket",
    [](CLI::App& app)
    {
        auto args = std::make_shared<ServeArgs>();
        app.add_option("--head", args->session.head, "animatable face model (.afm.glb) to show")
            ->check(CLI::ExistingFile);
        app.add_option("--fap", args->session.fap, "FAP stream (.fap) to play")->check(CLI::ExistingFile);
        app.add_option("--video", args->session.video,
                       "video shown beside the head, in sync (e.g. tracking.mp4)")
            ->check(CLI::ExistingFile);
        app.add_option("--root", args->session.root, "folder served at / (e.g. out/demo)")
            ->check(CLI::ExistingDirectory);
        app.add_flag(
            "--stream", args->stream,
            "push the .fap over ws://HOST:PORT/stream at its frame rate, looping, like a live tracker");
        app.add_option("--port", args->port, "TCP port (default 8080; 0: any free port)")
            ->check(CLI::Range(0, 65535));
        app.add_option("--host", args->host, "address to listen on (default 127.0.0.1: this machine only)");
        app.add_option("--seconds", args->seconds, "stop after this many seconds (default: Ctrl-C)");
        return std::function<int()>([args] { return run_serve(*args); });
    },
    560}};
} // namespace
} // namespace facedrive::app
