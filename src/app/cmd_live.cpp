// facedrive live: track a camera or video frame by frame, encode FAPs and animate a head at interactive
// rate, shown in a window (OpenCV highgui), written as a side-by-side MP4, streamed to browsers (--serve:
// the web player over HTTP, the FAPs over WebSocket) and/or to a VMC receiver (--vmc: VSeeFace, Warudo,
// ...; interop::FapVmcStream); prints frames/s of the whole chain and of each part on stderr.
#include "app/live_loop.hpp"
#include "app/missing_faps.hpp"
#include "app/progress_line.hpp"
#include "app/serve_session.hpp"
#include "app/subcommand.hpp"
#include "core/error.hpp"
#include "interop/vmc_sender.hpp"
#include "mpeg4/fap_table.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <netdb.h>
#include <opencv2/highgui.hpp>
#include <string>
#include <sys/socket.h>
#include <sys/un.h>
#include <thread>
#include <unistd.h>
#include <utility>

namespace facedrive::app
{
namespace
{
struct LiveArgs
{
    std::string model, head, input, out, size;
    bool window = false, sequential = false, raw = false, realtime = false;
    int serve_port = -1; // --serve PORT
    std::string host = "127.0.0.1";
    std::string neutral = "first";
    std::string vmc, vmc_calibration; // HOST:PORT; a FAP calibration file
    bool vmc_arkit = false;
    int supersample = 1;
    std::size_t max_frames = 0;
};

std::atomic<bool> interrupted{false};

void on_interrupt(int)
{
    interrupted.store(true);
}

constexpr const char* window_name = "facedrive live";

// True when something listens where DISPLAY points (":N", "unix:N" -> the local X socket, "host:N" -> TCP
// 6000 + N). highgui's Qt backend aborts the process when it cannot connect, so this is checked first.
bool x_display_reachable(const std::string& display)
{
    const auto colon = display.rfind(':');
    if (colon == std::string::npos)
    {
        return false;
    }
    const std::string host = display.substr(0, colon);
    const int number = std::atoi(display.c_str() + colon + 1);
    if (host.empty() || host == "unix")
    {
        const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
        sockaddr_un address{};
        address.sun_family = AF_UNIX;
        std::snprintf(address.sun_path, sizeof address.sun_path, "/tmp/.X11-unix/X%d", number);
        const bool ok = fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0;
        if (fd >= 0)
        {
            ::close(fd);
        }
        return ok;
    }
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), std::to_string(6000 + number).c_str(), &hints, &found) != 0)
    {
        return false;
    }
    bool ok = false;
    for (const addrinfo* a = found; a != nullptr && !ok; a = a->ai_next)
    {
        const int fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
        ok = fd >= 0 && ::connect(fd, a->ai_addr, a->ai_addrlen) == 0;
        if (fd >= 0)
        {
            ::close(fd);
        }
    }
    ::freeaddrinfo(found);
    return ok;
}

