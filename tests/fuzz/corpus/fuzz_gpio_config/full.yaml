gpio:
  camera_trigger: {chip: gpiochip0, line: 17}
  trigger_pulse_us: 100
  estop: {chip: gpiochip0, line: ESTOP_N, active_low: true}
  head_reset: {chip: gpiochip0, line: 22, active_low: true}
  head_boot0: {chip: gpiochip0, line: 23}
  reset_hold_ms: 50
