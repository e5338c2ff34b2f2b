#include "platform/posix/tcp_link.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "platform/posix/socket_setup.hpp"
#include "protocol/mavlink.hpp"

namespace strapdown {

// Collects the whole frames a client's bytes complete.
class TcpServerLink::Inbox : public FrameSink {
public:
    explicit Inbox(std::string& inbox) : inbox_(inbox) {}
    void frame(const mavlink_message_t&, const uint8_t* bytes, size_t length) override {
        inbox_.append(reinterpret_cast<const char*>(bytes), length);
    }

private:
    std::string& inbox_;
};

TcpServerLink::TcpServerLink(uint16_t port, uint8_t systemId) : systemId_(systemId) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    if (listener_ < 0) {
        error_ = std::string("cannot open a TCP socket: ") + std::strerror(errno);
        return;
    }
    const int yes = 1;
    setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    const int bound = bindToLocalPort(listener_, port);
    if (bound < 0 || listen(listener_, kMaxClients + 1) != 0) {
        error_ = "cannot listen on TCP port " + std::to_string(port) + ": " + std::strerror(errno);
        close(listener_);
        listener_ = -1;
        return;
    }
    port_ = uint16_t(bound);
    setNonBlocking(listener_);
}

TcpServerLink::~TcpServerLink() {
    // The listener first: a ground station reconnects the moment its stream ends, and a listener
    // still open then would complete that connection in its backlog only to reset it when it
    // closes, a phantom "connected" (tests/platform/posix/test_tcp_link.cpp).
    if (listener_ >= 0) close(listener_);
    for (Client& client : clients_) drop(client);
}

int TcpServerLink::clients() const {
    return int(std::count_if(std::begin(clients_), std::end(clients_), [](const Client& c) { return c.fd >= 0; }));
}

void TcpServerLink::drop(Client& client) {
    if (client.fd >= 0) close(client.fd);
    client.fd = -1;
    client.frames.reset();
    client.unsent.clear();
}

void TcpServerLink::refuse(int fd) {
    char text[MAVLINK_MSG_STATUSTEXT_FIELD_TEXT_LEN + 1] = {};
    std::snprintf(text, sizeof text, "virtual board busy: %d TCP clients already", kMaxClients);
    // From the board's system and autopilot component, on a channel of its own (the application's
    // sequence numbers stay gap-free for the clients it serves).
    mavlink_message_t message;
    mavlink_msg_statustext_pack_chan(systemId_, MAV_COMP_ID_AUTOPILOT1, MAVLINK_COMM_3, &message, MAV_SEVERITY_ERROR, text, 0, 0);
    uint8_t frame[MAVLINK_MAX_PACKET_LEN];
    const uint16_t n = mavlink_msg_to_send_buffer(frame, &message);
    const ssize_t sent = send(fd, frame, n, MSG_NOSIGNAL);
    (void)sent;  // refused either way
    close(fd);
    std::fprintf(stderr, "virtual-board: refused a TCP client: %s\n", text);
}

void TcpServerLink::acceptPending() {
    if (listener_ < 0) return;
    for (;;) {
        const int fd = accept(listener_, nullptr, nullptr);
        if (fd < 0) return;
        Client* free = nullptr;
        for (Client& client : clients_)
            if (client.fd < 0) {
                free = &client;
                break;
            }
        if (free == nullptr) {
            refuse(fd);
            continue;
        }
        setNonBlocking(fd);
        const int yes = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);  // frames go out as they are made
        free->fd = fd;
    }
}

bool TcpServerLink::flush(Client& client) {
    if (client.unsent.empty()) return true;
    const ssize_t n = send(client.fd, client.unsent.data(), client.unsent.size(), MSG_NOSIGNAL);
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK) drop(client);  // the client went away
        return false;
    }
    client.unsent.erase(0, size_t(n));
    return client.unsent.empty();
}

size_t TcpServerLink::write(const uint8_t* data, size_t length) {
    acceptPending();
    size_t accepted = 0;
    for (Client& client : clients_) {
        if (client.fd < 0 || !flush(client)) continue;  // a full socket skips this frame whole
        const ssize_t n = send(client.fd, data, length, MSG_NOSIGNAL);
        if (n < 0) {
            if (errno != EAGAIN && errno != EWOULDBLOCK) drop(client);
            continue;
        }
        // The socket took part of the frame: the rest goes first next time, so the frame stays whole.
        client.unsent.assign(reinterpret_cast<const char*>(data) + n, length - size_t(n));
        accepted = length;
    }
    return accepted;
}

size_t TcpServerLink::read(uint8_t* buffer, size_t capacity) {
    acceptPending();
    Inbox inbox(inbox_);
    // Until something is there, each client once, round-robin (no client starves the others).
    for (int tried = 0; inbox_.empty() && tried < kMaxClients; ++tried) {
        Client& client = clients_[nextClient_];
        nextClient_ = (nextClient_ + 1) % kMaxClients;
        if (client.fd < 0) continue;
        uint8_t bytes[512];
        const ssize_t n = recv(client.fd, bytes, sizeof bytes, 0);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) {  // closed or gone
            drop(client);
            continue;
        }
        if (n > 0) client.frames.feed(bytes, size_t(n), inbox);
    }
    const size_t n = std::min(capacity, inbox_.size());
    std::memcpy(buffer, inbox_.data(), n);
    inbox_.erase(0, n);
    return n;
}

}  // namespace strapdown
