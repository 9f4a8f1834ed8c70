#!/usr/bin/env bash
# The all-GPU benchmark of issue 4 and the GPU validation of issue 3, for a machine
# with a real GPU: SPHERIC Test 2 at 110k and 1M particles (steps/s, PIPS, GPU time by
# NL/PI/SU in each JSON summary), a GPU profile, the CPU/GPU scaling bench (10k, 100k,
# 1M particles: the paper's Figure 11), then the 6 s validation at 110k particles.
#
#   bash profiling/gpu_bench.sh OUT_DIR [SLUICE_BINARY]
#
# Without a Vulkan loader on the machine, unpack one first (Debian packages libvulkan1
# and friends, `dpkg -x` into /). Results go to OUT_DIR as JSON and text.
set -euo pipefail
out=${1:?usage: gpu_bench.sh OUT_DIR [SLUICE_BINARY]}
bin=${2:-target/release/sluice}
mkdir -p "$out"
export WGPU_BACKEND=vulkan
"$bin" plan scenes/spheric_test2.ron --backend gpu > "$out/plan.txt"
for case in "0.02 0.05" "0.0091 0.01"; do
    set -- $case
    "$bin" run scenes/spheric_test2.ron --dp "$1" --end-time "$2" --backend gpu \
        --no-output --json > "$out/bench_dp$1.json" 2> "$out/bench_dp$1.log"
done
"$bin" run scenes/spheric_test2.ron --backend gpu --steps 50 --warmup 5 --no-output \
    --profile "$out/profile_gpu" > "$out/profile_gpu.txt" 2>&1
"$bin" bench scenes/spheric_test2.ron --particles 10k,100k,1M --backend cpu,gpu \
    --steps 20 --warmup 3 --out "$out/scaling" > "$out/scaling.txt" 2>&1
"$bin" validate scenes/spheric_test2.ron \
    --experiment scenes/data/spheric_test2/test_case_2_exp_data.dat \
    --dp 0.02 --window 0,6 --backend gpu --out "$out/validation" > "$out/validation.txt" 2>&1
