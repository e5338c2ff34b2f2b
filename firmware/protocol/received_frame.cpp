#include "protocol/received_frame.hpp"

#include <cstring>

namespace strapdown {

void decodePayload(const ReceivedFrame& frame, void* out, size_t size) {
    std::memset(out, 0, size);
    std::memcpy(out, frame.payload, frame.length < size ? frame.length : size);
}

}  // namespace strapdown
