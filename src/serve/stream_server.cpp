#include "serve/stream_server.hpp"

#include "core/error.hpp"

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <fstream>
#include <mutex>
#include <random>
#include <sys/eventfd.h>
#include <thread>
#include <unistd.h>

namespace facedrive::serve
{
namespace
{
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr auto http_idle_timeout = std::chrono::seconds(30);
constexpr std::size_t request_body_limit = 64 * 1024;
constexpr std::size_t client_message_limit = 4096;  // clients send nothing but control frames
constexpr int client_send_buffer_bytes = 16 * 1024; // backpressure reaches the queue within seconds
constexpr const char* server_name = "facedrive";

// The last N messages, by sequence number (guarded by Shared::mutex).
class MessageRing
{
public:
    explicit MessageRing(std::size_t capacity) : slots_(std::max<std::size_t>(capacity, 1))
    {
        for (auto& slot : slots_)
        {
            slot.bytes.reserve(fap_message_max_bytes);
        }
    }
    // The slot for the next message (overwriting the oldest); commit with commit().
    std::vector<std::uint8_t>& next_slot(bool text)
    {
        auto& slot = slots_[next_ % slots_.size()];
        slot.text = text;
        return slot.bytes;
    }
    void commit() { ++next_; }
    [[nodiscard]] std::uint64_t next() const { return next_; }
    [[nodiscard]] std::uint64_t oldest() const { return next_ > slots_.size() ? next_ - slots_.size() : 0; }
    // Copies message `sequence` (oldest() <= sequence < next()) into `out`; returns whether it is text.
    bool copy(std::uint64_t sequence, std::vector<std::uint8_t>& out) const
    {
        const auto& slot = slots_[sequence % slots_.size()];
        out.assign(slot.bytes.begin(), slot.bytes.end());
        return slot.text;
    }

private:
    struct Slot
    {
        std::vector<std::uint8_t> bytes;
        bool text = false;
    };
    std::vector<Slot> slots_;
    std::uint64_t next_ = 0;
};

class WsSession;

// What the server and its sessions share; sessions keep it alive, so their order of destruction with
// the server does not matter.
struct Shared
{
    explicit Shared(StreamServerOptions o) : options(std::move(o)), ring(options.client_queue_frames) {}

    StreamServerOptions options;
    std::mutex mutex; // guards ring and frame_sequence
    MessageRing ring;
    std::uint32_t frame_sequence = 0;
    std::vector<std::weak_ptr<WsSession>> sessions; // I/O thread only
    std::atomic<std::size_t> clients{0};
    std::atomic<std::uint64_t> frames_published{0}, messages_sent{0}, bytes_sent{0}, frames_dropped{0};
};

class WsSession : public std::enable_shared_from_this<WsSession>
{
public:
    WsSession(tcp::socket socket, std::shared_ptr<Shared> shared)
        : ws_(std::move(socket)), shared_(std::move(shared))
    {
        out_.reserve(fap_message_max_bytes);
    }
    ~WsSession()
    {
        if (open_)
        {
            --shared_->clients;
        }
    }

    void start(http::request<http::string_body> request)
    {
        beast::get_lowest_layer(ws_).expires_never();
        ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
        ws_.set_option(websocket::stream_base::decorator(
            [](websocket::response_type& response) { response.set(http::field::server, server_name); }));
        ws_.read_message_max(client_message_limit);
        boost::system::error_code ignored;
        beast::get_lowest_layer(ws_).socket().set_option(
            net::socket_base::send_buffer_size(client_send_buffer_bytes), ignored);
        beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ignored);
        ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
    }

    // Sends the next queued message unless one is on its way (I/O thread).
    void pump()
    {
        if (!open_ || writing_)
        {
            return;
        }
        bool text = false;
        {
            std::lock_guard lock(shared_->mutex);
            const auto& ring = shared_->ring;
            if (next_ < ring.oldest())
            {
                shared_->frames_dropped += ring.oldest() - next_;
                next_ = ring.oldest();
            }
            if (next_ >= ring.next())
            {
                return;
            }
            text = ring.copy(next_++, out_);
        }
        write(text);
    }

private:
    void on_accept(beast::error_code ec)
    {
        if (ec)
        {
            return;
        }
        open_ = true;
        ++shared_->clients;
        shared_->sessions.push_back(weak_from_this());
        StreamHello hello = shared_->options.hello;
        {
            std::lock_guard lock(shared_->mutex);
            next_ = shared_->ring.next(); // a new client starts with the next frame
            hello.next_sequence = shared_->frame_sequence;
        }
        const std::string json = hello_message_json(hello);
        out_.assign(json.begin(), json.end());
        write(true);
        read();
    }

