// The MAVLink parameter protocols over the device's settings: PARAM_REQUEST_LIST / _READ /
// PARAM_SET → PARAM_VALUE for the numbers (parameter_table.hpp), and PARAM_EXT_REQUEST_LIST /
// _READ / PARAM_EXT_SET → PARAM_EXT_VALUE / PARAM_EXT_ACK for the strings (string_parameters.hpp).
// A refused set says why in a STATUSTEXT and answers with the unchanged value, as the protocol asks.
// Numbers travel as parameter_table.hpp says: REAL32, or INT32 bytewise; a set of any numeric type
// is converted to the parameter's own.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_settings.hpp"
#include "app/outbox.hpp"
#include "app/parameter_table.hpp"
#include "protocol/mavlink.hpp"
#include "protocol/received_frame.hpp"

namespace strapdown {

class ParameterProtocol {
public:
    // `radioLinks`: the links LNK_RADIO may choose on this board (DeviceConfig::radioLinks).
    explicit ParameterProtocol(Outbox& outbox, uint8_t radioLinks = kAllRadioLinks)
        : outbox_(outbox), radioLinks_(radioLinks) {}

    // Whether `message` belongs to the parameter protocols.
    static bool handles(uint32_t messageId);
    // Answers `message`; `wired`: it came over USB serial (secrets may be set). Returns the index of
    // the number a PARAM_SET changed (the caller applies the settings), else −1.
    int handle(const ReceivedFrame& message, DeviceSettings& settings, bool wired);
    // A PARAM_REQUEST_LIST is answered a few parameters per pass, so the streams keep their rate.
    void continueList(const DeviceSettings& settings);
    void sendParameter(const DeviceSettings& settings, size_t index);

private:
    int handleParameterSet(const ReceivedFrame& message, DeviceSettings& settings);
    void sendParameter(const DeviceSettings& settings, size_t index, const ParameterInfo& info);  // info: parameterInfo(index)
    void handleStringParameter(const ReceivedFrame& message, DeviceSettings& settings, bool wired);
    void sendStringParameter(const DeviceSettings& settings, size_t index, bool ack, uint8_t result);
    void reportUnknownParameter(const char* id);

    Outbox& outbox_;
    uint8_t radioLinks_;
    int listIndex_ = -1;  // next parameter of a PARAM_REQUEST_LIST answer, −1 when none
};

}  // namespace strapdown
