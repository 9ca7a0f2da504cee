#!/usr/bin/env bash
# One GPU session's measurements, old against new in the same run (see bench/NOTES.md, "Session 5").
#   bash bench/gpu_ab.sh plan OLD_DIR     # plan_speed of the old checkout, then of this one (same card)
#   bash bench/gpu_ab.sh valid BASE_DIR   # validate_speed of the base checkout, then of this one (same card)
#   bash bench/gpu_ab.sh agree BASE_DIR   # planned grasps validated by both checkouts, per-grasp agreement
#   bash bench/gpu_ab.sh sim DEV_OBJECTS  # the 12-object dataset, 2,000 starts each, validated (issue 10 target)
#   bash bench/gpu_ab.sh speed            # issue 22 item 1: plan_speed (Barrett, SVH, 2,000 and 8,000 starts, the
#                                         # PyTorch reference at 2,000, per-kernel profile) and refine_speed
#   bash bench/gpu_ab.sh protocols DATA   # validate_speed at 2,000 and 8,000 worlds for paper, six-direction and
#                                         # dexgraspbench, then the sim mode on DATA/objects/dev
#   bash bench/gpu_ab.sh hold DATA        # bench/hold_table.py: every hand of DATA/hands and the bundled ones on
#                                         # DATA/objects/dev, this planner (or PLANNERS='a={..} b={..}') x dexgraspbench
#                                         # and paper protocols (or VALIDATES='name={..} ..'), STARTS (32) per object,
#                                         # HANDS (names or paths) to override the hands; resumes from /tmp/hold
#   bash bench/gpu_ab.sh holdab BASE DATA # the hold mode for two checkouts in one run, hand by hand (BASE's first):
#                                         # BASE_HANDS (default HANDS) under BASE's code into /tmp/hold_base, HANDS
#                                         # under this one into /tmp/hold; both resume; prints both tables
#   bash bench/gpu_ab.sh mask DATA        # issue 21: bench/mask_table.py (HANDS, default barrett schunk_svh; 4 x 4
#                                         # scenes, STARTS (64); full, completed, isolated; validated in the scene);
#                                         # scenes from /tmp/mask/scenes if there (the CPU's), resumes from /tmp/mask
#   bash bench/gpu_ab.sh cache DATA       # compile what the hold and mask modes compile (a short hold table, then the
#                                         # mask mode for MASK_TIMEOUT), then pack Warp's kernel cache into $OUT as
#                                         # warpcache.tar.xz.* parts (< 15 MiB each) for the next fresh machine
#   bash bench/gpu_ab.sh restore DIR      # unpack warpcache.tar.xz.* parts from DIR into Warp's kernel cache
# Writes everything under $OUT; prints a short table last.
set -u
OUT=${OUT:-bench-out}; mkdir -p "$OUT"
# hold and holdab: planner and validation variants when PLANNERS / VALIDATES are unset (compact JSON, no spaces:
# the variables are split on whitespace into one NAME=JSON word per variant)
default_planners='main={}'
default_validates='dgb={"protocol":"dexgraspbench"} paper={"protocol":"paper"}'
default_hands() {  # the shared dexterous hands and Barrett of DATA ($1), then the bundled ones
  echo "$(ls -d "$1"/hands/*/ | grep -E 'allegro|shadow|schunk|dclaw' | tr '\n' ' ') barrett schunk_svh parallel_jaw $1/hands/barrett"
}
case "$1" in
plan)
  old=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  (cd "$old" && PYTHONPATH=$PWD timeout 250 python bench/plan_speed.py --device cuda:0 --objects can.obj \
     --starts 2000 8000 --repeats 3 --no-torch --no-record --out "$OUT/plan_old.json" > "$OUT/plan_old.txt" 2>&1)
  timeout 300 python bench/plan_speed.py --device cuda:0 --objects can.obj --starts 2000 8000 --repeats 3 \
     --torch-max-starts 2000 --no-record --out "$OUT/plan_new.json" > "$OUT/plan_new.txt" 2>&1
  echo "== old"; grep -A20 "kernel time" "$OUT/plan_old.txt" | head -30; tail -6 "$OUT/plan_old.txt"
  echo "== new"; grep -A20 "kernel time" "$OUT/plan_new.txt" | head -30; tail -6 "$OUT/plan_new.txt"
  ;;