// Fails early and clearly when highgui has nowhere to draw.
void open_window()
{
    const char* x11 = std::getenv("DISPLAY");
    const char* wayland = std::getenv("WAYLAND_DISPLAY");
    const bool has_x11 = x11 != nullptr && *x11 != '\0';
    if (!has_x11 && (wayland == nullptr || *wayland == '\0'))
    {
        throw Error("--window: there is no display (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                    "use --out OUT.mp4 to write the video instead");
    }
    if (has_x11 && !x_display_reachable(x11))
    {
        throw Error(std::string("--window: cannot connect to the display DISPLAY=") + x11 +
                    " (no X server there); use --out OUT.mp4 to write the video instead");
    }
    try
    {
        cv::namedWindow(window_name, cv::WINDOW_AUTOSIZE);
    }
    catch (const cv::Exception& e)
    {
        throw Error(std::string("--window: cannot open a window (OpenCV highgui): ") + e.what());
    }
}

void print_report(const LiveReport& r)
{
    const double n = static_cast<double>(std::max<std::size_t>(r.frames, 1));
    std::fprintf(stderr,
                 "live: %zu frames (%zu tracked, %zu redetected, %zu lost) in %.2f s: %.1f frames/s%s\n",
                 r.frames, r.tracked, r.redetected, r.lost, r.seconds, r.frames_per_second(),
                 r.pipelined ? " (tracking and animation pipelined on 2 threads)" : " (one thread)");
    const auto& s = r.stages;
    const std::pair<const char*, double> parts[] = {
        {"decode", s.decode}, {"fit", s.fit},         {"encode", s.encode}, {"blend", s.blend},
        {"render", s.render}, {"compose", s.compose}, {"write", s.write},   {"show", s.show}};
    std::fprintf(stderr, "live: per frame:");
    for (const auto& [name, seconds] : parts)
    {
        if (seconds > 0)
        {
            std::fprintf(stderr, " %s %.2f ms", name, 1e3 * seconds / n);
        }
    }
    const double track_s = s.decode + s.fit + s.encode;
    const double animate_s = s.blend + s.render + s.compose + s.write + s.show;
    std::fprintf(stderr,
                 "\nlive: tracking thread %.1f ms/frame (%.0f frames/s), animation thread %.1f ms/frame "
                 "(%.0f frames/s)\n",
                 1e3 * track_s / n, track_s > 0 ? n / track_s : 0, 1e3 * animate_s / n,
                 animate_s > 0 ? n / animate_s : 0);
    // The machine may be shared: processor time says what the chain costs, whatever else runs.
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    std::fprintf(stderr,
                 "live: processor time %.1f ms/frame over all threads (%.0f%% of %u cores while it ran): "
                 "at most about %.0f frames/s if the cores were free\n",
                 1e3 * r.cpu_seconds / n, r.seconds > 0 ? 100 * r.cpu_seconds / (r.seconds * cores) : 0.0,
                 cores,
                 r.cpu_seconds > 0 ? n * std::min<double>(cores, r.pipelined ? 2 : 1) / r.cpu_seconds : 0.0);
    warn_missing_faps(r.missing_faps);
}

serve::FrameSource stream_source(track::FrameStatus status)
{
    switch (status)
    {
    case track::FrameStatus::Tracked:
        return serve::FrameSource::Tracked;
    case track::FrameStatus::Redetected:
        return serve::FrameSource::Redetected;
    default:
        return serve::FrameSource::Lost;
    }
}

// The page, the head and the live stream on http://HOST:PORT/ (app/serve_session.hpp).
std::unique_ptr<serve::StreamServer> start_stream_server(int port, const std::string& host,
                                                         const std::string& head)
{
    ServeSession session;
    session.head = head;
    session.live = true;
    auto server = std::make_unique<serve::StreamServer>(stream_server_options(session, host, port));
    print_serving(*server, host);
    return server;
}

int run(const LiveArgs& args)
{
    if (!args.window && args.out.empty() && args.serve_port < 0 && args.vmc.empty())
    {
        throw Error("give --window (show it), --out OUT.mp4 (write it), --serve PORT (stream it to browsers) "
                    "or --vmc HOST:PORT (stream it to a VMC receiver), or several");
    }
    std::shared_ptr<interop::FapVmcStream> vmc;
    if (!args.vmc.empty())
    {
        std::optional<interop::TakeCalibration> calibration;
        if (!args.vmc_calibration.empty())
        {
            calibration = interop::load_calibration(args.vmc_calibration);
        }
        vmc = std::make_shared<interop::FapVmcStream>(args.vmc, interop::ArkitRetarget::load_default(),
                                                      interop::VmcOptions{args.vmc_arkit}, calibration);
    }
    else if (args.vmc_arkit || !args.vmc_calibration.empty())
    {
        throw Error("--vmc-arkit and --vmc-calibration need --vmc HOST:PORT");
    }
    if (args.neutral != "first" && args.neutral != "mean")
    {
        throw Error("--neutral: expected 'first' or 'mean', got '" + args.neutral + "'");
    }
    LiveOptions options;
    options.model = args.model;
    options.head = args.head;
    options.input = args.input;
    if (!args.out.empty())
    {
        options.out = args.out;
    }
    if (!args.size.empty() &&
        (std::sscanf(args.size.c_str(), "%dx%d", &options.head_size.width, &options.head_size.height) != 2 ||
         options.head_size.width <= 0 || options.head_size.height <= 0))
    {
        throw Error("--size: expected WIDTHxHEIGHT, e.g. 288x288, got '" + args.size + "'");
    }
    options.supersample = args.supersample;
    options.max_frames = args.max_frames;
    options.neutral_first = args.neutral == "first";
    options.filter = !args.raw;
    options.pipelined = !args.sequential;
    if (args.window)
    {
        open_window();
        options.show = [](const cv::Mat& image)
        {
            cv::imshow(window_name, image);
            const int key = cv::waitKey(1);
            return key != 27 && key != 'q' && cv::getWindowProperty(window_name, cv::WND_PROP_VISIBLE) > 0;
        };
    }
    else
    {
        options.progress = stderr_progress();
    }
    options.realtime = args.realtime;
    std::unique_ptr<serve::StreamServer> server;
    if (args.serve_port >= 0)
    {
        server = start_stream_server(args.serve_port, args.host, args.head);
    }
    if (server || vmc)
    {
        options.on_faps = [&server, vmc](const LiveFapFrame& frame)
        {
            if (server)
            {
                server->publish(frame.faps, stream_source(frame.status), frame.capture_time_ms);
            }
            if (vmc)
            {
                vmc->send(frame.faps, frame.stream_time_s);
            }
        };
    }
    interrupted.store(false);
    options.stop = &interrupted;
    const auto previous = std::signal(SIGINT, on_interrupt); // Ctrl-C ends the run and keeps the video
    LiveReport report;
    try
    {
        report = run_live(options);
    }
    catch (...)
    {
        std::signal(SIGINT, previous);
        throw;
    }
    std::signal(SIGINT, previous);
    if (args.window)
    {
        cv::destroyAllWindows();
    }
    if (server)
    {
        server->publish_end();
        print_stream_stats(*server, "live");
    }
    print_report(report);
    if (report.missing_frames > 0)
    {
        std::fprintf(stderr, "facedrive: warning: %s: %zu frame(s) could not be decoded and were skipped\n",
                     options.input.c_str(), report.missing_frames);
    }
    if (report.input_ended_early)
    {
        std::fprintf(stderr,
                     "facedrive: warning: %s stopped delivering frames after %zu, short of the count its "
                     "container announces (truncated or corrupt?); the run ended there\n",
                     options.input.c_str(), report.frames);
    }
    if (vmc)
    {
        const interop::VmcSender& sender = vmc->sender();
        std::fprintf(stderr, "live: VMC to %s: %zu frames sent (%zu messages each), %zu dropped\n",
                     sender.destination().c_str(), sender.frames_sent(), sender.messages_per_frame(),
                     sender.frames_dropped());
    }
    if (options.out)
    {
        std::cout << "wrote " << *options.out << " (" << report.frames << " frames, "
                  << report.image_size.width << "x" << report.image_size.height << ", " << report.codec
                  << ")\n";
    }
    return 0;
}

const Registration registration{Subcommand{
    "live",
    "Track a camera or video, encode FAPs and animate a head frame by frame: side by side in a window or "
    "MP4, streamed to browsers (--serve) or to a VMC receiver (--vmc)",
    [](CLI::App& app)
    {
        auto args = std::make_shared<LiveArgs>();
        app.add_option("--model", args->model, "person-specific AAM (.aam, from train)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--head", args->head, "animatable face model (.afm.glb, from build-head)")
            ->required()
            ->check(CLI::ExistingFile);
        app.add_option("--input", args->input, "camera:N or a video file")->required();
        app.add_flag("--window", args->window, "show the result in a window (Esc or q stops)");
        app.add_option("--out", args->out, "write the side-by-side video (.mp4)");
        app.add_option("--size", args->size,
                       "head panel WIDTHxHEIGHT (default: square at the input's height)");
        app.add_option("--max-frames", args->max_frames, "stop after N frames (default: the whole input)");
        app.add_option("--supersample", args->supersample, "head anti-aliasing factor 1-4 (default 1)");
        app.add_option("--neutral", args->neutral,
                       "FAP neutral face: 'first' tracked frame (default) or the Candide-3 'mean' shape");
        app.add_flag("--raw", args->raw, "no One Euro filter on the FAP values");
        app.add_option("--serve", args->serve_port,
                       "stream the FAPs to browsers: serve the web player and the head on "
                       "http://127.0.0.1:PORT/ (0: any free port)")
            ->check(CLI::Range(0, 65535));
        app.add_option("--host", args->host, "address --serve listens on (default 127.0.0.1)");
        app.add_flag("--realtime", args->realtime,
                     "read a video file at its frame rate, as a camera delivers frames");
        app.add_flag("--sequential", args->sequential, "track and animate on one thread (for comparison)");
        app.add_option("--vmc", args->vmc,
                       "also send every frame to a VMC receiver at HOST:PORT (VSeeFace, Warudo: usually "
                       "127.0.0.1:39539): VRM 0 presets and the head bone, over OSC/UDP");
        app.add_flag("--vmc-arkit", args->vmc_arkit, "with --vmc: also the 52 ARKit shapes (perfect sync)");
        app.add_option("--vmc-calibration", args->vmc_calibration,
                       "with --vmc: FAP range calibration to apply (from track --save-arkit-calibration)");
        return std::function<int()>([args] { return run(*args); });
    },
    550}};
} // namespace
} // namespace facedrive::app
