#!/usr/bin/env bash
# Compares two builds of fluidcast-bench-render on a noisy machine: every configuration of both
# builds runs once per round, alternating, and the medians over the rounds are printed, so both
# builds see the same minutes of load. Used for docs/performance/render.md.
#
#   bench/render/alternate_builds.sh OLD_BENCH NEW_BENCH [ROUNDS]
#
# OLD_BENCH / NEW_BENCH: paths to fluidcast-bench-render binaries (build an older commit in a
# git worktree for OLD). Cases: 10k balls at 128^3 and 100 balls at 80^3. CONFIGS (environment)
# lists "build stage [extra bench options]" entries separated by ';', default: the old build's
# cpu stage, the new build's cpu stage with and without occlusion culling.
set -euo pipefail
if [[ $# -lt 2 ]]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
old=$1
new=$2
rounds=${3:-4}
configs=${CONFIGS:-"old cpu;new cpu --occlusion-culling on;new cpu --occlusion-culling off"}
for bin in "$old" "$new"; do
  [[ -x $bin ]] || { echo "alternate_builds: not an executable: $bin" >&2; exit 2; }
done
results=$(mktemp)
trap 'rm -f "$results"' EXIT
# The columns wanted, found by their headers (the table grew columns over time).
wanted="upload|field|cells|marching cubes|shading|total|fps|draw cpu, main thread|frame cpu, all threads"
for ((r = 1; r <= rounds; ++r)); do
  echo "round $r of $rounds" >&2
  for case in "10000 128" "100 80"; do
    read -r balls grid <<<"$case"
    IFS=';' read -ra entries <<<"$configs"
    for config in "${entries[@]}"; do
      read -r build stage extra <<<"$config"
      bin=$old
      [[ $build == new ]] && bin=$new
      # shellcheck disable=SC2086  # extra holds options
      OMP_WAIT_POLICY=passive "$bin" --balls "$balls" --grids "$grid" --pipelines accelerated --field-passes cpu \
        --marching-cubes "$stage" $extra --frames 5 2>/dev/null | grep '^|' |
        awk -F'|' -v key="$balls@$grid $config" -v wanted="$wanted" '
          NR == 1 { for (i = 2; i < NF; ++i) { gsub(/^ +| +$/, "", $i); column[$i] = i } next }
          /^\|---/ { next }
          { n = split(wanted, names, "|"); line = key
            for (w = 1; w <= n; ++w) line = line "|" $(column[names[w]])
            print line }' >>"$results"
    done
  done
done
echo "| case | upload | field | cells | marching cubes | shading | total | fps | draw cpu, main thread | frame cpu, all threads | rounds |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
cut -d'|' -f1 "$results" | awk '!seen[$0]++' | while read -r key; do
  row="| $key"
  for column in 2 3 4 5 6 7 fps 9 10; do
    if [[ $column == fps ]]; then  # of the median total, not the median of the rounds' fps
      row+=" | $(awk -v t="$total" 'BEGIN { printf "%.1f", 1000 / t }')"
      continue
    fi
    median=$(grep -F "$key|" "$results" | cut -d'|' -f"$column" | sort -g |
      awk '{ v[NR] = $1 } END { if (NR % 2) m = v[(NR + 1) / 2]; else m = (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f", m }')
    [[ $column == 7 ]] && total=$median
    row+=" | $median"
  done
  echo "$row | $(grep -cF "$key|" "$results") |"
done
