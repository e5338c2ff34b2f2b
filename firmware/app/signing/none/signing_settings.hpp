// Builds without message signing (the ATmega328P, device_signing.hpp here): no key, no timestamp,
// in RAM or in the settings record (41 bytes of the Uno's 2 KB). See ../mavlink/signing_settings.hpp.
#pragma once

#define STRAPDOWN_SIGNING_SETTINGS
