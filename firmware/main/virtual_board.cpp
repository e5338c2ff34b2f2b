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
#include "platform/posix/board_options.hpp"
#include "platform/posix/file_storage.hpp"
#include "platform/posix/parent_watch.hpp"
#include "platform/posix/posix_clock.hpp"
#include "platform/posix/replay_imu.hpp"
#include "platform/posix/simulated_imu.hpp"

using namespace strapdown;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

struct Options {
    BoardOptions board;     // link, rate, estimator, system id, storage (shared with the Linux board)
    double duration = 0.0;  // s of device time; 0 = until stopped
    bool fast = false;
    uint32_t seed = 1;
    Motion motion = Motion::Tumble;
    bool magnetometer = true;
    bool distort = false;     // add the simulator's known sensor errors (for calibration)
    std::string replay;       // raw-count CSV to replay instead of the simulation
    ThermalProfile thermal;   // die temperature and the gyroscope bias it moves
    MagneticEvents magnetic;  // a hard-iron change, a passing magnet
};

// "A:B" as two numbers.
bool parsePair(const char* text, double& a, double& b) {
    const char* colon = std::strchr(text, ':');
    if (!colon) return false;
    return parseNumber(std::string(text, colon).c_str(), a) && parseNumber(colon + 1, b);
}

int usage(const char* message) {
    std::fprintf(stderr,
                 "virtual-board: %s\n"
                 "usage: strapdown-virtual-board %s\n"
                 "       [--duration S] [--fast] [--seed N] [--motion tumble|still|turn|poses] [--no-mag]\n"
                 "       [--distort] [--replay-csv FILE] [--warm-up RISE_C:TAU_S] [--heat-gun AT_S:RISE_C]\n"
                 "       [--hard-iron-change AT_S:FRACTION] [--magnet AT_S]\n",
                 message, kBoardOptionsUsage);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        std::string error;
        const OptionParse shared = parseBoardOption(argc, argv, i, o.board, error);
        if (shared == OptionParse::Bad) return usage(error.c_str());
        if (shared == OptionParse::Taken) continue;
        const std::string a = argv[i];
        const bool hasValue = i + 1 < argc;
        double number = 0;
        if (a == "--fast") {
            o.fast = true;
        } else if (a == "--no-mag") {
            o.magnetometer = false;
        } else if (a == "--distort") {
            o.distort = true;
        } else if (!hasValue) {
            return usage(("unknown or incomplete option " + a).c_str());
        } else if (a == "--duration") {
            if (!parseNumber(argv[++i], number) || number < 0) return usage("--duration wants seconds ≥ 0");
            o.duration = number;
        } else if (a == "--seed") {
            if (!parseNumber(argv[++i], number) || number < 0) return usage("--seed wants a number");
            o.seed = uint32_t(number);
        } else if (a == "--replay-csv") {
            o.replay = argv[++i];
        } else if (a == "--warm-up") {
            double rise = 0, tau = 0;
            if (!parsePair(argv[++i], rise, tau) || tau <= 0) return usage("--warm-up wants RISE_C:TAU_S, e.g. 25:200");
            o.thermal.warmUpRise = rise;
            o.thermal.warmUpTimeConstant = tau;
        } else if (a == "--heat-gun") {
            double at = 0, rise = 0;
            if (!parsePair(argv[++i], at, rise) || at < 0) return usage("--heat-gun wants AT_S:RISE_C, e.g. 120:15");
            o.thermal.stepTime = at;
            o.thermal.stepRise = rise;
        } else if (a == "--hard-iron-change") {
            double at = 0, fraction = 0;
            if (!parsePair(argv[++i], at, fraction) || at < 0) return usage("--hard-iron-change wants AT_S:FRACTION, e.g. 30:0.3");
            o.magnetic.hardIronChangeTime = at;
            // A fixed direction, `fraction` of the simulated earth field (49.2 µT).
            o.magnetic.hardIronChange = Vector3T<double>(0.6, -0.5, 0.62).normalized() * (fraction * 49.244);
        } else if (a == "--magnet") {
            if (!parseNumber(argv[++i], number) || number < 0) return usage("--magnet wants the time of its pass, s");
            o.magnetic.magnetTime = number;
        } else if (a == "--motion") {
            const std::string v = argv[++i];
            if (v == "tumble") o.motion = Motion::Tumble;
            else if (v == "still") o.motion = Motion::Still;
            else if (v == "turn") o.motion = Motion::Turn;
            else if (v == "poses") o.motion = Motion::Poses;
            else return usage("--motion is tumble, still, turn or poses");
        } else {
            return usage(("unknown option " + a).c_str());
        }
    }

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    std::signal(SIGHUP, onSignal);
    endWithParent();

    // Settings the board applies at boot (the sample rate, its UDP port), unless given here.
    FileStorage storage(o.board.storage);
    DeviceSettings stored;
    if (loadSettings(&storage, stored) == SettingsLoad::Loaded)
        applyStoredSettings(stored.sampleRateHz, stored.udpPort, o.board);

    BoardLink boardLink;
    std::string error;
    if (!boardLink.open(o.board, error)) {
        std::fprintf(stderr, "virtual-board: %s\n", error.c_str());
        return 1;
    }
    Link& link = boardLink.link();

    SteadyClock realClock;
    SimulatedClock simulatedClock;
    const Clock& clock = o.fast ? static_cast<const Clock&>(simulatedClock) : static_cast<const Clock&>(realClock);

    SimulationSettings simulation;
    simulation.rateHz = o.board.rate;
    simulation.seed = o.seed;
    simulation.motion = o.motion;
    simulation.magnetometer = o.magnetometer;
    simulation.distort = o.distort;
    simulation.thermal = o.thermal;
    simulation.magnetic = o.magnetic;
    SimulatedImu simulated(simulation, clock);
    std::unique_ptr<ReplayImu> replay;
    if (!o.replay.empty()) {
        replay.reset(new ReplayImu(o.replay, clock));
        if (!replay->ok()) {
            std::fprintf(stderr, "virtual-board: %s\n", replay->error().c_str());
            return 1;
        }
        o.board.rate = replay->rateHz();  // a replay runs at its recording's rate
    }
    Imu& imu = replay ? static_cast<Imu&>(*replay) : static_cast<Imu&>(simulated);
    const auto nextSampleUs = [&]() { return replay ? replay->nextSampleUs() : simulated.nextSampleUs(); };

    DeviceConfig config;
    config.systemId = o.board.systemId;
    config.nominalSamplePeriod = float(1.0 / o.board.rate);
    config.linkIsUsbSerial = o.board.pty;  // the pty stands for the board's USB port
    config.defaults.estimator = uint8_t(o.board.estimator);
    config.defaults.accelerometerSensitivity = kSimAccelerometerSensitivity;
    config.defaults.gyroscopeSensitivity = kSimGyroscopeSensitivity;
    config.defaults.magnetometerSensitivity = kSimMagnetometerSensitivity;
    config.defaults.sampleRateHz = float(o.board.rate);

    std::fprintf(stderr, "virtual-board: %s, %g Hz%s\n", boardLink.describe(o.board).c_str(), o.board.rate,
                 o.fast ? ", as fast as possible" : "");
    std::fflush(stderr);

    const uint64_t endUs = o.duration > 0 ? uint64_t(o.duration * 1e6) : UINT64_MAX;
    uint32_t samples = 0, dropped = 0;
    bool running = true;
    while (running && !g_stop) {
        // One "power cycle": the application starts from storage, as a board does after reset.
        DeviceApplication app(imu, link, clock, config, &storage);
        std::fprintf(stderr, "virtual-board: %s\n", plainText(describe(app.settingsLoad())));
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
