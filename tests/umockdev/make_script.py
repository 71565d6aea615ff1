#!/usr/bin/env python3
"""Writes force_probe.script: scripted input reports of the generic force probe
(report id 1, int32 x/y/z in micrometres, a buttons byte, two pad bytes), in
umockdev's script format (bytes below 32 as '^' + (b + 64), '^' as '^`'). Its caret()
is the format's encoder for the other script writers too (tests/probe_test/)."""
import struct

def caret(data: bytes) -> bytes:
    out = bytearray()
    for c in data:
        if c < 32:
            out += bytes([ord('^'), c + 64])
        elif c == ord('^'):
            out += b'^`'
        else:
            out.append(c)
    return bytes(out)

def main():
    positions = [(100000, 110000, 150000), (100500, 110000, 149000), (101000, 110000, 148000), (101000, 110000, 147000)]
    with open('force_probe.script', 'wb') as f:
        for i, (x, y, z) in enumerate(positions):
            report = struct.pack('<BiiiBBB', 1, x, y, z, 1 if i >= 2 else 0, 0, 0)
            f.write(b'r 20 ' + caret(report) + b'\n')
        # A malformed report: unknown id 9.
        f.write(b'r 20 ' + caret(struct.pack('<B15x', 9)) + b'\n')


if __name__ == '__main__':
    main()
