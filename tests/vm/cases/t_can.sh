# SocketCAN: vcan0 with the CAN FD MTU, vcan1 classic; the transport against the real stack.
modprobe vcan
modprobe can-raw
ip link add dev vcan0 type vcan
ip link set vcan0 mtu 72
ip link set vcan0 up
ip link add dev vcan1 type vcan
ip link set vcan1 mtu 16
ip link set vcan1 up
vm_can_test

# `vergence head` over SocketCAN against a stand-in head controller, with can-utils as peers.
fake_head --can vcan0 > /tmp/fake_head.out &
fake_pid=$!
i=0; while ! grep -q ready /tmp/fake_head.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
candump -L vcan0 > /tmp/vcan0.log &
dump_pid=$!
vergence_head_vm head status --can vcan0 | tee /tmp/status.out
grep -q "firmware 1.2.3" /tmp/status.out
grep -q "mode operational" /tmp/status.out
# The stand-in's axes never move: the motions cross the bus and are answered, and the commands,
# which wait for the outcome, say the target was not reached (exit 3). The emulator below moves.
rc=0; vergence_head_vm head move pan 0.25 --can vcan0 > /tmp/move.out 2>&1 || rc=$?
cat /tmp/move.out
[ "$rc" = 3 ]
grep -q "pan target 0.250000: NOT REACHED" /tmp/move.out
rc=0; vergence_head_vm head saccade --pan 0.1 --elevation -0.05 --can vcan0 > /tmp/saccade.out 2>&1 || rc=$?
[ "$rc" = 3 ]
grep -q "123.5 ms" /tmp/saccade.out
# One owner per node: while a monitor holds node 10, a second program is refused with exit code
# 3 naming it; candump (running since above) is not affected; once the monitor is gone the node
# is free again.
vergence_head_vm head monitor --json --can vcan0 > /tmp/monitor.out &
mon_pid=$!
i=0; while ! grep -q '{' /tmp/monitor.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
rc=0; vergence_head_vm head status --can vcan0 > /tmp/busy.out 2>&1 || rc=$?
kill $mon_pid; wait $mon_pid || true
cat /tmp/busy.out
[ "$rc" = 3 ]
grep -q "can:vcan0 node 10 is in use by pid $mon_pid (vergence_head_vm head monitor" /tmp/busy.out
kill -0 $dump_pid
vergence_head_vm head status --can vcan0 | grep -q "mode operational"
# A Hello sent with cansend is answered by a Hello from node 10. One FD frame: the 28-byte
# payload (major 1, minor 0, the rest zero), 3 padding bytes (so the frame is a valid FD
# length, 32), the tail byte E0 (start, end, toggle, transfer 0). Identifier: priority 5,
# message 0x01, destination, source, padding 3.
hello_id=$(printf '%08X' $(( (5 << 26) | (1 << 18) | (10 << 11) | (1 << 4) | 3 )))
reply_id=$(printf '%08X' $(( (5 << 26) | (1 << 18) | (1 << 11) | (10 << 4) | 3 )))
zeros=$(printf '%058d' 0)
cansend vcan0 "${hello_id}##10100${zeros}E0"
i=0; while ! grep -q "vcan0 ${reply_id}##" /tmp/vcan0.log && [ $((i += 1)) -lt 50 ]; do sleep 0.1; done
kill $dump_pid
grep -q "vcan0 ${reply_id}##" /tmp/vcan0.log
vergence_head_vm head decode /tmp/vcan0.log | tee /tmp/decoded.out | tail -n 5
grep -q "10->1 Hello" /tmp/decoded.out
grep -q "10->1 AxisStates" /tmp/decoded.out
grep -q "1->10 MoveAxis" /tmp/decoded.out
kill $fake_pid

# The emulated head controller itself on SocketCAN: `vergence-hil --can` on the classic bus
# (vcan1) and on the FD bus (vcan0); `vergence head` reads its status and flashes a new image
# through its bootloader (135-byte BootWrite steps: multi-frame transfers either way).
vm_make_image /tmp/v3.bin 3.4.5
for ifc in vcan1 vcan0; do
  vergence-hil --can "$ifc" --duration 0 --robot /config/robot/default.yaml > /tmp/hil.out 2>&1 &
  hil_pid=$!
  i=0; while ! grep -q "can: $ifc" /tmp/hil.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
  grep -q "can: $ifc node 10" /tmp/hil.out
  vergence_head_vm head status --can "$ifc" | tee /tmp/hil_status.out
  grep -q "board 2" /tmp/hil_status.out
  # The firmware core moves: a move over CAN waits for the arrival and exits 0 saying where.
  vergence_head_vm head move pan 0.2 --can "$ifc" | tee /tmp/hil_move.out
  grep -Eq "pan at 0\.(199|200|201)[0-9]* \(target 0\.200000\)" /tmp/hil_move.out
  bounded 60 vergence_head_vm head flash /tmp/v3.bin --quiet --can "$ifc" | tee /tmp/flash.out
  grep -q "flashed 3.4.5" /tmp/flash.out
  # Each step after the update bounded (scripts/vm/bounded: a hang fails here, named, with its
  # threads' stacks). The hang once seen here, and in t_usb, was `head status` joining its
  # receiver thread, itself stuck in a callback of link::first that unsubscribe() had let run on
  # into a dead stack frame (fixed in Client::unsubscribe; ClientOverLinks.Unsubscribe*).
  hil_log() { echo "--- vergence-hil's output:"; cat /tmp/hil.out; }
  if ! bounded 30 vergence_head_vm head status --can "$ifc" > /tmp/hil_status2.out 2>&1; then
    echo "can: head status after the update failed or hung (30 s)"; cat /tmp/hil_status2.out; hil_log; exit 1
  fi
  grep -q "firmware 3.4.5" /tmp/hil_status2.out
  if [ "$ifc" = vcan0 ]; then
    # can-utils as the peer of the emulated controller: a Hello sent with cansend is answered
    # (the FD frame and identifiers of the fake_head case above), and what candump saw decodes.
    candump -L vcan0 > /tmp/hil_vcan0.log &
    dump_pid=$!
    sleep 0.2
    cansend vcan0 "${hello_id}##10100${zeros}E0"
    i=0; while ! grep -q "vcan0 ${reply_id}##" /tmp/hil_vcan0.log && [ $((i += 1)) -lt 50 ]; do sleep 0.1; done
    kill $dump_pid
    grep -q "vcan0 ${reply_id}##" /tmp/hil_vcan0.log
    if ! timeout 30 vergence_head_vm head decode /tmp/hil_vcan0.log > /tmp/hil_decoded.out 2>&1; then
      echo "can: head decode failed or hung (30 s)"; tail -n 5 /tmp/hil_decoded.out; exit 1
    fi
    grep -q "10->1 Hello" /tmp/hil_decoded.out
    grep -q "10->1 AxisStates" /tmp/hil_decoded.out
  fi
  kill $hil_pid
  i=0; while kill -0 $hil_pid 2>/dev/null && [ $((i += 1)) -lt 100 ]; do sleep 0.1; done
  if kill -0 $hil_pid 2>/dev/null; then
    echo "can: vergence-hil --can $ifc did not exit within 10 s of SIGTERM"; hil_log; exit 1
  fi
  wait $hil_pid || true
done
