// The one way firmware code includes the generated MAVLink C library. Its channel state (sequence
// numbers, parser buffers, signing) must exist once per program, not once per translation unit
// as the header-only default gives: so the state is external, defined in mavlink_state.cpp.
#pragma once

#define MAVLINK_EXTERNAL_RX_STATUS 1
#define MAVLINK_EXTERNAL_RX_BUFFER 1

#include <mavlink_types.h>

extern mavlink_status_t m_mavlink_status[MAVLINK_COMM_NUM_BUFFERS];
extern mavlink_message_t m_mavlink_buffer[MAVLINK_COMM_NUM_BUFFERS];

#include <strapdown/mavlink.h>
