%YAML:1.0
---
# Geometry and cameras of the stereo head (OpenCV FileStorage YAML). Read by host/vision
# (load_head_model: what the host believes) and by hil/world (load_head_rig: the simulated
# head's truth). Frames and the kinematic chain: docs/vision.md. Owner: vision (issue 8).
#
# I and H are the Escher head's (SceneLib models_head_escher.h); the axis offsets are those of
# a compact 4-axis head: the elevation axis 4 cm above the pan joint, the vergence axes 3 cm
# ahead of the elevation axis, each optical centre 2 cm ahead of its vergence axis.
interocular_m: 0.180
head_height_m: 1.305
pan_axis_offset_m: [ 0.0, 0.0, 0.0 ]
elevation_offset_m: [ 0.0, 0.04, 0.0 ]
vergence_offset_m: [ 0.0, 0.0, 0.03 ]
optical_centre_offset_m: [ 0.0, 0.0, 0.02 ]
image_width: 640
image_height: 480
camera_matrix_left: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]
dist_coeffs_left: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.0, 0.0, 0.0, 0.0 ]
camera_matrix_right: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 319.5, 0., 500., 239.5, 0., 0., 1. ]
dist_coeffs_right: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.05, 0.0, 0.0, 0.0, 0.0 ]