    void write(bool text)
    {
        writing_ = true;
        ws_.text(text);
        ws_.async_write(net::buffer(out_),
                        [self = shared_from_this()](beast::error_code ec, std::size_t bytes)
                        { self->on_write(ec, bytes); });
    }

    void on_write(beast::error_code ec, std::size_t bytes)
    {
        writing_ = false;
        if (ec)
        {
            close();
            return;
        }
        ++shared_->messages_sent;
        shared_->bytes_sent += bytes;
        pump();
    }

    // Reads (and ignores) what the client sends, so that pings, pongs and the close handshake work.
    void read()
    {
        ws_.async_read(in_,
                       [self = shared_from_this()](beast::error_code ec, std::size_t bytes)
                       {
                           if (ec)
                           {
                               self->close();
                               return;
                           }
                           self->in_.consume(bytes);
                           self->read();
                       });
    }

    void close()
    {
        if (open_)
        {
            open_ = false;
            --shared_->clients;
        }
    }

    websocket::stream<beast::tcp_stream> ws_;
    std::shared_ptr<Shared> shared_;
    beast::flat_buffer in_;
    std::vector<std::uint8_t> out_;
    std::uint64_t next_ = 0;
    bool open_ = false, writing_ = false;
};

std::string_view to_std(beast::string_view text)
{
    return {text.data(), text.size()};
}

std::string_view request_path(beast::string_view target)
{
    const std::string_view t = to_std(target);
    return t.substr(0, t.find_first_of("?#"));
}

class HttpSession : public std::enable_shared_from_this<HttpSession>
{
public:
    HttpSession(tcp::socket socket, std::shared_ptr<Shared> shared)
        : stream_(std::move(socket)), shared_(std::move(shared))
    {
    }

    void read()
    {
        parser_.emplace();
        parser_->body_limit(request_body_limit);
        stream_.expires_after(http_idle_timeout);
        http::async_read(stream_, buffer_, *parser_,
                         [self = shared_from_this()](beast::error_code ec, std::size_t)
                         { self->on_read(ec); });
    }

private:
    void on_read(beast::error_code ec)
    {
        if (ec)
        {
            beast::error_code ignored;
            stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
            return;
        }
        http::request<http::string_body> request = parser_->release();
        if (websocket::is_upgrade(request))
        {
            if (request_path(request.target()) != "/stream")
            {
                return send(
                    text_response(request, http::status::not_found, "no WebSocket here; use /stream\n"));
            }
            if (shared_->clients.load() >= shared_->options.max_clients)
            {
                return send(text_response(request, http::status::service_unavailable, "too many clients\n"));
            }
            std::make_shared<WsSession>(stream_.release_socket(), shared_)->start(std::move(request));
            return;
        }
        answer(request);
    }

    void answer(const http::request<http::string_body>& request)
    {
        if (request.method() != http::verb::get && request.method() != http::verb::head)
        {
            return send(text_response(request, http::status::method_not_allowed, "GET or HEAD only\n"));
        }
        const std::string_view path = request_path(request.target());
        const auto& options = shared_->options;
        if (path == "/session.json" && !options.session_json.empty())
        {
            return send(string_response(request, http::status::ok, options.session_json, "application/json"));
        }
        const auto file = resolve_target(options.routes, to_std(request.target()));
        if (!file)
        {
            if (path == "/" && !options.root_redirect.empty())
            {
                auto response =
                    text_response(request, http::status::found, "see " + options.root_redirect + "\n");
                response.set(http::field::location, options.root_redirect);
                return send(std::move(response));
            }
            return send(
                text_response(request, http::status::not_found, "not found: " + std::string(path) + "\n"));
        }
        serve_file(request, *file);
    }

