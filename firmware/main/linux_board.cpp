// The Linux board: the device application on a Linux computer with an IMU on its I²C pins (a
// Raspberry Pi, say): the same firmware as the virtual board — links, settings file, clock and
// command line shared with it (platform/posix/board_options.hpp) — with a real MPU-6050,
// MPU-9250 or ICM-20948 read through /dev/i2c-N instead of the simulation.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>

#include "app/device_application.hpp"
#include "drivers/ak8963.hpp"
#include "drivers/icm20948.hpp"
#include "drivers/mpu6050.hpp"
#include "drivers/mpu9250.hpp"
#include "platform/linux/i2c_dev_bus.hpp"
#include "platform/posix/board_options.hpp"
#include "platform/posix/file_storage.hpp"
#include "platform/posix/posix_clock.hpp"

using namespace strapdown;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) { g_stop = 1; }

enum class ImuKind { Mpu6050, Mpu9250, Icm20948 };

struct Options {
    BoardOptions board;  // link, rate, estimator, system id, storage (shared with the virtual board)
    int i2cBus = 1;      // /dev/i2c-1: the Raspberry Pi's pins 3 and 5
    ImuKind imu = ImuKind::Mpu6050;
    uint8_t address = 0x68;
    double duration = 0.0;  // s; 0 = until stopped
};

int usage(const char* message) {
    std::fprintf(stderr,
                 "linux-board: %s\n"
                 "usage: strapdown-linux-board [--i2c-bus N] [--imu mpu6050|mpu9250|icm20948] [--address 0x68]\n"
                 "       %s\n"
                 "       [--duration S]\n",
                 message, kBoardOptionsUsage);
    return 2;
}

// The chosen driver, whichever it is, with what the application needs to know about it.
struct BoardImu {
    std::unique_ptr<Imu> imu;
    InvensenseModel model = InvensenseModel::None;
    uint8_t whoAmI = 0;
    float accelerometerSensitivity = 0, gyroscopeSensitivity = 0, magnetometerSensitivity = 0;
    std::string magnetometer;  // what became of the magnetometer, for the start-up line
};

