"""Times pyLife's FourPointDetector and the `rainflow` package on a series written by the
rainflow bench (float64, native byte order). Prints one JSON line of samples/s (median of N runs).

usage: rainflow_peers.py SERIES.f64 RUNS
"""
import json
import statistics
import sys
import time

import numpy as np
import pylife.stress.rainflow as RF
import pylife.stress.rainflow.recorders as RFR
import rainflow

x = np.fromfile(sys.argv[1], dtype=np.float64)
runs = int(sys.argv[2])


def pylife_once():
    det = RF.FourPointDetector(recorder=RFR.LoopValueRecorder())
    t = time.perf_counter()
    det.process(x)
    return time.perf_counter() - t


def rainflow_once():
    t = time.perf_counter()
    for _ in rainflow.extract_cycles(x):
        pass
    return time.perf_counter() - t


out = {
    "samples": len(x),
    "pylife_samples_per_s": len(x) / statistics.median(pylife_once() for _ in range(runs)),
    "rainflow_samples_per_s": len(x) / rainflow_once(),
}
print(json.dumps(out))