    void serve_file(const http::request<http::string_body>& request, const std::filesystem::path& file)
    {
        beast::error_code ec;
        http::file_body::value_type body;
        body.open(file.c_str(), beast::file_mode::scan, ec);
        if (ec)
        {
            return send(text_response(request, http::status::not_found,
                                      "cannot open " + file.filename().string() + "\n"));
        }
        const std::uint64_t size = body.size();
        const std::string_view range_header = to_std(request[http::field::range]);
        if (!range_header.empty())
        {
            const auto range = parse_byte_range(range_header, size);
            if (!range)
            {
                auto response = text_response(request, http::status::range_not_satisfiable, "bad range\n");
                response.set(http::field::content_range, "bytes */" + std::to_string(size));
                return send(std::move(response));
            }
            std::string bytes(range->last - range->first + 1, '\0');
            std::ifstream in(file, std::ios::binary);
            in.seekg(static_cast<std::streamoff>(range->first));
            in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
            auto response =
                string_response(request, http::status::partial_content, std::move(bytes), content_type(file));
            response.set(http::field::content_range, "bytes " + std::to_string(range->first) + "-" +
                                                         std::to_string(range->last) + "/" +
                                                         std::to_string(size));
            return send(std::move(response));
        }
        http::response<http::file_body> response{http::status::ok, request.version()};
        decorate(response, content_type(file), request.keep_alive());
        if (request.method() == http::verb::head)
        {
            http::response<http::empty_body> head{http::status::ok, request.version()};
            decorate(head, content_type(file), request.keep_alive());
            head.content_length(size);
            return send(std::move(head));
        }
        response.body() = std::move(body);
        response.prepare_payload();
        send(std::move(response));
    }

    template <typename Response>
    static void decorate(Response& response, std::string_view type, bool keep_alive)
    {
        response.set(http::field::server, server_name);
        response.set(http::field::content_type, beast::string_view(type.data(), type.size()));
        response.set(http::field::cache_control, "no-cache");
        response.set(http::field::accept_ranges, "bytes");
        response.keep_alive(keep_alive);
    }

    static http::response<http::string_body> string_response(const http::request<http::string_body>& request,
                                                             http::status status, std::string body,
                                                             std::string_view type)
    {
        http::response<http::string_body> response{status, request.version()};
        decorate(response, type, request.keep_alive());
        const bool head = request.method() == http::verb::head;
        response.body() = head ? std::string() : std::move(body);
        response.prepare_payload();
        return response;
    }

    static http::response<http::string_body> text_response(const http::request<http::string_body>& request,
                                                           http::status status, std::string body)
    {
        return string_response(request, status, std::move(body), "text/plain; charset=utf-8");
    }

    template <typename Body>
    void send(http::response<Body>&& response)
    {
        auto held = std::make_shared<http::response<Body>>(std::move(response));
        response_ = held;
        http::async_write(
            stream_, *held,
            [self = shared_from_this(), close = held->need_eof()](beast::error_code ec, std::size_t)
            {
                self->response_.reset();
                if (ec || close)
                {
                    beast::error_code ignored;
                    self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                    return;
                }
                self->read();
            });
    }

    beast::tcp_stream stream_;
    std::shared_ptr<Shared> shared_;
    beast::flat_buffer buffer_;
    std::optional<http::request_parser<http::string_body>> parser_;
    std::shared_ptr<void> response_;
};

std::string random_session_id()
{
    std::random_device device;
    std::uniform_int_distribution<std::uint32_t> digits;
    char text[17];
    std::snprintf(text, sizeof text, "%08x%08x", digits(device), digits(device));
    return text;
}

} // namespace

struct StreamServer::Impl
{
    explicit Impl(StreamServerOptions options)
        : shared(std::make_shared<Shared>(std::move(options))), acceptor(ioc), wake(ioc)
    {
    }

    void accept()
    {
        acceptor.async_accept(ioc,
                              [this](beast::error_code ec, tcp::socket socket)
                              {
                                  if (!ec)
                                  {
                                      std::make_shared<HttpSession>(std::move(socket), shared)->read();
                                  }
                                  if (acceptor.is_open())
                                  {
                                      accept();
                                  }
                              });
    }

