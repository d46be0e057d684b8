// Test helper: a real OSC receiver, oscdump from liblo-tools, listening on a free UDP port and writing what
// it receives to a file, plus a parser that checks the per-frame VMC message sequence in its output.
#pragma once

#include <array>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <lo/lo.h>
#include <netinet/in.h>
#include <sstream>
#include <string>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace facedrive::test_util
{

class OscDump
{
public:
    OscDump() = default;
    OscDump(const OscDump&) = delete;
    OscDump& operator=(const OscDump&) = delete;
    ~OscDump() { stop(); }

    // Starts oscdump and waits (up to 10 s) until a probe message comes through. False if it never does.
    bool start()
    {
        port_ = free_udp_port();
        file_ = std::filesystem::temp_directory_path() /
                ("facedrive_oscdump_" + std::to_string(::getpid()) + "_" + std::to_string(port_) + ".txt");
        pid_ = ::fork();
        if (pid_ == 0)
        {
            const std::string port = std::to_string(port_);
            if (std::freopen(file_.c_str(), "w", stdout) == nullptr)
            {
                ::_exit(127);
            }
            ::execlp("oscdump", "oscdump", "-L", port.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
        lo_address probe = lo_address_new("127.0.0.1", std::to_string(port_).c_str());
        bool seen = false;
        for (int i = 0; i < 200 && !seen; ++i)
        {
            lo_send(probe, "/facedrive/probe", "");
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            seen = !lines_with("/facedrive/probe").empty();
        }
        lo_address_free(probe);
        return seen;
    }

    void stop()
    {
        if (pid_ > 0)
        {
            ::kill(pid_, SIGTERM);
            ::waitpid(pid_, nullptr, 0);
            pid_ = -1;
            std::filesystem::remove(file_);
        }
    }

    [[nodiscard]] int port() const { return port_; }

    // The received lines (without the probes) once `count` lines with `address` have arrived, or after
    // 20 s, whichever comes first.
    std::vector<std::string> wait_for(const std::string& address, std::size_t count)
    {
        for (int i = 0;
             i < 400 && lines_with(address + " ").size() + lines_with(address + "\n").size() < count; ++i)
        {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        std::vector<std::string> out;
        for (const auto& l : lines())
        {
            if (l.find("/facedrive/probe") == std::string::npos)
            {
                out.push_back(l);
            }
        }
        return out;
    }

private:
    static int free_udp_port()
    {
        const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
        socklen_t n = sizeof a;
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
        ::close(fd);
        return ntohs(a.sin_port);
    }

    std::vector<std::string> lines() const
    {
        std::ifstream in(file_);
        std::vector<std::string> out;
        for (std::string l; std::getline(in, l);)
        {
            out.push_back(l + "\n");
        }
        return out;
    }

    std::vector<std::string> lines_with(const std::string& s) const
    {
        std::vector<std::string> out;
        for (const auto& l : lines())
        {
            if (l.find(s) != std::string::npos)
            {
                out.push_back(l);
            }
        }
        return out;
    }

    int port_ = 0;
    pid_t pid_ = -1;
    std::filesystem::path file_;
};

// One frame as received: "" error when the messages came in the VMC order with the right types.
struct VmcFrame
{
    std::string error;
    double time_s = 0;
    std::array<double, 4> head_quaternion{};
    std::vector<std::string> blend_names;
    std::vector<double> blend_values;
};

inline std::string joined(const std::vector<std::string>& lines)
{
    std::string s;
    for (const auto& l : lines)
    {
        s += l;
    }
    return s;
}

// oscdump lines "TIMETAG ADDRESS TYPES ARGS..." -> frames: OK (i) T (f) Root/Pos (sfffffff) Bone/Pos
// (sfffffff, "Head") Blend/Val (sf)... Blend/Apply ().
inline std::vector<VmcFrame> parse_vmc_frames(const std::vector<std::string>& lines)
{
    std::vector<VmcFrame> frames;
    enum class Expect
    {
        Ok,
        Time,
        Root,
        Bone,
        Blend
    } expect = Expect::Ok;
    for (const auto& line : lines)
    {
        std::istringstream in(line);
        std::string tag, address, types;
        in >> tag >> address;
        if (address != "/VMC/Ext/Blend/Apply")
        {
            in >> types;
        }
        std::vector<std::string> args;
        for (std::string a; in >> a;)
        {
            args.push_back(a);
        }
        auto fail = [&](const std::string& what)
        {
            if (!frames.empty() && frames.back().error.empty())
            {
                frames.back().error = what + " in: " + line;
            }
        };
        auto unquote = [](const std::string& s) { return s.size() >= 2 ? s.substr(1, s.size() - 2) : s; };
        switch (expect)
        {
        case Expect::Ok:
            frames.emplace_back();
            if (address != "/VMC/Ext/OK" || types != "i" || args.size() != 1)
            {
                fail("expected /VMC/Ext/OK i");
            }
            expect = Expect::Time;
            break;
        case Expect::Time:
            if (address != "/VMC/Ext/T" || types != "f" || args.size() != 1)
            {
                fail("expected /VMC/Ext/T f");
            }
            else
            {
                frames.back().time_s = std::stod(args[0]);
            }
            expect = Expect::Root;
            break;
        case Expect::Root:
            if (address != "/VMC/Ext/Root/Pos" || types != "sfffffff" || args.size() != 8)
            {
                fail("expected /VMC/Ext/Root/Pos sfffffff");
            }
            expect = Expect::Bone;
            break;
        case Expect::Bone:
            if (address != "/VMC/Ext/Bone/Pos" || types != "sfffffff" || args.size() != 8 ||
                unquote(args[0]) != "Head")
            {
                fail("expected /VMC/Ext/Bone/Pos sfffffff \"Head\"");
            }
            else
            {
                for (std::size_t i = 0; i < 4; ++i)
                {
                    frames.back().head_quaternion[i] = std::stod(args[4 + i]);
                }
            }
            expect = Expect::Blend;
            break;
        case Expect::Blend:
            if (address == "/VMC/Ext/Blend/Apply")
            {
                expect = Expect::Ok;
            }
            else if (address != "/VMC/Ext/Blend/Val" || types != "sf" || args.size() != 2)
            {
                fail("expected /VMC/Ext/Blend/Val sf or /VMC/Ext/Blend/Apply");
            }
            else
            {
                frames.back().blend_names.push_back(unquote(args[0]));
                frames.back().blend_values.push_back(std::stod(args[1]));
            }
            break;
        }
    }
    if (expect != Expect::Ok && !frames.empty() && frames.back().error.empty())
    {
        frames.back().error = "the last frame has no /VMC/Ext/Blend/Apply";
    }
    return frames;
}

} // namespace facedrive::test_util
