axes:
  solo:
    motor: {resistance_ohm: 3, torque_constant_nm_per_a: 0.01, back_emf_v_s_per_rad: 0.01, rotor_inertia_kg_m2: 1e-6}
    gearbox: {ratio: 5, backlash_rad: 0.01}
    load: {inertia_kg_m2: 1e-5, coulomb_nm: 0.001}
    hard_stops: {min_rad: -1, max_rad: 1}
    encoder: {counts_per_rev: 512, mount: output}
    limit_switches: [{name: a, position_rad: 0.5, trips: above}]
