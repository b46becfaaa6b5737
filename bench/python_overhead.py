#!/usr/bin/env python3
"""Overhead of a Python call into vmrheo._core against the C API.

For each tissue size: the time per step of sim.step(1) called from a Python
loop, against the same number of vmr_sim_step calls in a C loop inside the
extension (vmrheo._core._bench_c_steps: no Python between the steps), and
sim.step(n) (one call, n steps, the GIL released, the stop callback polled).
Also the cost of a few accessors, sim.step(0) (the whole call without a
step) and an empty Python lambda (the loop itself). The difference between
the first two columns is the cost of a call.
Run: PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py
"""
import sys
import time

import vmrheo
from vmrheo import _core


def best(f, reps=5):
    t = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        t.append(time.perf_counter() - t0)
    return min(t)


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [16, 100, 400]
    reps = 15
    print("vmrheo %s, SIMD %s, Python %s; best of %d interleaved repetitions"
          % (vmrheo.__version__, vmrheo.simd(), sys.version.split()[0], reps))
    print("%6s %8s %14s %14s %14s %12s" % ("N", "steps", "C loop us/st", "step(1) us/st", "step(n) us/st",
                                           "call ns"))
    for n in sizes:
        s = vmrheo.Simulation({"tissue.N": n, "shear.rate": 1e-3})
        steps = max(1000, 100000 // n)
        s.step(steps // 10)  # warm up
        st = s.step

        def py_loop():
            for _ in range(steps):
                st(1)

        # interleaved, so that a busy machine slows all three alike; the
        # minimum over the repetitions is the undisturbed time
        c = p = r = float("inf")
        for _ in range(reps):
            c = min(c, _core._bench_c_steps(s, steps))
            p = min(p, best(py_loop, 1))
            r = min(r, best(lambda: s.step(steps), 1))
        c, p, r = c / steps, p / steps, r / steps
        print("%6d %8d %14.3f %14.3f %14.3f %12.0f" % (n, steps, c * 1e6, p * 1e6, r * 1e6, (p - c) * 1e9))
    s = vmrheo.Simulation({"tissue.N": 100})
    k = 100000
    pr = vmrheo.Params()
    for name, f in [("sim.step(0) (no step)", lambda: s.step(0)), ("sim.strain", lambda: s.strain),
                    ("sim.step_count", lambda: s.step_count), ("sim.stress()", lambda: s.stress()),
                    ("sim.x (view)", lambda: s.x), ("sim.positions (copy)", lambda: s.positions),
                    ("p['tissue.p0']", lambda: pr["tissue.p0"]), ("empty lambda", lambda: None)]:
        def loop():
            for _ in range(k):
                f()
        print("%-22s %8.0f ns per call" % (name, best(loop, reps) / k * 1e9))


if __name__ == "__main__":
    main()
