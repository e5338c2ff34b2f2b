// Where the estimator core's constant images live, and how it copies them out: here, on every
// board with one address space (and natively, for the tests and the Python binding), in ordinary
// read-only memory, copied as it is. The AVR keeps them in flash instead (../flash/), where avr-gcc
// would otherwise copy each into its 2-8 KB of RAM at boot. The build selects one of the two
// folders on its include path, so the core reads both the same way without an #ifdef.
#pragma once

#include <cstddef>
#include <cstring>

// On the definition of a constant image: where it is kept (nothing to say here).
#define SD_CORE_READ_ONLY

namespace strapdown {

// Copies `size` bytes of a constant image (defined SD_CORE_READ_ONLY).
inline void coreReadOnlyCopy(void* to, const void* from, size_t size) { std::memcpy(to, from, size); }

}  // namespace strapdown
