// Counts heap allocations made while a scope is open, so tests can prove the core allocates
// nothing. malloc/calloc/realloc are wrapped at link time (-Wl,--wrap), operator new is replaced.
#pragma once

#include <cstddef>

namespace strapdown_test {

class AllocationScope {
public:
    AllocationScope();
    ~AllocationScope();
    std::size_t count() const;
};

}  // namespace strapdown_test
