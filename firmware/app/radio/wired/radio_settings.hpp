// Boards without a radio (the 8-bit AVR): no radio settings, no radio parameters (LNK_UDP_PORT
// neither: DeviceSettings keeps its udpPort, unused, where stored records have it), no text
// parameters (see ../wireless/radio_settings.hpp for the boards that have them).
#pragma once

namespace strapdown {

struct RadioSettings {};

}  // namespace strapdown

#define STRAPDOWN_RADIO_PARAMETERS(UINT8, UINT16)
#define STRAPDOWN_RADIO_STRINGS(TEXT, SECRET, KEY)
