#include "app/status_text.hpp"

#include "app/firmware_version.hpp"
#include "app/number_text.hpp"

namespace strapdown {

namespace {
// "strapdown <major>.<minor>.<patch> ", composed by the compiler from firmware_version.hpp and kept
// with the constant data: one text appended at boot, not three numbers formatted (as formatNumber
// writes a whole number: its digits alone).
constexpr size_t decimalDigits(unsigned value) { return value < 10 ? 1 : value < 100 ? 2 : 3; }  // a uint8_t's
struct VersionPrefix {
    char text[sizeof "strapdown " - 1 + decimalDigits(kFirmwareMajor) + 1 + decimalDigits(kFirmwareMinor) + 1 +
              decimalDigits(kFirmwarePatch) + 1 + 1];  // the dots, the space, the zero
};
constexpr VersionPrefix versionPrefix() {
    VersionPrefix prefix{};
    const char head[] = "strapdown ";
    size_t at = 0;
    for (size_t i = 0; head[i] != '\0'; ++i) prefix.text[at++] = head[i];
    const unsigned parts[3] = {kFirmwareMajor, kFirmwareMinor, kFirmwarePatch};
    for (size_t i = 0; i < 3; ++i) {
        if (i > 0) prefix.text[at++] = '.';
        const size_t digits = decimalDigits(parts[i]);
        unsigned rest = parts[i];
        for (size_t k = digits; k-- > 0; rest /= 10) prefix.text[at + k] = char('0' + rest % 10);
        at += digits;
    }
    prefix.text[at] = ' ';
    return prefix;
}
constexpr VersionPrefix kVersionPrefix SD_READ_ONLY = versionPrefix();
}  // namespace

void versionText(StatusText& text, const ReadOnlyText* boardName, const ReadOnlyText* imuName) {
    text[0] = '\0';
    appendReadOnly(text, sizeof text, reinterpret_cast<const ReadOnlyText*>(kVersionPrefix.text));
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
