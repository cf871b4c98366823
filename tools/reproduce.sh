#!/usr/bin/env bash
# Every measured figure of the README's "Results at a glance" and of docs/, in one command:
#   tools/reproduce.sh              all steps (several hours cold on 2 cores: the four units'
#                                   synthesis about 1 h, the FPGA step about 1.5 h; far less
#                                   with the synthesis and Verilator caches of build/ warm)
#   tools/reproduce.sh hw           the hardware steps only (lint .. frames)
#   tools/reproduce.sh STEP ...     the named steps, e.g. synth depth
#   tools/reproduce.sh --list       the steps and what each reproduces
# Results land where each command puts them (src/trisect/data/results/, out/); one log per step in
# out/reproduce/. Stops at the first failing step. Run tools/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
T=.venv/bin/trisect
[ -x "$T" ] || { echo "reproduce: .venv missing, run tools/setup.sh first" >&2; exit 2; }
JOBS="${JOBS:-2}"
LOG=out/reproduce

# name | what it reproduces | command
STEPS=(
  "fp|host FP path vs integer reference, REC table size and error (docs/fp-semantics.md)|$T bench fp"
  "embree|agreement with Embree on the six scenes, build and render time ratios (docs/scenes.md)|$T bench embree"
  "lint|Verilator -Wall on the four IU configurations, the TU node step, every block of the unit and the top trisect_rtu (default and paper configurations)|$T rtl lint"
  "cosim|RTL vs model, full vector counts (docs/rtl.md)|$T rtl cosim --full"
  "resources|FP units per IU configuration vs the paper's 24 / 23 / 6|$T rtl resources --json $LOG/resources.json"
  "synth|SKY130 HD / SG13G2 area and clock, IU configurations + TU node step and the frustum builder (src/trisect/data/results/)|$T synth --jobs $JOBS && $T synth module --module trisect_frustum"
  "array|the same with Yosys' array multipliers (Fold 1, Fold 2)|$T synth --mult array --configs fold1,fold2 --jobs $JOBS"
  "sweep|FP-unit pipeline depth sweep and the area floor (synth.md)|$T synth sweep --jobs $JOBS"
  "depth|whole-IU pipeline depth: area, clock, latency (iu_depth.png)|$T synth depth --jobs $JOBS"
  "blocks|the unit's blocks (control slave, SRAM wrapper, cache, memory port, result writer, leaf fetch, ray generator, stack, traversal control, frustum builder) against their references (docs/registers.md, storage.md, memory.md, unit.md, rtl.md)|$T rtl blocks"
  "depth_cosim|the depths of 'depth' against the model|$T rtl cosim --config iu_fold2_cull1 --stages 1/1/1/0 --stages 1/2/2/0 --stages 2/1/2/0 --stages 2/2/2/0 --stages 3/3/3/0"
  "gatesim|gate-level SKY130 netlists vs the model (FP units, TU, IU Fold 2 and Fold 1 with culling)|$T synth gatesim --design fp --vectors 100000 && $T synth gatesim --design tu --vectors 100000 && $T synth gatesim --design iu_fold2_cull1 --vectors 100000 && $T synth gatesim --design iu_fold1_cull1 --vectors 100000"
  "fpga|ECP5-85 place and route of the IU and TU node step, 3 seeds, the whole unit packed (30 min of synth_ecp5), post-synthesis netlists vs the model (docs/fpga.md)|$T fpga --designs iu_fold2_cull1,tu,rtu --seeds 3 --jobs $JOBS && $T fpga postsim --designs iu_fold2_cull1 --vectors 100000 && $T fpga postsim --designs tu --vectors 100000"
  "unit|the whole ray tracing unit (trisect_rtu, SRAMs as macro black boxes): logic per block, macros, Fmax, both libraries (docs/synthesis.md; 12-50 min per unit and library, depending on the load), and the units with 8, 4 and 2 MSHRs per cache|$T synth unit --jobs $JOBS && $T synth unit -P CacheNodeMshrs=4 -P CacheIndexMshrs=4 -P CacheVertexMshrs=4 --jobs $JOBS && $T synth unit --config mshr2 --jobs $JOBS && $T synth unit --config mshr8 --jobs $JOBS"
  "frames|whole frames through the RTL unit: every pixel against trisect render, cycles and counters against trisect sim (docs/unit.md): four scenes at 512x384, fold1, tiny-caches and paper (frustum culling) on three scenes at 128x96, paper on conference at 512x384, mshr8 and mshr2 on conference at 512x384 and three scenes at 128x96|$T rtl frame default --against-sim --no-progress -o $LOG/default_rtl.png --stats $LOG/default_rtl.json && $T rtl frame office --against-sim --no-progress -o $LOG/office_rtl.png --stats $LOG/office_rtl.json && $T rtl frame bunny --against-sim --no-progress -o $LOG/bunny_rtl.png --stats $LOG/bunny_rtl.json && $T rtl frame conference --against-sim --no-progress -o $LOG/conference_rtl.png --stats $LOG/conference_rtl.json && $T rtl frame default --config fold1 --width 128 --height 96 --against-sim --no-progress -o $LOG/default_fold1_rtl.png --stats $LOG/default_fold1_rtl.json && $T rtl frame office --config fold1 --width 128 --height 96 --against-sim --no-progress -o $LOG/office_fold1_rtl.png --stats $LOG/office_fold1_rtl.json && $T rtl frame bunny --config fold1 --width 128 --height 96 --against-sim --no-progress -o $LOG/bunny_fold1_rtl.png --stats $LOG/bunny_fold1_rtl.json && $T rtl frame default --config tiny-caches --width 128 --height 96 --against-sim --no-progress -o $LOG/default_tiny-caches_rtl.png --stats $LOG/default_tiny-caches_rtl.json && $T rtl frame office --config tiny-caches --width 128 --height 96 --against-sim --no-progress -o $LOG/office_tiny-caches_rtl.png --stats $LOG/office_tiny-caches_rtl.json && $T rtl frame bunny --config tiny-caches --width 128 --height 96 --against-sim --no-progress -o $LOG/bunny_tiny-caches_rtl.png --stats $LOG/bunny_tiny-caches_rtl.json && $T rtl frame default --config paper --width 128 --height 96 --against-sim --no-progress -o $LOG/default_paper_rtl.png --stats $LOG/default_paper_rtl.json && $T rtl frame office --config paper --width 128 --height 96 --against-sim --no-progress -o $LOG/office_paper_rtl.png --stats $LOG/office_paper_rtl.json && $T rtl frame bunny --config paper --width 128 --height 96 --against-sim --no-progress -o $LOG/bunny_paper_rtl.png --stats $LOG/bunny_paper_rtl.json && $T rtl frame conference --config paper --against-sim --no-progress -o $LOG/conference_paper_rtl.png --stats $LOG/conference_paper_rtl.json && $T rtl frame default --config mshr2 --width 128 --height 96 --against-sim --no-progress -o $LOG/default_mshr2_rtl.png --stats $LOG/default_mshr2_rtl.json && $T rtl frame office --config mshr2 --width 128 --height 96 --against-sim --no-progress -o $LOG/office_mshr2_rtl.png --stats $LOG/office_mshr2_rtl.json && $T rtl frame bunny --config mshr2 --width 128 --height 96 --against-sim --no-progress -o $LOG/bunny_mshr2_rtl.png --stats $LOG/bunny_mshr2_rtl.json && $T rtl frame conference --config mshr2 --against-sim --no-progress -o $LOG/conference_mshr2_rtl.png --stats $LOG/conference_mshr2_rtl.json && $T rtl frame default --config mshr8 --width 128 --height 96 --against-sim --no-progress -o $LOG/default_mshr8_rtl.png --stats $LOG/default_mshr8_rtl.json && $T rtl frame office --config mshr8 --width 128 --height 96 --against-sim --no-progress -o $LOG/office_mshr8_rtl.png --stats $LOG/office_mshr8_rtl.json && $T rtl frame bunny --config mshr8 --width 128 --height 96 --against-sim --no-progress -o $LOG/bunny_mshr8_rtl.png --stats $LOG/bunny_mshr8_rtl.json && $T rtl frame conference --config mshr8 --against-sim --no-progress -o $LOG/conference_mshr8_rtl.png --stats $LOG/conference_mshr8_rtl.json"
  "paper|the paper's six-scene experiment, Tables 1 and 3, and the same with 8, 4 and 2 MSHRs per cache (docs/simulator.md, synthesis.md)|$T bench paper --out out/paper && $T bench paper --set cache.node.mshrs=4 --set cache.index.mshrs=4 --set cache.vertex.mshrs=4 --no-embree --out out/paper_mshr4 && $T bench paper --config mshr2 --no-embree --out out/paper_mshr2 && $T bench paper --config mshr8 --no-embree --out out/paper_mshr8"
  "simsweep|the simulator's design-space sweeps on conference (docs/simulator.md)|$T sweep conference --out out/sweep --no-progress"
  "ray|a conference-size sweep serially and on a local 2-worker Ray: speed-up against ideal (docs/simulator.md)|$T bench ray --json $LOG/ray.json --no-progress"
)
HW="lint cosim blocks resources synth array sweep depth depth_cosim gatesim fpga unit frames"

