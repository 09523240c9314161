#!/usr/bin/env bash
# Installs every build and run dependency of spinshear from Debian's packages.
# Idempotent: when everything is present it only checks and returns (as any user).
# Not root and something missing: with sudo that needs no password it installs through sudo;
# otherwise it names the missing packages to ask an administrator for and exits 1 without
# touching anything (README, "Without root").
#   scripts/setup.sh [EXTRA_PACKAGE...]   also require these packages
set -euo pipefail

packages=(
  build-essential cmake pkg-config git clang-format
  libeigen3-dev libsqlite3-dev sqlite3 libgsl-dev libnlopt-cxx-dev
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  gnuplot-nox
  help2man                        # the man pages, from the --help texts
  python3-pandas poppler-utils   # docs/python.md and its test; pdfinfo checks `tables --format pdf`
  python3-dev pybind11-dev python3-pybind11 python3-numpy  # the Python module (python/)
  python3-matplotlib python3-tqdm jupyter-nbconvert python3-ipykernel  # its notebook and bars
  jq                              # reading simulate --json in docs/python.md, and its test
  lammps                          # the LAMMPS checks of tests/interchange (lmp)
  openmpi-bin valgrind            # bench/compare_lammps.sh (mpirun -np 2 lmp); bench/kernel_profile
  slurmctld slurmd slurm-client   # the one-node Slurm of the backend tests (scripts/slurm-local.sh)
  slurmdbd mariadb-server          # its accounting, for sacct (scripts/slurm-local.sh)
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present" >&2
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    sudo_cmd=(sudo)
  else
    cat >&2 <<ADVICE
setup: you are not root, and spinshear needs Debian packages that are not installed
(${#missing[@]} of ${#packages[@]}):
    ${missing[*]}
Ask an administrator to install them (nothing else needs root):
    apt-get install --no-install-recommends ${missing[*]}
or, if you may use sudo:  sudo $0${*:+ $*}
Once they are installed, scripts/build.sh, scripts/demo.sh and scripts/test.sh run as you
(the Slurm backend test starts daemons and needs root: scripts/test.sh -E slurm skips it).
ADVICE
    exit 1
  fi
fi

echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt_opts=(-y -q -o DPkg::Lock::Timeout=600 --no-install-recommends)
"${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -q
"${sudo_cmd[@]}" apt-get install "${apt_opts[@]}" "${missing[@]}"
