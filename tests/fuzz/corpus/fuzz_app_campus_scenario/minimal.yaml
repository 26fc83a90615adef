kind: cooperative-grid
name: t
world: w.yaml
vehicles:
  - {name: a, gps: {bias_x_m: 1}, trajectory: [{t_s: 0, x_m: 0, z_m: 0}, {t_s: 1, x_m: 0, z_m: 1}]}
  - {name: b, gps: {}, trajectory: [{t_s: 0, x_m: 2, z_m: 0}, {t_s: 1, x_m: 2, z_m: 1}]}
