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

// The reason chosen first and the line written once: a switch with the writing in each case was
// compiled to three copies of its start.
void parameterRefusedText(StatusText& text, const char* id, float value, ParameterSet result, const ParameterInfo& info) {
    const bool outOfRange = result != ParameterSet::WrongType && result != ParameterSet::NotFinite && result != ParameterSet::NotInteger;
    text[0] = '\0';
    appendText(text, sizeof text, id);
    appendReadOnly(text, sizeof text, SD_TEXT(" "));
    appendNumber(text, sizeof text, value);
    appendReadOnly(text, sizeof text, result == ParameterSet::WrongType    ? SD_TEXT(": wrong type")
                                      : result == ParameterSet::NotFinite  ? SD_TEXT(": not a number")
                                      : result == ParameterSet::NotInteger ? SD_TEXT(": not an integer")
                                                                           : SD_TEXT(" not in "));
    if (!outOfRange) return;
    appendNumber(text, sizeof text, info.minimum);
    appendReadOnly(text, sizeof text, SD_TEXT(".."));
    appendNumber(text, sizeof text, info.maximum);
}

void stringParameterRefusedText(StatusText& text, const char* id, StringSet result) {
    text[0] = '\0';
    appendText(text, sizeof text, id);
    appendReadOnly(text, sizeof text, SD_TEXT(": "));
    appendText(text, sizeof text, describe(result));
}

}  // namespace strapdown
