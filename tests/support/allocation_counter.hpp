// Counts the heap allocations a piece of code makes, to prove that per-frame paths allocate nothing after
// their first frame. Every allocation goes through malloc in the end (operator new, Eigen's aligned_malloc,
// OpenCV's fastMalloc via posix_memalign), so the counter replaces the C allocation functions of the test
// binary that links it and forwards them to glibc; it counts only on the thread that armed it.
// Under AddressSanitizer the sanitizer owns malloc: the counter is then unavailable and tests skip.
#pragma once

#include <cstddef>

namespace facedrive::testing
{

// True when this binary's allocations can be counted (not under a sanitizer that replaces malloc).
bool allocation_counting_available();

// Counts allocations (malloc, calloc, realloc, the aligned variants, and so operator new) made on this
// thread between construction and count(). Scopes do not nest.
class AllocationCounter
{
public:
    AllocationCounter();
    ~AllocationCounter();
    AllocationCounter(const AllocationCounter&) = delete;
    AllocationCounter& operator=(const AllocationCounter&) = delete;

    // Allocations so far, and the bytes they asked for.
    [[nodiscard]] std::size_t count() const;
    [[nodiscard]] std::size_t bytes() const;
};

} // namespace facedrive::testing

// Skips the running test when allocations cannot be counted in this build.
#define FACEDRIVE_REQUIRE_ALLOCATION_COUNTING()                                                              \
    do                                                                                                       \
    {                                                                                                        \
        if (!::facedrive::testing::allocation_counting_available())                                          \
        {                                                                                                    \
            GTEST_SKIP() << "allocation counting is unavailable under a sanitizer";                          \
        }                                                                                                    \
    } while (false)
