faults:
  - {kind: frame_loss, start_s: 1.5, duration_s: 2, probability: 0.25, direction: node_to_host}
  - {kind: delay, delay_s: 0.005, jitter_s: 0.002}
  - {kind: limit_stuck, axis: pan, switch: max, state: inactive}
  - {kind: encoder_glitch, axis: pan, counts: -40, start_s: 3}
  - {kind: reset, start_s: 4}
