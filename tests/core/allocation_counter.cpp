#include "allocation_counter.hpp"

#include <cstdlib>
#include <new>

namespace {
thread_local int g_depth = 0;
thread_local std::size_t g_count = 0;
void note() {
    if (g_depth > 0) ++g_count;
}
}  // namespace

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __wrap_malloc(std::size_t n) {
    note();
    return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
    note();
    return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t n) {
    note();
    return __real_realloc(p, n);
}
}

void* operator new(std::size_t n) {
    note();
    void* p = __real_malloc(n == 0 ? 1 : n);
    if (p == nullptr) std::abort();
    return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace strapdown_test {
AllocationScope::AllocationScope() {
    g_count = 0;
    ++g_depth;
}
AllocationScope::~AllocationScope() { --g_depth; }
std::size_t AllocationScope::count() const { return g_count; }
}  // namespace strapdown_test
