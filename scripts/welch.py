"""Compare two batches run by two builds, metric by metric (docs/speed.md).

    sfsl-before --batch --runs 100 --json before.json
    sfsl-after  --batch --runs 100 --json after.json
    python3 scripts/welch.py before.json after.json     # needs scipy

Prints, for every method and per-run metric, both means, Welch's p and Mann-Whitney's p,
then the smallest Welch p: a change of floating-point detail should leave every column
above 0.05 (one in twenty falls below by chance; repeat on fresh seeds).
"""
import json, sys
from scipy import stats
a=json.load(open(sys.argv[1])); b=json.load(open(sys.argv[2]))
cols=["ldi","train_failures","early_failures","test_failures","test_distance_cm","test_reached"]
worst=1.0
print(f"{'method':10} {'column':17} {'before':>9} {'after':>9} {'Welch p':>8} {'MW p':>8}")
for m in a["methods"]:
    for c in cols:
        x=[r[c] for r in a["methods"][m]["runs"] if r.get(c) is not None]
        y=[r[c] for r in b["methods"][m]["runs"] if r.get(c) is not None]
        if len(x)<2 or len(y)<2: continue
        if len(set(x+y))==1: p=1.0; u=1.0
        else:
            p=stats.ttest_ind(x,y,equal_var=False).pvalue; u=stats.mannwhitneyu(x,y).pvalue
        worst=min(worst,p)
        print(f"{m:10} {c:17} {sum(x)/len(x):9.2f} {sum(y)/len(y):9.2f} {p:8.3f} {u:8.3f}")
print("smallest Welch p:", round(worst,3))
