# USB: a configfs gadget on dummy_hcd whose one function is a FunctionFsDevice echo server;
# UsbTransport (libusb) drives it from the host side of the same kernel.
modprobe dummy_hcd
modprobe usb_f_fs
G=/sys/kernel/config/usb_gadget/vergence
mkdir $G
echo 0x1209 > $G/idVendor
echo 0x0001 > $G/idProduct
mkdir $G/strings/0x409
echo Vergence > $G/strings/0x409/manufacturer
echo "Vergence VM gadget" > $G/strings/0x409/product
echo VMTEST01 > $G/strings/0x409/serialnumber
mkdir $G/configs/c.1 $G/functions/ffs.headlink
ln -s $G/functions/ffs.headlink $G/configs/c.1/
mkdir -p /dev/ffs-headlink
mount -t functionfs headlink /dev/ffs-headlink
vm_ffs_echo /dev/ffs-headlink > /tmp/ffs.out &
echo_pid=$!
wait_for() { i=0; while [ ! -e "$1" ] && [ $((i += 1)) -lt 100 ]; do sleep 0.1; done; [ -e "$1" ]; }
wait_for /dev/ffs-headlink/ep2
udc=$(ls /sys/class/udc | head -n1)
echo "$udc" > $G/UDC
wait_for /sys/bus/usb/devices/1-1/serial
rc=0
VERGENCE_VM_USB=1209:0001:VMTEST01 VERGENCE_VM_USB_UDC=$G/UDC VERGENCE_VM_UDC=$udc vm_usb_test || rc=$?
echo "" > $G/UDC || true
kill $echo_pid 2>/dev/null || true
wait $echo_pid 2>/dev/null || true
[ $rc -eq 0 ] || exit $rc

# `vergence head status --usb` (libusb) against a stand-in head controller served through the
# same FunctionFS function.
fake_head --ffs /dev/ffs-headlink > /tmp/fake_head_usb.out &
fake_pid=$!
i=0; while ! grep -q ready /tmp/fake_head_usb.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
echo "$udc" > $G/UDC
wait_for /sys/bus/usb/devices/1-1/serial
vergence_head_vm head status --usb 1209:0001:VMTEST01 | tee /tmp/usb_status.out
grep -q "firmware 1.2.3" /tmp/usb_status.out
grep -q "on usb:1209:0001:VMTEST01" /tmp/usb_status.out
vergence_head_vm head list --usb 1209:0001 | grep -q "usb:1209:0001:VMTEST01"
# One owner: while a monitor has the device claimed, a second program is refused with exit code 3
# naming it (not a raw LIBUSB_ERROR_BUSY).
vergence_head_vm head monitor --json --usb 1209:0001:VMTEST01 > /tmp/usb_monitor.out &
mon_pid=$!
i=0; while ! grep -q '{' /tmp/usb_monitor.out && [ $((i += 1)) -lt 100 ]; do sleep 0.05; done
rc=0; vergence_head_vm head status --usb 1209:0001:VMTEST01 > /tmp/usb_busy.out 2>&1 || rc=$?
kill $mon_pid; wait $mon_pid || true
cat /tmp/usb_busy.out
[ "$rc" = 3 ]
grep -q "usb:1209:0001:VMTEST01 is in use by pid $mon_pid (vergence_head_vm head monitor" /tmp/usb_busy.out
echo "" > $G/UDC || true
kill $fake_pid 2>/dev/null || true
wait $fake_pid 2>/dev/null || true

# The emulated head controller itself as the USB device: `vergence-hil --ffs` (firmware core and
# bootloader) driven through libusb — status, and an update through its bootloader.
vergence-hil --ffs /dev/ffs-headlink --duration 0 --robot /config/robot/default.yaml > /tmp/hil_usb.out 2>&1 &
hil_pid=$!
wait_for /dev/ffs-headlink/ep2
echo "$udc" > $G/UDC
wait_for /sys/bus/usb/devices/1-1/serial
vergence_head_vm head status --usb 1209:0001:VMTEST01 | tee /tmp/hil_usb_status.out
grep -q "board 2" /tmp/hil_usb_status.out
vm_make_image /tmp/v4.bin 4.0.1
bounded 60 vergence_head_vm head flash /tmp/v4.bin --quiet --usb 1209:0001:VMTEST01 | tee /tmp/usb_flash.out
grep -q "flashed 4.0.1" /tmp/usb_flash.out
# Each step bounded (scripts/vm/bounded), so that a hang fails here, named and placed (its
# threads' stacks), rather than at the VM's timeout.
hil_log() { echo "--- vergence-hil's output:"; cat /tmp/hil_usb.out; }
if ! bounded 30 vergence_head_vm head status --usb 1209:0001:VMTEST01 > /tmp/hil_usb_status4.out 2>&1; then
  echo "usb: head status after the update failed or hung (30 s)"; cat /tmp/hil_usb_status4.out; hil_log; exit 1
fi
grep -q "firmware 4.0.1" /tmp/hil_usb_status4.out
echo "usb: unbinding the gadget"
timeout 20 sh -c "echo '' > $G/UDC" || echo "usb: unbinding the UDC failed or hung (20 s)"
kill $hil_pid 2>/dev/null || true
i=0; while kill -0 $hil_pid 2>/dev/null && [ $((i += 1)) -lt 100 ]; do sleep 0.1; done
if kill -0 $hil_pid 2>/dev/null; then
  echo "usb: vergence-hil did not exit within 10 s of SIGTERM"; hil_log; exit 1
fi
wait $hil_pid 2>/dev/null || true