valid)
  base=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  (cd "$base" && PYTHONPATH=$PWD timeout 280 python bench/validate_speed.py --device cuda:0 --worlds 8000 \
     --json "$OUT/validate_base.json" > "$OUT/validate_base.txt" 2>&1)
  timeout 280 python bench/validate_speed.py --device cuda:0 --worlds 8000 --json "$OUT/validate_new.json" \
     > "$OUT/validate_new.txt" 2>&1
  echo "== base"; grep "worlds:" "$OUT/validate_base.txt"; tail -2 "$OUT/validate_base.txt"
  echo "== new"; grep "worlds:" "$OUT/validate_new.txt"; tail -2 "$OUT/validate_new.txt"
  ;;
agree)
  timeout 560 python bench/validate_agree.py --baseline "$2" --device cuda:0 --starts 2000 --out "$OUT/agree" \
     > "$OUT/agree.txt" 2>&1
  tail -12 "$OUT/agree.txt"
  ;;
sim)
  dev=$2
  start=$(date +%s.%N)
  timeout 300 warpgrasp dataset --hand barrett --objects "$dev" --starts 2000 --validate --device cuda:0 \
     --out "$OUT/dataset" --no-progress > "$OUT/dataset.txt" 2>&1
  end=$(date +%s.%N)
  tail -3 "$OUT/dataset.txt"
  python -c "print('dataset wall s', round($end - $start, 1))"
  ;;
speed)
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  timeout "${PLAN_TIMEOUT:-360}" python bench/plan_speed.py --device cuda:0 --objects can.obj --starts 2000 8000 \
     --repeats 3 --torch-max-starts 2000 --no-record --out "$OUT/plan.json" > "$OUT/plan.txt" 2>&1
  echo "plan exit $?"
  timeout "${REFINE_TIMEOUT:-180}" python bench/refine_speed.py --device cuda:0 --out "$OUT/refine.json" \
     > "$OUT/refine.txt" 2>&1
  echo "refine exit $?"
  echo "== plan"; grep -A24 "kernel time" "$OUT/plan.txt" | head -30; tail -12 "$OUT/plan.txt"
  echo "== refine"; tail -8 "$OUT/refine.txt"
  ;;
protocols)
  data=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  for p in paper six-direction dexgraspbench; do
    timeout "${VALID_TIMEOUT:-100}" python bench/validate_speed.py --device cuda:0 --worlds 2000,8000 --protocol $p \
       --json "$OUT/validate_$p.json" > "$OUT/validate_$p.txt" 2>&1
    echo "== $p exit $?"; grep "worlds:" "$OUT/validate_$p.txt"; tail -2 "$OUT/validate_$p.txt"
  done
  bash "$0" sim "$data/objects/dev"
  ;;
hold)
  data=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  hands=${HANDS:-$(default_hands "$data")}
  timeout "${HOLD_TIMEOUT:-540}" python bench/hold_table.py --device cuda:0 --hands $hands --objects "$data/objects/dev" \
     --starts "${STARTS:-32}" --planner ${PLANNERS:-$default_planners} \
     --validate ${VALIDATES:-$default_validates} \
     --out /tmp/hold > /tmp/hold_log.txt 2>&1
  echo "exit $?"; cp /tmp/hold/rows.jsonl /tmp/hold/summary.json /tmp/hold_log.txt "$OUT/" 2>/dev/null
  wc -l /tmp/hold/rows.jsonl; tail -45 /tmp/hold_log.txt
  ;;
holdab)
  base=$2; data=$3
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  hands=${HANDS:-$(default_hands "$data")}
  deadline=$(( $(date +%s) + ${HOLD_TIMEOUT:-540} ))
  for h in $hands; do
    for side in base new; do
      if [ $side = base ]; then
        case " ${BASE_HANDS:-$hands} " in *" $h "*) ;; *) continue ;; esac
        code=$base; out=/tmp/hold_base
      else
        code=$PWD; out=/tmp/hold
      fi
      left=$(( deadline - $(date +%s) )); [ $left -gt 5 ] || break 2
      (cd "$code" && PYTHONPATH=$code:$PYTHONPATH timeout $left python bench/hold_table.py --device cuda:0 --hands $h \
         --objects "$data/objects/dev" --starts "${STARTS:-16}" --planner ${PLANNERS:-$default_planners} \
         --validate ${VALIDATES:-$default_validates} \
         --out $out >> /tmp/hold_${side}_log.txt 2>&1)
      echo "$side $h exit $?"
    done
  done
  for side in base new; do
    d=/tmp/hold; [ $side = base ] && d=/tmp/hold_base
    mkdir -p "$OUT/$side"; cp $d/rows.jsonl $d/summary.json /tmp/hold_${side}_log.txt "$OUT/$side/" 2>/dev/null
    echo "== $side"; python -c "import json, sys
