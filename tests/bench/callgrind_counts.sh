#!/usr/bin/env bash
# Instruction counts per cycle under valgrind --tool=callgrind: repeatable whatever else the
# machine is doing, unlike wall-clock figures. For each configuration it runs
# bench_instructions (a whole 20 s FL+TVC run through rt::JobRunner::step) with only the cycles
# instrumented, and prints the inclusive instructions per call of
#   cycle       rt::JobRunner::step (read, controller, interlocks, write, record, advance)
#   controller  control::FlTvcController::update
#   plant       SimulatedPlant::advance (physics step + sensor noise + measurements)
#   physics     plant::step (the RK4 step alone, with the FSAL derivative)
# for the plant of 830f2a4 (baseline, tests/engine/plant/baseline_plant.hpp) and the engine's.
# JOBS "service" is the job the service builds for an FL run (a fading reference motion, so the
# stroke interlock's braking range every cycle; force-rate stops; an RMS abort), "bare" the job
# of the figures before 2026-12-15 (bench_instructions --job).
#
# Usage: tests/bench/callgrind_counts.sh [BUILD_DIR]   (default build/, a Release build)
# Environment: CYCLES (default 200000 = 20 s), VARIANTS (default "improved paper"),
#              NOISE (default "0 1"), PLANTS (default "baseline engine"), JOBS (default
#              "service").
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${1:-$ROOT/build}"
BIN="$BUILD/tests/bench/bench_instructions"
CYCLES="${CYCLES:-200000}"
VARIANTS="${VARIANTS:-improved paper}"
NOISE="${NOISE:-0 1}"
PLANTS="${PLANTS:-baseline engine}"
JOBS="${JOBS:-service}"
command -v valgrind >/dev/null || { echo "callgrind_counts: valgrind is not installed" >&2; exit 1; }
[[ -x "$BIN" ]] || { echo "callgrind_counts: build $BIN first (cmake --build $BUILD --target bench_instructions)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# Largest inclusive count of the function whose name starts with $2 in profile $1.
inclusive() {
  callgrind_annotate --inclusive=yes --threshold=100 "$1" 2>/dev/null |
    awk -v fn="$2" 'index($0, fn) { gsub(",", "", $1); if ($1 + 0 > best) best = $1 + 0 }
                    END { print best + 0 }'
}

printf '%s\n' "instructions per call, $CYCLES cycles of the 20 s FL+TVC run (valgrind $(valgrind --version))"
printf '%-8s %-8s %-6s %-9s %10s %11s %10s %10s\n' job plant noise variant cycle controller plant physics
for job in $JOBS; do
for variant in $VARIANTS; do
  for noise in $NOISE; do
    for plant in $PLANTS; do
      out="$TMP/cg.$job.$plant.$noise.$variant"
      nice -n 10 valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file="$out" \
        "$BIN" --plant "$plant" --noise "$noise" --variant "$variant" --job "$job" --cycles "$CYCLES" \
        >"$TMP/log" 2>&1 || { cat "$TMP/log" >&2; exit 1; }
      n="$(awk '/^cycles/ { print $2 }' "$TMP/log")"
      if [[ "$plant" == engine ]]; then
        adv="shakelab::io::SimulatedPlant::advance()"
        phys="shakelab::plant::step("
      else
        adv="shakelab::plant::baseline::SimulatedPlant::advance()"
        phys="shakelab::plant::baseline::step("
      fi
      awk -v jb="$job" -v p="$plant" -v no="$noise" -v va="$variant" -v n="$n" \
        -v cy="$(inclusive "$out" "shakelab::rt::JobRunner::step(")" \
        -v co="$(inclusive "$out" "shakelab::control::FlTvcController::update(")" \
        -v pl="$(inclusive "$out" "$adv")" -v ph="$(inclusive "$out" "$phys")" \
        'BEGIN { printf "%-8s %-8s %-6s %-9s %10.1f %11.1f %10.1f %10.1f\n", jb, p, no, va, cy / n, co / n, pl / n, ph / n }'
    done
  done
done
done
