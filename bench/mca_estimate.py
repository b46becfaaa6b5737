#!/usr/bin/env python3
"""Cycles per vertex-step of vmr_bench on a CPU we cannot run on, estimated
from the binary: valgrind's callgrind counts how often each instruction of
the step runs, and llvm-mca (LLVM's machine-code analyser, which models the
pipelines of named CPUs, e.g. znver3 for the AMD Zen 3) gives the cycles per
iteration of each innermost loop when its data are in the L1 cache (true at
N = 100, where the whole tissue is a few tens of kilobytes).

usage: bench/mca_estimate.py BENCH [--cpu znver3] [--n 100] [--steps 5000]
                             [--simd avx2] [--top 12] [BENCH ARGS...]

BENCH is a vmr_bench binary (not a wrapper script: the instruction addresses
are read from it). It runs twice under callgrind, STEPS and 2 STEPS steps,
and the difference per vertex-step drops the tissue's creation. For every
innermost loop (a backward jump with no other inside it; overlapping ones, a
rotated loop's, as one region) the loop body goes to llvm-mca, and its
cycles per instruction times the instructions it ran per vertex-step is that
loop's share; instructions outside innermost loops (the
loops' set-up, the step's serial code) are counted at --outer-ipc
instructions per cycle (default 2). Prints one line per function, then the
sum. It is a model: it knows neither cache misses, nor branch
mispredictions, nor the front end, so a measured figure on the CPU itself
is higher; the ratio between two builds is the more robust number.
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile


def run_callgrind(bench, steps, n, simd, extra, out):
    env = dict(os.environ, VMR_SIMD=simd)
    cmd = ["valgrind", "--tool=callgrind", "--dump-instr=yes", "--callgrind-out-file=" + out, bench,
           "--reps", "1", "--warmup", "0", "--steps", str(steps)] + extra + [str(n)]
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("mca_estimate.py: %s failed under valgrind:\n%s" % (bench, r.stderr[-2000:]))
    last = [l for l in r.stdout.splitlines() if l and not l.startswith("#")][-1].split()
    return int(last[1])  # vertices


def parse_callgrind(path, binary):
    """Instruction address -> execution count, for the objects named binary."""
    counts = collections.Counter()
    names = {}
    ob_ok = False
    addr = 0
    skip_next = False

    def named(val, table):
        m = re.match(r"\((\d+)\)(?:\s+(.*))?$", val)
        if not m:
            return val
        if m.group(2) is not None:
            table[m.group(1)] = m.group(2)
        return table.get(m.group(1), "")

    real = os.path.realpath(binary)
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line:
                continue
            if line.startswith("ob="):
                ob_ok = os.path.realpath(named(line[3:], names)) == real
                continue
            if line.startswith("cob="):  # an object may be named first where it is called
                named(line[4:], names)
                continue
            if line.startswith("calls="):
                skip_next = True  # the next cost line is the call's inclusive cost
                continue
            c0 = line[0]
            if not (c0.isdigit() or c0 in "+-*"):
                continue
            parts = line.split()
            p = parts[0]
            if p.startswith("0x"):
                addr = int(p, 16)
            elif p.startswith("+"):
                addr += int(p[1:])
            elif p.startswith("-"):
                addr -= int(p[1:])
            if skip_next:
                skip_next = False
                continue
            if ob_ok and len(parts) >= 3:
                counts[addr] += int(parts[2])
    return counts


def disassemble(binary):
    """Instructions in address order: (address, text, function)."""
    out = subprocess.run(["objdump", "-d", "--no-show-raw-insn", binary], stdout=subprocess.PIPE,
                         text=True, check=True).stdout
    ins = []
    fn = None
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if m:
            fn = m.group(2)
            continue
        m = re.match(r"^\s+([0-9a-f]+):\s+(.*)$", line)
        if m and fn:
            ins.append((int(m.group(1), 16), m.group(2).split("#")[0].strip(), fn))
    return ins


def innermost_loops(ins):
    """(first index, jump index) of loops closed by a backward jump with no
    other backward jump strictly inside."""
    index = {a: i for i, (a, _, _) in enumerate(ins)}
    loops = []
    for i, (a, t, fn) in enumerate(ins):
        m = re.match(r"^j\w+\s+([0-9a-f]+)\b", t)
        if not m:
            continue
        tgt = int(m.group(1), 16)
        if tgt < a and tgt in index and ins[index[tgt]][2] == fn:
            loops.append((index[tgt], i))
    inner = sorted(l for l in loops if not any(o != l and l[0] <= o[0] and o[1] < l[1] for o in loops))
    # a rotated loop has two backward jumps over overlapping ranges: one region
    merged = []
    for lo, hi in inner:
        if merged and lo <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(hi, merged[-1][1]))
        else:
            merged.append((lo, hi))
    return merged


def mca_cycles(body, cpu):
    """llvm-mca's cycles per iteration of a loop body (jumps dropped)."""
    text = "\n".join(t for t in body if not t.startswith("j")) + "\n"
    with tempfile.NamedTemporaryFile("w", suffix=".s", delete=False) as f:
        f.write(text)
        name = f.name
    try:
        r = subprocess.run(["llvm-mca", "-mcpu=" + cpu, "-iterations=400", name], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    finally:
        os.unlink(name)
    if r.returncode != 0:
        return None
    it = re.search(r"^Iterations:\s+(\d+)", r.stdout, re.M)
    cyc = re.search(r"^Total Cycles:\s+(\d+)", r.stdout, re.M)
    return int(cyc.group(1)) / int(it.group(1)) if it and cyc else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bench")
    ap.add_argument("--cpu", default="znver3")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--simd", default="avx2")
    ap.add_argument("--top", type=int, default=12)
    ap.add_argument("--outer-ipc", type=float, default=2.0)
    a, a.extra = ap.parse_known_args()
    for tool in ("valgrind", "llvm-mca", "objdump"):
        if subprocess.run(["sh", "-c", "command -v " + tool], stdout=subprocess.DEVNULL).returncode:
            sys.exit("mca_estimate.py: %s is not installed" % tool)
    with tempfile.TemporaryDirectory() as d:
        nv = run_callgrind(a.bench, a.steps, a.n, a.simd, a.extra, d + "/a")
        run_callgrind(a.bench, 2 * a.steps, a.n, a.simd, a.extra, d + "/b")
        ca = parse_callgrind(d + "/a", a.bench)
        cb = parse_callgrind(d + "/b", a.bench)
    vs = a.steps * nv
    per = {addr: (cb[addr] - ca.get(addr, 0)) / vs for addr in cb}
    ins = disassemble(a.bench)
    in_loop = set()
    fn_cyc = collections.Counter()
    fn_ins = collections.Counter()
    fn_out = collections.Counter()
    unmodelled = 0.0
    for lo, hi in innermost_loops(ins):
        body = [t for _, t, _ in ins[lo:hi + 1]]
        fn = ins[lo][2]
        n_ins = sum(per.get(x[0], 0.0) for x in ins[lo:hi + 1])
        if n_ins < 1e-3 or any(t.startswith("call") for t in body):
            continue  # not run, or counted with the outer code
        c = mca_cycles(body, a.cpu)
        if c is None:
            unmodelled += n_ins
            continue
        # the body's cycles per instruction times the instructions it ran (for
        # a simple loop: cycles per iteration times iterations; a region of
        # paths runs them at the body's mean rate)
        fn_cyc[fn] += c / len(body) * n_ins
        fn_ins[fn] += n_ins
        in_loop.update(x[0] for x in ins[lo:hi + 1])
    fn_of = {addr: fn for addr, _, fn in ins}
    for addr, v in per.items():
        if addr not in in_loop and addr in fn_of:
            fn_out[fn_of[addr]] += v
    total_in = sum(fn_ins.values())
    total_out = sum(fn_out.values())
    rows = sorted(set(fn_cyc) | set(fn_out), key=lambda f: -(fn_cyc[f] + fn_out[f] / a.outer_ipc))
    print("# %s, N = %d (%d vertices), %s kernels, llvm-mca -mcpu=%s; per vertex-step" %
          (a.bench, a.n, nv, a.simd, a.cpu, ))
    print("%-36s %9s %9s %9s %9s" % ("function", "loop_ins", "loop_cyc", "other_ins", "cycles"))
    shown = 0
    for f in rows:
        cyc = fn_cyc[f] + fn_out[f] / a.outer_ipc
        if shown < a.top and cyc > 0.05:
            print("%-36s %9.2f %9.2f %9.2f %9.2f" % (f[:36], fn_ins[f], fn_cyc[f], fn_out[f], cyc))
            shown += 1
    loops = sum(fn_cyc.values())
    print("%-36s %9.2f %9.2f %9.2f %9.2f" % ("total", total_in, loops, total_out,
                                            loops + total_out / a.outer_ipc))
    if unmodelled:
        print("# %.2f instructions per vertex-step in loops llvm-mca could not read" % unmodelled)


if __name__ == "__main__":
    main()
