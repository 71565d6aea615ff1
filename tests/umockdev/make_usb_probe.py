#!/usr/bin/env python3
"""Writes usb_probe.umockdev and usb_probe.ioctl: a custom force probe (1209:4d54)
speaking microsim's USB protocol (docs/USB_PROTOCOL.md) on interrupt endpoints 0x81
(32-byte state packets) and 0x01 (16-byte force packets). The .ioctl file holds the
IN transfers as USBDEVFS_REAPURBNDELAY records (what libusb 1.0.26 reaps with):
valid packets, one with a bad CRC, one out of sequence, more valid ones, and finally
the URB failing with ENODEV: the cable pulled.

With --bench OUT_PREFIX it writes instead a clean recording for `probe-test`'s reports
step (tests/probe_test/): 3000 valid packets of the probe held still, its cut and
clutch buttons pressed in turn, and the unplug only after them."""
import struct
import sys

def crc16(data: bytes) -> int:
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc

def state(seq, pos_um, buttons=0, status=0, t_us=0, bad_crc=False):
    body = struct.pack('<BBBBiiiHHI6x', 0xA5, 0x5A, 0x01, seq & 0xFF, *pos_um, buttons, status, t_us)
    crc = crc16(body) ^ (0x1234 if bad_crc else 0)
    return body + struct.pack('<H', crc)

# Device, configuration, interface and endpoint descriptors (sysfs "descriptors").
device = struct.pack('<BBHBBBBHHHBBBB', 18, 1, 0x0200, 0xFF, 0, 0, 64, 0x1209, 0x4D54, 0x0100, 1, 2, 3, 1)
config = struct.pack('<BBHBBBBB', 9, 2, 9 + 9 + 7 + 7, 1, 1, 0, 0x80, 50)
interface = struct.pack('<BBBBBBBBB', 9, 4, 0, 0, 2, 0xFF, 0, 0, 0)
ep_in = struct.pack('<BBBBHB', 7, 5, 0x81, 3, 32, 1)
ep_out = struct.pack('<BBBBHB', 7, 5, 0x01, 3, 16, 1)
descriptors = (device + config + interface + ep_in + ep_out).hex()

def write_device(name, devnum, packets):
    with open(name + '.umockdev', 'w') as f:
        f.write(f"""P: /devices/pci0000:00/0000:00:14.0/usb1/1-4
N: bus/usb/001/{devnum:03d}
E: BUSNUM=001
E: DEVNUM={devnum:03d}
E: DEVNAME=/dev/bus/usb/001/{devnum:03d}
E: DEVTYPE=usb_device
E: DRIVER=usb
E: PRODUCT=1209/4d54/100
E: SUBSYSTEM=usb
A: busnum=1\\n
A: devnum={devnum}\\n
A: speed=12\\n
A: bConfigurationValue=1\\n
A: idVendor=1209\\n
A: idProduct=4d54\\n
A: manufacturer=microsim\\n
A: product=USB force probe\\n
H: descriptors={descriptors}
""")
    with open(name + '.ioctl', 'w') as f:
        f.write(f'@DEV /dev/bus/usb/001/{devnum:03d} (usbdevfs)\n')
        for p in packets:
            f.write(f'USBDEVFS_REAPURBNDELAY 0 1 129 0 0 32 32 0 {p.hex()}\n')
        f.write('USBDEVFS_REAPURBNDELAY 0 1 129 -19 0 32 0 0 \n')

def faulty():
    packets = []
    seq = 10
    for i in range(6):
        packets.append(state(seq, (1000 * i, 20000, 90000 - 500 * i), buttons=1 if i >= 3 else 0, t_us=1000 * i))
        seq += 1
    packets.append(state(seq, (0, 0, 0), bad_crc=True))             # rejected: CRC
    packets.append(state(seq - 2, (0, 0, 0)))                        # rejected: older sequence number
    for i in range(6, 10):
        packets.append(state(seq, (1000 * i, 20000, 90000 - 500 * i), buttons=1, t_us=1000 * i))
        seq += 1
    return packets


def still(n):
    """The probe at rest at (0, 20, 90) mm; cut held over packets 300-600, clutch over
    900-1200. The replay is reaped as fast as the backend asks, not on a timeline: at
    any pace from 1,200 to n packets a second, both presses fall in a 1 s step and the
    recording outlasts it."""
    packets = []
    for i in range(n):
        buttons = 1 if 300 <= i < 600 else 2 if 900 <= i < 1200 else 0
        packets.append(state(i, (0, 20000, 90000), buttons=buttons, t_us=1000 * i))
    return packets


if len(sys.argv) == 3 and sys.argv[1] == '--bench':
    write_device(sys.argv[2], 11, still(8000))
else:
    # The same device plugged back in gets the next address, as the kernel numbers it.
    write_device('usb_probe', 11, faulty())
    write_device('usb_probe_replug', 12, faulty())
