#!/usr/bin/env bash
# The Slurm backend against a real one-node Slurm on localhost (scripts/slurm-local.sh, started
# here in a temporary state folder and stopped at the end, also on failure): a campaign of two
# runs and one that cannot be placed goes to Slurm as a job array plus a merge job; the test
# waits for the scheduler (`run --wait` waits for the merge job and exits with its status),
# then checks the tasks' states, the merged database, what `spinshear status` shows (also from
# the accounting, sacct, once the controller has forgotten the jobs, and from squeue alone
# where there is no sacct), and that a resubmission sends only the run that is not complete.
#   slurm_backend_test.sh SPINSHEAR_BINARY REPOSITORY
set -euo pipefail
bin=$1
repo=$2
if [[ $(id -u) -ne 0 ]]; then
  echo "FAIL: this test runs a local Slurm cluster (slurmctld, slurmd) and must run as root" >&2
  exit 1
fi
started=$(date +%s)
work=$(mktemp -d /tmp/spinshear-slurm-test-XXXXXX)
chmod 755 "$work"
state=$work/slurm-state
cleanup() {
  "$repo/scripts/slurm-local.sh" stop "$state" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/camp.runs/slurm/*/*.out "$state"/slurmctld.log; do
    [[ -f $f ]] && { echo "--- $f" >&2; tail -n 20 "$f" >&2; }
  done
  exit 1
}

eval "$("$repo/scripts/slurm-local.sh" start "$state")"
[[ -n ${SLURM_CONF:-} ]] || fail "slurm-local.sh did not print SLURM_CONF"

cat >"$work/camp.toml" <<'TOML'
[campaign]
name = "slurm-test"
seed = 9

[scene]
box = 16.0
dt = 0.01
warmup_strain = 0.5
measure_strain = 2.0
sample_interval = 20
record = { collisions = true, samples = true, gr = true }
checkpoint_seconds = 0.5

[[grid]]
nu = [0.5, 0.7]
mu = 0.3
gamma_dot = 1e-2

[[grid]]
name = "impossible"
nu = 0.85
mu = 0.3
gamma_dot = 1e-2

[[override]]
where = { grid = "impossible" }
set = { box = 8 }
TOML
dir=$work/camp.runs

# Wait until the scheduler has none of these jobs left to run (timeout in seconds).
wait_for_jobs() {
  local jobs=$1 timeout=$2
  for ((i = 0; i < timeout * 2; ++i)); do
    local left
    left=$(squeue -h -r -j "$jobs" -t pending,running,configuring,completing,suspended 2>/dev/null | wc -l)
    [[ $left -eq 0 ]] && return 0
    sleep 0.5
  done
  fail "jobs $jobs still in the queue after $timeout s: $(squeue -h -r -t all -j "$jobs")"
}

# 1. Submit: three tasks, at most two at a time, and the merge job after them; wait for it.
job=$(timeout 180 "$bin" run "$work/camp.toml" --backend slurm --max-parallel 2 \
  --sbatch-arg=--time=00:05:00 --wait 2>"$work/submit.err") ||
  fail "submission with --wait failed: $(cat "$work/submit.err")"
[[ $job =~ ^[0-9]+$ ]] || fail "run --backend slurm printed '$job', not a job id"
merge_job=$(cat "$dir/slurm/1/merge_job")
grep -q "#SBATCH --array=0-2%2" "$dir/slurm/1/array.sh" || fail "no throttled array in array.sh"
grep -q "#SBATCH --time=00:05:00" "$dir/slurm/1/array.sh" || fail "--sbatch-arg not passed through"
# The user's --time replaces the script's own; its --mem is the plan's estimate.
[[ $(grep -c "^#SBATCH --time=" "$dir/slurm/1/array.sh") -eq 1 ]] ||
  fail "two --time lines: $(grep -- "--time" "$dir/slurm/1/array.sh")"
grep -q "^#SBATCH --mem=[0-9]*M$" "$dir/slurm/1/array.sh" || fail "no --mem: $(cat "$dir/slurm/1/array.sh")"
grep -q "submitted job array $job (3 tasks, at most 2 at a time) and merge job $merge_job" \
  "$work/submit.err" || fail "submission message: $(cat "$work/submit.err")"
grep -q "^1 $job $merge_job " "$dir/slurm/submissions.txt" || fail "job ids not recorded"
grep -q "merge job $merge_job ended COMPLETED, exit 0" "$work/submit.err" ||
  fail "--wait did not wait for the merge job: $(cat "$work/submit.err")"
[[ $(squeue -h -t all -j "$merge_job" -o '%T') == COMPLETED ]] || fail "--wait returned early"
wait_for_jobs "$job,$merge_job" 120

# 2. The scheduler's view: the two runs completed, the impossible one failed.
states=$(squeue -h -r -t all -j "$job" -o '%K %T' | sort)
[[ $(grep -c COMPLETED <<<"$states") -eq 2 ]] || fail "tasks: $states"
[[ $(grep -c FAILED <<<"$states") -eq 1 ]] || fail "tasks: $states"
[[ $(squeue -h -t all -j "$merge_job" -o '%T') == COMPLETED ]] || fail "merge job did not complete"

# 3. The merged database holds the two complete runs with every row of their stores.
complete=$(sqlite3 "$dir/campaign.sqlite" "SELECT count(*) FROM runs WHERE status = 'complete'")
[[ $complete -eq 2 ]] || fail "campaign.sqlite holds $complete complete runs, not 2"
merged_samples=$(sqlite3 "$dir/campaign.sqlite" "SELECT count(*) FROM samples")
merged_collisions=$(sqlite3 "$dir/campaign.sqlite" "SELECT count(*) FROM collisions")
store_samples=0
store_collisions=0
for store in "$dir"/runs/*/run.sqlite; do
  [[ $(sqlite3 "$store" "SELECT status FROM runs") == complete ]] || continue
  store_samples=$((store_samples + $(sqlite3 "$store" "SELECT count(*) FROM samples")))
  store_collisions=$((store_collisions + $(sqlite3 "$store" "SELECT count(*) FROM collisions")))
done
((merged_samples > 0 && merged_samples == store_samples)) ||
  fail "samples: merged $merged_samples, stores $store_samples"
((merged_collisions > 0 && merged_collisions == store_collisions)) ||
  fail "collisions: merged $merged_collisions, stores $store_collisions"

# 4. status shows the scheduler's view beside the stores', and why the failed run failed.
"$bin" status "$dir" >"$work/status.txt" || fail "status failed"
[[ $(grep -c "done .*${job}_[0-9] COMPLETED" "$work/status.txt") -eq 2 ]] || fail "status: $(cat "$work/status.txt")"
grep -q "failed .*${job}_[0-9] FAILED (NonZeroExitCode) *failed: invalid nu: could not place" \
  "$work/status.txt" || fail "status: $(cat "$work/status.txt")"
grep -q "3 runs: 2 done, 0 running, 1 failed, 0 pending" "$work/status.txt" ||
  fail "status summary: $(cat "$work/status.txt")"
grep -q "slurm merge job $merge_job COMPLETED" "$work/status.txt" || fail "status: no merge job"

# 5. Resubmitting sends only the run that is not complete (and --skip-failed sends nothing).
if "$bin" run "$work/camp.toml" --backend slurm --skip-failed 2>"$work/skip.err"; then
  fail "a campaign with a failed run exited 0 with --skip-failed"
fi
grep -q "nothing to submit" "$work/skip.err" || fail "skip: $(cat "$work/skip.err")"
# The merge job of this one fails (its database is not a store: a usage error, exit 2): --wait
# exits with its status.
mv "$dir/campaign.sqlite" "$work/campaign.sqlite"
echo "not a database" >"$dir/campaign.sqlite"
set +e
job2=$(timeout 180 "$bin" run "$work/camp.toml" --backend slurm --wait 2>"$work/submit2.err")
code=$?
set -e
[[ $code -eq 2 ]] || fail "run --wait after a failed merge job exited $code: $(cat "$work/submit2.err")"
grep -q "merge job $(cat "$dir/slurm/2/merge_job") ended FAILED, exit 2" "$work/submit2.err" ||
  fail "second submission: $(cat "$work/submit2.err")"
mv "$work/campaign.sqlite" "$dir/campaign.sqlite"
grep -q "#SBATCH --array=0-0%50" "$dir/slurm/2/array.sh" || fail "second array: $(cat "$dir/slurm/2/array.sh")"
# Without --sbatch-arg the plan's limits (the minimum of 10 minutes for these short runs), which
# this Slurm accepted and ran.
grep -q "^#SBATCH --time=00:10:00$" "$dir/slurm/2/array.sh" || fail "second array's --time: $(cat "$dir/slurm/2/array.sh")"
grep -q "^#SBATCH --time=00:10:00$" "$dir/slurm/2/merge.sh" || fail "merge job's --time: $(cat "$dir/slurm/2/merge.sh")"
[[ $(wc -l <"$dir/slurm/2/runs.txt") -eq 1 ]] || fail "second submission runs: $(cat "$dir/slurm/2/runs.txt")"
wait_for_jobs "$job2,$(cat "$dir/slurm/2/merge_job")" 120
failed_id=$(awk '{print $2}' "$dir/slurm/2/runs.txt")
[[ $(sqlite3 "$dir/runs/$failed_id/run.sqlite" "SELECT sessions FROM runs") -eq 2 ]] ||
  fail "the failed run was not tried a second time"
for store in "$dir"/runs/*/run.sqlite; do
  [[ $(sqlite3 "$store" "SELECT status FROM runs") == complete ]] || continue
  [[ $(sqlite3 "$store" "SELECT sessions FROM runs") -eq 1 ]] || fail "$store was run again"
done

# 6. status after the controller forgot the jobs (restarted with its state cleared): the
# accounting still knows how every task ended. Without sacct, status says what it cannot know.
if sacct -n -X -j "$job" -o State >/dev/null 2>&1; then
  kill "$(cat "$state/slurmctld.pid")"
  for _ in $(seq 100); do
    st=$(ps -o stat= -p "$(cat "$state/slurmctld.pid" 2>/dev/null || echo 1)" 2>/dev/null || true)
    [[ -z $st || $st == Z* ]] && break
    sleep 0.1
  done
  slurmctld -c -f "$SLURM_CONF"
  for _ in $(seq 100); do
    [[ $(sinfo -h -o %T 2>/dev/null) == idle* ]] && break
    sleep 0.2
  done
  squeue -h -j "$job" >/dev/null 2>&1 && fail "the restarted controller still knows job $job"
  "$bin" status "$dir" >"$work/status-sacct.txt" || fail "status failed"
  [[ $(grep -c "done .*${job}_[0-9] COMPLETED" "$work/status-sacct.txt") -eq 2 ]] ||
    fail "status from sacct: $(cat "$work/status-sacct.txt")"
  grep -q "failed .*${job2}_0 FAILED (exit code 1:0)" "$work/status-sacct.txt" ||
    fail "status from sacct: $(cat "$work/status-sacct.txt")"
  grep -q "slurm merge job $merge_job COMPLETED" "$work/status-sacct.txt" ||
    fail "status from sacct: $(cat "$work/status-sacct.txt")"
  mkdir "$work/no-sacct"
  ln -s "$(command -v squeue)" "$work/no-sacct/squeue"
  PATH=$work/no-sacct "$bin" status "$dir" >"$work/status-squeue.txt" ||
    fail "status without sacct failed"
  grep -q "slurm: the scheduler no longer knows some tasks of job $job, $job2" "$work/status-squeue.txt" ||
    fail "status without sacct: $(cat "$work/status-squeue.txt")"
  grep -q "3 runs: 2 done, 0 running, 1 failed" "$work/status-squeue.txt" ||
    fail "status without sacct: $(cat "$work/status-squeue.txt")"
else
  fail "the local cluster keeps no accounting (sacct): scripts/setup.sh installs slurmdbd and mariadb-server, slurm-local.sh starts them; see $state/slurmdbd.log"
fi

# 7. Names never become code: a campaign folder and a file whose names hold what a shell or
# sbatch would take for syntax (quotes, $(...), '#', ';', '&', Slurm's %j), and an sbatch option
# with spaces and '#', go to the real scheduler: the scripts parse (bash -n), the task writes its
# output where the script says, the run completes and is merged, and nothing the names spell ran.
hostile="$work/odd dir 'q' \"d\" \$(touch INJECTED) #c ;x &y %j"
mkdir -p "$hostile"
hostile_file="$hostile/tiny \$(touch INJECTED).toml"
cat >"$hostile_file" <<'TOML'
[campaign]
name = "tiny 'quoted' $(touch INJECTED) # not a comment"
seed = 4

[scene]
box = 10.0
warmup_strain = 0.01
measure_strain = 0.05
sample_interval = 5

[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [0.05]
TOML
hostile_dir="$hostile/runs \$(touch INJECTED)"
(cd "$work" && timeout 180 "$bin" run "$hostile_file" --dir "$hostile_dir" --backend slurm \
  --sbatch-arg="--comment=a b # c" --wait >/dev/null 2>"$work/hostile.err") ||
  fail "the hostile names' submission failed: $(cat "$work/hostile.err")"
for script in array.sh merge.sh; do
  bash -n "$hostile_dir/slurm/1/$script" || fail "$script does not parse: $(cat "$hostile_dir/slurm/1/$script")"
done
[[ -f "$hostile_dir/slurm/1/task-0.out" ]] ||
  fail "the task's output is not where the script says: $(ls -R "$hostile_dir/slurm")"
[[ $(sqlite3 "$hostile_dir/campaign.sqlite" "SELECT count(*) FROM runs WHERE status = 'complete'") -eq 1 ]] ||
  fail "the hostile campaign's run was not merged: $(cat "$work/hostile.err")"
injected=$(find "$work" / -maxdepth 1 -name INJECTED 2>/dev/null; find "$work" -name INJECTED)
[[ -z $injected ]] || fail "a name ran as code: $injected"

echo "PASS: Slurm backend with sacct, job arrays $job and $job2, hostile names, in $(($(date +%s) - started)) s"
