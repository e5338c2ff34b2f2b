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
// Where a frame is dropped, and so where the parser looks for the next start byte, is MAVLink's
// (mavlink_frame_char_buffer, mavlink_helpers.h): an unknown incompat flag at its byte, a bad CRC
// after its second byte, or after the signature of a signed frame (test_lean_frame_receiver.cpp
// compares the two parsers over random streams).
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/string_parameters.hpp"
#include "protocol/mavlink.hpp"
#include "protocol/received_frame.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

#include <checksum.h>  // MAVLink's CRC

namespace strapdown {

namespace frame_receiver_detail {

// mavgen's table, as the receiver reads it: 3 bytes an entry on the AVR instead of
// mavlink_msg_entry_t's 10 (the lengths and target offsets are not needed; the ids fit 16 bits):
// made at compile time, so that only this form is in the program.
constexpr mavlink_msg_entry_t kMavgenEntries[] = MAVLINK_MESSAGE_CRCS;
constexpr size_t kEntryCount = sizeof kMavgenEntries / sizeof kMavgenEntries[0];

struct Entry {
    uint16_t id;
    uint8_t crcExtra;
};
struct Table {
    Entry entries[kEntryCount];
};

constexpr Table receiveTable() {
    Table table{};
    for (size_t i = 0; i < kEntryCount; ++i)
        table.entries[i] = Entry{uint16_t(kMavgenEntries[i].msgid), kMavgenEntries[i].crc_extra};
    return table;
}

constexpr bool idsFitSixteenBits() {
    for (const mavlink_msg_entry_t& entry : kMavgenEntries)
        if (entry.msgid > 0xFFFF) return false;
    return true;
}
static_assert(idsFitSixteenBits(), "a message id of 24 bits: the receive table's ids are 16");
static_assert(kEntryCount < 256, "the receive table is searched with an 8-bit count");

}  // namespace frame_receiver_detail

class FrameReceiver {
public:
    // A build with text parameters (a radio) reads PARAM_EXT_SET's 147 bytes: then the whole payload.
    // Otherwise 32 bytes hold every field the application reads: COMMAND_LONG's and COMMAND_INT's
    // target_system is byte 30 (param3..7, x, y, z and confirmation, beyond it, are never read),
    // PARAM_SET is 23 bytes, FILE_TRANSFER_PROTOCOL's header 15, TIMESYNC 16, and a SETUP_SIGNING,
    // which this build only refuses, is read for its target_system (byte 8), not its key.
    static constexpr uint8_t kPayloadCapacity = kHasStringParameters ? 255 : 32;

    explicit FrameReceiver(uint8_t) {}

