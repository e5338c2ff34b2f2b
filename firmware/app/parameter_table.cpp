#include "app/parameter_table.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "app/stream_schedule.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

namespace strapdown {
namespace {

#define SD_FLOAT(name, member, lo, hi) {name, ParameterType::Real32, uint16_t(offsetof(DeviceSettings, member)), lo, hi}
#define SD_BOOL(name, member) {name, ParameterType::Uint8, uint16_t(offsetof(DeviceSettings, member)), 0.0f, 1.0f}
#define SD_UINT8(name, member, lo, hi) {name, ParameterType::Uint8, uint16_t(offsetof(DeviceSettings, member)), lo, hi}
#define SD_UINT16(name, member, lo, hi) {name, ParameterType::Uint16, uint16_t(offsetof(DeviceSettings, member)), lo, hi}
#define SD_MATRIX(prefix, member, lo, hi)                                                                   \
    SD_FLOAT(prefix "00", member[0], lo, hi), SD_FLOAT(prefix "01", member[1], lo, hi),                    \
        SD_FLOAT(prefix "02", member[2], lo, hi), SD_FLOAT(prefix "10", member[3], lo, hi),                \
        SD_FLOAT(prefix "11", member[4], lo, hi), SD_FLOAT(prefix "12", member[5], lo, hi),                \
        SD_FLOAT(prefix "20", member[6], lo, hi), SD_FLOAT(prefix "21", member[7], lo, hi),                \
        SD_FLOAT(prefix "22", member[8], lo, hi)
// A stream's interval, named in the stream table (stream_table.hpp).
#define SD_STREAM(id, message, parameter, interval) SD_FLOAT(parameter, streamIntervalUs[id], -1.0f, 1e7f),
#define SD_VECTOR(prefix, member, lo, hi) \
    SD_FLOAT(prefix "X", member[0], lo, hi), SD_FLOAT(prefix "Y", member[1], lo, hi), SD_FLOAT(prefix "Z", member[2], lo, hi)

// The parameters as written, for the compiler only: the program keeps the compact table below,
// of those this build carries (parameterDefinition(i)).
constexpr ParameterInfo kWritten[] = {
    {"SD_ESTIMATOR", ParameterType::Uint8, uint16_t(offsetof(DeviceSettings, estimator)), 0.0f, 1.0f},
    {"SD_GYRO_BOOT", ParameterType::Uint8, uint16_t(offsetof(DeviceSettings, gyroBiasAtBoot)), 0.0f, 1.0f},
    // The estimators' (estimator_parameters.hpp), those of this build (estimator_settings.hpp).
    STRAPDOWN_ESTIMATOR_PARAMETERS(SD_FLOAT, SD_BOOL)
    // Calibration (compensation.hpp, seed eqs. 1-4): raw counts in, SI out.
    SD_MATRIX("CAL_ACC_MIS", calibration.accelerometer.misalignment, -10.0f, 10.0f),
    SD_MATRIX("CAL_ACC_SCL", calibration.accelerometer.scale, -1.0f, 1.0f),
    SD_VECTOR("CAL_ACC_B", calibration.accelerometer.bias, -32768.0f, 32767.0f),
    SD_MATRIX("CAL_MAG_SI", calibration.magnetometer.softIronInverse, -100.0f, 100.0f),
    SD_VECTOR("CAL_MAG_B", calibration.magnetometer.bias, -32768.0f, 32767.0f),
    SD_MATRIX("CAL_GYR_SCL", calibration.gyroscope.scale, -1.0f, 1.0f),
    SD_VECTOR("CAL_GYR_B", calibration.gyroscope.bias, -32768.0f, 32767.0f),
    // Gyroscope bias over temperature and hard-iron learning (in_use_calibration.hpp of this build).
    STRAPDOWN_IN_USE_PARAMETERS(SD_FLOAT, SD_BOOL)
    // Sampling and streams (µs between frames; 0 every estimator step; −1 off).
    SD_FLOAT("SD_RATE_HZ", sampleRateHz, 1.0f, 5000.0f),
    STRAPDOWN_STREAMS(SD_STREAM)
    // Links: USB serial, then the radio's (radio_settings.hpp of this build: none on a board without one).
    {"LNK_BAUD", ParameterType::Uint32, uint16_t(offsetof(DeviceSettings, serialBaud)), 9600.0f, 4000000.0f},
    STRAPDOWN_RADIO_PARAMETERS(SD_UINT8, SD_UINT16)
};

#undef SD_FLOAT
#undef SD_BOOL
#undef SD_UINT8
#undef SD_UINT16
#undef SD_MATRIX
#undef SD_VECTOR
#undef SD_STREAM

// A parameter is carried unless it holds the interval of a stream this build does not publish
// (StreamSchedule::published: SR_SCALED_IMU on the ATmega328P), which would set nothing. Its
// member stays in DeviceSettings, where stored records have it.
constexpr bool carried(const ParameterInfo& p) {
    constexpr size_t first = offsetof(DeviceSettings, streamIntervalUs);
    if (p.offset < first || p.offset >= first + sizeof(DeviceSettings::streamIntervalUs)) return true;
    return StreamSchedule::published(kStreams[(p.offset - first) / sizeof(float)].messageId);
}
constexpr size_t countCarried() {
    size_t n = 0;
    for (const ParameterInfo& p : kWritten) n += carried(p) ? 1 : 0;
    return n;
}
constexpr size_t kCount = countCarried();
// Which of kWritten they are (indices, not copies: avr-gcc 5 cannot read a name copied in a
// constant expression).
struct CarriedIndices {
    uint8_t at[kCount];
};
static_assert(sizeof kWritten / sizeof kWritten[0] <= 256, "an index into kWritten is one byte");
constexpr CarriedIndices carriedIndices() {
    CarriedIndices carriedOnes{};
    size_t n = 0;
    for (size_t i = 0; i < sizeof kWritten / sizeof kWritten[0]; ++i)
        if (carried(kWritten[i])) carriedOnes.at[n++] = uint8_t(i);
    return carriedOnes;
}
constexpr CarriedIndices kCarried = carriedIndices();
// The parameters of this build, in the order written: what the table below holds.
constexpr const ParameterInfo& parameterDefinition(size_t i) { return kWritten[kCarried.at[i]]; }

constexpr size_t heldSize(ParameterType type) {
    return type == ParameterType::Real32 || type == ParameterType::Uint32 ? 4 : type == ParameterType::Uint16 ? 2 : 1;
}
// What the code below relies on, checked over the definitions:
//  * an integer parameter's range lies within 0 .. 2^31 − 1 and within its held type: so a value
//    that passed the range check converts to uint32_t exactly when it is whole (setParameter's
//    whole-number check and store, without std::floor's libm routine), fits the member it is
//    stored in, and its INT32 wire encoding is its bytes zero-extended (encodeParameter);
//  * a name is ASCII (bit 7 marks its last character in the table) and not empty.
constexpr float kTwoToThe31 = 2147483648.0f;  // above int32's range, exact in float
constexpr bool validDefinition(const ParameterInfo& p) {
    if (p.name[0] == '\0') return false;
    for (size_t k = 0; k < kParameterNameCapacity && p.name[k] != '\0'; ++k)
        if (uint8_t(p.name[k]) >= 0x80) return false;
    if (p.type == ParameterType::Real32) return true;
    const bool fitsHeldType = p.type == ParameterType::Uint32 || p.maximum <= (p.type == ParameterType::Uint8 ? 255.0f : 65535.0f);
    return 0.0f <= p.minimum && p.minimum <= p.maximum && p.maximum < kTwoToThe31 && fitsHeldType;
}
constexpr bool validDefinitions() {
    for (size_t i = 0; i < kCount; ++i)
        if (!validDefinition(parameterDefinition(i))) return false;
    return true;
}
static_assert(validDefinitions(), "an integer parameter's range lies in 0 .. 2^31 - 1 and its held type's; names are ASCII");

// The table the program keeps (read_only_data.hpp: in flash on the AVR), built from the definitions by
// the compiler: the parameters one after the other, each
//   a header byte: ParameterType in bits 0-1, bit 2 "a range index follows" (else the previous
//     parameter's range), bit 3 "an offset follows" (else it is held right after the previous
//     one: previous offset + its size), bits 4-7 how many leading characters its name shares with
//     the previous parameter's (front coding: CAL_ACC_MIS01 after CAL_ACC_MIS00 is "1");
//   the range index (one byte) and the offset (two, little-endian) when the header says so;
//   the rest of the name, at least one character (a name is ASCII: its last character is marked
//   by bit 7, kLastCharacter, not followed by a NUL);
// then the distinct ranges (most parameters share one) and the checkpoints (below). The Uno's 70
// parameters take 412 bytes, its 21 ranges 168 and 5 checkpoints 10: 590 bytes of flash instead of
// 1,330 (19 bytes a parameter, its name in a fixed 16). A parameter is decoded by walking from the
// checkpoint before it; a name is found by walking the whole table (a PARAM_SET or a
// PARAM_REQUEST_READ by name, as the fixed table was searched).
constexpr uint8_t kTypeBits = 0x03, kRangeFollows = 0x04, kOffsetFollows = 0x08;
constexpr uint8_t kLastCharacter = 0x80;
constexpr unsigned kPrefixShift = 4;
constexpr size_t kMaximumPrefix = 15;
// Every 16th parameter is written whole (its full name, range and offset) and its place is kept, so
// that a parameter is decoded from the nearest such one before it: at most 16 entries of walking
// (~3,000 cycles on the AVR, 0.2 ms), not the whole table, for each PARAM_VALUE of a list. Every
// 8th was 58 bytes more of the Uno's flash (a checkpoint costs its whole name) for half the walk.
constexpr size_t kCheckpointEvery = 16;
constexpr size_t kCheckpointCount = (kCount + kCheckpointEvery - 1) / kCheckpointEvery;
constexpr bool checkpoint(size_t i) { return i % kCheckpointEvery == 0; }

constexpr size_t nameLength(const char* name) {
    size_t n = 0;
    while (n < kParameterNameCapacity - 1 && name[n] != '\0') ++n;
    return n;
}
constexpr bool sameRange(const ParameterInfo& a, const ParameterInfo& b) {
    return a.minimum == b.minimum && a.maximum == b.maximum;
}
constexpr size_t sharedPrefix(size_t i) {
    if (checkpoint(i)) return 0;
    const char* a = parameterDefinition(i - 1).name;
    const char* b = parameterDefinition(i).name;
    size_t n = 0;
    // At least the last character stays: it carries the end mark (a name may be the start of the one before).
    while (n < kMaximumPrefix && n + 1 < nameLength(b) && a[n] == b[n]) ++n;
    return n;
}
constexpr bool rangeFollows(size_t i) { return checkpoint(i) || !sameRange(parameterDefinition(i - 1), parameterDefinition(i)); }
constexpr bool offsetFollows(size_t i) {
    return checkpoint(i) || parameterDefinition(i).offset != parameterDefinition(i - 1).offset + heldSize(parameterDefinition(i - 1).type);
}
constexpr size_t entrySize(size_t i) {
    return 1 + (rangeFollows(i) ? 1 : 0) + (offsetFollows(i) ? 2 : 0) + nameLength(parameterDefinition(i).name) - sharedPrefix(i);
}
constexpr size_t tableSize() {
    size_t n = 0;
    for (size_t i = 0; i < kCount; ++i) n += entrySize(i);
    return n;
}
constexpr size_t countRanges() {
    size_t n = 0;
    for (size_t i = 0; i < kCount; ++i) {
        bool seen = false;
        for (size_t j = 0; j < i; ++j) seen = seen || sameRange(parameterDefinition(j), parameterDefinition(i));
        n += seen ? 0 : 1;
    }
    return n;
}
constexpr size_t kRangeCount = countRanges();
static_assert(kRangeCount <= 256, "a range index is one byte");

struct ParameterRange {
    float minimum;
    float maximum;
};
struct ParameterTable {
    uint8_t entries[tableSize()];
    ParameterRange ranges[kRangeCount];
    uint16_t checkpoints[kCheckpointCount];  // where in `entries` parameters 0, 16, 32, ... start
};

constexpr ParameterTable buildTable() {
    ParameterTable table{};
    size_t ranges = 0, at = 0;
    for (size_t i = 0; i < kCount; ++i) {
        const ParameterInfo& definition = parameterDefinition(i);
        size_t range = 0;
        while (range < ranges && !(table.ranges[range].minimum == definition.minimum &&
                                   table.ranges[range].maximum == definition.maximum))
            ++range;
        if (range == ranges) table.ranges[ranges++] = ParameterRange{definition.minimum, definition.maximum};
        const size_t prefix = sharedPrefix(i);
        if (checkpoint(i)) table.checkpoints[i / kCheckpointEvery] = uint16_t(at);
        table.entries[at++] = uint8_t(uint8_t(definition.type) | (rangeFollows(i) ? kRangeFollows : 0) |
                                      (offsetFollows(i) ? kOffsetFollows : 0) | prefix << kPrefixShift);
        if (rangeFollows(i)) table.entries[at++] = uint8_t(range);
        if (offsetFollows(i)) {
            table.entries[at++] = uint8_t(definition.offset & 0xFF);
            table.entries[at++] = uint8_t(definition.offset >> 8);
        }
        const size_t length = nameLength(definition.name);
        for (size_t k = prefix; k < length; ++k)
            table.entries[at++] = uint8_t(uint8_t(definition.name[k]) | (k + 1 == length ? kLastCharacter : 0));
    }
    return table;
}

constexpr ParameterTable kTable SD_READ_ONLY = buildTable();

// Walks the table: each next() decodes the following parameter into `info`. `Read` gives the
// table's bytes: from where the program keeps it (flash on the AVR), or, for the compiler's check
// below, from the table being built.
template <typename Read> class TableWalkT {
public:
    // From the start of the table, or from the checkpoint at `at` (a parameter written whole).
    constexpr explicit TableWalkT(Read read, size_t at = 0) : read_(read), at_(at) {}
    constexpr void next() {
        const uint8_t header = take();
        const ParameterType previousType = info.type;
        info.type = ParameterType(header & kTypeBits);
        if (header & kRangeFollows) range = take();
        if (header & kOffsetFollows) {
            const uint8_t low = take();
            info.offset = uint16_t(low | uint16_t(take()) << 8);
        } else {
            info.offset = uint16_t(info.offset + heldSize(previousType));
        }
        size_t k = header >> kPrefixShift;
        for (bool last = false; !last;) {
            const uint8_t c = take();
            info.name[k++] = char(c & ~kLastCharacter);
            last = (c & kLastCharacter) != 0;
        }
        info.name[k] = '\0';
    }
    ParameterInfo info{};
    uint8_t range = 0;  // the index of the decoded parameter's range

private:
    // The next byte of the table. Out of line: each read with its step was a copy of the
    // member's load and store (the AVR keeps the walk in memory across the calls).
    [[gnu::noinline]] constexpr uint8_t take() { return read_(at_++); }

    Read read_;
    size_t at_;
};

struct StoredTable {
    uint8_t operator()(size_t at) const { return readOnlyByte(&kTable.entries[at]); }
};
using TableWalk = TableWalkT<StoredTable>;

// The compiler's proof that the table holds the definitions: decoded, every parameter has its
// name, type, offset and range.
struct BuiltTable {
    const ParameterTable* table;
    constexpr uint8_t operator()(size_t at) const { return table->entries[at]; }
};
constexpr bool decodesToDefinitions() {
    constexpr ParameterTable built = buildTable();
    TableWalkT<BuiltTable> walk{BuiltTable{&built}};
    for (size_t i = 0; i < kCount; ++i) {
        walk.next();
        const ParameterInfo& definition = parameterDefinition(i);
        if (walk.info.type != definition.type || walk.info.offset != definition.offset) return false;
        if (checkpoint(i)) {  // decoded from its checkpoint alone, it is the same parameter
            TableWalkT<BuiltTable> alone{BuiltTable{&built}, built.checkpoints[i / kCheckpointEvery]};
            alone.next();
            if (alone.info.offset != definition.offset || alone.range != walk.range) return false;
            for (size_t k = 0; k < kParameterNameCapacity; ++k) {
                if (alone.info.name[k] != definition.name[k]) return false;
                if (definition.name[k] == '\0') break;
            }
        }
        if (built.ranges[walk.range].minimum != definition.minimum || built.ranges[walk.range].maximum != definition.maximum)
            return false;
        for (size_t k = 0; k < kParameterNameCapacity; ++k) {
            if (walk.info.name[k] != definition.name[k]) return false;
            if (definition.name[k] == '\0') break;
        }
    }
    return true;
}
static_assert(decodesToDefinitions(), "the parameter table decodes to the definitions");

}  // namespace

size_t parameterCount() { return kCount; }
ParameterInfo parameterInfo(size_t index) {
    if (index >= kCount) index = 0;
    uint16_t from;
    readOnlyCopy(&from, &kTable.checkpoints[index / kCheckpointEvery], sizeof from);
    TableWalk walk{StoredTable{}, from};
    for (size_t i = index - index % kCheckpointEvery; i <= index; ++i) walk.next();
    // The range straight into the result: its minimum and maximum lie there as in ParameterRange.
    static_assert(offsetof(ParameterInfo, maximum) == offsetof(ParameterInfo, minimum) + sizeof(float) &&
                      sizeof(ParameterRange) == 2 * sizeof(float),
                  "ParameterInfo's minimum and maximum are laid out as a ParameterRange");
    readOnlyCopy(&walk.info.minimum, &kTable.ranges[walk.range], sizeof(ParameterRange));
    return walk.info;
}

int findParameter(const char* name) {
    TableWalk walk{StoredTable{}};
    for (size_t i = 0; i < kCount; ++i) {
        walk.next();
        if (std::strncmp(name, walk.info.name, kParameterNameCapacity - 1) == 0) return int(i);
    }
    return -1;
}

int findParameterAt(size_t offset) {
    TableWalk walk{StoredTable{}};
    for (size_t i = 0; i < kCount; ++i) {
        walk.next();
        if (walk.info.offset == offset) return int(i);
    }
    return -1;
}

// MAV_PARAM_TYPE values (common.xml), kept here so the table needs no MAVLink header.
constexpr uint8_t kMavUint8 = 1, kMavInt8 = 2, kMavUint16 = 3, kMavInt16 = 4, kMavUint32 = 5, kMavInt32 = 6,
                  kMavReal32 = 9;

uint8_t mavParameterType(ParameterType type) { return type == ParameterType::Real32 ? kMavReal32 : kMavInt32; }

int streamOfParameter(size_t index) {
    const size_t first = offsetof(DeviceSettings, streamIntervalUs);
    const size_t offset = parameterInfo(index).offset;
    if (offset < first || offset >= first + sizeof(DeviceSettings::streamIntervalUs)) return -1;
    return int((offset - first) / sizeof(float));
}

// A parameter's member, as the four bytes of the wire's param_value: a float's own, an integer's
// zero-extended (a little-endian board, as every one here is: the low bytes come first), which is
// its INT32 (validDefinition). One copy of the member's bytes for every type.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "integer parameters are read and written by their low bytes");
float encodeParameter(const DeviceSettings& settings, const ParameterInfo& p) {
    uint32_t bits = 0;
    std::memcpy(&bits, reinterpret_cast<const uint8_t*>(&settings) + p.offset, heldSize(p.type));
    float wire;
    std::memcpy(&wire, &bits, sizeof wire);
    return wire;
}
float encodeParameter(const DeviceSettings& settings, size_t index) { return encodeParameter(settings, parameterInfo(index)); }

bool decodeWireValue(float wireValue, uint8_t mavType, float& value) {
    if (mavType == kMavReal32) {
        value = wireValue;
        return true;
    }
    // An integer type: its bytes at the start of the float's (MAVLink is little-endian on the wire,
    // and so is every board here).
    uint8_t b[4];
    std::memcpy(b, &wireValue, sizeof b);
    const uint32_t u = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24;
    switch (mavType) {
        case kMavUint8: value = float(uint8_t(u)); return true;
        case kMavInt8: value = float(int8_t(uint8_t(u))); return true;
        case kMavUint16: value = float(uint16_t(u)); return true;
        case kMavInt16: value = float(int16_t(uint16_t(u))); return true;
        case kMavUint32: value = float(u); return true;
        case kMavInt32: value = float(int32_t(u)); return true;
        default: return false;  // 64-bit and custom types: not for these parameters
    }
}

float getParameter(const DeviceSettings& settings, size_t index) {
    const ParameterInfo p = parameterInfo(index);
    const float encoded = encodeParameter(settings, p);
    if (p.type == ParameterType::Real32) return encoded;
    uint32_t integer;
    std::memcpy(&integer, &encoded, sizeof integer);
    return float(integer);
}

ParameterSet setParameter(DeviceSettings& settings, const ParameterInfo& p, float value) {
    if (!std::isfinite(value)) return ParameterSet::NotFinite;
    if (value < p.minimum || value > p.maximum) return ParameterSet::OutOfRange;
    uint32_t bits;  // the member's bytes to be, as encodeParameter reads them
    if (p.type == ParameterType::Real32) {
        std::memcpy(&bits, &value, sizeof bits);
    } else {
        // In range, an integer parameter's value lies in 0 .. 2^31 − 1 (validDefinition): it converts
        // to uint32_t, exactly when whole (std::floor's libm routine is not needed on the AVR for it),
        // and its low bytes are the member's (bool members are one byte holding 0 or 1).
        bits = uint32_t(value);
        if (float(bits) != value) return ParameterSet::NotInteger;
    }
    std::memcpy(reinterpret_cast<uint8_t*>(&settings) + p.offset, &bits, heldSize(p.type));
    return ParameterSet::Ok;
}

ParameterSet setParameter(DeviceSettings& settings, size_t index, float value, uint8_t mavType) {
    if (index >= kCount) return ParameterSet::UnknownName;
    const ParameterInfo p = parameterInfo(index);
    if (mavType != 0 && mavType != mavParameterType(p.type)) return ParameterSet::WrongType;
    return setParameter(settings, p, value);
}

}  // namespace strapdown
