name: robot
gpio:
