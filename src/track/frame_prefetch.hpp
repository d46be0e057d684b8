// Decoding ahead: a FrameSource read on its own thread into a small ring of reused Frames (a bounded
// queue), so that decoding the next frames overlaps fitting and writing this one and two cores are busy
// in `track`. Frames come out in source order, each valid until the next call; a decoder error is
// rethrown by next(). No allocation per frame once the ring's buffers are sized.
#pragma once

#include "track/frame_source.hpp"

#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace facedrive::track
{

class FramePrefetcher
{
public:
    // Starts decoding at once: at most `max_frames` frames (0: all), at most `depth` (>= 2) ahead.
    // `source` is the decoder thread's until stop(): read its counters only after stop().
    explicit FramePrefetcher(FrameSource& source, std::size_t max_frames = 0, std::size_t depth = 4);
    ~FramePrefetcher();
    FramePrefetcher(const FramePrefetcher&) = delete;
    FramePrefetcher& operator=(const FramePrefetcher&) = delete;

    // The next frame (valid until the next call or stop()), or nullptr at the end.
    [[nodiscard]] const Frame* next();
    // Stops decoding and joins the thread (also done by the destructor); next() then returns nullptr.
    void stop();

private:
    void decode_loop();

    FrameSource& source_;
    std::size_t max_frames_;
    std::vector<Frame> ring_;
    std::mutex mutex_;
    std::condition_variable changed_;
    std::size_t decoded_ = 0;  // frames put into the ring
    std::size_t released_ = 0; // frames handed back by the consumer
    bool holding_ = false;     // the consumer holds ring_[released_ % size]
    bool finished_ = false;    // the decoder ran out (end, max_frames or error)
    bool stopping_ = false;
    std::exception_ptr error_;
    std::thread thread_;
};

} // namespace facedrive::track
