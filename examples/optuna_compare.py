#!/usr/bin/env python3
"""Optuna's CmaEsSampler (the paper's optimizer, default settings) on timplan's model.

Every candidate is scored by one `timplan evaluate PRODUCT -` process (one
path.json per line in, one JSON line out), so both optimizers see the same
model. The protocol is the fixtures' optimizer anchor: R runs x E
evaluations, run i with K = 5 + (i mod 6) segments and seed i, each
coordinate in [0, 1] over the domain. Compare with
`timplan optimize PRODUCT --runs 8` (K 5..10 by default).

    pip install optuna cmaes
    python3 examples/optuna_compare.py target/release/timplan PRODUCT.toml out.jsonl [R [E]]

Prints one JSON line per run (its best objective, converged, coverage) and
a summary line (median of the runs' bests, converged runs).
"""
import json, subprocess, sys, tomllib, statistics, optuna, time
B, product, out = sys.argv[1], sys.argv[2], sys.argv[3]
runs = int(sys.argv[4]) if len(sys.argv) > 4 else 8
evals = int(sys.argv[5]) if len(sys.argv) > 5 else 1000
optuna.logging.set_verbosity(optuna.logging.WARNING)
dom = tomllib.load(open(product, 'rb'))['domain']
W, H = dom['width'], dom['height']
svc = subprocess.Popen([B, 'evaluate', product, '-'], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
def evaluate(points):
    svc.stdin.write(json.dumps({'strokes': [points]}) + '\n'); svc.stdin.flush()
    return json.loads(svc.stdout.readline())
log = open(out, 'a'); rows = []
for i in range(runs):
    K = 5 + i % 6; t0 = time.time()
    best = {'objective': float('inf')}
    def objective(trial):
        global best
        x = [trial.suggest_float(f'x{j}', 0.0, 1.0) for j in range(2 * (K + 1))]
        pts = [[x[2 * k] * W, x[2 * k + 1] * H] for k in range(K + 1)]
        r = evaluate(pts)
        if 'error' in r: return float('inf')
        if r['objective'] < best['objective']: best = r
        return r['objective']
    study = optuna.create_study(sampler=optuna.samplers.CmaEsSampler(seed=i))
    study.optimize(objective, n_trials=evals)
    row = dict(product=product, run=i, K=K, best=best['objective'], converged=best.get('converged'), coverage=best.get('coverage'), overflow_ratio=best.get('overflow_ratio'), wall=round(time.time() - t0, 1))
    rows.append(row); print(json.dumps(row), flush=True); log.write(json.dumps(row) + '\n'); log.flush()
bests = [r['best'] for r in rows]
print(json.dumps(dict(product=product, summary=True, median=statistics.median(bests), converged=sum(bool(r['converged']) for r in rows), runs=len(rows))))
