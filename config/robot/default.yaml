# Vergence default robot: a mobile base (bicycle kinematics, rear drive wheel, front steering)
# carrying a high-performance 4-axis active stereo head (pan, elevation, left and right vergence).
# Read by vergence::plant::load_robot_config (hil/plant/include/vergence/plant/config.hpp); every
# key is checked and an unknown key is an error, so this file is also the schema.
#
# Units are SI and in the key names. Angles are output-side radians (degrees in the comments).
# Conventions (see the interfaces note): pan positive to the left, elevation positive up, each
# vergence angle positive when that eye turns inwards; vehicle pose (x, z, heading) in the world
# frame, y up, heading from +z towards +x.
#
# Where the numbers come from. None of this is one real robot's datasheet; every value is chosen
# to be plausible for its class and is marked with its source:
#  * Head geometry: the interocular separation I = 0.338 m is the figure Davison & Murray (PAMI
#    2002) give for their head, Yorick; the head height H is our choice for this base.
#  * Head performance: research heads of this class (Yorick, Sharkey et al., Mechatronics 1993;
#    the KTH and Rochester heads; the Agile Eye, Gosselin et al. 1996) reach several hundred
#    degrees per second on pan and elevation and about 1000 deg/s on vergence, with
#    accelerations of thousands of deg/s^2. The motors and ratios below are sized so the plant
#    can exceed the firmware's limits (which are the firmware's parameters, not this file's):
#    pan/elevation no-load output speed ~27 rad/s (1500 deg/s), vergence ~23 rad/s.
#  * Motors: brushed DC motors of the 20-90 W precious-metal/graphite-brush class at 24 V
#    (Maxon RE 25 / RE 35-like values, rounded; Kt = Ke in SI units). Inductances are the order
#    of magnitude such motors list (0.1-0.3 mH), giving electrical time constants ~0.1-0.3 ms.
#  * Gearboxes: planetary heads of ratio 20-30 with ~0.85 efficiency and a few arc-minutes of
#    backlash (catalogue figures for precision planetary gearheads are 0.5-1 deg for standard
#    and under 0.1 deg for low-backlash ones; we take the low-backlash class).
#  * Loads: inertias estimated from masses and radii of gyration (pan: the whole upper head,
#    ~3 kg at ~0.08 m -> 0.02 kg m^2; elevation ~0.01; an eye with its camera ~0.3 kg ->
#    5e-4 kg m^2; the vehicle mass of 40 kg reflected to the drive wheel m r^2 = 0.4 kg m^2).
#  * Encoders: 500-line quadrature (2000 counts/rev) on the motor shaft, with an index mark.
#  * Base: wheelbase and wheel radius chosen for a small indoor robot; the slip noise gives a
#    1 sigma odometry error of ~1 cm of distance and ~0.3 deg of heading per metre travelled,
#    typical of rubber wheels on a lab floor.

robot:
  name: vergence-default
  description: mobile base with a 4-axis active stereo head

simulation:
  servo_rate_hz: 10000      # the firmware's servo tick
  substeps: 4               # plant steps per tick (40 kHz); the linear parts are exact anyway
  seed: 1                   # every noise source derives its own stream from this

head:
  interocular_m: 0.338      # I, Davison & Murray 2002 (Yorick)
  height_m: 1.0             # H, head centre above the ground (our base)

