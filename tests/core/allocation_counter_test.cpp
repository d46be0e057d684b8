// The test-support allocation counter must see every route to the heap, or "allocates nothing" proves
// nothing.
#include "support/allocation_counter.hpp"

#include <cstdlib>
#include <gtest/gtest.h>
#include <memory>
#include <thread>
#include <vector>

using facedrive::testing::AllocationCounter;

namespace
{
// Keeps the optimiser from eliding an allocation whose memory is never read.
void escape(void* p)
{
    asm volatile("" : : "g"(p) : "memory");
}
} // namespace

TEST(AllocationCounter, SeesNewMallocAndAlignedAllocations)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    AllocationCounter counter;
    auto boxed = std::make_unique<int>(7);
    std::vector<double> values(100);
    void* raw = std::malloc(16);
    void* aligned = nullptr;
    ASSERT_EQ(posix_memalign(&aligned, 64, 256), 0);
    escape(boxed.get());
    escape(values.data());
    escape(raw);
    escape(aligned);
    const std::size_t seen = counter.count();
    std::free(raw);
    std::free(aligned);
    EXPECT_EQ(seen, 4u);
    EXPECT_GE(counter.bytes(), sizeof(int) + 100 * sizeof(double) + 16 + 256);
}

TEST(AllocationCounter, CountsNothingWithoutAllocationsOrOnOtherThreads)
{
    FACEDRIVE_REQUIRE_ALLOCATION_COUNTING();
    std::vector<int> reserved;
    reserved.reserve(8);
    {
        AllocationCounter counter;
        for (int i = 0; i < 8; ++i)
        {
            reserved.push_back(i);
        }
        EXPECT_EQ(counter.count(), 0u);
    }
    AllocationCounter counter;
    const std::size_t before = counter.count();
    std::thread(
        []
        {
            auto other = std::make_unique<std::vector<int>>(1000);
            escape(other->data());
        })
        .join();
    // Starting the thread allocates its state here; the worker's own allocations are not counted.
    EXPECT_LE(counter.count() - before, 2u);
}
