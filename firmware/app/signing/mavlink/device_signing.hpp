// The message signing of this build: MAVLink 2 signing (app/message_signing.hpp), on every board
// with the flash and RAM for its SHA-256 (all but the ATmega328P: ../none/). The build selects
// this folder or ../none/ on its include path, so the application has no #ifdef for it.
#pragma once

#include "app/message_signing.hpp"

namespace strapdown {

class DeviceSigning : public MessageSigning {
public:
    static constexpr bool kAvailable = true;
};

}  // namespace strapdown