    // The eventfd says "new messages": every client gets a chance to send.
    void wait_for_wake()
    {
        wake.async_read_some(net::buffer(&wake_count, sizeof wake_count),
                             [this](beast::error_code ec, std::size_t)
                             {
                                 if (ec)
                                 {
                                     return;
                                 }
                                 auto& sessions = shared->sessions;
                                 std::erase_if(sessions, [](const auto& s) { return s.expired(); });
                                 for (const auto& weak : sessions)
                                 {
                                     if (auto session = weak.lock())
                                     {
                                         session->pump();
                                     }
                                 }
                                 wait_for_wake();
                             });
    }

    void notify()
    {
        const std::uint64_t one = 1;
        [[maybe_unused]] const auto written = ::write(wake_fd, &one, sizeof one);
    }

    std::shared_ptr<Shared> shared;
    net::io_context ioc{1};
    tcp::acceptor acceptor;
    net::posix::stream_descriptor wake;
    int wake_fd = -1;
    std::uint64_t wake_count = 0;
    std::uint16_t port = 0;
    std::thread thread;
};

StreamServer::StreamServer(StreamServerOptions options)
{
    if (options.hello.session.empty())
    {
        options.hello.session = random_session_id();
    }
    const std::string where = options.host + ":" + std::to_string(options.port);
    impl_ = std::make_unique<Impl>(std::move(options));
    auto& impl = *impl_;
    beast::error_code ec;
    const std::string host =
        impl.shared->options.host == "localhost" ? "127.0.0.1" : impl.shared->options.host;
    const auto address = net::ip::make_address(host, ec);
    if (ec)
    {
        throw Error("serve: '" + impl.shared->options.host + "' is not an IP address to listen on");
    }
    const tcp::endpoint endpoint(address, impl.shared->options.port);
    impl.acceptor.open(endpoint.protocol(), ec);
    if (!ec)
    {
        impl.acceptor.set_option(net::socket_base::reuse_address(true), ec);
        impl.acceptor.bind(endpoint, ec);
    }
    if (!ec)
    {
        impl.acceptor.listen(net::socket_base::max_listen_connections, ec);
    }
    if (ec)
    {
        throw Error("serve: cannot listen on " + where + ": " + ec.message());
    }
    impl.port = impl.acceptor.local_endpoint().port();
    impl.wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (impl.wake_fd < 0)
    {
        throw Error("serve: cannot create an eventfd");
    }
    impl.wake.assign(impl.wake_fd);
    impl.accept();
    impl.wait_for_wake();
    impl.thread = std::thread([&impl] { impl.ioc.run(); });
}

StreamServer::~StreamServer()
{
    impl_->ioc.stop();
    impl_->thread.join();
}

std::uint16_t StreamServer::port() const noexcept
{
    return impl_->port;
}

const std::string& StreamServer::session() const noexcept
{
    return impl_->shared->options.hello.session;
}

void StreamServer::publish(const mpeg4::FapFrame& faps, FrameSource source, double capture_time_ms)
{
    auto& shared = *impl_->shared;
    {
        std::lock_guard lock(shared.mutex);
        StreamFrame frame;
        frame.sequence = shared.frame_sequence++;
        frame.capture_time_ms = capture_time_ms;
        frame.source = source;
        frame.faps = faps;
        encode_fap_message(frame, shared.ring.next_slot(false));
        shared.ring.commit();
    }
    ++shared.frames_published;
    impl_->notify();
}

void StreamServer::publish_end()
{
    auto& shared = *impl_->shared;
    {
        std::lock_guard lock(shared.mutex);
        const std::string json = end_message_json();
        auto& slot = shared.ring.next_slot(true);
        slot.assign(json.begin(), json.end());
        shared.ring.commit();
    }
    impl_->notify();
}

StreamServerStats StreamServer::stats() const
{
    const auto& shared = *impl_->shared;
    return {shared.clients.load(), shared.frames_published.load(), shared.messages_sent.load(),
            shared.bytes_sent.load(), shared.frames_dropped.load()};
}

double unix_time_ms()
{
    return std::chrono::duration<double, std::milli>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

} // namespace facedrive::serve