axes:
  pan:
    motor:                  # 90 W class (RE 35-like): no-load 800 rad/s at 24 V
      resistance_ohm: 1.0
      inductance_h: 0.00030
      torque_constant_nm_per_a: 0.030
      back_emf_v_s_per_rad: 0.030
      rotor_inertia_kg_m2: 6.5e-6
      viscous_nm_s_per_rad: 2.0e-6
      coulomb_nm: 0.002
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 30.0, efficiency: 0.85, backlash_rad: 0.0005}   # 1.7 arcmin
    load: {inertia_kg_m2: 0.020, viscous_nm_s_per_rad: 0.002, coulomb_nm: 0.05, static_nm: 0.07}
    hard_stops: {min_rad: -2.80, max_rad: 2.80}          # +-160 deg
    current_sense: {lsb_a: 0.005, range_a: 15.0, noise_a: 0.01}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    limit_switches:
      - {name: min, position_rad: -2.70, trips: below, hysteresis_rad: 0.01}   # -155 deg
      - {name: max, position_rad: 2.70, trips: above, hysteresis_rad: 0.01}
    initial_position_rad: 0.30      # where it was left at power-off (the firmware must home)

  elevation:
    motor:
      resistance_ohm: 1.0
      inductance_h: 0.00030
      torque_constant_nm_per_a: 0.030
      back_emf_v_s_per_rad: 0.030
      rotor_inertia_kg_m2: 6.5e-6
      viscous_nm_s_per_rad: 2.0e-6
      coulomb_nm: 0.002
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 30.0, efficiency: 0.85, backlash_rad: 0.0005}
    load: {inertia_kg_m2: 0.010, viscous_nm_s_per_rad: 0.001, coulomb_nm: 0.03, static_nm: 0.04}
    hard_stops: {min_rad: -1.05, max_rad: 1.05}          # +-60 deg
    current_sense: {lsb_a: 0.005, range_a: 15.0, noise_a: 0.01}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    limit_switches:
      - {name: min, position_rad: -0.96, trips: below, hysteresis_rad: 0.01}   # -55 deg
      - {name: max, position_rad: 0.96, trips: above, hysteresis_rad: 0.01}
    initial_position_rad: -0.10

  vergence_left:
    motor:                  # 20 W class (RE 25-like): no-load ~1040 rad/s at 24 V
      resistance_ohm: 2.3
      inductance_h: 0.00024
      torque_constant_nm_per_a: 0.023
      back_emf_v_s_per_rad: 0.023
      rotor_inertia_kg_m2: 1.1e-6
      viscous_nm_s_per_rad: 5.0e-7
      coulomb_nm: 0.001
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 45.0, efficiency: 0.80, backlash_rad: 0.0003}   # 1 arcmin
    load: {inertia_kg_m2: 5.0e-4, viscous_nm_s_per_rad: 1.0e-4, coulomb_nm: 0.005, static_nm: 0.007}
    hard_stops: {min_rad: -0.20, max_rad: 0.95}          # -11 .. +54 deg (inwards positive)
    current_sense: {lsb_a: 0.002, range_a: 6.0, noise_a: 0.005}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    limit_switches:
      - {name: min, position_rad: -0.15, trips: below, hysteresis_rad: 0.005}
      - {name: max, position_rad: 0.90, trips: above, hysteresis_rad: 0.005}
    initial_position_rad: 0.05

  vergence_right:
    motor:
      resistance_ohm: 2.3
      inductance_h: 0.00024
      torque_constant_nm_per_a: 0.023
      back_emf_v_s_per_rad: 0.023
      rotor_inertia_kg_m2: 1.1e-6
      viscous_nm_s_per_rad: 5.0e-7
      coulomb_nm: 0.001
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 45.0, efficiency: 0.80, backlash_rad: 0.0003}
    load: {inertia_kg_m2: 5.0e-4, viscous_nm_s_per_rad: 1.0e-4, coulomb_nm: 0.005, static_nm: 0.007}
    hard_stops: {min_rad: -0.20, max_rad: 0.95}
    current_sense: {lsb_a: 0.002, range_a: 6.0, noise_a: 0.005}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    limit_switches:
      - {name: min, position_rad: -0.15, trips: below, hysteresis_rad: 0.005}
      - {name: max, position_rad: 0.90, trips: above, hysteresis_rad: 0.005}
    initial_position_rad: 0.08

  steering:                 # front wheel steering actuator (lead screw-like high ratio)
    motor:
      resistance_ohm: 1.0
      inductance_h: 0.00030
      torque_constant_nm_per_a: 0.030
      back_emf_v_s_per_rad: 0.030
      rotor_inertia_kg_m2: 6.5e-6
      viscous_nm_s_per_rad: 2.0e-6
      coulomb_nm: 0.002
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 100.0, efficiency: 0.70, backlash_rad: 0.001}
    load: {inertia_kg_m2: 0.05, viscous_nm_s_per_rad: 0.5, coulomb_nm: 1.0, static_nm: 1.5}   # tyre scrub
    hard_stops: {min_rad: -0.65, max_rad: 0.65}          # +-37 deg
    current_sense: {lsb_a: 0.005, range_a: 15.0, noise_a: 0.01}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    limit_switches:
      - {name: min, position_rad: -0.62, trips: below, hysteresis_rad: 0.01}
      - {name: max, position_rad: 0.62, trips: above, hysteresis_rad: 0.01}
    initial_position_rad: 0.0

  drive:                    # rear drive wheel; continuous, no stops, no switches
    motor:                  # 150 W class: no-load 480 rad/s at 24 V -> 2.4 m/s at the rim
      resistance_ohm: 0.5
      inductance_h: 0.00020
      torque_constant_nm_per_a: 0.050
      back_emf_v_s_per_rad: 0.050
      rotor_inertia_kg_m2: 1.5e-5
      viscous_nm_s_per_rad: 5.0e-6
      coulomb_nm: 0.005
    bridge: {supply_v: 24.0, max_duty: 0.97, on_resistance_ohm: 0.02}
    gearbox: {ratio: 20.0, efficiency: 0.85, backlash_rad: 0.002}
    load: {inertia_kg_m2: 0.41, viscous_nm_s_per_rad: 0.05, coulomb_nm: 0.4, static_nm: 0.6}   # 40 kg at r = 0.1 m, rolling resistance
    current_sense: {lsb_a: 0.01, range_a: 30.0, noise_a: 0.02}
    encoder: {counts_per_rev: 2000, mount: motor, index_angle_rad: 0.0}
    initial_position_rad: 0.0

vehicle:
  kinematics: bicycle       # rear wheel driven, front wheel steered (tricycle: front driven too)
  wheelbase_m: 0.50
  wheel_radius_m: 0.10
  steering_axis: steering
  drive_axis: drive
  slip:
    longitudinal_bias: 0.0
    longitudinal_sigma_sqrt_m: 0.01         # 1 cm per sqrt(m)
    heading_sigma_rad_per_sqrt_m: 0.005     # 0.3 deg per sqrt(m)
  initial_pose: {x_m: 0.0, z_m: 0.0, heading_rad: 0.0}