BoardImu startImu(const Options& o, RegisterBus& bus, const Clock& clock) {
    BoardImu result;
    if (o.imu == ImuKind::Icm20948) {
        Icm20948Settings settings;
        settings.address = o.address;
        settings.sampleRateHz = uint16_t(o.board.rate);
        std::unique_ptr<Icm20948> icm(new Icm20948(bus, clock, settings));
        result.model = icm->begin();
        result.whoAmI = icm->whoAmI();
        result.accelerometerSensitivity = icm->accelerometerSensitivity();
        result.gyroscopeSensitivity = icm->gyroscopeSensitivity();
        result.magnetometerSensitivity = Icm20948::kMagnetometerSensitivity;
        char line[96];
        std::snprintf(line, sizeof line, icm->magnetometerPresent() ? "AK09916 magnetometer" :
                      "no AK09916 answered (WIA2 0x%02X): 6D", unsigned(icm->magnetometerWhoAmI()));
        result.magnetometer = line;
        result.imu = std::move(icm);
        return result;
    }
    Mpu6050Settings settings;
    settings.address = o.address;
    settings.sampleRateHz = uint16_t(o.board.rate);
    if (o.imu == ImuKind::Mpu9250) {
        std::unique_ptr<Mpu9250> mpu(new Mpu9250(bus, clock, settings));
        result.model = mpu->begin();
        result.whoAmI = mpu->inertial().whoAmI();
        result.accelerometerSensitivity = mpu->inertial().accelerometerSensitivity();
        result.gyroscopeSensitivity = mpu->inertial().gyroscopeSensitivity();
        result.magnetometerSensitivity = Ak8963::kSensitivity;
        result.magnetometer = mpu->magnetometerPresent() ? "AK8963 magnetometer" : "no AK8963 answered: 6D";
        result.imu = std::move(mpu);
        return result;
    }
    std::unique_ptr<Mpu6050> mpu(new Mpu6050(bus, clock, settings));
    result.model = mpu->begin();
    result.whoAmI = mpu->whoAmI();
    result.accelerometerSensitivity = mpu->accelerometerSensitivity();
    result.gyroscopeSensitivity = mpu->gyroscopeSensitivity();
    result.magnetometerSensitivity = 0.15f;  // unused: no magnetometer
    result.magnetometer = "6D";
    result.imu = std::move(mpu);
    return result;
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
        if (i + 1 >= argc) return usage(("unknown or incomplete option " + a).c_str());
        const char* value = argv[++i];
        double number = 0;
        if (a == "--i2c-bus") {
            if (!parseNumber(value, number) || number < 0 || number > 1023) return usage("--i2c-bus wants a bus number, e.g. 1");
            o.i2cBus = int(number);
        } else if (a == "--imu") {
            const std::string v = value;
            if (v == "mpu6050") o.imu = ImuKind::Mpu6050;
            else if (v == "mpu9250") o.imu = ImuKind::Mpu9250;
            else if (v == "icm20948") o.imu = ImuKind::Icm20948;
            else return usage("--imu is mpu6050, mpu9250 or icm20948");
        } else if (a == "--address") {
            char* end = nullptr;
            const long address = std::strtol(value, &end, 0);  // 0x68 or 104
            if (end == value || *end != '\0' || address < 0x03 || address > 0x77)
                return usage("--address wants a 7-bit I2C address, e.g. 0x68");
            o.address = uint8_t(address);
        } else if (a == "--duration") {
            if (!parseNumber(value, number) || number < 0) return usage("--duration wants seconds ≥ 0");
            o.duration = number;
        } else {
            return usage(("unknown option " + a).c_str());
        }
    }

    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);

    FileStorage storage(o.board.storage);
    DeviceSettings stored;
    if (loadSettings(&storage, stored) == SettingsLoad::Loaded)
        applyStoredSettings(stored.sampleRateHz, stored.udpPort, o.board);

    const double fastestHz = o.imu == ImuKind::Icm20948 ? 1100.0 : 1000.0;  // the parts' largest output rates
    if (o.board.rate > fastestHz) {
        std::fprintf(stderr, "linux-board: %g Hz is more than the IMU gives; %g Hz\n", o.board.rate, fastestHz);
        o.board.rate = fastestHz;
    }

    I2cDevBus bus(o.i2cBus);
    if (!bus.ok()) {
        std::fprintf(stderr, "linux-board: %s\n", bus.error().c_str());
        return 1;
    }
    SteadyClock clock;
    BoardImu imu = startImu(o, bus, clock);
    if (imu.model == InvensenseModel::None) {
        std::fprintf(stderr, "linux-board: nothing answered at 0x%02X on %s: %s\n", unsigned(o.address),
                     bus.path().c_str(), describeTransferError(bus.lastErrno()));
        return 1;
    }
    if (imu.model == InvensenseModel::Unknown) {
        std::fprintf(stderr, "linux-board: the device at 0x%02X on %s has WHO_AM_I 0x%02X, not a part this driver knows\n",
                     unsigned(o.address), bus.path().c_str(), unsigned(imu.whoAmI));
        return 1;
    }
    if (!imu.imu->healthy()) {
        std::fprintf(stderr, "linux-board: %s at 0x%02X on %s did not accept its configuration\n", modelName(imu.model),
                     unsigned(o.address), bus.path().c_str());
        return 1;
    }
    std::fprintf(stderr, "linux-board: %s (WHO_AM_I 0x%02X) at 0x%02X on %s, %s\n", modelName(imu.model),
                 unsigned(imu.whoAmI), unsigned(o.address), bus.path().c_str(), imu.magnetometer.c_str());

    BoardLink boardLink;
    std::string error;
    if (!boardLink.open(o.board, error)) {
        std::fprintf(stderr, "linux-board: %s\n", error.c_str());
        return 1;
    }

    DeviceConfig config;
    config.systemId = o.board.systemId;
    config.nominalSamplePeriod = float(1.0 / o.board.rate);
    config.linkIsUsbSerial = o.board.pty;
    config.defaults.estimator = uint8_t(o.board.estimator);
    config.defaults.accelerometerSensitivity = imu.accelerometerSensitivity;
    config.defaults.gyroscopeSensitivity = imu.gyroscopeSensitivity;
    config.defaults.magnetometerSensitivity = imu.magnetometerSensitivity;
    config.defaults.sampleRateHz = float(o.board.rate);
    std::fprintf(stderr, "linux-board: %s, %g Hz\n", boardLink.describe(o.board).c_str(), o.board.rate);
    std::fflush(stderr);

    // Between samples the loop polls data-ready a few times per sample period.
    const auto poll = std::chrono::microseconds(int64_t(1e6 / o.board.rate / 4));
    const uint64_t endUs = o.duration > 0 ? uint64_t(o.duration * 1e6) : UINT64_MAX;
    uint32_t samples = 0;
    bool healthy = true;
    while (!g_stop && clock.microseconds() < endUs) {
        // One "power cycle": the application starts from storage, as a board does after reset.
        DeviceApplication app(*imu.imu, boardLink.link(), clock, config, &storage);
        std::fprintf(stderr, "linux-board: %s\n", plainText(describe(app.settingsLoad())));
        while (!g_stop && !app.rebootRequested() && clock.microseconds() < endUs) {
            if (!app.step()) std::this_thread::sleep_for(poll);
            // The driver retries and re-initialises a part that stops answering (SYS_STATUS says so
            // to the host); the journal gets one line when it goes and one when it is back.
            if (imu.imu->healthy() != healthy) {
                healthy = !healthy;
                if (healthy) std::fprintf(stderr, "linux-board: IMU answering again\n");
                else std::fprintf(stderr, "linux-board: IMU stopped answering (%s); retrying\n",
                                  describeTransferError(bus.lastErrno()));
                std::fflush(stderr);
            }
        }
        samples += app.samplesProcessed();
        if (app.rebootRequested()) std::fprintf(stderr, "linux-board: rebooting\n");
    }
    std::fprintf(stderr, "linux-board: stopped after %u samples (IMU %s)\n", samples,
                 imu.imu->healthy() ? "healthy" : "unhealthy");
    return 0;
}
