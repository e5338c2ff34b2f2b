#include "platform/posix/tcp_link.hpp"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "platform/posix/socket_setup.hpp"

namespace strapdown {

TcpServerLink::TcpServerLink(uint16_t port) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    if (listener_ < 0) {
        error_ = std::string("cannot open a TCP socket: ") + std::strerror(errno);
        return;
    }
    const int yes = 1;
    setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    const int bound = bindToLocalPort(listener_, port);
    if (bound < 0 || listen(listener_, 1) != 0) {
        error_ = "cannot listen on TCP port " + std::to_string(port) + ": " + std::strerror(errno);
        close(listener_);
        listener_ = -1;
        return;
    }
    port_ = uint16_t(bound);
    setNonBlocking(listener_);
}

TcpServerLink::~TcpServerLink() {
    drop();
    if (listener_ >= 0) close(listener_);
}

void TcpServerLink::drop() {
    if (client_ >= 0) close(client_);
    client_ = -1;
}

void TcpServerLink::acceptPending() {
    if (client_ >= 0 || listener_ < 0) return;
    const int fd = accept(listener_, nullptr, nullptr);
    if (fd < 0) return;
    setNonBlocking(fd);
    const int yes = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);  // frames go out as they are made
    client_ = fd;
}

size_t TcpServerLink::write(const uint8_t* data, size_t length) {
    acceptPending();
    if (client_ < 0) return 0;
    const ssize_t n = send(client_, data, length, MSG_NOSIGNAL);
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK) drop();  // the client went away
        return 0;
    }
    return size_t(n);
}

size_t TcpServerLink::read(uint8_t* buffer, size_t capacity) {
    acceptPending();
    if (client_ < 0) return 0;
    const ssize_t n = recv(client_, buffer, capacity, 0);
    if (n == 0) {  // orderly close
        drop();
        return 0;
    }
    if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK) drop();
        return 0;
    }
    return size_t(n);
}

}  // namespace strapdown
