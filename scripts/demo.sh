#!/usr/bin/env bash
# The README's demo command: sets up, builds the spinshear executable alone (the test command
# builds the tests), runs the demo campaign (8 small runs of campaigns/demo.toml, as many at a
# time as cores) into runs/demo/, then writes the study's figure tables from the merged
# database and draws them (PNG, with gnuplot). Running it again repeats no run.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release spinshear
bin=build/release/bin/spinshear
dir=runs/demo
echo "== the demo campaign: its runs and what they cost" >&2
"$bin" plan campaigns/demo.toml --summary --calibration-seconds 0.2
echo >&2
echo "== running it into $dir (a second demo.sh runs nothing: every run is complete)" >&2
"$bin" run campaigns/demo.toml --dir "$dir"
echo >&2
echo "== where every run stands" >&2
"$bin" status "$dir"
echo >&2
echo "== the figures' tables and pictures from the merged database $dir/campaign.sqlite" >&2
"$bin" tables "$dir/campaign.sqlite" --out "$dir/tables" --plot
ls "$dir/tables"
echo "== look at them: $dir/tables/figure*.png (redraw one: cd $dir/tables && gnuplot figure4.gp)" >&2
