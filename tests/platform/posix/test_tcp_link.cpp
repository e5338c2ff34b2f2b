// The virtual board's TCP server (platform/posix/tcp_link.cpp) as a ground station sees it when the
// board stops: once a client's stream has ended, the port refuses connections. A ground station
// reconnects the moment its stream ends; had the listener stayed open a little longer than the
// clients, the kernel would complete that connection on the dying listener's backlog and reset it
// a moment later: a phantom "connected, disconnected" the user (and the host's TCP reconnect test,
// under load) saw.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <memory>
#include <thread>

#include "doctest/doctest.h"
#include "platform/posix/tcp_link.hpp"

namespace strapdown {
namespace {

int connectTo(uint16_t port) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

}  // namespace

TEST_CASE("a TCP client whose stream ended finds the board's port already closed") {
    // The race is microseconds wide when the order is wrong: the first client (the first the
    // server closes) polls without blocking on its own thread and reconnects the instant it reads
    // the end of its stream, while the server still closes its other clients; many stops make a
    // wrong order show (with the listener closed last, this failed in most runs).
    int reconnected = 0;
    for (int stop = 0; stop < 1000; ++stop) {
        auto server = std::make_unique<TcpServerLink>(0);
        REQUIRE(server->ok());
        const uint16_t port = server->port();
        int clients[TcpServerLink::kMaxClients];
        for (int& client : clients) {
            client = connectTo(port);
            REQUIRE(client >= 0);
            const uint8_t byte = 0;
            for (int tries = 0; server->clients() < int(&client - clients) + 1 && tries < 100000; ++tries)
                server->write(&byte, 1);  // accepted, in this order
        }
        REQUIRE(server->clients() == TcpServerLink::kMaxClients);
        std::atomic<int> after{-2};
        std::thread groundStation([&] {
            uint8_t buffer[256];
            for (;;) {
                const ssize_t n = recv(clients[0], buffer, sizeof buffer, MSG_DONTWAIT);
                if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)) break;  // the stream ended
            }
            after = connectTo(port);
        });
        server.reset();  // the board stops
        groundStation.join();
        if (after >= 0) {
            ++reconnected;
            close(after);
        }
        for (const int client : clients) close(client);
    }
    CHECK(reconnected == 0);
}

}  // namespace strapdown
