#!/bin/bash
# Old vs new solver timings in one run: telewalk bench solvers pinned to core 1, alternating.
#   bench/solvers/compare_recordings.sh R OLD_TELEWALK OLD_RECORDING NEW_TELEWALK NEW_RECORDING [OUT]
# (recordings from `telewalk walk --record-qp`; the new binary also runs on the old recording, and on
# its own without hints). Prints p50 and p99 of each run and their medians over the R runs.
R=${1:-3}; OLD=$2; OLDREC=$3; NEW=$4; NEWREC=$5; OUT=${6:-/tmp/compare_recordings}; mkdir -p $OUT
for r in $(seq $R); do
  taskset -c 1 $OLD bench solvers --problems $OLDREC --solvers active-set --json > $OUT/res_old_oldrec_$r.json 2>/dev/null
  taskset -c 1 $NEW bench solvers --problems $NEWREC --solvers active-set --json > $OUT/res_new_newrec_$r.json 2>/dev/null
  taskset -c 1 $NEW bench solvers --problems $OLDREC --solvers active-set --json > $OUT/res_new_oldrec_$r.json 2>/dev/null
  taskset -c 1 $NEW bench solvers --problems $NEWREC --solvers active-set --json --no-hints > $OUT/res_new_newrec_nohints_$r.json 2>/dev/null
done
python3 - "$R" "$OUT" <<'PY'
import json, sys, statistics
R, OUT = int(sys.argv[1]), sys.argv[2]
for tag in ["old_oldrec", "new_newrec", "new_oldrec", "new_newrec_nohints"]:
    acc = {}
    for r in range(1, R + 1):
        d = json.load(open(f"{OUT}/res_{tag}_{r}.json"))
        for s in d["sets"]:
            for x in s["results"]:
                acc.setdefault((s["stream"], x["mode"]), []).append((x["solve_time_us"]["p50"], x["solve_time_us"]["p99"], x["solved"], s["problems"]))
    for k, v in sorted(acc.items()):
        print(f"{tag:20s} {k[0]:5s} {k[1]:5s} p50 " + " ".join(f"{a:6.2f}" for a, _, _, _ in v) + "  p99 " + " ".join(f"{b:6.2f}" for _, b, _, _ in v) + f"  solved {v[0][2]}/{v[0][3]}  median-of-runs p50 {statistics.median(a for a,_,_,_ in v):.2f} p99 {statistics.median(b for _,b,_,_ in v):.2f}")
PY
