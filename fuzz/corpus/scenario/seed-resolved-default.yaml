# ftimu-sim scenario, every value resolved: `ftimu-sim --scenario THIS_FILE` gives the
# same files again. Units: see docs/SIMULATOR.md.
seed: 1
imus: 2
rate: 200  # Hz
duration: 40  # s
profile:
  type: paper
  jitter: 0.3  # deg rms
earth:
  gravity: 9.80665  # m/s²
  field: 48  # µT
  dip: 60  # deg
  declination: 0  # deg
vehicle:
  drag: 0.4  # 1/s
  altitude_kp: 4  # 1/s²
  altitude_kd: 4  # 1/s
wind:
  mean: [0, 0, 0]  # m/s NED
  gust: 0.5  # m/s rms
vibration:
  rotor_hz: 120  # Hz
  accel_1p: [1.5, 1.5, 3]  # m/s²
  accel_2p: [0.8, 0.8, 1.5]  # m/s²
  gyro_1p: [0.03, 0.03, 0.01]  # rad/s
  gyro_2p: [0.01, 0.01, 0.005]  # rad/s
imu:
  accel_noise_density: 0.0029419949999999998  # m/s²/√Hz
  accel_bias_sigma: 0.032688833333333334  # m/s²
  accel_bias_walk: 6e-05  # m/s²/√s
  accel_scale_sigma: 0.01  # 1
  accel_cross_sigma: 0.006666666666666667  # 1
  accel_range: 156.9064  # m/s²
  accel_lsb: 0.0047884033203125  # m/s²
  accel_lpf: 44.8  # Hz
  gyro_noise_density: 0.00017453292519943296  # rad/s/√Hz
  gyro_bias_sigma: 0.02908882086657216  # rad/s
  gyro_bias_walk: 2e-05  # rad/s/√s
  gyro_scale_sigma: 0.01  # 1
  gyro_cross_sigma: 0.006666666666666667  # 1
  gyro_range: 34.90658503988659  # rad/s
  gyro_lsb: 0.0010652644360316954  # rad/s
  gyro_lpf: 41  # Hz
  mag_rate: 100  # Hz
  mag_noise: 0.4  # µT
  mag_lsb: 0.15  # µT
  mag_range: 4800  # µT
  mag_scale_sigma: 0.01  # 1
  mag_cross_sigma: 0.006666666666666667  # 1
  mag_hard_iron_sigma: 1  # µT
  mag_motor: 2  # µT
  mounting_sigma: 0.005235987755982988  # rad
faults:  # accel in g, gyro in rad/s, mag in |M_E|; slopes per s
  - {imu: 1, sensor: link, type: stall, t: 20}
  - {imu: 2, sensor: accel, axis: z, type: spikes, t: 5, value: 3, rate: 2}
