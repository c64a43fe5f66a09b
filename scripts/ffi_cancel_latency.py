#!/usr/bin/env python3
"""How soon a run stops after a host asks, through the C ABI (ctypes).

For each input: one full run recording when each progress report came (the
longest gap between reports bounds the wait for a cancel), then REPEATS runs
each cancelled by another thread at a random moment, timing from the
request to the call's return. Prints medians and maxima in milliseconds.

usage: ffi_cancel_latency.py LIB.so VOLUME.nrrd [GRADIENTS.nrrd] [--mesh M.off --cubes N]
       [--repeats 10]
"""
import argparse
import os
import random
import statistics
import sys
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "rust_core" / "shrec-ffi" / "python"))
sys.path.insert(0, str(HERE.parent / "tests" / "ffi"))
import shrec_ffi  # noqa: E402
from nrrd_min import read_nrrd  # noqa: E402


def read_off(path):
    import numpy as np
    words = Path(path).read_text().split()
    assert words[0] == "OFF"
    nv, nf = int(words[1]), int(words[2])
    v = np.array(words[4:4 + 3 * nv], np.float32).reshape(nv, 3)
    rest = np.array(words[4 + 3 * nv:], np.int64).reshape(nf, 4)
    return v, rest[:, 1:].astype(np.uint32)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("lib")
    ap.add_argument("volume", nargs="?")
    ap.add_argument("gradients", nargs="?")
    ap.add_argument("--mesh")
    ap.add_argument("--cubes", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    lib = shrec_ffi.Library(a.lib)
    if a.mesh:
        positions, triangles = read_off(a.mesh)
        label = f"remesh {Path(a.mesh).name} at {a.cubes} cubes"

        def run(progress):
            return lib.remesh(positions, triangles, {"cubes": a.cubes}, progress)
    else:
        volume, spacing, header = read_nrrd(a.volume)
        gradients = read_nrrd(a.gradients)[0] if a.gradients else None
        options = {"isovalue": float(header["shrec_isovalue"])}
        label = f"extract {Path(a.volume).name} ({'input' if a.gradients else 'reliable'} gradients)"

        def run(progress):
            return lib.extract(volume, spacing, gradients=gradients, options=options,
                               progress=progress)

    times = []
    t0 = time.perf_counter()
    run(lambda stage, f: times.append((time.perf_counter(), stage)) or True)
    t1 = time.perf_counter()
    marks = [t0] + [t for t, _ in times] + [t1]
    gaps = [(marks[i + 1] - marks[i], times[i][1] if i < len(times) else "end")
            for i in range(len(marks) - 1)]
    worst = max(gaps)
    print(f"{label}: {1e3 * (t1 - t0):.0f} ms, {len(times)} reports, longest gap "
          f"{1e3 * worst[0]:.0f} ms (before \"{worst[1]}\")")
    rng = random.Random(a.seed)
    waits = []
    for _ in range(a.repeats):
        stop = threading.Event()
        asked = []

        def ask(delay):
            time.sleep(delay)
            asked.append(time.perf_counter())
            stop.set()

        timer = threading.Thread(target=ask, args=(rng.uniform(0.0, 0.9) * (t1 - t0),))
        timer.start()
        try:
            run(lambda stage, f: not stop.is_set())
            done = None
        except shrec_ffi.ShrecCancelled:
            done = time.perf_counter()
        timer.join()
        if done is not None and asked:
            waits.append(done - asked[0])
    if waits:
        print("  waits (ms):", " ".join(f"{1e3 * w:.0f}" for w in sorted(waits)))
        print(f"  cancelled {len(waits)} of {a.repeats} runs: wait median "
              f"{1e3 * statistics.median(waits):.0f} ms, max {1e3 * max(waits):.0f} ms "
              f"(threads: {os.environ.get('RAYON_NUM_THREADS', 'all')})")


if __name__ == "__main__":
    main()
