// The MAVLink channel state of the whole program (see mavlink.hpp).
#include "protocol/mavlink.hpp"

mavlink_status_t m_mavlink_status[MAVLINK_COMM_NUM_BUFFERS];
mavlink_message_t m_mavlink_buffer[MAVLINK_COMM_NUM_BUFFERS];
