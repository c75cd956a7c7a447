# A flight defined point by point: attitude setpoints (deg) with times (s). Between
# setpoints each angle follows a smooth (C², quintic) curve; an angle left out of a
# setpoint has no knot there. *_rate (deg/s) lets an angle pass a setpoint moving:
# here a 25° banked turn at 30°/s from 14 s to 26 s.
seed: 42
imus: 2
rate: 200
duration: 36
profile:
  type: setpoints
  jitter: 0.2    # deg rms of pilot corrections on top of the setpoints
  setpoints:
    - {t: 0,  roll: 0,   pitch: 0,   yaw: 0}
    - {t: 3,  roll: 0,   pitch: -10}            # nose down: accelerate north
    - {t: 6,  pitch: 0}
    - {t: 8,  roll: 15,  pitch: 5}
    - {t: 11, roll: 0,   pitch: 0}
    - {t: 12, yaw: 0}
    - {t: 14, roll: 25,  yaw: 30, yaw_rate: 30}
    - {t: 26, roll: 25,  yaw: 390, yaw_rate: 30}
    - {t: 28, roll: 0,   yaw: 420}
    - {t: 33, pitch: 0}
wind:
  mean: [2.0, -1.0, 0.0]   # m/s NED
  gust: 0.8                # m/s rms
faults:
  - {imu: 1, sensor: accel, axis: y, type: drift, t: 16, value: 0.2}   # g/s, slow drift
  - {imu: 2, type: dropout, t: 20, t_end: 22, probability: 0.3}
