# The paper's flight (three sequential manoeuvres, ~40 s) with three IMUs and the
# fault of Table I row Ω_p: a 1.74 rad/s bias on IMU 2's gyro x from t = 10 s.
#   ftimu-sim --scenario config/sim/paper_gyro_bias.yaml --out /tmp/flight
seed: 1
imus: 3
rate: 200        # Hz
profile:
  type: paper
faults:
  - {imu: 2, sensor: gyro, axis: x, type: bias, t: 10, value: 1.74}   # rad/s
