#!/usr/bin/env python3
"""Our eight baselines against scikit-learn's, on the same features and the same folds.

    python3 crates/motionstyle-eval/peers/sklearn_baselines.py [--features F.csv --meta M.csv] [--seed N]

Creates a virtual environment under /tmp (PEER_VENV overrides; the one benches/peers/compare.py uses) with
numpy and scikit-learn, writes seeded synthetic feature sets (a binary one with a constant and a rescaled
column, a three-class one with unequal take counts), adds the CSV pair given on the command line if any, runs
`cargo run -p motionstyle-eval --example baselines` on each (EVAL_BASELINES_BIN points at a built binary
instead), then runs scikit-learn on the folds our program printed and compares per-sample predictions.

Tolerances, and why:
- k-NN (brute force, k = 1): predictions must be identical. Both compute the same distances up to rounding, and
  the synthetic data has no exact ties; on data with tied distances, scikit-learn's argpartition may pick
  another of the tied samples (we take the smallest index).
- SVM with `--f32-cache` against SVC(shrinking=False): the same algorithm (libsvm's WSS2 SMO, update, stopping
  rule and bias), the same sample order, and the kernel cache rounded to f32 as libsvm's `Qfloat` cache is: the
  iterates are the same, so predictions must be identical and decision values agree within DEC_TOL_EXACT
  (relative to the largest |decision|; measured <= 3e-14, real 1482- to 1995-feature exports included).
  Why not bit-for-bit, and where DEC_TOL_EXACT comes from: scikit-learn's dense libsvm takes every dot product
  from BLAS ddot (OpenBLAS picks its SIMD kernel, hence its summation order, for the CPU at run time); we use
  one matrix product. Kernel values then differ by up to ~3e-15 relative (a real fold: max 2.8e-15, a third
  bit-identical). Where libsvm's own arithmetic is exact we reproduce it exactly -- the Gaussian's K(x_i, x_i)
  is exp(0) = 1 since libsvm takes ||x_i||^2 from the same dot, and gamma='scale' rounds as NumPy's X.var()
  (pairwise sums) -- because the f64 diagonal QD steers every step: a few ulps there sent one real fold down
  another path (3.25e-4 apart). The f32 rounding absorbs the ~3e-15, unless a value falls that close to an f32
  rounding midpoint (~7e-8 per entry: some 0.01 per 340-sample solve; none on the real fold, the nearest
  1.3e-12 away). With the same iterates, decisions differ by sum_i |coef_i| * 3e-15 <= C * n_SV * 3e-15
  (also libsvm sums ||x - sv||^2 directly at prediction, we expand it), ~1e-12 at most for n_SV <= 300:
  DEC_TOL_EXACT = 1e-9 keeps that margin up to 3e5 support vectors, while another path shows far above it
  (largest differences 3e-7 to 7e-7 on the long synthetic vectors of tests/it/libsvm.rs, 3.25e-4 on the real
  fold). A FAIL here is
  thus a different path: a solver bug, or (rarely) a cached value at an f32 rounding midpoint.
- SVM as we run it (f64 cache) against SVC() (scikit-learn's default, shrinking on): libsvm's f32 cache moves
  the iterates by ~1e-7 relative, which can end a solve elsewhere inside the 1e-3 KKT tolerance (decision
  values then differ by up to ~1e-3), and shrinking changes the path; a sample on the boundary can flip: at most
  MAX_FLIP_FRACTION of the predictions may differ, and the average accuracy by at most one sample per class.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
VENV = os.environ.get("PEER_VENV", os.path.join(tempfile.gettempdir(), "motionstyle-peers-venv"))
PY = os.path.join(VENV, "bin", "python")
DEC_TOL_EXACT = 1e-9
MAX_FLIP_FRACTION = 0.02


def ensure_venv():
    if not os.path.exists(PY):
        subprocess.run([sys.executable, "-m", "venv", VENV], check=True)
    probe = subprocess.run([PY, "-c", "import sklearn, numpy, scipy"], capture_output=True)
    if probe.returncode != 0:
        subprocess.run([PY, "-m", "pip", "install", "-q", "numpy", "scipy", "scikit-learn"], check=True)


GENERATE = r'''
import sys
import numpy as np

out, seed = sys.argv[1], int(sys.argv[2])
rng = np.random.default_rng(seed)

def make(name, takes_per_class, cycles, n_features, signal):
    rows, meta, group = [], [], 0
    centres = rng.standard_normal((len(takes_per_class), n_features))
    for label, n_takes in enumerate(takes_per_class):
        for _ in range(n_takes):
            take = rng.standard_normal(n_features) * 0.8  # what one take shares: actor, speed
            for _ in range(cycles):
                rows.append(signal * centres[label] + take + rng.standard_normal(n_features))
                meta.append((label, group))
            group += 1
    x = np.array(rows)
    if name == "binary":
        x[:, 3] = 2.5            # a constant feature: standardised to 0, lowers Var(X) for gamma='scale'
        x[:, 5] *= 1000.0        # a feature in other units: standardisation must undo it
    np.savetxt(f"{out}/{name}.csv", x, delimiter=",", fmt="%.17g")
    with open(f"{out}/{name}.meta.csv", "w") as f:
        f.write("label,group\n")
        f.writelines(f"{l},{g}\n" for l, g in meta)

make("binary", [6, 6], 5, 80, 0.35)
make("three-class", [5, 4, 3], 4, 30, 0.5)
make("binary-large", [12, 10], 18, 150, 0.25)  # ~400 samples: enough iterations for libsvm to shrink
'''

PEER = r'''
import json, sys
import numpy as np
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

features, meta, folds_path = sys.argv[1:4]
x = np.loadtxt(features, delimiter=",", ndmin=2)
y = np.loadtxt(meta, delimiter=",", skiprows=1, dtype=int, ndmin=2)[:, 0]
folds = json.load(open(folds_path))

def knn(metric):
    return lambda: KNeighborsClassifier(n_neighbors=1, algorithm="brute", metric=metric)

def svm(shrinking, **kw):
    return lambda: make_pipeline(StandardScaler(), SVC(C=1.0, tol=1e-3, shrinking=shrinking, **kw))

def svms(shrinking, tag):
    return {
        f"svm-linear{tag}": svm(shrinking, kernel="linear"),
        f"svm-quadratic{tag}": svm(shrinking, kernel="poly", degree=2, gamma=1.0, coef0=1.0),
        f"svm-cubic{tag}": svm(shrinking, kernel="poly", degree=3, gamma=1.0, coef0=1.0),
        f"svm-gaussian{tag}": svm(shrinking, kernel="rbf", gamma="scale"),
    }

models = {
    "knn-euclidean": knn("euclidean"),
    "knn-cityblock": knn("manhattan"),
    "knn-cosine": knn("cosine"),
    "knn-correlation": knn("correlation"),
    **svms(False, ""),
    **svms(True, "+shrinking"),
}
result = {}
for name, make in models.items():
    pred = np.full(len(y), -1)
    dec = np.full(len(y), np.nan)
    for test in folds:
        test = np.array(test)
        train = np.setdiff1d(np.arange(len(y)), test)
        model = make().fit(x[train], y[train])
        pred[test] = model.predict(x[test])
        if name.startswith("svm") and len(np.unique(y)) == 2:
            dec[test] = model.decision_function(x[test])
    classes = np.unique(y)
    acc = {str(c): float(np.mean(pred[y == c] == c)) for c in classes}
    result[name] = {"accuracy": acc, "average": float(np.mean(list(acc.values()))), "predictions": pred.tolist(),
                    "decision": [None if np.isnan(d) else float(d) for d in dec]}
print(json.dumps(result))
'''


def ours(features, meta, seed, f32_cache):
    exe = os.environ.get("EVAL_BASELINES_BIN")
    cmd = [exe] if exe else ["cargo", "run", "-q", "-p", "motionstyle-eval", "--example", "baselines", "--"]
    cmd += [features, meta] + (["--seed", str(seed)] if seed is not None else [])
    cmd += ["--f32-cache"] if f32_cache else []
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed: {r.stderr.strip()}")
    return json.loads(r.stdout)


def compare(name, features, meta, seed, tmp):
    o64 = ours(features, meta, seed, False)
    o32 = {c["classifier"]: c for c in ours(features, meta, seed, True)["classifiers"]}
    folds_path = os.path.join(tmp, f"{name}.folds.json")
    with open(folds_path, "w") as f:
        json.dump(o64["folds"], f)
    p = json.loads(subprocess.run([PY, "-c", PEER, features, meta, folds_path], capture_output=True, text=True,
                                  check=True).stdout)
    n = o64["n_samples"]
    n_classes = len(o64["classifiers"][0]["accuracy"])
    print(f"\n{name}: {n} samples x {o64['n_features']} features, {len(o64['folds'])} folds")
    print(f"{'ours':30} {'scikit-learn':22} {'ours':>7} {'theirs':>7} {'|diff|':>7} {'flips':>5} "
          f"{'max|dec diff|':>13}  verdict")
    failures = []
    for c in o64["classifiers"]:
        k = c["classifier"]
        if k.startswith("knn"):
            rows = [(k, c, k, "brute, k=1", "exact")]
        else:
            rows = [(k + " (f32 cache)", o32[k], k, "shrinking=False", "exact"),
                    (k, c, k + "+shrinking", "default", "tolerance")]
        for ours_name, mine, peer_key, peer_label, rule in rows:
            t = p[peer_key]
            flips = sum(a != b for a, b in zip(mine["predictions"], t["predictions"]))
            diff = abs(mine["average"] - t["average"])
            pairs = [(a, b) for a, b in zip(mine["decision"], t["decision"]) if a is not None and b is not None]
            dec = max((abs(a - b) for a, b in pairs), default=None)
            scale = max([1.0] + [abs(b) for _, b in pairs])
            if rule == "exact":
                ok = flips == 0 and (dec is None or dec <= DEC_TOL_EXACT * scale)
            else:
                # One sample's worth of accuracy per class bounds the allowed difference of the average.
                ok = flips <= max(1, int(MAX_FLIP_FRACTION * n)) and diff <= n_classes / n + 1e-12
            if not ok:
                failures.append(f"{name}/{ours_name}")
            dec_s = f"{dec:13.3g}" if dec is not None else f"{'-':>13}"
            print(f"{ours_name:30} {peer_label:22} "
                  f"{mine['average']:7.4f} {t['average']:7.4f} {diff:7.4f} {flips:5d} {dec_s}  "
                  f"{'ok' if ok else 'FAIL'} ({rule})")
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--features", help="a features CSV (one sample per line, no header)")
    ap.add_argument("--meta", help="its label,group CSV")
    ap.add_argument("--seed", type=int, default=None, help="shuffle take order with this seed")
    ap.add_argument("--data-seed", type=int, default=7, help="seed of the synthetic feature sets")
    args = ap.parse_args()
    ensure_venv()
    tmp = tempfile.mkdtemp()
    subprocess.run([PY, "-c", GENERATE, tmp, str(args.data_seed)], check=True)
    sets = [(n, f"{tmp}/{n}.csv", f"{tmp}/{n}.meta.csv") for n in ["binary", "three-class", "binary-large"]]
    if args.features:
        if not args.meta:
            sys.exit("--features needs --meta")
        sets.append(("given", os.path.abspath(args.features), os.path.abspath(args.meta)))
    failures = []
    for name, features, meta in sets:
        failures += compare(name, features, meta, args.seed, tmp)
    if failures:
        sys.exit(f"\ndisagreement beyond tolerance: {', '.join(failures)}")
    print("\nall within tolerance")


if __name__ == "__main__":
    main()
