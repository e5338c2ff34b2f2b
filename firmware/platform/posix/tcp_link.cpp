#include "platform/posix/tcp_link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace strapdown {

TcpServerLink::TcpServerLink(uint16_t port) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    if (listener_ < 0) {
        error_ = std::string("cannot open a TCP socket: ") + std::strerror(errno);
        return;
    }
    const int yes = 1;
    setsockopt(listener_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_ANY);
    address.sin_port = htons(port);
    if (bind(listener_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || listen(listener_, 1) != 0) {
        error_ = "cannot listen on TCP port " + std::to_string(port) + ": " + std::strerror(errno);
        close(listener_);
        listener_ = -1;
        return;
    }
    socklen_t length = sizeof address;
    getsockname(listener_, reinterpret_cast<sockaddr*>(&address), &length);
    port_ = ntohs(address.sin_port);
    fcntl(listener_, F_SETFL, fcntl(listener_, F_GETFL, 0) | O_NONBLOCK);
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
    fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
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
