#!/usr/bin/env bash
# The end-to-end demo behind `make demo`: simulate a small city walked in four sessions (the last
# one "months later", with changed appearance), ingest three of them, build and summarize one
# multi-session map, export the localization map, then run longmapd replaying the fourth session
# at real time against it (with its own RouDi) while `longmap echo` listens on DDS, score the
# poses longmapd recorded (--record-poses) with `longmap eval-traj` after the run, and print a
# short report. Every process it starts is stopped on exit, whatever happens.
#
# Usage: tests/demo/run_demo.sh BUILD_DIR OUT_DIR
# Env: DEMO_DURATION_S (60), DEMO_APPEARANCE (0.6: change of the last session), DEMO_KEEP (landmarks
# kept by summarization, 20000).
set -euo pipefail

build=$(realpath "${1:?usage: run_demo.sh BUILD_DIR OUT_DIR}")
out=$(realpath -m "${2:?usage: run_demo.sh BUILD_DIR OUT_DIR}")
src=$(cd "$(dirname "$0")/../.." && pwd)
bin="$build/bin"
duration_s=${DEMO_DURATION_S:-60}
appearance=${DEMO_APPEARANCE:-0.6}
keep=${DEMO_KEEP:-20000}

pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT INT TERM

step() { printf '\n== %s\n' "$*" >&2; }
# --json: the last line of stdout is the JSON object (a human summary may come before it).
# Numbers are rounded to 3 decimals for the report.
round3='if type == "number" then (. * 1000 | round) / 1000 else . end'
json_field() { tail -n 1 "$1" | jq -r "$2 | $round3"; }

mkdir -p "$out"
start_s=$(date +%s)

step "simulating 4 sessions of ${duration_s} s (last one with appearance change ${appearance})"
if [ ! -f "$out/sim/.complete" ]; then
  rm -rf "$out/sim"
  "$bin/longmap" sim city --out "$out/sim" --sessions 4 --duration-s "$duration_s" --stereo \
    --route shared --appearance-change "$appearance" --json > "$out/sim.json"
  touch "$out/sim/.complete"
fi

maps=()
for s in 00 01 02; do
  step "ingesting session_$s (VIO)"
  "$bin/longmap" ingest "$out/sim/session_$s" -o "$out/session_$s.lmap" --json \
    > "$out/ingest_$s.json"
  printf '   %s frames, %s landmarks, ATE %s m over %s m, %s ms/frame p50\n' \
    "$(json_field "$out/ingest_$s.json" .frames)" "$(json_field "$out/ingest_$s.json" .landmarks)" \
    "$(json_field "$out/ingest_$s.json" .ate_rmse_m)" \
    "$(json_field "$out/ingest_$s.json" .distance_m)" \
    "$(json_field "$out/ingest_$s.json" .ms_per_frame_p50)" >&2
  maps+=("$out/session_$s.lmap")
done

step "building the multi-session map"
"$bin/longmap" build "${maps[@]}" -o "$out/built.lmap" --json > "$out/build.json"
step "summarizing to ${keep} landmarks"
"$bin/longmap" summarize "$out/built.lmap" -o "$out/summary.lmap" --keep "$keep" --json \
  > "$out/summarize.json"
step "exporting the localization map"
"$bin/longmap" export-loc "$out/summary.lmap" -o "$out/demo.locmap" --json > "$out/export.json"

step "localizing every 2nd frame of session_03 independently (recall, false positives)"
"$bin/longmap" localize "$out/demo.locmap" "$out/sim/session_03" --stride 2 --json \
  > "$out/localize.json"

step "starting RouDi and longmapd, replaying session_03 at real time"
export CYCLONEDDS_URI="file://$src/config/cyclonedds.xml"
roudi_log="$out/roudi.log"
iox-roudi -c "$src/config/roudi.toml" > "$roudi_log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do grep -q "RouDi is ready" "$roudi_log" && break; sleep 0.1; done
"$bin/longmap" echo --topic rt/longmap/pose --timeout-s $((duration_s + 30)) --json \
  > "$out/echo.json" 2> "$out/echo.log" &
echo_pid=$!
pids+=($echo_pid)
"$bin/longmapd" --config "$src/config/daemon.yaml" --map "$out/demo.locmap" \
  --replay "$out/sim/session_03" --rate 1.0 --report "$out/report.json" \
  --record-poses "$out/poses.csv" 2> "$out/longmapd.log"
wait "$echo_pid" || true

step "scoring the recorded poses against the ground truth (longmap eval-traj)"
gt="$out/sim/session_03/mav0/state_groundtruth_estimate0/data.csv"
# Map-frame poses through the map's own ground-truth alignment; VIO poses SE(3)-aligned. A run
# that never localized has no map-frame pose to score.
"$bin/longmap" eval-traj --gt "$gt" --est "$out/poses.csv" --locmap "$out/demo.locmap" --json \
  > "$out/eval_map.json" 2> "$out/eval_map.log" || echo '{}' > "$out/eval_map.json"
"$bin/longmap" eval-traj --gt "$gt" --est "$out/poses.odom.csv" --align se3 --json \
  > "$out/eval_odom.json" 2> "$out/eval_odom.log" || echo '{}' > "$out/eval_odom.json"

report="$out/report.json"  # pretty-printed: read it whole
report_field() { jq -r "$1 | $round3" "$report"; }
printf '\nlongmap demo: %d s end to end\n' $(( $(date +%s) - start_s ))
printf '  map: %s of %s missions aligned, %s loop edges, %s landmarks merged, vertex ATE %s m;\n' \
  "$(json_field "$out/build.json" .aligned_missions)" "$(json_field "$out/build.json" .missions)" \
  "$(json_field "$out/build.json" .loop_edges)" "$(json_field "$out/build.json" .merged_landmarks)" \
  "$(json_field "$out/build.json" .ate_rmse_m)"
printf '       %s landmarks after summarization (of %s)\n' \
  "$(json_field "$out/summarize.json" .after.landmarks)" "$(json_field "$out/build.json" .landmarks)"
printf '  replay of session_03 (appearance change %s):\n' "$appearance"
printf '    per-frame localization: recall %s, false positives %s, median error %s m\n' \
  "$(json_field "$out/localize.json" .recall)" "$(json_field "$out/localize.json" .false_positives)" \
  "$(json_field "$out/localize.json" .median_position_error_m)"
printf '    longmapd: localized fraction %s, ATE of the map-frame poses %s m (VIO alone: %s m)\n' \
  "$(report_field .localized_fraction)" "$(json_field "$out/eval_map.json" '.ate_rmse_m // "n/a"')" \
  "$(json_field "$out/eval_odom.json" '.ate_rmse_m // "n/a"')"
printf '    latency frame -> pose p50 %s ms, p99 %s ms; frames dropped %s of %s\n' \
  "$(report_field .latency_ms.p50)" "$(report_field .latency_ms.p99)" \
  "$(report_field .frames_dropped)" "$(report_field .frames_in)"
printf '    DDS receive latency (longmap echo) p50 %s ms, p99 %s ms\n' \
  "$(json_field "$out/echo.json" '.latency_ms.p50 // "n/a"' 2>/dev/null || echo n/a)" \
  "$(json_field "$out/echo.json" '.latency_ms.p99 // "n/a"' 2>/dev/null || echo n/a)"
printf '  JSON report: %s\n' "$report"
