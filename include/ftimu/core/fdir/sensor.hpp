// The sensors of one IMU as the fault monitor, the simulator's faults and the logs
// name them (accel, gyro, mag, and link for the whole row). Its own small header so
// that the simulator can use it without the voter's types.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "ftimu/core/config/setting.hpp"

namespace ftimu {

enum class Sensor : std::uint8_t { kAccel = 0, kGyro = 1, kMag = 2, kLink = 3 };
inline constexpr int kSensorCount = 4;

// The one name table: --events, the daemon's log, the simulator's `sensor=` and the
// benchmarks' tables, through to_string and choice_value (setting.hpp).
inline constexpr std::array<SettingChoice<Sensor>, kSensorCount> kSensorNames = {
    {{"accel", Sensor::kAccel},
     {"gyro", Sensor::kGyro},
     {"mag", Sensor::kMag},
     {"link", Sensor::kLink}}};
constexpr std::span<const SettingChoice<Sensor>> setting_choices(Sensor) {
  return kSensorNames;
}

}  // namespace ftimu
