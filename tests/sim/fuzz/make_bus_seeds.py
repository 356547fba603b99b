#!/usr/bin/env python3
"""Writes seeds/bus/ for fuzz_bus (input layout: the comment at the top of fuzz_bus.cpp).

From a bus recording (`dxl tap`, hil/README.md "Bus recordings"): the host's chunks as raw-byte
records, the recorded time between them as time records. Without a recording only the hand-framed
seeds are written.

    tests/sim/fuzz/make_bus_seeds.py [walk.tap]
"""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "seeds", "bus")

WIRE = 0x02        # option A: wire timing
LOCKSTEP = 0x04    # option A: lockstep (plant steps before each BULK_READ)
FSR = 0x01         # option A: FSR boards


def raw(chunk):
    """Raw-byte records (kind 0), at most 64 bytes each."""
    out = bytearray()
    for i in range(0, len(chunk), 64):
        part = chunk[i:i + 64]
        out.append(((len(part) - 1) << 2) | 0)
        out += part
    return out


def wait(ns):
    """Time records (kind 2) for about `ns`: plant steps of whole ms, then wire-speed gaps."""
    out = bytearray()
    ms = ns // 1_000_000
    while ms > 0:
        step = min(ms, 24)
        out.append(((15 + step) << 2) | 2)
        ms -= step
    rest = (ns % 1_000_000) // 20_000
    while rest > 0:
        step = min(rest, 15)
        out.append((step << 2) | 2)
        rest -= step
    return out


def framed(ident, instruction, params, bad_checksum=False):
    """A packet the harness frames (kind 1)."""
    return bytes([(1 | (4 if bad_checksum else 0)), ident, instruction, len(params)]) + bytes(params)


def from_recording(path, first, count):
    """Host chunks [first, first + count) of a recording, with the recorded gaps."""
    records = []
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 4 and parts[1] == ">" and parts[0].isdigit():
                records.append((int(parts[0]), bytes.fromhex(parts[2])))
    body = bytearray()
    chosen = records[first:first + count]
    for k, (t, chunk) in enumerate(chosen):
        body += raw(chunk)
        if k + 1 < len(chosen):
            body += wait(chosen[k + 1][0] - t)
    return bytes(body)


def write(name, options, body):
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(bytes(options) + body)


def main():
    os.makedirs(OUT, exist_ok=True)
    ping, read, write_, reg_write, action, reset, sync_write, bulk_read = 1, 2, 3, 4, 5, 6, 0x83, 0x92
    # Power on, ping everyone, read the CM730 and a servo, one SYNC_WRITE of goals, one BULK_READ.
    body = framed(200, write_, [24, 1]) + wait(50_000_000)
    body += framed(254, ping, [])
    body += framed(200, read, [0, 6]) + framed(7, read, [36, 8])
    goals = [0x1E, 2]
    for i in range(1, 21):
        goals += [i, 0x00, 0x08]
    body += framed(254, sync_write, goals) + wait(8_000_000)
    entries = [0x00, 30, 200, 24]
    for i in range(1, 21):
        entries += [6, i, 36]
    body += framed(254, bulk_read, entries) + wait(8_000_000)
    write("startup-framed", [WIRE | LOCKSTEP, 0, 0], body)
    # The instructions servos know besides READ/WRITE, and a corrupt packet.
    body = framed(200, write_, [24, 1]) + wait(20_000_000)
    body += framed(3, reg_write, [30, 0x00, 0x08]) + framed(254, action, [])
    body += framed(5, write_, [3, 42]) + framed(42, ping, [])
    body += framed(9, reset, []) + framed(11, read, [0, 74], bad_checksum=True)
    body += framed(200, write_, [4, 34]) + framed(200, ping, [])
    write("instructions-framed", [FSR, 0, 0], body)
    if len(sys.argv) > 1:
        # darwin-walk's start-up (CM730, servo checks, power, first goals) and a stretch of walking.
        write("walk-startup", [WIRE | LOCKSTEP, 0, 0], from_recording(sys.argv[1], 0, 70))
        write("walk-steady", [WIRE | LOCKSTEP | FSR, 0, 0], from_recording(sys.argv[1], 400, 12))


if __name__ == "__main__":
    main()
