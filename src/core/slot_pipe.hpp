// A fixed pool of N slots handed between a producer thread and a consumer thread (a two-stage pipeline,
// e.g. tracking beside rendering, or rendering beside video encoding): the producer fills free slots and
// pushes them ready, the consumer takes them in order and gives them back, so nothing is allocated per item
// once the slots' buffers have their sizes. All members are thread-safe.
#pragma once

#include <array>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>

namespace facedrive
{

template <class Slot, std::size_t N = 3>
class SlotPipe
{
public:
    SlotPipe()
    {
        for (std::size_t i = 0; i < N; ++i)
        {
            free_[i] = &slots_[i];
        }
    }
    SlotPipe(const SlotPipe&) = delete;
    SlotPipe& operator=(const SlotPipe&) = delete;

    // Producer: a free slot to fill (waits for one); nullptr once the pipe was closed.
    Slot* take_free()
    {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return closed_ || free_count_ > 0; });
        return closed_ ? nullptr : free_[--free_count_];
    }
    // Producer: the slot is filled.
    void push_ready(Slot* slot)
    {
        {
            std::lock_guard lock(mutex_);
            ready_[(ready_first_ + ready_count_++) % N] = slot;
        }
        changed_.notify_all();
    }
    // Consumer: the oldest ready slot (waits for one); nullptr when the producer has ended and everything
    // was consumed, or the pipe was closed.
    Slot* take_ready()
    {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return closed_ || ended_ || ready_count_ > 0; });
        if (closed_ || ready_count_ == 0)
        {
            return nullptr;
        }
        Slot* slot = ready_[ready_first_];
        ready_first_ = (ready_first_ + 1) % N;
        --ready_count_;
        return slot;
    }
    // Consumer: done with the slot.
    void give_back(Slot* slot)
    {
        {
            std::lock_guard lock(mutex_);
            free_[free_count_++] = slot;
        }
        changed_.notify_all();
    }
    // Producer: no more slots will be pushed.
    void end()
    {
        {
            std::lock_guard lock(mutex_);
            ended_ = true;
        }
        changed_.notify_all();
    }
    // Either side: stop now (the other side's waits return nullptr).
    void close()
    {
        {
            std::lock_guard lock(mutex_);
            closed_ = true;
        }
        changed_.notify_all();
    }

private:
    std::array<Slot, N> slots_;
    std::array<Slot*, N> free_{};
    std::array<Slot*, N> ready_{};
    std::size_t free_count_ = N, ready_first_ = 0, ready_count_ = 0;
    bool ended_ = false, closed_ = false;
    std::mutex mutex_;
    std::condition_variable changed_;
};

// Runs `beside` on a second thread while `here` runs on this one, the two joined by `pipe`. An exception
// on either side closes the pipe (the other side's waits then return nullptr); both threads are joined
// before anything propagates, this thread's exception first, else the other thread's.
template <class Pipe, class Beside, class Here>
void run_beside(Pipe& pipe, Beside&& beside, Here&& here)
{
    std::exception_ptr failure;
    std::thread other(
        [&]
        {
            try
            {
                beside();
            }
            catch (...)
            {
                failure = std::current_exception();
                pipe.close();
            }
        });
    try
    {
        here();
    }
    catch (...)
    {
        pipe.close();
        other.join();
        throw;
    }
    other.join();
    if (failure)
    {
        std::rethrow_exception(failure);
    }
}

} // namespace facedrive