names() { for s in "${STEPS[@]}"; do echo "${s%%|*}"; done; }

if [ "${1:-}" = "--list" ] || [ "${1:-}" = "-h" ] || [ "${1:-}" = "--help" ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  echo
  for s in "${STEPS[@]}"; do
    IFS='|' read -r n what _ <<<"$s"
    printf '  %-12s %s\n' "$n" "$what"
  done
  exit 0
fi

want=("$@")
[ ${#want[@]} -eq 0 ] && mapfile -t want < <(names)
if [ "${want[*]}" = "hw" ]; then read -r -a want <<<"$HW"; fi
for w in "${want[@]}"; do
  names | grep -qx -- "$w" || { echo "reproduce: unknown step '$w' (tools/reproduce.sh --list)" >&2; exit 2; }
done

mkdir -p "$LOG"
summary=()
for s in "${STEPS[@]}"; do
  IFS='|' read -r n what cmd <<<"$s"
  [[ " ${want[*]} " == *" $n "* ]] || continue
  echo "== $n: $what"
  echo "   $cmd   (log $LOG/$n.log)"
  t0=$(date +%s)
  rc=0
  bash -c "$cmd" >"$LOG/$n.log" 2>&1 || rc=$?
  if [ "$rc" -eq 0 ]; then
    summary+=("$(printf '%-12s ok      %5ss' "$n" $(( $(date +%s) - t0 )))")
  elif [ "$rc" -eq 3 ]; then  # a benchmark ran and wrote its figures, but missed a target
    summary+=("$(printf '%-12s ran     %5ss  (a target missed: grep MISSED %s)' "$n" $(( $(date +%s) - t0 )) "$LOG/$n.log")")
  else
    tail -20 "$LOG/$n.log" >&2
    echo "reproduce: step '$n' failed (exit $rc); full log $LOG/$n.log" >&2
    exit 1
  fi
done
echo "== done"
printf '%s\n' "${summary[@]}"
