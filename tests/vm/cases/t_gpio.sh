# GPIO: one gpio-sim chip with named lines; vergence::gpio drives and watches them.
modprobe gpio-sim
C=/sys/kernel/config/gpio-sim/vergence
mkdir $C $C/bank0
echo 8 > $C/bank0/num_lines
echo vergence-sim > $C/bank0/label
for l in 0:ESTOP_N 1:CAM_TRIG 2:HEAD_NRST 3:HEAD_BOOT0; do
  mkdir $C/bank0/line${l%%:*}
  echo ${l#*:} > $C/bank0/line${l%%:*}/name
done
echo 1 > $C/live
chip=$(cat $C/bank0/chip_name)
gpioinfo $chip | head -n 5
VERGENCE_VM_GPIO_CHIP=$chip VERGENCE_VM_GPIO_SIM=/sys/devices/platform/$(cat $C/dev_name)/$chip vm_gpio_test
