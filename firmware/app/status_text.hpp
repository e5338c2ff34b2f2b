// The STATUSTEXT lines the application composes from values. A frame carries 50 characters; a
// longer line goes in chunks (outbox.hpp), so a line may hold up to 79 here (80 with the zero: the
// longest, a refused parameter with its range, needs about 60). Fixed lines are written where they
// are sent.
#pragma once

#include <cstddef>

#include "app/parameter_table.hpp"
#include "app/string_parameters.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

namespace strapdown {

constexpr size_t kStatusTextCapacity = 80;
using StatusText = char[kStatusTextCapacity];

// "strapdown 1.2.3 <board>, IMU <imu>"
void versionText(StatusText& text, const ReadOnlyText* boardName, const ReadOnlyText* imuName);
// "gyro bias measured (save to keep): <x> <y> <z>" (counts)
void gyroBiasText(StatusText& text, const float bias[3]);
// "unknown parameter <id>"
void unknownParameterText(StatusText& text, const char* id);
// "<id> <value>: <reason>" or "<id> <value> not in <min>..<max>"
void parameterRefusedText(StatusText& text, const char* id, float value, ParameterSet result, const ParameterInfo& info);
// "<id>: <reason>"
void stringParameterRefusedText(StatusText& text, const char* id, StringSet result);

}  // namespace strapdown
