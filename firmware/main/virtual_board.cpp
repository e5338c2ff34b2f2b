// The virtual board: the device application compiled for Linux, with a simulated IMU and the
// UDP link of a WiFi board. `strapdown sim` starts it; the host cannot tell it from a board.
#include <csignal>
#include <memory>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "app/device_application.hpp"
#include "platform/posix/file_storage.hpp"
#include "platform/posix/posix_clock.hpp"
#include "platform/posix/pty_link.hpp"
#include "platform/posix/replay_imu.hpp"
#include "platform/posix/tcp_link.hpp"
#include "platform/posix/simulated_imu.hpp"
#include "platform/posix/udp_link.hpp"

using namespace strapdown;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

struct Options {
    std::string host = "127.0.0.1";
    uint16_t port = 14550;
    uint16_t listenPort = 0;
    double rate = 200.0;
    double duration = 0.0;  // s of device time; 0 = until stopped
    bool fast = false;
    uint32_t seed = 1;
    Motion motion = Motion::Tumble;
    bool magnetometer = true;
    EstimatorKind estimator = EstimatorKind::Mekf;
    uint8_t systemId = 1;
    std::string storage;  // settings file; empty: in memory
    bool pty = false;     // a pseudo-terminal instead of UDP
    int tcpPort = -1;     // a TCP server instead of UDP (0: any free port)
    bool distort = false;     // add the simulator's known sensor errors (for calibration)
    std::string replay;       // raw-count CSV to replay instead of the simulation
    bool rateGiven = false;   // otherwise the stored SD_RATE_HZ
    bool portGiven = false;   // otherwise the stored LNK_UDP_PORT
    std::string ptyLink;  // fixed name for the pty (a symlink)
};

int usage(const char* message) {
    std::fprintf(stderr,
                 "virtual-board: %s\n"
                 "usage: strapdown-virtual-board [--udp HOST:PORT | --tcp PORT | --pty [--pty-link PATH]] [--listen PORT]\n"
                 "       [--rate HZ] [--duration S]\n"
                 "       [--fast] [--seed N] [--motion tumble|still|turn|poses] [--no-mag] [--estimator mekf|aqua-kf]\n"
                 "       [--system-id N] [--storage FILE] [--distort] [--replay-csv FILE]\n",
                 message);
    return 2;
}

