// The message signing of this build: MAVLink 2 signing (app/message_signing.hpp), on every board
// with the flash and RAM for its SHA-256 (all but the ATmega328P: ../none/). The build selects
// this folder or ../none/ on its include path, so the application has no #ifdef for it.
#pragma once

#include "app/device_settings.hpp"
#include "app/message_signing.hpp"

namespace strapdown {

// MessageSigning on the device's settings (their signing fields, signing_settings.hpp here), in
// the interface ../none/device_signing.hpp has too.
class DeviceSigning : public MessageSigning {
public:
    static constexpr bool kAvailable = true;

    static bool enabled(const DeviceSettings& settings) { return settings.signingEnabled != 0; }
    void apply(const DeviceSettings& settings, uint8_t channel, uint64_t nowUs) {
        MessageSigning::apply(enabled(settings), settings.signingKey, settings.signingTimestamp, channel, nowUs);
    }
    void advance(const DeviceSettings& settings, uint64_t nowUs) { MessageSigning::advance(settings.signingTimestamp, nowUs); }
    static SigningSetup setup(const mavlink_setup_signing_t& request, bool wired, DeviceSettings& settings) {
        return MessageSigning::setup(request, wired, settings.signingEnabled, settings.signingKey, settings.signingTimestamp);
    }
    // Before a save: the timestamp reached, so that a restart does not sign with older ones.
    void keepTimestamp(DeviceSettings& settings) const {
        if (enabled(settings)) settings.signingTimestamp = timestamp();
    }
};

}  // namespace strapdown
