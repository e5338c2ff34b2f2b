// The receiver of the builds without signing (the ATmega328P): a small MAVLink 2 parser that keeps
// only the first kPayloadCapacity bytes of a payload — all the application reads of the messages
// it handles (the largest: SETUP_SIGNING, 42 bytes, to refuse it; of FILE_TRANSFER_PROTOCOL it
// reads the 15-byte header) — instead of MAVLink's 291-byte message buffer. The CRC is checked over
// the whole frame with the message's CRC extra (mavgen's table of the messages the build receives,
// MAVLINK_MESSAGE_CRCS, which on the AVR receive_crcs.py cuts to those the application handles;
// kept with the constant data: flash on the AVR); a signed frame's signature is skipped, as MAVLink's parser does without signing.
// MAVLink 1 frames are taken too: the board answers in MAVLink 2, but a ground station may speak 1
// until it has heard 2 (pymavlink's mavutil does, unless MAVLINK20 is set), and MAVLink's own parser,
// on the boards that sign, takes both.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/string_parameters.hpp"
#include "protocol/mavlink.hpp"
#include "protocol/received_frame.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

#include <checksum.h>  // MAVLink's CRC

namespace strapdown {

class FrameReceiver {
public:
    // A build with text parameters (a radio) reads PARAM_EXT_SET's 147 bytes: then the whole payload.
    // Otherwise 32 bytes hold every field the application reads: COMMAND_LONG's and COMMAND_INT's
    // target_system is byte 30 (param3..7, x, y, z and confirmation, beyond it, are never read),
    // PARAM_SET is 23 bytes, FILE_TRANSFER_PROTOCOL's header 15, TIMESYNC 16, and a SETUP_SIGNING,
    // which this build only refuses, is read for its target_system (byte 8), not its key.
    static constexpr uint8_t kPayloadCapacity = kHasStringParameters ? 255 : 32;

    explicit FrameReceiver(uint8_t) {}

    bool parse(uint8_t byte, ReceivedFrame& frame) {
        // One copy of the CRC step (X.25, MAVLink's crc_accumulate): it takes the bytes from the
        // length to the payload's last, then, in place of the first CRC byte that arrives, the
        // message's CRC extra — MAVLink's order; the CRC's two bytes are compared as they arrive.
        uint8_t crcInput = byte;
        bool known = false;
        if (state_ == State::Crc0) {
            mavlink_msg_entry_t entry;
            known = findEntry(messageId(), entry) && length_ <= entry.max_msg_len;
            crcInput = entry.crc_extra;  // findEntry leaves the last entry read when the id is not known
        }
        if (state_ >= State::Length && state_ <= State::Crc0) crc_accumulate(crcInput, &crc_);
        switch (state_) {
            case State::Idle:
                if (byte == MAVLINK_STX || byte == MAVLINK_STX_MAVLINK1) {
                    crc_init(&crc_);
                    // MAVLink 1's header (seq, sysid, compid, an 8-bit msgid) is MAVLink 2's without
                    // the flags before it and the id's upper bytes after it: it is read into the
                    // same places, the others left zero.
                    headerStart_ = byte == MAVLINK_STX ? 0 : 2;
                    state_ = State::Length;
                }
                return false;
            case State::Length:
                length_ = byte;
                for (uint8_t& field : header_) field = 0;
                index_ = headerStart_;
                state_ = State::Header;
                return false;
            case State::Header:  // incompat_flags, compat_flags, seq, sysid, compid, msgid (3)
                header_[index_++] = byte;
                if (index_ == (headerStart_ == 0 ? kHeaderBytes : kHeaderBytes - 2)) {
                    if ((header_[0] & ~MAVLINK_IFLAG_SIGNED) != 0) {  // a feature this parser does not know
                        state_ = State::Idle;
                        return false;
                    }
                    index_ = 0;
                    state_ = length_ > 0 ? State::Payload : State::Crc0;
                }
                return false;
            case State::Payload:
                if (index_ < kPayloadCapacity) payload_[index_] = byte;
                if (++index_ == length_) state_ = State::Crc0;
                return false;
            case State::Crc0:
                crcLowGood_ = known && byte == uint8_t(crc_);
                state_ = State::Crc1;
                return false;
            case State::Crc1: {
                const bool good = crcLowGood_ && byte == uint8_t(crc_ >> 8);
                signatureLeft_ = (header_[0] & MAVLINK_IFLAG_SIGNED) ? MAVLINK_SIGNATURE_BLOCK_LEN : 0;
                state_ = signatureLeft_ ? State::Signature : State::Idle;
                if (!good) {
                    state_ = State::Idle;
                    return false;
                }
                if (signatureLeft_) return false;
                return deliver(frame);
            }
            case State::Signature:
                if (--signatureLeft_ == 0) {
                    state_ = State::Idle;
                    return deliver(frame);
                }
                return false;
        }
        return false;
    }

private:
    enum class State : uint8_t { Idle, Length, Header, Payload, Crc0, Crc1, Signature };
    static constexpr uint8_t kHeaderBytes = 8;

    static bool findEntry(uint32_t id, mavlink_msg_entry_t& entry) {
        static const mavlink_msg_entry_t kEntries[] SD_READ_ONLY = MAVLINK_MESSAGE_CRCS;
        for (const mavlink_msg_entry_t& candidate : kEntries) {
            readOnlyCopy(&entry, &candidate, sizeof entry);
            if (entry.msgid == id) return true;
        }
        return false;
    }

    uint32_t messageId() const {
        return uint32_t(header_[5]) | uint32_t(header_[6]) << 8 | uint32_t(header_[7]) << 16;
    }

    bool deliver(ReceivedFrame& frame) const {
        frame = ReceivedFrame{messageId(), header_[3], header_[4], uint8_t(length_ < kPayloadCapacity ? length_ : kPayloadCapacity),
                              payload_};
        return true;
    }

    static_assert(kHasStringParameters ||
                      (offsetof(mavlink_command_long_t, target_system) < kPayloadCapacity &&
                       offsetof(mavlink_command_int_t, target_system) < kPayloadCapacity &&
                       offsetof(mavlink_setup_signing_t, target_system) < kPayloadCapacity &&
                       sizeof(mavlink_param_set_t) <= kPayloadCapacity &&
                       sizeof(mavlink_param_request_read_t) <= kPayloadCapacity &&
                       sizeof(mavlink_timesync_t) <= kPayloadCapacity),
                  "the payload kept holds every field the application reads");

    // Only the state starts with a value: each of the others is written before it is read in a
    // frame (the length and the CRC at its start, the header before the id is read, the CRC's
    // first byte before its second, the payload up to the length delivered), so initialisers
    // would be stores at boot for nothing (on the AVR, 4 bytes of code per byte).
    State state_ = State::Idle;
    uint8_t length_;
    uint8_t index_;
    uint8_t headerStart_;  // where the frame's header begins in header_: 0 (MAVLink 2) or 2 (MAVLink 1)
    bool crcLowGood_;  // the CRC's first byte matched (and the message is one this build handles)
    uint8_t signatureLeft_;
    uint16_t crc_;
    uint8_t header_[kHeaderBytes];
    uint8_t payload_[kPayloadCapacity];
};

}  // namespace strapdown
