#!/usr/bin/env python3
"""Floating-point operations per sounding of one fitness evaluation, counted
from two callgrind runs of `cargo xtask measure fitness-throughput` that
differ only in the number of evaluations (docs/performance.md, "This
machine's limit").

    cargo build --release -p xtask
    B=target/release/xtask
    for n in 2 6; do RAYON_NUM_THREADS=1 ONLY_EVALS=1 valgrind --tool=callgrind \
        --dump-instr=yes --callgrind-out-file=/tmp/cg.$n $B measure fitness-throughput 200 $n; done
    python3 xtask/src/measure/callgrind_ops.py $B /tmp/cg.2 /tmp/cg.6 4 SOUNDINGS

(4 = the difference in evaluations; SOUNDINGS as the runs print.) Valgrind
has no AVX-512, so the runs take the AVX2 path; the count of operations per
sounding (instructions times lanes) is the same for AVX-512.
"""
import collections
import re
import subprocess
import sys


def self_costs(path, object_name):
    """Ir per instruction address inside `object_name` (self cost only)."""
    counts = collections.Counter()
    names, current, last, after_call = {}, None, 0, False
    for line in open(path):
        line = line.rstrip("\n")
        m = re.match(r"(c?ob)=\((\d+)\)(?: (.*))?$", line)
        if m:
            if m.group(3):
                names[m.group(2)] = m.group(3)
            if m.group(1) == "ob":
                current = names.get(m.group(2))
            continue
        if line.startswith("calls="):
            after_call = True  # the next cost line is the call's inclusive cost
            continue
        if not line or line[0] not in "0123456789+-*":
            continue
        parts = line.split()
        pos = parts[0]
        if pos.startswith("0x"):
            address = int(pos, 16)
        elif pos[0] in "+-":
            address = last + int(pos)
        elif pos == "*":
            address = last
        else:
            continue
        last = address
        if after_call:
            after_call = False
            continue
        if current and current.endswith(object_name) and len(parts) >= 3:
            counts[address] += int(parts[2])
    return counts


def main():
    binary, fewer, more, evaluations, soundings = sys.argv[1:6]
    per = float(evaluations) * float(soundings)
    name = binary.rsplit("/", 1)[-1]
    a, b = self_costs(fewer, name), self_costs(more, name)
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary], capture_output=True, text=True).stdout
    instructions = {}
    for line in listing.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\t(\S+)\s*(.*)", line)
        if m:
            instructions[int(m.group(1), 16)] = (m.group(2), m.group(3))
    ops, executed = collections.Counter(), 0
    for address in set(a) | set(b):
        d = b.get(address, 0) - a.get(address, 0)
        if d <= 0:
            continue
        executed += d
        op, args = instructions.get(address, ("?", ""))
        m = re.match(r"v?(mul|add|sub|div|sqrt)(pd|sd)$", op)
        if not m:
            continue
        lanes = 1 if m.group(2) == "sd" else 8 if "%zmm" in args else 4 if "%ymm" in args else 2
        ops[m.group(1)] += d * lanes
    print(f"instructions executed per sounding and evaluation: {executed / per:.1f}")
    for kind in ["mul", "add", "sub", "sqrt", "div"]:
        print(f"{kind:>5}: {ops[kind] / per:7.1f} per sounding")
    print(f"multiplies, adds and subtracts: {(ops['mul'] + ops['add'] + ops['sub']) / per:.1f} per sounding")


if __name__ == "__main__":
    main()
