// Python binding of the estimator core (module strapdown._core). The Python side runs the very
// same C++ as the firmware: per-sample objects, and batch calls that loop over a whole recording
// in C++ with the GIL released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "app/parameter_table.hpp"
#include "app/stream_table.hpp"
#include "core/aqua.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "core/compensation.hpp"
#include "core/estimator_flags.hpp"
#include "core/multiplicative_kalman_filter.hpp"
#include "core/thermal_gyro_bias.hpp"
#include "protocol/telemetry_frames.hpp"

namespace nb = nanobind;
using namespace strapdown;

namespace {

using InputN3 = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;
using Input3 = nb::ndarray<const double, nb::shape<3>, nb::c_contig, nb::device::cpu>;
using Input4 = nb::ndarray<const double, nb::shape<4>, nb::c_contig, nb::device::cpu>;
using Input33 = nb::ndarray<const double, nb::shape<3, 3>, nb::c_contig, nb::device::cpu>;

template <typename T, size_t Cols> nb::ndarray<nb::numpy, T> newArray(size_t rows, T** data) {
    T* buffer = new T[rows * Cols > 0 ? rows * Cols : 1];
    nb::capsule owner(buffer, [](void* p) noexcept { delete[] static_cast<T*>(p); });
    *data = buffer;
    if (Cols == 1) return nb::ndarray<nb::numpy, T>(buffer, {rows}, owner);
    return nb::ndarray<nb::numpy, T>(buffer, {rows, Cols}, owner);
}

template <typename S> Vector3T<S> vec3(const double* p) { return Vector3T<S>(S(p[0]), S(p[1]), S(p[2])); }

template <typename S> nb::ndarray<nb::numpy, double> toArray(const Vector4T<S>& q) {
    double* d;
    auto out = newArray<double, 1>(4, &d);
    for (int i = 0; i < 4; ++i) d[i] = double(q(i));
    return out;
}

void checkSameLength(const InputN3& a, const InputN3& b, const char* what) {
    if (a.shape(0) != b.shape(0))
        throw nb::value_error((std::string(what) + ": arrays must have the same number of rows").c_str());
}

// Whole recording through one filter: returns (N×4 quaternions, N flags).
template <typename Filter, typename Parameters>
nb::tuple runFilter(InputN3 gyr, InputN3 acc, std::optional<InputN3> mag, double dt, const Parameters& parameters) {
    using S = typename Filter::Vector3::Scalar;
    checkSameLength(gyr, acc, "gyr and acc");
    if (mag) checkSameLength(gyr, *mag, "gyr and mag");
    const size_t n = gyr.shape(0);
    double* q;
    uint16_t* flags;
    auto quaternions = newArray<double, 4>(n, &q);
    auto flagArray = newArray<uint16_t, 1>(n, &flags);
    const double* g = gyr.data();
    const double* a = acc.data();
    const double* m = mag ? mag->data() : nullptr;
    {
        nb::gil_scoped_release release;
        Filter filter(parameters);
        for (size_t i = 0; i < n; ++i) {
            flags[i] = m ? filter.update(vec3<S>(g + 3 * i), vec3<S>(a + 3 * i), vec3<S>(m + 3 * i), S(dt))
                         : filter.update(vec3<S>(g + 3 * i), vec3<S>(a + 3 * i), S(dt));
            const Vector4T<S>& qi = filter.quaternion();
            for (int k = 0; k < 4; ++k) q[4 * i + k] = filter.initialized() ? double(qi(k)) : NAN;
        }
    }
    return nb::make_tuple(quaternions, flagArray);
}

// AQUA on every row: returns (N×4 quaternions, N status codes); NaN rows where acc is invalid.
template <typename S> nb::tuple runAqua(InputN3 acc, std::optional<InputN3> mag) {
    if (mag) checkSameLength(acc, *mag, "acc and mag");
    const size_t n = acc.shape(0);
    double* q;
    uint8_t* status;
    auto quaternions = newArray<double, 4>(n, &q);
    auto statusArray = newArray<uint8_t, 1>(n, &status);
    const double* a = acc.data();
    const double* m = mag ? mag->data() : nullptr;
    {
        nb::gil_scoped_release release;
        for (size_t i = 0; i < n; ++i) {
            Vector4T<S> qi;
            const AquaStatus s = m ? aqua9D<S>(vec3<S>(a + 3 * i), vec3<S>(m + 3 * i), qi) : aqua6D<S>(vec3<S>(a + 3 * i), qi);
            status[i] = static_cast<uint8_t>(s);
            for (int k = 0; k < 4; ++k) q[4 * i + k] = s == AquaStatus::AccelerometerInvalid ? NAN : double(qi(k));
        }
    }
    return nb::make_tuple(quaternions, statusArray);
}

// A filter with the parameters it was set with, for Python's `parameters` property: the core
// filters need not keep a copy of the whole parameter struct (the MEKF keeps only what its update
// reads; on the ATmega328P the device's settings hold them already).
template <typename Filter, typename Parameters> struct FilterWithParameters : Filter {
    explicit FilterWithParameters(const Parameters& p) : Filter(p), parameters(p) {}
    void setParameters(const Parameters& p) {
        Filter::setParameters(p);
        parameters = p;
    }
    Parameters parameters;
};

template <typename Filter, typename Parameters> void bindFilter(nb::module_& m, const char* name, const char* doc) {
    using S = typename Filter::Vector3::Scalar;
    using Bound = FilterWithParameters<Filter, Parameters>;
    nb::class_<Bound>(m, name, doc)
        .def(nb::init<const Parameters&>(), nb::arg("parameters") = Parameters())
        .def(
            "update",
            [](Bound& f, Input3 gyr, Input3 acc, std::optional<Input3> mag, double dt) -> uint16_t {
                return mag ? f.update(vec3<S>(gyr.data()), vec3<S>(acc.data()), vec3<S>(mag->data()), S(dt))
                           : f.update(vec3<S>(gyr.data()), vec3<S>(acc.data()), S(dt));
            },
            nb::arg("gyr"), nb::arg("acc"), nb::arg("mag").none(), nb::arg("dt"),
            "One step: gyr [rad/s], acc [m/s²], mag [µT] or None (6D), dt [s]. Returns the step's flags.")
        .def("reset", [](Bound& f) { f.reset(); })
        .def(
            "set_quaternion", [](Bound& f, Input4 q) {
                const double* d = q.data();
                return f.setQuaternion(Vector4T<S>(S(d[0]), S(d[1]), S(d[2]), S(d[3])));
            },
            nb::arg("q"))
        .def_prop_ro("initialized", [](const Bound& f) { return f.initialized(); })
        .def_prop_ro("quaternion", [](const Bound& f) { return toArray<S>(f.quaternion()); },
                     nb::rv_policy::move, "q_EB (w, x, y, z): body → ENU earth")
        .def_prop_ro("euler_angles", [](const Bound& f) {
            const Vector3T<S> e = f.eulerAngles();
            double* d;
            auto out = newArray<double, 1>(3, &d);
            for (int i = 0; i < 3; ++i) d[i] = double(e(i));
            return out;
        }, nb::rv_policy::move, "(roll, pitch, yaw) [rad], intrinsic z-y'-x'' in ENU")
        .def_prop_ro("covariance", [](const Bound& f) {
            constexpr size_t n = std::remove_reference_t<decltype(f.covariance())>::RowsAtCompileTime;
            double* d;
            auto out = newArray<double, n>(n, &d);
            for (int r = 0; r < n; ++r)
                for (int c = 0; c < n; ++c) d[n * r + c] = double(f.covariance()(r, c));
            return out;
        }, nb::rv_policy::move)
        .def_prop_ro("flags", [](const Bound& f) { return f.flags(); })
        .def_prop_ro("at_rest", [](const Bound& f) { return f.atRest(); })
        .def_prop_ro("gyroscope_bias", [](const Bound& f) {
            const Vector3T<S>& b = f.gyroscopeBias();
            double* d;
            auto out = newArray<double, 1>(3, &d);
            for (int i = 0; i < 3; ++i) d[i] = double(b(i));
            return out;
        }, nb::rv_policy::move, "rad/s, measured at rest (eq. 3)")
        .def_prop_ro("parameters", [](const Bound& f) { return f.parameters; })
        .def("set_parameters", [](Bound& f, const Parameters& p) { f.setParameters(p); }, nb::arg("parameters"));
}

void copyMatrix(float dst[9], Input33 m) {
    for (int i = 0; i < 9; ++i) dst[i] = float(m.data()[i]);
}

nb::ndarray<nb::numpy, double> compensateRows(InputN3 raw, Input33 matrixA, std::optional<Input33> matrixB,
                                              Input3 bias, int kind) {
    const size_t n = raw.shape(0);
    double* out;
    auto result = newArray<double, 3>(n, &out);
    SensorCalibration c{};
    float b[3] = {float(bias.data()[0]), float(bias.data()[1]), float(bias.data()[2])};
    if (kind == 0) {
        copyMatrix(c.accelerometer.misalignment, matrixA);
        copyMatrix(c.accelerometer.scale, *matrixB);
        std::memcpy(c.accelerometer.bias, b, sizeof b);
    } else if (kind == 1) {
        copyMatrix(c.magnetometer.softIronInverse, matrixA);
        std::memcpy(c.magnetometer.bias, b, sizeof b);
    } else {
        copyMatrix(c.gyroscope.scale, matrixA);
        std::memcpy(c.gyroscope.bias, b, sizeof b);
    }
    const double* r = raw.data();
    for (size_t i = 0; i < n; ++i) {
        const Vector3T<double> in = vec3<double>(r + 3 * i);
        const Vector3T<double> v = kind == 0   ? compensateAccelerometer<double>(c.accelerometer, in)
                                   : kind == 1 ? compensateMagnetometer<double>(c.magnetometer, in)
                                               : compensateGyroscope<double>(c.gyroscope, in);
        for (int k = 0; k < 3; ++k) out[3 * i + k] = v(k);
    }
    return result;
}

// MAVLink frames exactly as the firmware packs them: one HEARTBEAT, then per sample
// ATTITUDE_QUATERNION, ATTITUDE and STRAPDOWN_ESTIMATOR_STATUS. For tests and for replays.
nb::bytes encodeAttitudeFrames(nb::ndarray<const uint64_t, nb::shape<-1>, nb::c_contig, nb::device::cpu> timeUsec,
                               InputN3 rates, nb::ndarray<const double, nb::shape<-1, 4>, nb::c_contig, nb::device::cpu> q,
                               InputN3 bias, uint16_t flags, uint8_t estimator, uint8_t systemId, uint8_t channel) {
    const size_t n = timeUsec.shape(0);
    if (rates.shape(0) != n || q.shape(0) != n || bias.shape(0) != n)
        throw nb::value_error("time_usec, rates, quaternions and bias must have the same number of rows");
    TelemetryFrames frames(systemId, 1, channel);
    std::string out;
    out.reserve((n * 3 + 1) * 64);
    uint8_t buffer[kMaximumFrameLength];
    size_t length = frames.heartbeat(buffer, sizeof buffer, 4 /* MAV_STATE_ACTIVE */);
    out.append(reinterpret_cast<const char*>(buffer), length);
    for (size_t i = 0; i < n; ++i) {
        AttitudeSample sample{};
        sample.timeUsec = timeUsec.data()[i];
        const double* qi = q.data() + 4 * i;
        sample.quaternion = Vector4T<float>(float(qi[0]), float(qi[1]), float(qi[2]), float(qi[3]));
        sample.angularRate = vec3<float>(rates.data() + 3 * i);
        sample.gyroscopeBias = vec3<float>(bias.data() + 3 * i);
        sample.flags = flags;
        sample.estimator = estimator;
        length = frames.attitudeQuaternion(sample, buffer, sizeof buffer);
        out.append(reinterpret_cast<const char*>(buffer), length);
        length = frames.attitude(sample, buffer, sizeof buffer);
        out.append(reinterpret_cast<const char*>(buffer), length);
        length = frames.estimatorStatus(sample, buffer, sizeof buffer);
        out.append(reinterpret_cast<const char*>(buffer), length);
    }
    return nb::bytes(out.data(), out.size());
}

}  // namespace

