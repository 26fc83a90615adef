# `vergence run` on the robot path with live cameras: two vivid capture devices opened through
# OpenCV's V4L2 backend, the head controller (vergence-hil) on a pty, a bounded run of the
# corridor-round-trip scenario. vivid's test pattern is no scene for SLAM: this checks the
# sources, the link and the outputs, not the map.
wait_for() { i=0; while [ ! -e "$1" ] && [ $((i += 1)) -lt 100 ]; do sleep 0.1; done; [ -e "$1" ]; }
# Two vivid instances, each one video capture node (/dev/video0, /dev/video1) with one webcam
# input.
modprobe vivid n_devs=2 node_types=0x1,0x1 num_inputs=1,1 input_types=0,0 vid_cap_nr=0,1
wait_for /dev/video0
wait_for /dev/video1
cat /sys/class/video4linux/video0/name /sys/class/video4linux/video1/name

vergence-hil --pty --duration 0 --robot /config/robot/default.yaml > /tmp/hil.out 2>&1 &
hil_pid=$!
i=0; while ! grep -qs "^pty: " /tmp/hil.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
pty=$(sed -n 's/^pty: //p' /tmp/hil.out | head -n1)
[ -n "$pty" ]
# TCG can stall a process for longer than the controller's 100 ms heartbeat watchdog: this case
# is about the sources, not about real-time scheduling.
vergence head params set 1 1 --serial "$pty"  # 0x0001 heartbeat_timeout_s

# The robot's scenario: the round trip's plan, robot and calibration; its world file is only
# the list of landmarks (on a robot nothing is rendered, so no textures).
mkdir -p /tmp/robot
{ echo "name: corridor-landmarks"; sed -n '/^landmarks:/,$p' /config/worlds/corridor.yaml; } > /tmp/robot/landmarks.yaml
sed 's#^world: .*#world: landmarks.yaml#; s#\.\./#/config/#' /config/scenarios/corridor-round-trip.yaml > /tmp/robot/scenario.yaml

# A camera that does not exist: a clear error naming it, nothing written.
if vergence run --serial "$pty" --left /dev/video7 --right /dev/video1 --config /config \
    --scenario /tmp/robot/scenario.yaml --duration 2 --out /tmp/bad > /tmp/bad.out 2>&1; then
  cat /tmp/bad.out
  exit 1
fi
cat /tmp/bad.out
grep -q "camera '/dev/video7': cannot open" /tmp/bad.out
[ ! -e /tmp/bad ]

rc=0
# --timeout 3: as for the watchdog above, a TCG stall must not count as a refused saccade.
vergence run --serial "$pty" --left /dev/video0 --right /dev/video1 --config /config \
  --scenario /tmp/robot/scenario.yaml --duration 8 --timeout 3 --out /tmp/cam > /tmp/run.out 2> /tmp/run.err || rc=$?
cat /tmp/run.err /tmp/run.out
[ $rc -eq 0 ]
kill $hil_pid
wait $hil_pid || true

# Both live devices through the V4L2 backend, at the calibration's size (640x480).
grep -q "cameras VideoCapture(/dev/video0: V4L2 640x480, /dev/video1: V4L2 640x480)" /tmp/run.err
# The head controller answered over the pty (its Hello names the node and the firmware).
grep -q "robot: head controller node 10 (firmware [0-9.]*) on serial:$pty" /tmp/run.err
# The head moved on the pipeline's saccades (acquisition looks in several directions). The node
# may refuse a direction beyond the soft limits (the pipeline then tries another), but nothing
# else: no timeout, no busy, no fault.
grep -q "^run: [1-9][0-9]* saccades (" /tmp/run.err
if grep "saccade refused" /tmp/run.err | grep -v "(out_of_limits)"; then exit 1; fi
# Every output was written; the metrics count the frames taken and the head's telemetry.
for f in metrics.json trajectory_est.tum trajectory_gt.tum map.yaml report.html; do
  [ -s "/tmp/cam/$f" ]
done
metric() { tr ',{}' '\n\n\n' < /tmp/cam/metrics.json | sed -n "s/^ *\"$1\": *\([0-9.e+-]*\) *$/\1/p" | head -n1; }
echo "frames $(metric camera_frames), axis states $(metric head_axis_states), sim time $(metric sim_time_s) s"
at_least() { awk -v v="$1" -v min="$2" 'BEGIN { exit !(v + 0 >= min) }'; }
# vivid's pattern gives no feature that survives acquisition, so the robot stays in "stop and
# acquire": a frame per saccade (about 3 a second on an idle machine, fewer than the
# scenario's 10 Hz). The floors prove that both sources flowed for the whole run, not a rate:
# under TCG on a loaded machine (a build beside it) the guest runs several times slower, and
# 6 frames and 388 states in 8 s were seen there.
at_least "$(metric camera_frames)" 4
# AxisStates stream at about 200 Hz of the guest's clock.
at_least "$(metric head_axis_states)" 150
# --duration 8: the step in progress, then 0.5 s after the stop; TCG is slow.
awk -v t="$(metric sim_time_s)" 'BEGIN { exit !(t >= 8 && t <= 11) }'
free -m | sed -n 2p
