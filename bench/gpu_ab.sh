#!/usr/bin/env bash
# One GPU session's measurements, old against new in the same run (see bench/NOTES.md, "Session 5").
#   bash bench/gpu_ab.sh plan OLD_DIR     # plan_speed of the old checkout, then of this one (same card)
#   bash bench/gpu_ab.sh valid BASE_DIR   # validate_speed of the base checkout, then of this one (same card)
#   bash bench/gpu_ab.sh agree BASE_DIR   # planned grasps validated by both checkouts, per-grasp agreement
#   bash bench/gpu_ab.sh sim DEV_OBJECTS  # the 12-object dataset, 2,000 starts each, validated (issue 10 target)
# Writes everything under $OUT; prints a short table last.
set -u
OUT=${OUT:-bench-out}; mkdir -p "$OUT"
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
esac
