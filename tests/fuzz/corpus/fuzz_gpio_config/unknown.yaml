gpio: {estop: {chip: c, line: 1, pin: 2}}
