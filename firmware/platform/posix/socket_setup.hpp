#pragma once
// Socket set-up shared by the virtual board's links (UDP, TCP, pseudo-terminal).

#include <cstdint>

namespace strapdown {

// Binds an IPv4 socket to every local address on `port` (0: the OS picks one). Returns the
// port actually bound, or -1 with errno set.
int bindToLocalPort(int fd, uint16_t port);

// The links never block the board's loop: a full or empty descriptor is reported, not waited on.
void setNonBlocking(int fd);

}  // namespace strapdown
