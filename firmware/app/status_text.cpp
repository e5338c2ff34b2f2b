#include "app/status_text.hpp"

#include "app/firmware_version.hpp"
#include "app/number_text.hpp"

namespace strapdown {

void versionText(StatusText& text, const ReadOnlyText* boardName, const ReadOnlyText* imuName) {
    text[0] = '\0';
    appendReadOnly(text, sizeof text, SD_TEXT("strapdown "));
    appendNumber(text, sizeof text, float(kFirmwareMajor));
    appendReadOnly(text, sizeof text, SD_TEXT("."));
    appendNumber(text, sizeof text, float(kFirmwareMinor));
    appendReadOnly(text, sizeof text, SD_TEXT("."));
    appendNumber(text, sizeof text, float(kFirmwarePatch));
    appendReadOnly(text, sizeof text, SD_TEXT(" "));
    appendReadOnly(text, sizeof text, boardName);
    appendReadOnly(text, sizeof text, SD_TEXT(", IMU "));
    appendReadOnly(text, sizeof text, imuName);
}

void gyroBiasText(StatusText& text, const float bias[3]) {
    text[0] = '\0';
    appendReadOnly(text, sizeof text, SD_TEXT("gyro bias measured (save to keep): "));
    for (int i = 0; i < 3; ++i) {
        appendNumber(text, sizeof text, bias[i]);
        if (i < 2) appendReadOnly(text, sizeof text, SD_TEXT(" "));
    }
}

void unknownParameterText(StatusText& text, const char* id) {
    text[0] = '\0';
    appendReadOnly(text, sizeof text, SD_TEXT("unknown parameter "));
    appendText(text, sizeof text, id);
}

void parameterRefusedText(StatusText& text, const char* id, float value, ParameterSet result, const ParameterInfo& info) {
    text[0] = '\0';
    appendText(text, sizeof text, id);
    appendReadOnly(text, sizeof text, SD_TEXT(" "));
    appendNumber(text, sizeof text, value);
    switch (result) {
        case ParameterSet::WrongType: appendReadOnly(text, sizeof text, SD_TEXT(": wrong type")); break;
        case ParameterSet::NotFinite: appendReadOnly(text, sizeof text, SD_TEXT(": not a number")); break;
        case ParameterSet::NotInteger: appendReadOnly(text, sizeof text, SD_TEXT(": not an integer")); break;
        default:
            appendReadOnly(text, sizeof text, SD_TEXT(" not in "));
            appendNumber(text, sizeof text, info.minimum);
            appendReadOnly(text, sizeof text, SD_TEXT(".."));
            appendNumber(text, sizeof text, info.maximum);
            break;
    }
}

void stringParameterRefusedText(StatusText& text, const char* id, StringSet result) {
    text[0] = '\0';
    appendText(text, sizeof text, id);
    appendReadOnly(text, sizeof text, SD_TEXT(": "));
    appendText(text, sizeof text, describe(result));
}

}  // namespace strapdown
