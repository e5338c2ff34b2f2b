#include "platform/posix/file_storage.hpp"

#include <cstdio>
#include <cstring>

namespace strapdown {

FileStorage::FileStorage(const std::string& path) : path_(path), memory_(kCapacity, 0xFF) {
    if (path_.empty()) return;
    if (std::FILE* f = std::fopen(path_.c_str(), "rb")) {
        const size_t n = std::fread(memory_.data(), 1, kCapacity, f);
        (void)n;  // a short or empty file reads as erased (0xFF) beyond its end
        std::fclose(f);
    }
}

bool FileStorage::read(size_t offset, uint8_t* data, size_t length) {
    if (offset + length > kCapacity) return false;
    std::memcpy(data, memory_.data() + offset, length);
    return true;
}

bool FileStorage::write(size_t offset, const uint8_t* data, size_t length) {
    if (offset + length > kCapacity) return false;
    std::memcpy(memory_.data() + offset, data, length);
    if (path_.empty()) return true;
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (f == nullptr) return false;
    const bool ok = std::fwrite(memory_.data(), 1, kCapacity, f) == kCapacity;
    return std::fclose(f) == 0 && ok;
}

}  // namespace strapdown
