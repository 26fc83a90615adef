simulation: {servo_rate_hz: .inf, substeps: -3}
axes: 7
