#!/usr/bin/env bash
# The CPU speed comparison of issue 14: SPHERIC Test 2 at dp 0.02 (110,611 particles),
# the first 0.1 s, no output, two binaries (before and after a change) alternated
# three times on 2 threads (the fastest of each counts), then once each on 1 thread,
# then 1M particles (`sluice bench --particles 1M`) and a profile of the new loop.
#
#   bash profiling/cpu_bench.sh OUT_DIR BEFORE_BINARY [AFTER_BINARY]
#
# Each run's JSON summary goes to OUT_DIR; summary.md tabulates them.
set -euo pipefail
out=${1:?usage: cpu_bench.sh OUT_DIR BEFORE_BINARY [AFTER_BINARY]}
before=${2:?usage: cpu_bench.sh OUT_DIR BEFORE_BINARY [AFTER_BINARY]}
after=${3:-target/release/sluice}
mkdir -p "$out"
scene=scenes/spheric_test2.ron
run() { # name binary threads
    "$2" run "$scene" --dp 0.02 --end-time 0.1 --threads "$3" --no-output --json \
        > "$out/$1.json"
}
for i in 1 2 3; do
    run "before_t2_$i" "$before" 2
    run "after_t2_$i" "$after" 2
done
run before_t1 "$before" 1
run after_t1 "$after" 1
for who in before after; do
    bin=$before
    [ "$who" = after ] && bin=$after
    "$bin" bench "$scene" --particles 1M --steps 10 --warmup 2 --threads 2 \
        --json "$out/${who}_1M.json" > "$out/${who}_1M.txt"
done
"$after" run "$scene" --dp 0.02 --steps 100 --warmup 5 --threads 2 --no-output \
    --profile "$out/profile" > "$out/profile.txt"
python3 - "$out" <<'PY'
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
rows = ["| run | lanes | threads | steps | wall s | steps/s | PIPS | B/particle |",
        "|---|---|---|---|---|---|---|---|"]
for f in sorted(out.glob("*_t*.json")):
    d = json.loads(f.read_text())
    rows.append(f"| {f.stem} | {d.get('lanes', 'scalar')} | {d['threads']} | {d['steps']} | "
                f"{d['wall_s']:.1f} | {d['steps_per_s']:.2f} | {d['pips']:.3e} | "
                f"{d['bytes_per_particle']:.0f} |")
for who in ("before", "after"):
    for c in json.loads((out / f"{who}_1M.json").read_text()):
        rows.append(f"| {who}_1M | {c.get('lanes', 'scalar')} | {c['threads']} | {c['steps']} | "
                    f"{c['wall_s']:.1f} | {c['steps_per_s']:.2f} | {c['pips']:.3e} | "
                    f"{c['bytes_per_particle']:.0f} |")
(out / "summary.md").write_text("\n".join(rows) + "\n")
print("\n".join(rows))
PY
