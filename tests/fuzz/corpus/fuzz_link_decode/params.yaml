headlink_params: 1
node: {firmware: 1.2.3}
params:
  1: {type: float32, value: 1.5}
  2: {type: int32, value: -20}
