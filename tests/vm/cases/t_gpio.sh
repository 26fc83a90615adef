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

# `vergence head reset` through the head controller's NRST and BOOT0 lines.
cat > /tmp/gpio.yaml <<YAML
gpio:
  head_reset: {chip: $chip, line: HEAD_NRST, active_low: true}
  head_boot0: {chip: $chip, line: HEAD_BOOT0}
  reset_hold_ms: 20
YAML
vergence_head_vm head reset --gpio /tmp/gpio.yaml | grep -q "reset into the application"
vergence_head_vm head reset --rom-bootloader --gpio /tmp/gpio.yaml | grep -q "ROM bootloader"
printf 'gpio:\n  estop: {chip: %s, line: ESTOP_N}\n' $chip > /tmp/no_reset.yaml
if vergence_head_vm head reset --gpio /tmp/no_reset.yaml 2> /tmp/reset.err; then exit 1; fi
grep -q "has no head_reset line" /tmp/reset.err
