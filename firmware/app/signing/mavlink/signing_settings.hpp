// The signing settings of builds with MAVLink 2 signing (device_signing.hpp): set over USB serial
// only (SETUP_SIGNING), kept with the settings. Members of DeviceSettings, declared flat by this
// macro (as the estimators' STRAPDOWN_ESTIMATOR_SETTINGS): in a struct of their own they would be
// 8-aligned as a whole where a uint64_t is, which moves them and grows the record (648 -> 656 B
// natively), and a record of another size is refused (settings_store.cpp): every stored setting lost.
// The build selects this folder or ../none/ on its include path.
#pragma once

#include <cstdint>

#define STRAPDOWN_SIGNING_SETTINGS   \
    uint8_t signingEnabled = 0;      \
    uint8_t signingKey[32] = {};     \
    uint64_t signingTimestamp = 0;  /* 10 µs units since 2015-01-01, as MAVLink counts */