for l in json.load(open(sys.argv[1]))['lines']:
    print(f\"{l['hand'].rstrip('/').split('/')[-1][:14]:14s} {l['validate']:6s} {l['starts']:4d} valid/s {l['valid_per_start']:.3f} \"
          f\"held/v {l['held_per_valid']:.2f} held/s {l['held_per_start']:.3f} shift {l['close_shift_mm_median'] or 0:.1f}\")" $d/summary.json
  done
  ;;
mask)
  data=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  timeout "${MASK_TIMEOUT:-540}" python bench/mask_table.py --device cuda:0 --hands ${HANDS:-barrett schunk_svh} \
     --objects "$data/objects/dev" --scenes 4 --objects-per-scene 4 --starts "${STARTS:-64}" --validate \
     --conditions full completed isolated --out /tmp/mask > /tmp/mask_log.txt 2>&1
  echo "exit $?"
  for d in /tmp/mask/*/; do [ -f "$d/rows.json" ] && cp "$d/rows.json" "$OUT/$(basename "$d")_rows.json"; done
  cp /tmp/mask/summary.json /tmp/mask_log.txt "$OUT/" 2>/dev/null
  grep -v "^Module\|^Warp\|^CUDA" /tmp/mask_log.txt | tail -40
  ;;
cache)
  data=$2
  cache=$(python -c "import warp as wp; wp.init(); print(wp.config.kernel_cache_dir)" 2>/dev/null | tail -1)
  pack() {  # Warp's kernel cache as it is now, in < 15 MiB parts (each step packs: a later timeout keeps them)
    rm -f "$OUT"/warpcache.tar.xz.*
    tar -cf - -C "$(dirname "$cache")" "$(basename "$cache")" | xz -T0 -3 | split -b 15M - "$OUT/warpcache.tar.xz."
    echo "packed $(du -sh "$cache" | cut -f1) of $cache: $(cat "$OUT"/warpcache.tar.xz.* | wc -c) bytes"
  }
  timeout "${HOLD_TIMEOUT:-240}" python bench/hold_table.py --device cuda:0 --hands schunk_svh --objects "$data/objects/dev" \
     --max-objects 1 --starts 2 --validate dgb='{"protocol": "dexgraspbench"}' paper='{"protocol": "paper"}' \
     --out /tmp/hold_cache > /tmp/hold_cache_log.txt 2>&1
  echo "hold exit $?"; pack
  OUT=/tmp/mask_out MASK_TIMEOUT=${MASK_TIMEOUT:-240} bash "$0" mask "$data" | tail -3
  pack; ls -la "$OUT"
  ;;
restore)
  ls "$2"/warpcache.tar.xz.* >/dev/null || exit 1
  cache=$(python -c "import warp as wp; wp.init(); print(wp.config.kernel_cache_dir)" 2>/dev/null | tail -1)
  mkdir -p "$(dirname "$cache")" && cat "$2"/warpcache.tar.xz.* | xz -d | tar -xf - -C "$(dirname "$cache")"
  echo "restored $(du -sh "$cache" | cut -f1) into $cache"
  ;;
oracle)
  data=$2
  nvidia-smi --query-gpu=name --format=csv,noheader | tee "$OUT/card.txt"
  hands="$(ls -d "$data"/hands/*/ | grep -E 'allegro|shadow|schunk|dclaw' | tr '\n' ' ') schunk_svh"
  timeout "${HOLD_TIMEOUT:-540}" python bench/hold_table.py --device cuda:0 --hands $hands --objects "$data/objects/dev" \
     --starts "${STARTS:-32}" --planner r8all='{"rolls": 8, "_hypotheses": "all"}' \
     --validate dgb='{"protocol": "dexgraspbench"}' --out /tmp/oracle > /tmp/oracle_log.txt 2>&1
  echo "exit $?"; cp /tmp/oracle/rows.jsonl /tmp/oracle_log.txt "$OUT/" 2>/dev/null
  wc -l /tmp/oracle/rows.jsonl; tail -25 /tmp/oracle_log.txt
  ;;
esac
