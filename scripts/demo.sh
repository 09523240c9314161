#!/usr/bin/env bash
# The README's demo command: sets up, builds and runs a small sheared, torqued scene.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release
bin=build/release/bin/spinshear
echo "== one sheared frictional scene without torque (nu = 0.7, mu = 0.3, L = 30 a)" >&2
"$bin" simulate --nu 0.7 --mu 0.3 --gamma-dot 1e-2 --box 30 --warmup-strain 2 --measure-strain 10
echo >&2
echo "== the same scene with a torque tau/gamma_dot^2 = 5 driving the spin (JSON)" >&2
"$bin" simulate --nu 0.7 --mu 0.3 --gamma-dot 1e-2 --tau-scaled 5 --box 30 --warmup-strain 2 \
  --measure-strain 10 --json --quiet
