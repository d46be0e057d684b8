#include "track/frame_prefetch.hpp"

#include <algorithm>

namespace facedrive::track
{

FramePrefetcher::FramePrefetcher(FrameSource& source, std::size_t max_frames, std::size_t depth)
    : source_(source), max_frames_(max_frames), ring_(std::max<std::size_t>(depth, 2))
{
    thread_ = std::thread([this] { decode_loop(); });
}

FramePrefetcher::~FramePrefetcher()
{
    stop();
}

void FramePrefetcher::decode_loop()
{
    for (;;)
    {
        std::size_t slot = 0;
        {
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [&] { return stopping_ || decoded_ - released_ < ring_.size(); });
            if (stopping_ || (max_frames_ > 0 && decoded_ >= max_frames_))
            {
                finished_ = true;
                changed_.notify_all();
                return;
            }
            slot = decoded_ % ring_.size(); // never the consumer's: decoded_ < released_ + size
        }
        bool more = false;
        try
        {
            more = source_.next(ring_[slot]);
        }
        catch (...)
        {
            std::lock_guard lock(mutex_);
            error_ = std::current_exception();
        }
        std::lock_guard lock(mutex_);
        if (!more)
        {
            finished_ = true;
            changed_.notify_all();
            return;
        }
        ++decoded_;
        changed_.notify_all();
    }
}

const Frame* FramePrefetcher::next()
{
    std::unique_lock lock(mutex_);
    if (holding_)
    {
        ++released_;
        holding_ = false;
        changed_.notify_all();
    }
    changed_.wait(lock, [&] { return decoded_ > released_ || finished_; });
    if (decoded_ > released_ && !stopping_)
    {
        holding_ = true;
        return &ring_[released_ % ring_.size()];
    }
    if (error_)
    {
        std::rethrow_exception(std::exchange(error_, nullptr));
    }
    return nullptr;
}

void FramePrefetcher::stop()
{
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        changed_.notify_all();
    }
    if (thread_.joinable())
    {
        thread_.join();
    }
}

} // namespace facedrive::track