bool parseNumber(const char* text, double& out) {
    char* end = nullptr;
    out = std::strtod(text, &end);
    return end != text && *end == '\0';
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        double number = 0;
        if (a == "--fast") {
            o.fast = true;
        } else if (a == "--no-mag") {
            o.magnetometer = false;
        } else if (a == "--pty") {
            o.pty = true;
        } else if (a == "--distort") {
            o.distort = true;
        } else if (!hasValue) {
            return usage(("unknown or incomplete option " + a).c_str());
        } else if (a == "--udp") {
            const std::string v = argv[++i];
            const size_t colon = v.rfind(':');
            if (colon == std::string::npos || !parseNumber(v.c_str() + colon + 1, number) || number < 1 || number > 65535)
                return usage("--udp wants HOST:PORT, e.g. 127.0.0.1:14550");
            o.host = v.substr(0, colon);
            o.port = uint16_t(number);
            o.portGiven = true;
        } else if (a == "--listen") {
            if (!parseNumber(argv[++i], number) || number < 0 || number > 65535) return usage("--listen wants a port");
            o.listenPort = uint16_t(number);
        } else if (a == "--rate") {
            if (!parseNumber(argv[++i], number) || number < 1 || number > 5000) return usage("--rate wants 1..5000 Hz");
            o.rate = number;
            o.rateGiven = true;
        } else if (a == "--duration") {
            if (!parseNumber(argv[++i], number) || number < 0) return usage("--duration wants seconds ≥ 0");
            o.duration = number;
        } else if (a == "--seed") {
            if (!parseNumber(argv[++i], number) || number < 0) return usage("--seed wants a number");
            o.seed = uint32_t(number);
        } else if (a == "--system-id") {
            if (!parseNumber(argv[++i], number) || number < 1 || number > 255) return usage("--system-id wants 1..255");
            o.systemId = uint8_t(number);
        } else if (a == "--replay-csv") {
            o.replay = argv[++i];
        } else if (a == "--tcp") {
            if (!parseNumber(argv[++i], number) || number < 0 || number > 65535) return usage("--tcp wants a port");
            o.tcpPort = int(number);
        } else if (a == "--pty-link") {
            o.ptyLink = argv[++i];
            o.pty = true;
        } else if (a == "--storage") {
            o.storage = argv[++i];
        } else if (a == "--motion") {
            const std::string v = argv[++i];
            if (v == "tumble") o.motion = Motion::Tumble;
            else if (v == "still") o.motion = Motion::Still;
            else if (v == "turn") o.motion = Motion::Turn;
            else if (v == "poses") o.motion = Motion::Poses;
            else return usage("--motion is tumble, still, turn or poses");
        } else if (a == "--estimator") {
            const std::string v = argv[++i];
            if (v == "mekf") o.estimator = EstimatorKind::Mekf;
            else if (v == "aqua-kf") o.estimator = EstimatorKind::AquaKalmanFilter;
            else return usage("--estimator is mekf or aqua-kf");
        } else {
            return usage(("unknown option " + a).c_str());
        }
    }

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    // Settings the board applies at boot (the sample rate, its UDP port), unless given here.
    FileStorage storage(o.storage);
    {
        DeviceSettings stored;
        if (loadSettings(&storage, stored) == SettingsLoad::Loaded) {
            if (!o.rateGiven) o.rate = stored.sampleRateHz;
            if (!o.portGiven) o.port = stored.udpPort;
        }
    }

    // Only the chosen link is opened (a UDP socket binds a port, a pty creates a device).
    const bool tcp = o.tcpPort >= 0;
    std::unique_ptr<UdpLink> udp;
    std::unique_ptr<PtyLink> pty;
    std::unique_ptr<TcpServerLink> tcpServer;
    Link* chosen = nullptr;
    std::string error;
    if (o.pty) {
        pty.reset(new PtyLink(o.ptyLink));
        if (pty->ok()) chosen = pty.get(); else error = pty->error();
    } else if (tcp) {
        tcpServer.reset(new TcpServerLink(uint16_t(o.tcpPort)));
        if (tcpServer->ok()) chosen = tcpServer.get(); else error = tcpServer->error();
    } else {
        udp.reset(new UdpLink(o.host, o.port, o.listenPort));
        if (udp->ok()) chosen = udp.get(); else error = udp->error();
    }
    if (chosen == nullptr) {
        std::fprintf(stderr, "virtual-board: %s\n", error.c_str());
        return 1;
    }
    Link& link = *chosen;

    SteadyClock realClock;
    SimulatedClock simulatedClock;
    const Clock& clock = o.fast ? static_cast<const Clock&>(simulatedClock) : static_cast<const Clock&>(realClock);

    SimulationSettings simulation;
    simulation.rateHz = o.rate;
    simulation.seed = o.seed;
    simulation.motion = o.motion;
    simulation.magnetometer = o.magnetometer;
    simulation.distort = o.distort;
    SimulatedImu simulated(simulation, clock);
    std::unique_ptr<ReplayImu> replay;
    if (!o.replay.empty()) {
        replay.reset(new ReplayImu(o.replay, clock));
        if (!replay->ok()) {
            std::fprintf(stderr, "virtual-board: %s\n", replay->error().c_str());
            return 1;
        }
        o.rate = replay->rateHz();  // a replay runs at its recording's rate
    }
    Imu& imu = replay ? static_cast<Imu&>(*replay) : static_cast<Imu&>(simulated);
    const auto nextSampleUs = [&]() { return replay ? replay->nextSampleUs() : simulated.nextSampleUs(); };

    DeviceConfig config;
    config.systemId = o.systemId;
    config.nominalSamplePeriod = float(1.0 / o.rate);
    config.linkIsUsbSerial = o.pty;  // the pty stands for the board's USB port
    config.defaults.estimator = uint8_t(o.estimator);
    config.defaults.calibration.accelerometer = makeAccelerometerCalibration(kSimAccelerometerSensitivity);
    config.defaults.calibration.gyroscope = makeGyroscopeCalibration(kSimGyroscopeSensitivity);
    config.defaults.calibration.magnetometer = makeMagnetometerCalibration(kSimMagnetometerSensitivity);
    config.defaults.sampleRateHz = float(o.rate);

    if (tcp) {
        std::fprintf(stderr, "virtual-board: MAVLink on TCP port %u, %g Hz%s\n", unsigned(tcpServer->port()), o.rate,
                     o.fast ? ", as fast as possible" : "");
    } else if (o.pty) {
        std::fprintf(stderr, "virtual-board: MAVLink on serial port %s%s%s, %g Hz%s\n", pty->path().c_str(),
                     o.ptyLink.empty() ? "" : " = ", o.ptyLink.c_str(), o.rate, o.fast ? ", as fast as possible" : "");
    } else {
        std::fprintf(stderr, "virtual-board: MAVLink over UDP to %s:%u from port %u, %g Hz%s\n", o.host.c_str(),
                     unsigned(o.port), unsigned(udp->localPort()), o.rate, o.fast ? ", as fast as possible" : "");
    }
    std::fflush(stderr);

    const uint64_t endUs = o.duration > 0 ? uint64_t(o.duration * 1e6) : UINT64_MAX;
    uint32_t samples = 0, dropped = 0;
    bool running = true;
    while (running && !g_stop) {
        // One "power cycle": the application starts from storage, as a board does after reset.
        DeviceApplication app(imu, link, clock, config, &storage);
        std::fprintf(stderr, "virtual-board: %s\n", describe(app.settingsLoad()));
        while (!g_stop && !app.rebootRequested()) {
            const uint64_t next = nextSampleUs();
            if (next > endUs) {
                running = false;
                break;
            }
            if (o.fast) {
                simulatedClock.set(next);
            } else {
                const uint64_t now = clock.microseconds();
                if (now + 200 < next) std::this_thread::sleep_for(std::chrono::microseconds(next - now - 100));
            }
            app.step();
        }
        samples += app.samplesProcessed();
        dropped += app.bytesDropped();
        if (app.rebootRequested()) std::fprintf(stderr, "virtual-board: rebooting\n");
    }
    std::fprintf(stderr, "virtual-board: stopped after %u samples (%u bytes the link refused)\n", samples, dropped);
    return 0;
}
