#include "platform/posix/pty_link.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "platform/posix/socket_setup.hpp"

namespace strapdown {

PtyLink::PtyLink(const std::string& symlinkPath) : symlink_(symlinkPath) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) {
        error_ = std::string("cannot create a pseudo-terminal: ") + std::strerror(errno);
        if (master_ >= 0) close(master_);
        master_ = -1;
        return;
    }
    const char* name = ptsname(master_);
    path_ = name ? name : "";
    slave_ = open(path_.c_str(), O_RDWR | O_NOCTTY);
    if (slave_ >= 0) {
        termios t;
        if (tcgetattr(slave_, &t) == 0) {
            cfmakeraw(&t);  // bytes as they are: no echo, no line editing, no CR/LF translation
            tcsetattr(slave_, TCSANOW, &t);
        }
    }
    setNonBlocking(master_);
    if (!symlink_.empty()) {
        const std::string temporary = symlink_ + ".new";
        unlink(temporary.c_str());
        if (::symlink(path_.c_str(), temporary.c_str()) != 0 || rename(temporary.c_str(), symlink_.c_str()) != 0) {
            error_ = "cannot create the symlink " + symlink_ + ": " + std::strerror(errno);
            close(master_);
            master_ = -1;
        }
    }
}

PtyLink::~PtyLink() {
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
}

size_t PtyLink::write(const uint8_t* data, size_t length) {
    if (master_ < 0) return 0;
    const ssize_t n = ::write(master_, data, length);
    return n < 0 ? 0 : size_t(n);  // EAGAIN: the host is not reading fast enough, as on a real UART
}

size_t PtyLink::read(uint8_t* buffer, size_t capacity) {
    if (master_ < 0) return 0;
    const ssize_t n = ::read(master_, buffer, capacity);
    return n <= 0 ? 0 : size_t(n);
}

}  // namespace strapdown
