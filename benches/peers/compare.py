#!/usr/bin/env python3
"""Side-by-side speed of motionstyle's warping against its peers, on the same inputs, in one run.

    python3 benches/peers/compare.py            # after `cargo build --release -p motionstyle-cli`

Creates a virtual environment under /tmp (PEER_VENV overrides) with dtaidistance, tslearn and numpy, writes the
inputs as CSV, times the peers in Python (best of several repeats) and ours with `motionstyle warp --repeat N
--json` (`seconds_per_call`: the median of N in-process calls, no start-up or I/O), and prints ours, theirs and
the ratio. The COW peer is a numpy port of cow.m (Tomasi et al. 2004), vectorised over arcs and channels as
cow.m is; it is checked to give our boundaries. MOTIONSTYLE_BIN points at another binary.
"""
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
VENV = os.environ.get("PEER_VENV", os.path.join(tempfile.gettempdir(), "motionstyle-peers-venv"))
PY = os.path.join(VENV, "bin", "python")


def ensure_venv():
    if not os.path.exists(PY):
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    probe = subprocess.run([PY, "-c", "import dtaidistance, tslearn, numpy"], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([PY, "-m", "pip", "install", "-q", "numpy", "dtaidistance", "tslearn"], check=True)


PEER = r'''
import json, sys, timeit
import numpy as np
from dtaidistance import dtw, dtw_ndim

out = sys.argv[1]
rng = np.random.default_rng(1)
a = np.cumsum(rng.standard_normal(1000)); b = np.cumsum(rng.standard_normal(1000))
a10 = np.cumsum(rng.standard_normal(10000)); b10 = np.cumsum(rng.standard_normal(10000))
A = rng.standard_normal((200, 60)).cumsum(0); B = rng.standard_normal((200, 60)).cumsum(0)
for name, m in [("a", a[:, None]), ("b", b[:, None]), ("a10", a10[:, None]), ("b10", b10[:, None]), ("A", A), ("B", B)]:
    np.savetxt(f"{out}/{name}.csv", m, delimiter=",", fmt="%.17g")

def best(f, number, repeat=5):
    return min(timeit.repeat(f, number=number, repeat=repeat)) / number

res = {}
res["dtw1d_1000"] = best(lambda: dtw.distance_fast(a, b, use_pruning=False), 5)
res["dtw1d_10000"] = best(lambda: dtw.distance_fast(a10, b10, use_pruning=False), 1, 3)
res["d_1000"] = dtw.distance_fast(a, b, use_pruning=False)
res["d_10000"] = dtw.distance_fast(a10, b10, use_pruning=False)
res["dtwnd"] = best(lambda: dtw_ndim.distance_fast(A, B, use_pruning=False), 20)
res["d_nd"] = dtw_ndim.distance_fast(A, B, use_pruning=False)
# dtaidistance's window w allows |i - j| < w: band 20 is window 21.
res["dtwnd_band20"] = best(lambda: dtw_ndim.distance_fast(A, B, window=21, use_pruning=False), 20)
res["d_nd_band20"] = dtw_ndim.distance_fast(A, B, window=21, use_pruning=False)
try:
    from tslearn.metrics import dtw as ts_dtw
    ts_dtw(a, b)  # compile
    res["tslearn_1000"] = best(lambda: ts_dtw(a, b), 5)
except Exception as e:  # tslearn is optional
    res["tslearn_error"] = str(e)

sys.path.insert(0, sys.argv[2])
from cow_numpy import cow
cow(A, B, 20, 3)
res["cow"] = best(lambda: cow(A, B, 20, 3), 3, 3)
res["cow_bounds"] = [int(v) for v in cow(A, B, 20, 3)[0]]
print(json.dumps(res))
'''


def ours(exe, args, repeat):
    r = subprocess.run([exe, "warp", *args, "--repeat", str(repeat), "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"motionstyle warp {' '.join(args)} failed: {r.stderr.strip()}")
    return json.loads(r.stdout)


def main():
    ensure_venv()
    exe = os.environ.get("MOTIONSTYLE_BIN", os.path.join(ROOT, "target", "release", "motionstyle"))
    if not os.path.exists(exe):
        sys.exit(f"no binary at {exe}: run `cargo build --release -p motionstyle-cli` or set MOTIONSTYLE_BIN")
    tmp = tempfile.mkdtemp()
    p = json.loads(subprocess.run([PY, "-c", PEER, tmp, HERE], capture_output=True, text=True, check=True).stdout)
    f = lambda n: f"{tmp}/{n}.csv"
    o1 = ours(exe, ["--method", "dtw", "--target", f("a"), "--sample", f("b"), "--no-path"], 20)
    o10 = ours(exe, ["--method", "dtw", "--target", f("a10"), "--sample", f("b10"), "--no-path"], 5)
    ond = ours(exe, ["--method", "dtw", "--target", f("A"), "--sample", f("B"), "--no-path"], 50)
    onb = ours(exe, ["--method", "dtw", "--target", f("A"), "--sample", f("B"), "--band", "20", "--no-path"], 50)
    oc = ours(exe, ["--method", "cow", "--target", f("A"), "--sample", f("B"), "--segment", "20", "--slack", "3",
                    "--centering", "global"], 50)
    ocp = ours(exe, ["--method", "cow", "--target", f("A"), "--sample", f("B"), "--segment", "20", "--slack", "3"], 50)
    for o, key in [(o1, "d_1000"), (o10, "d_10000"), (ond, "d_nd"), (onb, "d_nd_band20")]:
        if abs(o["distance"] - p[key]) > 1e-9 * p[key]:
            print(f"WARNING: distance {o['distance']} differs from dtaidistance's {p[key]} ({key})")
    if oc["sample_boundaries"] != p["cow_bounds"]:
        print(f"WARNING: COW boundaries {oc['sample_boundaries']} differ from the numpy port's {p['cow_bounds']}")
    rows = [
        ("DTW 1-D n=1000 full", o1, "dtaidistance", p["dtw1d_1000"], 1000 ** 2),
        ("DTW 1-D n=10000 full", o10, "dtaidistance", p["dtw1d_10000"], 10000 ** 2),
        ("DTW 60ch 200x200 full", ond, "dtaidistance ndim", p["dtwnd"], None),
        ("DTW 60ch 200x200 band 20", onb, "dtaidistance ndim", p["dtwnd_band20"], None),
        ("COW 60x200 seg 20 slack 3 global", oc, "numpy cow.m", p["cow"], None),
        ("COW 60x200 seg 20 slack 3 per-channel", ocp, "numpy cow.m (global)", p["cow"], None),
    ]
    if "tslearn_1000" in p:
        rows.insert(1, ("DTW 1-D n=1000 full", o1, "tslearn", p["tslearn_1000"], 1000 ** 2))
    print(f"{'case':40} {'ours':>12} {'peer':>22} {'theirs':>12} {'ratio':>8}  ns/cell")
    for name, o, peer, theirs, cells in rows:
        t = o["seconds_per_call"]
        cells = cells or o.get("cells")
        nspc = f"{t * 1e9 / cells:.3f}" if cells and "DTW" in name else "-"
        print(f"{name:40} {t * 1e3:9.4f} ms {peer:>22} {theirs * 1e3:9.4f} ms {theirs / t:7.1f}x  {nspc}")


if __name__ == "__main__":
    main()
