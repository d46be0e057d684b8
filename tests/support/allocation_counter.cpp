// The replacement C allocation functions behind AllocationCounter (see the header): each forwards to
// glibc's own implementation (__libc_*), counting first when this thread has armed the counter.
#include "support/allocation_counter.hpp"

#include <cerrno>
#include <cstdlib>

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define FACEDRIVE_SANITIZED_MALLOC 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FACEDRIVE_SANITIZED_MALLOC 1
#endif

namespace
{
// initial-exec: the counter is read inside malloc, where a lazily allocated TLS block would recurse.
__attribute__((tls_model("initial-exec"))) thread_local bool armed = false;
__attribute__((tls_model("initial-exec"))) thread_local std::size_t allocations = 0;
__attribute__((tls_model("initial-exec"))) thread_local std::size_t allocated_bytes = 0;

inline void note(std::size_t size)
{
    if (armed)
    {
        ++allocations;
        allocated_bytes += size;
    }
}
} // namespace

#ifndef FACEDRIVE_SANITIZED_MALLOC
extern "C"
{
    void* __libc_malloc(std::size_t size);
    void* __libc_calloc(std::size_t count, std::size_t size);
    void* __libc_realloc(void* p, std::size_t size);
    void* __libc_memalign(std::size_t alignment, std::size_t size);
    void __libc_free(void* p);

    void* malloc(std::size_t size)
    {
        note(size);
        return __libc_malloc(size);
    }
    void* calloc(std::size_t count, std::size_t size)
    {
        note(count * size);
        return __libc_calloc(count, size);
    }
    void* realloc(void* p, std::size_t size)
    {
        note(size);
        return __libc_realloc(p, size);
    }
    void free(void* p)
    {
        __libc_free(p);
    }
    void* memalign(std::size_t alignment, std::size_t size)
    {
        note(size);
        return __libc_memalign(alignment, size);
    }
    void* aligned_alloc(std::size_t alignment, std::size_t size)
    {
        note(size);
        return __libc_memalign(alignment, size);
    }
    int posix_memalign(void** out, std::size_t alignment, std::size_t size)
    {
        if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0)
        {
            return EINVAL;
        }
        note(size);
        void* p = __libc_memalign(alignment, size);
        if (p == nullptr && size != 0)
        {
            return ENOMEM;
        }
        *out = p;
        return 0;
    }
}
#endif

namespace facedrive::testing
{

bool allocation_counting_available()
{
#ifdef FACEDRIVE_SANITIZED_MALLOC
    return false;
#else
    return true;
#endif
}

AllocationCounter::AllocationCounter()
{
    allocations = 0;
    allocated_bytes = 0;
    armed = true;
}

AllocationCounter::~AllocationCounter()
{
    armed = false;
}

std::size_t AllocationCounter::count() const
{
    return allocations;
}

std::size_t AllocationCounter::bytes() const
{
    return allocated_bytes;
}

} // namespace facedrive::testing
