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
