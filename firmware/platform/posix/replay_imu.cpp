#include "platform/posix/replay_imu.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace strapdown {

ReplayImu::ReplayImu(const std::string& path, const Clock& clock) : clock_(clock) {
    std::FILE* f = std::fopen(path.c_str(), "r");
    if (f == nullptr) {
        error_ = "cannot open replay file " + path;
        return;
    }
    char line[512];
    size_t number = 0;
    uint64_t first = 0;
    while (std::fgets(line, sizeof line, f)) {
        ++number;
        if (number == 1) continue;  // header
        long long t;
        int v[10];
        if (std::sscanf(line, "%lld,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d", &t, &v[0], &v[1], &v[2], &v[3], &v[4], &v[5],
                        &v[6], &v[7], &v[8], &v[9]) != 11 || t < 0) {
            error_ = path + ": line " + std::to_string(number) + " is not t_us,ax,ay,az,gx,gy,gz,mx,my,mz,has_mag";
            break;
        }
        RawImuSample s{};
        if (rows_.empty()) first = uint64_t(t);
        s.timeUsec = uint64_t(t) - first + 5000;  // device time starts shortly after boot
        for (int i = 0; i < 3; ++i) {
            s.accelerometer[i] = int16_t(v[i]);
            s.gyroscope[i] = int16_t(v[3 + i]);
            s.magnetometer[i] = int16_t(v[6 + i]);
        }
        s.hasMagnetometer = v[9] != 0;
        rows_.push_back(s);
    }
    std::fclose(f);
    if (error_.empty() && rows_.size() < 2) error_ = path + ": fewer than two samples";
}

double ReplayImu::rateHz() const {
    if (rows_.size() < 2) return 0.0;
    return double(rows_.size() - 1) / (double(rows_.back().timeUsec - rows_.front().timeUsec) * 1e-6);
}

bool ReplayImu::read(RawImuSample& sample) {
    if (finished() || clock_.microseconds() < rows_[next_].timeUsec) return false;
    sample = rows_[next_++];
    return true;
}

}  // namespace strapdown
