#!/usr/bin/env bash
# The local backend's parallelism: one campaign of R equal runs (the same scene, R replicas),
# run with `spinshear run --jobs 1` and with `--jobs J` in fresh folders; prints both wall
# times and the ratio (ideal: min(J, cores, R), less the serial start and merge). The runs
# record samples and g(r) but not collisions, whose merge at the end would be a serial part of
# its own. The merged databases must hold the same runs.
# Usage: bench/campaign_jobs.sh [J] [R] [MEASURE_STRAIN]   (default 2 4 80; about 2 s a run)
#        SPINSHEAR=path/to/spinshear to skip the release build.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${1:-2}
replicas=${2:-4}
strain=${3:-80}
if [[ -z ${SPINSHEAR:-} ]]; then
  scripts/build.sh release >/dev/null
  SPINSHEAR=build/release/bin/spinshear
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/equal.toml" <<TOML
[campaign]
name = "equal-runs"
seed = 7
replicas = $replicas

[scene]
box = 24.0
dt = 0.01
warmup_strain = 1.0
measure_strain = $strain
sample_interval = 50
record = { collisions = false, samples = true, gr = true }

[grid]
nu = 0.6
mu = 0.3
gamma_dot = 1e-2
TOML

wall() {  # wall-clock seconds of one campaign run into a fresh folder
  local dir=$1 n=$2 start end
  start=$(date +%s.%N)
  "$SPINSHEAR" run "$work/equal.toml" --dir "$dir" --jobs "$n" --quiet 2>"$dir.log" ||
    { cat "$dir.log" >&2; exit 1; }
  end=$(date +%s.%N)
  awk -v a="$start" -v b="$end" 'BEGIN { print b - a }' 
}

echo "campaign: $replicas equal runs (nu = 0.6, L = 24, strain 1 + $strain, samples and g(r) recorded); $(nproc) cores"
t1=$(wall "$work/jobs1" 1)
printf "  --jobs 1:  %6.2f s\n" "$t1"
tj=$(wall "$work/jobs$jobs" "$jobs")
printf "  --jobs %s:  %6.2f s\n" "$jobs" "$tj"
printf "  speed-up:  %6.2f  (jobs 1 / jobs %s; ideal %s)\n" "$(awk -v a="$t1" -v b="$tj" 'BEGIN { print a / b }')" "$jobs" \
  "$(( jobs < replicas ? (jobs < $(nproc) ? jobs : $(nproc)) : replicas ))"
count() { sqlite3 "$1/campaign.sqlite" "SELECT count(*) || ' runs, ' || (SELECT count(*) FROM samples) || ' samples' FROM runs WHERE status = 'complete'"; }
a=$(count "$work/jobs1")
b=$(count "$work/jobs$jobs")
echo "  merged:    $a (jobs 1), $b (jobs $jobs)"
[[ $a == "$b" ]] || { echo "the two campaigns differ" >&2; exit 1; }
