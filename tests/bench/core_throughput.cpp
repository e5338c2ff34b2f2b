// Native throughput and footprint of the estimator core, without Python in the loop.
// Prints one JSON object per line (make bench).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/aqua.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "core/multiplicative_kalman_filter.hpp"

using namespace strapdown;

namespace {

struct Sample {
    Vector3T<float> gyr, acc, mag;
};

std::vector<Sample> syntheticMotion(int n, float dt) {
    std::vector<Sample> samples(static_cast<size_t>(n));
    Vector4T<double> q = quat::fromEulerZYX<double>(0.2, -0.1, 0.5);
    const Vector3T<double> g(0, 0, 9.80665), field(0, 20, -45);
    for (int i = 0; i < n; ++i) {
        const double t = i * dt;
        const Vector3T<double> w(1.5 * std::sin(0.7 * t), std::cos(0.4 * t), 0.8 * std::sin(0.3 * t + 1));
        q = quat::multiply<double>(q, quat::fromRotationVector<double>(w * double(dt)));
        const Matrix3T<double> rt = quat::toRotationMatrix<double>(q).transpose();
        samples[size_t(i)] = {w.cast<float>(), (rt * g).cast<float>(), (rt * field).cast<float>()};
    }
    return samples;
}

template <typename F> double bestUpdatesPerSecond(F&& run, int n, int repeats) {
    double best = 0;
    for (int r = 0; r < repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        run();
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (seconds > 0 && n / seconds > best) best = n / seconds;
    }
    return best;
}

}  // namespace

int main() {
    const int n = 1000000;
    const float dt = 1.0f / 285.7f;
    const std::vector<Sample> samples = syntheticMotion(n, dt);
    volatile float sink = 0;

    const double kf9 = bestUpdatesPerSecond([&] {
        AquaKalmanFilter f;
        for (const Sample& s : samples) f.update(s.gyr, s.acc, s.mag, dt);
        sink = sink + f.quaternion()(0);
    }, n, 3);
    const double kf6 = bestUpdatesPerSecond([&] {
        AquaKalmanFilter f;
        for (const Sample& s : samples) f.update(s.gyr, s.acc, dt);
        sink = sink + f.quaternion()(0);
    }, n, 3);
    const double mekf9 = bestUpdatesPerSecond([&] {
        MultiplicativeKalmanFilter f;
        for (const Sample& s : samples) f.update(s.gyr, s.acc, s.mag, dt);
        sink = sink + f.quaternion()(0);
    }, n, 3);
    const double aqua = bestUpdatesPerSecond([&] {
        Vector4T<float> q;
        for (const Sample& s : samples) {
            aqua9D<float>(s.acc, s.mag, q);
            sink = sink + q(0);
        }
    }, n, 3);

    std::printf("{\"bench\": \"core_native\", \"what\": \"AQUA-KF 9D updates per second, native C++ float, no Python\", "
                "\"value\": %.4g, \"unit\": \"updates/s\", \"peer\": null}\n", kf9);
    std::printf("{\"bench\": \"core_native\", \"what\": \"MEKF 9D updates per second, native C++ float, no Python\", "
                "\"value\": %.4g, \"unit\": \"updates/s\", \"peer\": \"aqua-kf 9D\", \"peer_value\": %.4g}\n", mekf9, kf9);
    std::printf("{\"bench\": \"core_native\", \"what\": \"AQUA-KF 6D updates per second, native C++ float, no Python\", "
                "\"value\": %.4g, \"unit\": \"updates/s\", \"peer\": null}\n", kf6);
    std::printf("{\"bench\": \"core_native\", \"what\": \"AQUA (algebraic, 9D) solutions per second, native C++ float\", "
                "\"value\": %.4g, \"unit\": \"solutions/s\", \"peer\": null}\n", aqua);
    std::printf("{\"bench\": \"core_native\", \"what\": \"AquaKalmanFilter<float> object size (all state, no heap)\", "
                "\"value\": %zu, \"unit\": \"bytes\", \"peer\": null}\n", sizeof(AquaKalmanFilter));
    std::printf("{\"bench\": \"core_native\", \"what\": \"MultiplicativeKalmanFilter<float> object size (all state, no heap)\", "
                "\"value\": %zu, \"unit\": \"bytes\", \"peer\": null}\n", sizeof(MultiplicativeKalmanFilter));
    return sink == 12345.0f ? 1 : 0;
}
