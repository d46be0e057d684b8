// The server over real sockets on localhost: files over HTTP (200, 206 ranges, 404, /session.json, the
// "/" redirect); WebSocket clients get the hello, then every published frame in order; a client that
// never reads does not hold up the publisher or the other clients, who still get the newest frame.
#include "core/error.hpp"
#include "serve/stream_server.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

namespace facedrive::serve
{
namespace
{
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
namespace fs = std::filesystem;

http::response<http::string_body> get(std::uint16_t port, const std::string& target,
                                      const std::string& range = "")
{
    net::io_context ioc;
    tcp::socket socket(ioc);
    socket.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    http::request<http::empty_body> request{http::verb::get, target, 11};
    request.set(http::field::host, "127.0.0.1");
    if (!range.empty())
    {
        request.set(http::field::range, range);
    }
    http::write(socket, request);
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(socket, buffer, response);
    return response;
}

class StreamServerTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        dir_ = fs::temp_directory_path() / ("facedrive_server_" + std::to_string(::getpid()));
        fs::create_directories(dir_);
        std::ofstream(dir_ / "index.html") << "<p>hello</p>";
        std::ofstream(dir_ / "data.bin") << "0123456789";
    }
    void TearDown() override { fs::remove_all(dir_); }

    StreamServerOptions options(std::size_t queue = 8) const
    {
        StreamServerOptions o;
        o.port = 0;
        o.routes.folders.push_back({"/files/", dir_});
        o.root_redirect = "/files/index.html";
        o.session_json = R"({"live":"/stream"})";
        o.client_queue_frames = queue;
        return o;
    }

    fs::path dir_;
};

TEST_F(StreamServerTest, ServesFilesRangesAndTheSession)
{
    StreamServer server(options());
    ASSERT_NE(server.port(), 0);
    auto r = get(server.port(), "/files/index.html");
    EXPECT_EQ(r.result(), http::status::ok);
    EXPECT_EQ(r.body(), "<p>hello</p>");
    EXPECT_EQ(r[http::field::content_type], "text/html; charset=utf-8");
    r = get(server.port(), "/files/data.bin", "bytes=2-4");
    EXPECT_EQ(r.result(), http::status::partial_content);
    EXPECT_EQ(r.body(), "234");
    EXPECT_EQ(r[http::field::content_range], "bytes 2-4/10");
    EXPECT_EQ(get(server.port(), "/files/data.bin", "bytes=20-").result(),
              http::status::range_not_satisfiable);
    EXPECT_EQ(get(server.port(), "/files/../x").result(), http::status::not_found);
    EXPECT_EQ(get(server.port(), "/session.json").body(), R"({"live":"/stream"})");
    r = get(server.port(), "/");
    EXPECT_EQ(r.result(), http::status::found);
    EXPECT_EQ(r[http::field::location], "/files/index.html");
}

TEST_F(StreamServerTest, RefusesAPortInUse)
{
    StreamServer first(options());
    auto o = options();
    o.port = first.port();
    o.routes = {};
    // SO_REUSEADDR allows rebinding a port in TIME_WAIT, not one with a listener.
    EXPECT_THROW(StreamServer second(o), facedrive::Error);
}

struct WsClient
{
    explicit WsClient(std::uint16_t port) : ws(ioc)
    {
        ws.next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
        ws.handshake("127.0.0.1", "/stream");
    }
    std::string read_text()
    {
        beast::flat_buffer buffer;
        ws.read(buffer);
        EXPECT_TRUE(ws.got_text());
        return beast::buffers_to_string(buffer.data());
    }
    StreamFrame read_frame()
    {
        beast::flat_buffer buffer;
        ws.read(buffer);
        EXPECT_TRUE(ws.got_binary());
        const auto data = buffer.data();
        return parse_fap_message(
            std::span<const std::uint8_t>(static_cast<const std::uint8_t*>(data.data()), data.size()));
    }
    net::io_context ioc;
    websocket::stream<tcp::socket> ws;
};

mpeg4::FapFrame frame_number(int k)
{
    mpeg4::FapFrame faps;
    faps.frame_number = k;
    faps.set(mpeg4::FapId{3}, 10.0 * k);
    return faps;
}

TEST_F(StreamServerTest, EveryClientGetsTheHelloThenEveryFrameInOrder)
{
    StreamServer server(options(64));
    WsClient a(server.port()), b(server.port());
    EXPECT_NE(a.read_text().find("\"session\":\"" + server.session() + "\""), std::string::npos);
    EXPECT_NE(b.read_text().find("\"type\":\"hello\""), std::string::npos);
    for (int k = 0; k < 40; ++k)
    {
        server.publish(frame_number(k), FrameSource::File, 1000.0 + k);
    }
    for (WsClient* client : {&a, &b})
    {
        for (int k = 0; k < 40; ++k)
        {
            const StreamFrame f = client->read_frame();
            EXPECT_EQ(f.sequence, static_cast<std::uint32_t>(k));
            EXPECT_EQ(f.faps.frame_number, k);
            EXPECT_EQ(f.faps.value(mpeg4::FapId{3}), 10.0 * k);
            EXPECT_EQ(f.capture_time_ms, 1000.0 + k);
            EXPECT_EQ(f.source, FrameSource::File);
        }
    }
    server.publish_end();
    EXPECT_EQ(a.read_text(), R"({"type":"end"})");
    EXPECT_EQ(server.stats().clients, 2u);
    EXPECT_EQ(server.stats().frames_published, 40u);
}

TEST_F(StreamServerTest, AClientThatNeverReadsHoldsUpNobody)
{
    StreamServer server(options(4));
    WsClient stalled(server.port()); // handshakes, then never reads again
    WsClient reader(server.port());
    (void)reader.read_text();
    constexpr int frames = 20000; // far more than the socket buffers hold
    for (int k = 0; k < frames; ++k)
    {
        server.publish(frame_number(k), FrameSource::Tracked, 0.0);
    }
    // The reader sees increasing sequence numbers and, in the end, the newest frame.
    std::int64_t last = -1;
    while (last != frames - 1)
    {
        const StreamFrame f = reader.read_frame();
        ASSERT_GT(static_cast<std::int64_t>(f.sequence), last);
        last = f.sequence;
    }
    EXPECT_GT(server.stats().frames_dropped, 0u); // the stalled client skipped old frames
}

} // namespace
} // namespace facedrive::serve
