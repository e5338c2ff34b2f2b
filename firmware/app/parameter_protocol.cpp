#include "app/parameter_protocol.hpp"

#include <cstring>

#include "app/number_text.hpp"
#include "app/parameter_table.hpp"
#include "app/status_text.hpp"
#include "app/string_parameters.hpp"
#include "estimator_bank.hpp"  // the estimators of this build: firmware/app/estimators/<choice>/, on the include path

namespace strapdown {
namespace {
// Whether the build has radio settings (firmware/app/radio/<choice>), LNK_RADIO among them, known to
// the compiler: a build without (the AVR) leaves the check of LNK_RADIO's value out.
#define STRAPDOWN_RADIO_PARAMETER_ONE(...) 1
constexpr int kRadioParameterOnes[] = {STRAPDOWN_RADIO_PARAMETERS(STRAPDOWN_RADIO_PARAMETER_ONE, STRAPDOWN_RADIO_PARAMETER_ONE) 0};
#undef STRAPDOWN_RADIO_PARAMETER_ONE
constexpr bool kHasRadioParameters = sizeof kRadioParameterOnes > sizeof(int);
}  // namespace

// The ids lie 0, 1 and 3 after PARAM_REQUEST_READ's, and PARAM_EXT_'s so after its own: an offset
// tested, not six comparisons. A build without text parameters (the AVR) takes PARAM_EXT_* as
// any message it does not handle (handle() did nothing with them there either).
static_assert(MAVLINK_MSG_ID_PARAM_REQUEST_LIST == MAVLINK_MSG_ID_PARAM_REQUEST_READ + 1 &&
                  MAVLINK_MSG_ID_PARAM_SET == MAVLINK_MSG_ID_PARAM_REQUEST_READ + 3 &&
                  MAVLINK_MSG_ID_PARAM_EXT_REQUEST_LIST == MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ + 1 &&
                  MAVLINK_MSG_ID_PARAM_EXT_SET == MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ + 3 &&
                  MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ > MAVLINK_MSG_ID_PARAM_REQUEST_READ + 3,
              "the parameter protocols' ids: READ, LIST = READ + 1, SET = READ + 3");
bool ParameterProtocol::handles(uint32_t messageId) {
    uint32_t offset = messageId - MAVLINK_MSG_ID_PARAM_REQUEST_READ;  // below it: a huge one
    if (kHasStringParameters && messageId >= MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ)
        offset = messageId - MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ;
    return offset <= 3 && offset != 2;
}

int ParameterProtocol::handle(const ReceivedFrame& message, DeviceSettings& settings, bool wired) {
    switch (uint16_t(message.messageId)) {  // one of handles()'s: below 2^16
        case MAVLINK_MSG_ID_PARAM_REQUEST_LIST: {
            mavlink_param_request_list_t request;
            decode(message, request);
            if (outbox_.addressedToUs(request.target_system)) listIndex_ = 0;
            return -1;
        }
        case MAVLINK_MSG_ID_PARAM_REQUEST_READ: {
            mavlink_param_request_read_t request;
            decode(message, request);
            if (!outbox_.addressedToUs(request.target_system)) return -1;
            char id[17] = {};
            std::memcpy(id, request.param_id, 16);
            const int index = request.param_index >= 0 ? int(request.param_index) : findParameter(id);
            if (index >= 0 && size_t(index) < parameterCount()) sendParameter(settings, size_t(index));
            return -1;
        }
        case MAVLINK_MSG_ID_PARAM_SET:
            return handleParameterSet(message, settings);
        default:
            if (kHasStringParameters) handleStringParameter(message, settings, wired);
            return -1;
    }
}

void ParameterProtocol::continueList(const DeviceSettings& settings) {
    for (int k = 0; k < 8 && listIndex_ >= 0; ++k) {
        sendParameter(settings, size_t(listIndex_));
        if (++listIndex_ >= int(parameterCount())) listIndex_ = -1;
    }
}

void ParameterProtocol::sendParameter(const DeviceSettings& settings, size_t index) {
    sendParameter(settings, index, parameterInfo(index));
}

void ParameterProtocol::sendParameter(const DeviceSettings& settings, size_t index, const ParameterInfo& info) {
    mavlink_param_value_t value{};
    std::memcpy(value.param_id, info.name, sizeof value.param_id);  // NUL-padded in the table (kParameterNameCapacity)
    value.param_value = encodeParameter(settings, info);
    value.param_type = mavParameterType(info.type);
    value.param_count = uint16_t(parameterCount());
    value.param_index = uint16_t(index);
    outbox_.send(SD_MESSAGE(PARAM_VALUE), value);
}

void ParameterProtocol::reportUnknownParameter(const char* id) {
    StatusText text;
    unknownParameterText(text, id);
    outbox_.statusText(MAV_SEVERITY_WARNING, text);
}

int ParameterProtocol::handleParameterSet(const ReceivedFrame& message, DeviceSettings& settings) {
    mavlink_param_set_t set;
    decode(message, set);
    if (!outbox_.addressedToUs(set.target_system)) return -1;
    char id[17] = {};
    std::memcpy(id, set.param_id, 16);
    const int index = findParameter(id);
    if (index < 0) {
        reportUnknownParameter(id);
        return -1;
    }
    const ParameterInfo info = parameterInfo(size_t(index));  // one walk of the table for the set, its refusal and its answer
    const uint8_t previousEstimator = settings.estimator;
    const RadioSettings previousRadio = settings.radio;
    // In the sender's type and encoding (REAL32 from MAVProxy, INT32 bytewise from MAVSDK and QGC),
    // converted to the parameter's own before the checks (parameter_table.hpp).
    float requested = set.param_value;
    const ParameterSet result = decodeWireValue(set.param_value, set.param_type, requested)
                                    ? setParameter(settings, info, requested)
                                    : ParameterSet::WrongType;
    if (kHasRadioParameters && result == ParameterSet::Ok && readOnlyCompare(id, reinterpret_cast<const char*>(SD_TEXT("LNK_RADIO")), 16) == 0 &&
        (radioLinks_ & (1u << unsigned(requested))) == 0) {
        settings.radio = previousRadio;  // valid, but not a radio this chip has (DeviceConfig::radioLinks)
        outbox_.statusText(MAV_SEVERITY_WARNING, unsigned(requested) == unsigned(RadioLink::BluetoothSpp)
                                                     ? SD_TEXT("LNK_RADIO 2 refused: chip has no Classic Bluetooth")
                                                     : SD_TEXT("LNK_RADIO refused: this chip has no such radio"));
        sendParameter(settings, size_t(index), info);
        return -1;
    }
    if (result == ParameterSet::Ok && !EstimatorBank::supports(settings.estimator)) {
        settings.estimator = previousEstimator;  // valid, but not in this build (estimator_bank.hpp)
        outbox_.statusText(MAV_SEVERITY_WARNING, SD_TEXT("SD_ESTIMATOR refused: not in this build"));
        sendParameter(settings, size_t(index), info);
        return -1;
    }
    if (result != ParameterSet::Ok) {
        // "<name> <value> refused: <reason>", then the unchanged value, as the protocol asks.
        StatusText text;
        parameterRefusedText(text, id, requested, result, info);
        outbox_.statusText(MAV_SEVERITY_WARNING, text);
    }
    sendParameter(settings, size_t(index), info);
    return result == ParameterSet::Ok ? index : -1;
}

void ParameterProtocol::sendStringParameter(const DeviceSettings& settings, size_t index, bool ack, uint8_t result) {
    const StringParameterInfo& info = stringParameterInfo(index);
    char value[129];
    stringParameterValue(settings, index, value);
    if (ack) {
        mavlink_param_ext_ack_t message{};
        copyPadded(message.param_id, info.name, sizeof message.param_id);
        std::memcpy(message.param_value, value, sizeof message.param_value);
        message.param_type = MAV_PARAM_EXT_TYPE_CUSTOM;
        message.param_result = result;
        outbox_.send(SD_MESSAGE(PARAM_EXT_ACK), message);
    } else {
        mavlink_param_ext_value_t message{};
        copyPadded(message.param_id, info.name, sizeof message.param_id);
        std::memcpy(message.param_value, value, sizeof message.param_value);
        message.param_type = MAV_PARAM_EXT_TYPE_CUSTOM;
        message.param_count = uint16_t(stringParameterCount());
        message.param_index = uint16_t(index);
        outbox_.send(SD_MESSAGE(PARAM_EXT_VALUE), message);
    }
}

void ParameterProtocol::handleStringParameter(const ReceivedFrame& message, DeviceSettings& settings, bool wired) {
    char id[17] = {};
    if (message.messageId == MAVLINK_MSG_ID_PARAM_EXT_REQUEST_LIST) {
        mavlink_param_ext_request_list_t request;
        decode(message, request);
        if (!outbox_.addressedToUs(request.target_system)) return;
        for (size_t i = 0; i < stringParameterCount(); ++i) sendStringParameter(settings, i, false, 0);
        return;
    }
    if (message.messageId == MAVLINK_MSG_ID_PARAM_EXT_REQUEST_READ) {
        mavlink_param_ext_request_read_t request;
        decode(message, request);
        if (!outbox_.addressedToUs(request.target_system)) return;
        std::memcpy(id, request.param_id, 16);
        const int index = request.param_index >= 0 ? int(request.param_index) : findStringParameter(id);
        if (index >= 0 && size_t(index) < stringParameterCount()) sendStringParameter(settings, size_t(index), false, 0);
        return;
    }
    mavlink_param_ext_set_t set;
    decode(message, set);
    if (!outbox_.addressedToUs(set.target_system)) return;
    std::memcpy(id, set.param_id, 16);
    const int index = findStringParameter(id);
    if (index < 0) {
        reportUnknownParameter(id);
        return;
    }
    const StringSet result = setStringParameter(settings, size_t(index), set.param_value, wired);
    if (result != StringSet::Ok) {
        StatusText text;
        stringParameterRefusedText(text, id, result);
        outbox_.statusText(MAV_SEVERITY_WARNING, text);
    }
    sendStringParameter(settings, size_t(index), true, result == StringSet::Ok ? PARAM_ACK_ACCEPTED : PARAM_ACK_FAILED);
}

}  // namespace strapdown
