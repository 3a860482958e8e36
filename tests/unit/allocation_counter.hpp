#pragma once
// Replaces the global operator new and delete of the test executable that includes it with ones
// that count every allocation, so that a test can show a hot path makes none. Include it from
// exactly one source file of an executable (every tests/unit/test_*.cpp is one).
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace trajswarm::test {

inline std::atomic<long> g_allocation_count{0};

// Allocations made so far by this executable (every thread).
inline long allocation_count() {
    return g_allocation_count.load(std::memory_order_relaxed);
}

// Out of line, so that GCC does not see free() meet operator new's result
// (-Wmismatched-new-delete) once the replaced operators are inlined.
[[gnu::noinline]] inline void* counted_allocation(std::size_t size) {
    g_allocation_count.fetch_add(1, std::memory_order_relaxed);
    if (void* memory = std::malloc(size == 0 ? 1 : size)) {
        return memory;
    }
    throw std::bad_alloc();
}

[[gnu::noinline]] inline void release_allocation(void* memory) noexcept {
    std::free(memory);
}

}  // namespace trajswarm::test

// Replacement functions may not be inline: defined here once per executable.
void* operator new(std::size_t size) {
    return trajswarm::test::counted_allocation(size);
}

void operator delete(void* memory) noexcept {
    trajswarm::test::release_allocation(memory);
}

void operator delete(void* memory, std::size_t) noexcept {
    trajswarm::test::release_allocation(memory);
}