// The firmware's parameter table, so that the host validates an edit with the device's own ranges.
nb::list parameterTable() {
    static const char* const kTypeNames[] = {"real32", "uint8", "uint16", "uint32"};
    nb::list table;
    for (size_t i = 0; i < parameterCount(); ++i) {
        const ParameterInfo& info = parameterInfo(i);
        table.append(nb::make_tuple(info.name, kTypeNames[size_t(info.type)], info.minimum, info.maximum));
    }
    return table;
}

// The firmware's stream table (firmware/app/stream_table.hpp): (SR_* parameter, MAVLink message
// id, default interval in µs: 0 every estimator step, −1 off), in the firmware's order.
nb::list streamTable() {
    nb::list table;
    for (const StreamInfo& stream : kStreams)
        table.append(nb::make_tuple(stream.parameter, stream.messageId, stream.defaultIntervalUs));
    return table;
}

NB_MODULE(_core, m) {
    m.doc() = "Strapdown estimator core (C++), bound to Python. Quaternions are q_EB = (w, x, y, z), "
              "body → East-North-Up earth frame; units rad/s, m/s², µT, s.";

    nb::class_<AquaKalmanFilterParameters>(m, "AquaKalmanFilterParameters",
                                           "Settings of AQUA-KF (see firmware/core/aqua_kalman_filter.hpp).")
        .def(nb::init<>())
        .def_rw("gyroscope_noise", &AquaKalmanFilterParameters::gyroscopeNoise, "σ_ω, rad/s")
        .def_rw("accelerometer_noise", &AquaKalmanFilterParameters::accelerometerNoise, "σ_a, m/s²")
        .def_rw("magnetometer_noise", &AquaKalmanFilterParameters::magnetometerNoise, "σ_m, µT")
        .def_rw("acceleration_deviation_scale", &AquaKalmanFilterParameters::accelerationDeviationScale,
                "δ_a, m/s² (0 = off)")
        .def_rw("accelerometer_time_constant", &AquaKalmanFilterParameters::accelerometerTimeConstant, "τ_a, s (0 = off)")
        .def_rw("gravity", &AquaKalmanFilterParameters::gravity, "g, m/s²")
        .def_rw("heading_noise_6d", &AquaKalmanFilterParameters::headingNoise6D, "6D pseudo-field σ")
        .def_rw("initial_covariance", &AquaKalmanFilterParameters::initialCovariance, "P₀ scale")
        .def_rw("maximum_angular_rate", &AquaKalmanFilterParameters::maximumAngularRate, "rad/s")
        .def_rw("minimum_acceleration", &AquaKalmanFilterParameters::minimumAcceleration, "m/s²")
        .def_rw("maximum_acceleration", &AquaKalmanFilterParameters::maximumAcceleration, "m/s²")
        .def_rw("minimum_magnetic_field", &AquaKalmanFilterParameters::minimumMagneticField, "µT")
        .def_rw("maximum_magnetic_field", &AquaKalmanFilterParameters::maximumMagneticField, "µT")
        .def_rw("maximum_time_step", &AquaKalmanFilterParameters::maximumTimeStep, "s")
        .def_rw("level_field_with_prediction", &AquaKalmanFilterParameters::levelFieldWithPrediction,
                "heading from the field levelled by the prediction (True) or by the accelerometer (Valenti)")
        .def_rw("magnetic_norm_deviation_scale", &AquaKalmanFilterParameters::magneticNormDeviationScale, "µT (0 = off)")
        .def_rw("magnetic_dip_deviation_scale", &AquaKalmanFilterParameters::magneticDipDeviationScale, "rad (0 = off)")
        .def_rw("magnetic_reference_time_constant", &AquaKalmanFilterParameters::magneticReferenceTimeConstant, "s")
        .def_rw("rest_bias_estimation", &AquaKalmanFilterParameters::restBiasEstimation, "bool")
        .def_rw("rest_gyroscope_threshold", &AquaKalmanFilterParameters::restGyroscopeThreshold, "rad/s")
        .def_rw("rest_accelerometer_threshold", &AquaKalmanFilterParameters::restAccelerometerThreshold, "m/s²")
        .def_rw("rest_minimum_time", &AquaKalmanFilterParameters::restMinimumTime, "s")
        .def_rw("maximum_gyroscope_bias", &AquaKalmanFilterParameters::maximumGyroscopeBias, "rad/s");

    nb::class_<MultiplicativeKalmanFilterParameters>(m, "MultiplicativeKalmanFilterParameters",
                                                     "Settings of the MEKF (firmware/core/multiplicative_kalman_filter.hpp).")
        .def(nb::init<>())
#define STRAPDOWN_MEKF_FIELD(py, cpp, doc) .def_rw(py, &MultiplicativeKalmanFilterParameters::cpp, doc)
        STRAPDOWN_MEKF_FIELD("gyroscope_noise", gyroscopeNoise, "σ_ω, rad/s")
        STRAPDOWN_MEKF_FIELD("bias_random_walk", biasRandomWalk, "σ_b, rad/s/√s")
        STRAPDOWN_MEKF_FIELD("initial_bias_sigma", initialBiasSigma, "rad/s")
        STRAPDOWN_MEKF_FIELD("initial_tilt_sigma", initialTiltSigma, "rad")
        STRAPDOWN_MEKF_FIELD("initial_heading_sigma", initialHeadingSigma, "rad")
        STRAPDOWN_MEKF_FIELD("accelerometer_noise", accelerometerNoise, "σ_a, m/s²")
        STRAPDOWN_MEKF_FIELD("accelerometer_time_constant", accelerometerTimeConstant, "τ_a, s (0 = off)")
        STRAPDOWN_MEKF_FIELD("acceleration_deviation_scale", accelerationDeviationScale, "δ_a, m/s² (0 = off)")
        STRAPDOWN_MEKF_FIELD("motion_bias_acceleration_threshold", motionBiasAccelerationThreshold, "m/s²")
        STRAPDOWN_MEKF_FIELD("magnetometer_noise", magnetometerNoise, "σ_m, µT")
        STRAPDOWN_MEKF_FIELD("magnetic_norm_deviation_scale", magneticNormDeviationScale, "µT (0 = off)")
        STRAPDOWN_MEKF_FIELD("magnetic_dip_deviation_scale", magneticDipDeviationScale, "rad (0 = off)")
        STRAPDOWN_MEKF_FIELD("magnetic_reference_time_constant", magneticReferenceTimeConstant, "s")
        STRAPDOWN_MEKF_FIELD("rest_gyroscope_noise", restGyroscopeNoise, "rad/s")
        STRAPDOWN_MEKF_FIELD("rest_gyroscope_threshold", restGyroscopeThreshold, "rad/s")
        STRAPDOWN_MEKF_FIELD("rest_accelerometer_threshold", restAccelerometerThreshold, "m/s²")
        STRAPDOWN_MEKF_FIELD("rest_minimum_time", restMinimumTime, "s")
        STRAPDOWN_MEKF_FIELD("maximum_gyroscope_bias", maximumGyroscopeBias, "rad/s")
        STRAPDOWN_MEKF_FIELD("gravity", gravity, "m/s²")
        STRAPDOWN_MEKF_FIELD("maximum_angular_rate", maximumAngularRate, "rad/s")
        STRAPDOWN_MEKF_FIELD("minimum_acceleration", minimumAcceleration, "m/s²")
        STRAPDOWN_MEKF_FIELD("maximum_acceleration", maximumAcceleration, "m/s²")
        STRAPDOWN_MEKF_FIELD("minimum_magnetic_field", minimumMagneticField, "µT")
        STRAPDOWN_MEKF_FIELD("maximum_magnetic_field", maximumMagneticField, "µT")
        STRAPDOWN_MEKF_FIELD("maximum_time_step", maximumTimeStep, "s");
#undef STRAPDOWN_MEKF_FIELD

    using AKP = AquaKalmanFilterParameters;
    using MKP = MultiplicativeKalmanFilterParameters;
    bindFilter<AquaKalmanFilterT<float>, AKP>(m, "AquaKalmanFilter", "AQUA-KF in single precision, as on the devices.");
    bindFilter<AquaKalmanFilterT<double>, AKP>(m, "AquaKalmanFilterF64", "AQUA-KF in double precision (reference).");
    bindFilter<MultiplicativeKalmanFilterT<float>, MKP>(m, "MultiplicativeKalmanFilter",
                                                        "MEKF with gyroscope bias, in single precision.");
    bindFilter<MultiplicativeKalmanFilterT<double>, MKP>(m, "MultiplicativeKalmanFilterF64",
                                                         "MEKF with gyroscope bias, in double precision.");

    m.def("run_aqua_kf", &runFilter<AquaKalmanFilterT<float>, AKP>, nb::arg("gyr"), nb::arg("acc"),
          nb::arg("mag").none(), nb::arg("dt"), nb::arg("parameters") = AKP(),
          "Runs AQUA-KF (float) over N samples; returns (N×4 quaternions, N flags).");
    m.def("run_aqua_kf_f64", &runFilter<AquaKalmanFilterT<double>, AKP>, nb::arg("gyr"), nb::arg("acc"),
          nb::arg("mag").none(), nb::arg("dt"), nb::arg("parameters") = AKP(),
          "Runs AQUA-KF (double) over N samples; returns (N×4 quaternions, N flags).");
    m.def("run_mekf", &runFilter<MultiplicativeKalmanFilterT<float>, MKP>, nb::arg("gyr"), nb::arg("acc"),
          nb::arg("mag").none(), nb::arg("dt"), nb::arg("parameters") = MKP(),
          "Runs the MEKF (float) over N samples; returns (N×4 quaternions, N flags).");
    m.def("run_mekf_f64", &runFilter<MultiplicativeKalmanFilterT<double>, MKP>, nb::arg("gyr"), nb::arg("acc"),
          nb::arg("mag").none(), nb::arg("dt"), nb::arg("parameters") = MKP(),
          "Runs the MEKF (double) over N samples; returns (N×4 quaternions, N flags).");
    m.def("aqua", &runAqua<double>, nb::arg("acc"), nb::arg("mag").none() = nb::none(),
          "AQUA per row (double): returns (N×4 quaternions, N status: 0 ok, 1 acc invalid, 2 no heading).");
    m.def("aqua_f32", &runAqua<float>, nb::arg("acc"), nb::arg("mag").none() = nb::none(),
          "AQUA per row in float, as on the devices.");

    m.def("compensate_accelerometer",
          [](InputN3 raw, Input33 misalignment, Input33 scale, Input3 bias) {
              return compensateRows(raw, misalignment, scale, bias, 0);
          },
          nb::arg("raw"), nb::arg("misalignment"), nb::arg("scale"), nb::arg("bias"), "Eq. 1 per row.");
    m.def("compensate_magnetometer",
          [](InputN3 raw, Input33 softIronInverse, Input3 bias) {
              return compensateRows(raw, softIronInverse, std::nullopt, bias, 1);
          },
          nb::arg("raw"), nb::arg("soft_iron_inverse"), nb::arg("bias"), "Eq. 2 per row.");
    m.def("compensate_gyroscope",
          [](InputN3 raw, Input33 scale, Input3 bias) { return compensateRows(raw, scale, std::nullopt, bias, 2); },
          nb::arg("raw"), nb::arg("scale"), nb::arg("bias"), "Eq. 4 per row.");

    m.def("fit_gyro_temperature",
          [](nb::ndarray<const double, nb::shape<-1>, nb::c_contig, nb::device::cpu> temperature, InputN3 meanRate) {
              // The device's own fit (thermal_gyro_bias.hpp) of rest points (T [°C], mean raw rate
              // [counts]): one implementation for the board and the host.
              if (temperature.shape(0) != meanRate.shape(0))
                  throw std::invalid_argument("temperature and mean_rate need as many rows");
              ThermalBiasCollector collector;
              for (size_t i = 0; i < temperature.shape(0); ++i) {
                  const float rate[3] = {float(meanRate(i, 0)), float(meanRate(i, 1)), float(meanRate(i, 2))};
                  collector.addPoint(float(temperature(i)), rate);
              }
              ThermalGyroModel model = makeThermalGyroModel();
              const ThermalFitResult result = collector.fit(model);
              nb::dict out;
              out["accepted"] = result == ThermalFitResult::Ok;
              out["verdict"] = std::string(describe(result));
              out["reference_temperature"] = model.referenceTemperature;
              nb::list coefficients;
              for (const auto& axis : model.coefficients) {
                  nb::list row;
                  for (float c : axis) row.append(c);
                  coefficients.append(row);
              }
              out["coefficients"] = coefficients;
              out["span"] = nb::make_tuple(model.minimumTemperature, model.maximumTemperature);
              out["residual_rms"] = model.residualRms;
              out["points"] = collector.pointCount();
              return out;
          },
          nb::arg("temperature"), nb::arg("mean_rate"),
          "The firmware's gyroscope temperature fit, b(T) = B0 + B1 (T − T0) + B2 (T − T0)² per axis in counts, "
          "of rest points; refused (accepted False, verdict the reason) below its span or point count.");

    m.def("encode_attitude_frames", &encodeAttitudeFrames, nb::arg("time_usec"), nb::arg("rates"),
          nb::arg("quaternions"), nb::arg("bias"), nb::arg("flags") = 1, nb::arg("estimator") = 0,
          nb::arg("system_id") = 1, nb::arg("channel") = 0,
          "MAVLink 2 bytes as the firmware packs them (HEARTBEAT, then ATTITUDE_QUATERNION, ATTITUDE, "
          "STRAPDOWN_ESTIMATOR_STATUS per sample); quaternions q_EB in ENU/FLU, converted to NED/FRD.");

    m.def("parameter_table", &parameterTable,
          "The device's parameters as the firmware defines them (firmware/app/parameter_table.cpp): a list of "
          "(name, type, minimum, maximum), type one of 'real32', 'uint8', 'uint16', 'uint32'. The host validates "
          "edits against the same table the device enforces.");
    m.def("stream_table", &streamTable,
          "The device's streams as the firmware defines them (firmware/app/stream_table.hpp): a list of "
          "(SR_* parameter, MAVLink message id, default interval in µs; 0 every estimator step, -1 off).");

    nb::module_ flags = m.def_submodule("flags", "Estimator step flags (firmware/core/estimator_flags.hpp).");
    flags.attr("INITIALIZED") = int(kFlagInitialized);
    flags.attr("INITIALIZED_NOW") = int(kFlagInitializedNow);
    flags.attr("TIME_STEP_REJECTED") = int(kFlagTimeStepRejected);
    flags.attr("GYROSCOPE_REJECTED") = int(kFlagGyroscopeRejected);
    flags.attr("ACCELEROMETER_REJECTED") = int(kFlagAccelerometerRejected);
    flags.attr("MAGNETOMETER_REJECTED") = int(kFlagMagnetometerRejected);
    flags.attr("MAGNETOMETER_DEGENERATE") = int(kFlagMagnetometerDegenerate);
    flags.attr("MAGNETOMETER_ABSENT") = int(kFlagMagnetometerAbsent);
    flags.attr("CORRECTION_SKIPPED") = int(kFlagCorrectionSkipped);
    flags.attr("NUMERICAL_RESET") = int(kFlagNumericalReset);
    flags.attr("AT_REST") = int(kFlagAtRest);
    flags.attr("MAGNETOMETER_DISTURBED") = int(kFlagMagnetometerDisturbed);
    flags.attr("ACCELEROMETER_DISTURBED") = int(kFlagAccelerometerDisturbed);
}