    // Out of line: on the ATmega328P the program is 28 bytes smaller than with it inlined into its
    // one caller (handleIncoming, itself in main), measured.
    [[gnu::noinline]] bool parse(uint8_t byte, ReceivedFrame& frame) {
        // The frame's end: the CRC's second byte, then a signature's 13 if the frame has one. The
        // CRC is checked by what is left of it (crc_): the first CRC byte, kept in index_, and the
        // second xored into it leave zero if both match; a frame to drop leaves a low byte that
        // is not zero whatever the second byte.
        if (state_ >= State::Crc1) {
            uint16_t residue = crc_;
            if (state_ == State::Crc1) {
                residue ^= uint16_t(byte) << 8 | index_;
                if ((header_[0] & MAVLINK_IFLAG_SIGNED) != 0) {
                    crc_ = residue;
                    index_ = MAVLINK_SIGNATURE_BLOCK_LEN;
                    state_ = State::Signature;
                    return false;
                }
            } else if (--index_ != 0) {
                return false;
            }
            state_ = State::Idle;
            if (residue != 0) return false;
            // The id's upper byte is zero: crcExtra() knows no message otherwise.
            frame = ReceivedFrame{uint16_t(header_[5] | header_[6] << 8), header_[3], header_[4],
                                  uint8_t(length_ < kPayloadCapacity ? length_ : kPayloadCapacity), payload_};
            return true;
        }
        switch (state_) {
            case State::Idle:
                if (byte == MAVLINK_STX || byte == MAVLINK_STX_MAVLINK1) {
                    crc_init(&crc_);
                    // MAVLink 1's header (seq, sysid, compid, an 8-bit msgid) is MAVLink 2's without
                    // the flags before it and the id's upper bytes after it: it is read into the
                    // same places (header_[2..5]), the flags and upper id bytes zero.
                    header_[0] = header_[6] = header_[7] = 0;
                    index_ = uint8_t(byte - MAVLINK_STX) * 2;  // 0 for MAVLink 2, 2 for MAVLink 1
                    headerEnd_ = kHeaderBytes - index_;
                    state_ = State::Length;
                }
                return false;
            case State::Length:
                length_ = byte;
                state_ = State::Header;
                break;
            case State::Header:  // incompat_flags, compat_flags, seq, sysid, compid, msgid (3)
                if (index_ == 0 && (byte & ~MAVLINK_IFLAG_SIGNED) != 0) {  // a feature this parser does not know
                    state_ = State::Idle;
                    return false;
                }
                header_[index_++] = byte;
                if (index_ == headerEnd_) {
                    index_ = 0;
                    state_ = State::Payload;
                }
                break;
            default:  // State::Payload, then the CRC's first byte
                if (index_ != length_) {
                    if (index_ < kPayloadCapacity) payload_[index_] = byte;
                    ++index_;
                    break;
                }
                state_ = State::Crc1;
                const int16_t extra = crcExtra();
                if (extra < 0) {  // a message this build does not take
                    index_ = uint8_t(~crc_);
                    return false;
                }
                // MAVLink's order: the CRC takes the message's CRC extra after the payload.
                index_ = byte;
                byte = uint8_t(extra);
                break;
        }
        // One copy of the CRC step (X.25, MAVLink's crc_accumulate), for the bytes from the length
        // to the payload's last, then the CRC extra.
        crc_accumulate(byte, &crc_);
        return false;
    }

private:
    enum class State : uint8_t { Idle, Length, Header, Payload, Crc1, Signature };
    static constexpr uint8_t kHeaderBytes = 8;
    static_assert(MAVLINK_STX_MAVLINK1 == MAVLINK_STX + 1, "the header's start is computed from the start byte");

    // The message's CRC extra, or -1 if this build does not take the message. A payload longer
    // than the message's is taken, as MAVLink's parser (the other boards') takes it: a newer
    // definition's extension fields, which the application does not read (decodePayload copies
    // at most the struct it knows).
    int16_t crcExtra() const {
        using namespace frame_receiver_detail;
        static const Table kTable SD_READ_ONLY = receiveTable();
        if (header_[7] != 0) return -1;
        const uint16_t id = uint16_t(header_[5] | header_[6] << 8);
        const Entry* entry = kTable.entries;
        for (uint8_t left = kEntryCount; left != 0; --left, ++entry)
            if (readOnlyWord(&entry->id) == id)
                return readOnlyByte(&entry->crcExtra);
        return -1;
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
    // frame (the CRC, the flags and the id's upper bytes at its start, the length before the
    // payload is counted, the header before the id is read, the payload up to the length
    // delivered), so initialisers would be stores at boot for nothing (on the AVR, 4 bytes of code
    // per byte).
    State state_ = State::Idle;
    uint8_t length_;
    uint8_t index_;      // where the next header or payload byte goes; the first CRC byte; the signature's bytes left
    uint8_t headerEnd_;  // where the frame's header ends in header_: 8 (MAVLink 2) or 6 (MAVLink 1)
    uint16_t crc_;
    uint8_t header_[kHeaderBytes];
    uint8_t payload_[kPayloadCapacity];
};

}  // namespace strapdown
