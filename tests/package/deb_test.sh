#!/usr/bin/env bash
# The Debian package, built by CPack from this build, then unpacked with `dpkg-deb -x` into a
# temporary root (not installed into the system, so the test needs no root and leaves the
# machine as it was): its name and fields; every library the executable needs is provided by
# a package its Depends declares, and those are installed here at the required versions;
# apt accepts it (`apt-get --simulate install ./spinshear_*.deb`); and the unpacked
# /usr/bin/spinshear runs a scene from a folder outside the clone and finds its man pages
# and campaigns under the root.
#   deb_test.sh BUILD_DIR PROJECT_VERSION
set -euo pipefail
build=$(cd "$1" && pwd)
version=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d /tmp/spinshear-deb-test-XXXXXX)
trap 'rm -rf "$work"' EXIT

(cd "$work" && cpack --config "$build/CPackConfig.cmake" -B "$work/out" >"$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log" >&2; fail "cpack failed"; }
deb=$work/out/spinshear_${version}_amd64.deb
[[ -f $deb ]] || fail "cpack did not write $deb: $(ls "$work/out")"
field() { dpkg-deb -f "$deb" "$1"; }
[[ $(field Package) == spinshear && $(field Version) == "$version" && $(field Architecture) == amd64 ]] ||
  fail "unexpected control fields: $(dpkg-deb -f "$deb")"
depends=$(field Depends)
echo "$(basename "$deb"): $(stat -c %s "$deb") bytes, Installed-Size $(field Installed-Size) KiB"
echo "Depends: $depends"
echo "Recommends: $(field Recommends); Suggests: $(field Suggests)"

# Every dependency is installed at (at least) the version it asks for.
declare -A declared=()
IFS=',' read -ra clauses <<<"$depends"
for clause in "${clauses[@]}"; do
  clause=$(xargs <<<"$clause")
  [[ $clause =~ ^([a-z0-9.+-]+)(\ \((>=|=|>>)\ ([^\)]+)\))?$ ]] || fail "cannot read dependency '$clause'"
  pkg=${BASH_REMATCH[1]} op=${BASH_REMATCH[3]} want=${BASH_REMATCH[4]}
  declared[$pkg]=1
  have=$(dpkg-query -W -f='${Version}' "$pkg" 2>/dev/null) || fail "dependency $pkg is not installed"
  case $op in
    ">=") dpkg --compare-versions "$have" ge "$want" || fail "$pkg $have is older than $want" ;;
    "=") dpkg --compare-versions "$have" eq "$want" || fail "$pkg $have is not $want" ;;
    ">>") dpkg --compare-versions "$have" gt "$want" || fail "$pkg $have is not newer than $want" ;;
  esac
done

dpkg-deb -x "$deb" "$work/root"
bin=$work/root/usr/bin/spinshear
# Each library the executable links directly (its NEEDED entries; the libraries' own
# dependencies are their packages' business) comes from a declared package (dpkg knows a library by
# the path its package ships, /lib or /usr/lib on a merged /usr, and the link or its target).
owner_of() {
  local real candidate
  real=$(readlink -f "$1")
  for candidate in "$1" "$real" "/usr$1" "${1#/usr}" "/usr$real" "${real#/usr}"; do
    dpkg-query -S "$candidate" 2>/dev/null | awk -F: 'NR == 1 {print $1}' && return 0
  done
  return 1
}
declare -A resolved=()
# (The dynamic loader, which position-independent code with thread-local storage names, is listed
# by its path alone.)
while read -r lib path; do resolved[$lib]=$path; done < <(ldd "$bin" |
  awk '/=>/ {print $1, $3} !/=>/ && $1 ~ /^\// {n = split($1, p, "/"); print p[n], $1}')
needed=$(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p')
[[ -n $needed ]] || fail "readelf finds no NEEDED library in $bin"
for lib in $needed; do
  path=${resolved[$lib]:-}
  [[ -n $path ]] || fail "$lib of the packaged executable is not found on this machine"
  owner=$(owner_of "$path") || fail "no Debian package owns $path ($lib)"
  [[ -n ${declared[$owner]:-} ]] || fail "$lib comes from $owner, which Depends does not declare"
  echo "  $lib: $owner"
done
echo "every library the packaged executable needs comes from a declared dependency"

# apt's resolver accepts the package on this machine (a simulation: nothing is installed).
apt-get --simulate -o Debug::NoLocking=1 install "$deb" >"$work/apt.log" 2>&1 ||
  { cat "$work/apt.log" >&2; fail "apt-get --simulate install refuses the package"; }
grep -q "^Inst spinshear " "$work/apt.log" || grep -q "spinshear is already the newest" "$work/apt.log" ||
  { cat "$work/apt.log" >&2; fail "apt-get --simulate does not install spinshear"; }

for f in usr/share/man/man1/spinshear.1.gz usr/share/man/man1/spinshear-simulate.1.gz \
  usr/share/spinshear/campaigns/demo.toml usr/share/doc/spinshear/README.md; do
  [[ -f $work/root/$f ]] || fail "the package lacks /$f"
done
[[ $("$bin" --version) == "spinshear $version+"* ]] || fail "packaged --version: $("$bin" --version)"
[[ $("$bin" --version) == $("$build/bin/spinshear" --version) ]] ||
  fail "the package holds another build than $build"
mkdir "$work/user" && cd "$work/user"
"$bin" simulate --nu 0.5 --mu 0.3 --gamma-dot 5e-3 --box 16 --warmup-strain 0.5 --measure-strain 1 \
  --json --quiet --db run.sqlite --record collisions,samples,gr >run.json ||
  fail "the packaged spinshear simulate failed"
grep -q '"N"' run.json || fail "simulate --json printed no summary: $(head -c 300 run.json)"
[[ $(sqlite3 run.sqlite 'SELECT status FROM runs') == complete ]] || fail "the packaged run is not complete"
[[ "spinshear $(sqlite3 run.sqlite 'SELECT code_version FROM runs')" == $("$bin" --version) ]] ||
  fail "the packaged binary's store does not carry its version"
"$bin" plan "$work/root/usr/share/spinshear/campaigns/demo.toml" --rate 1e8 >/dev/null ||
  fail "the packaged spinshear cannot plan its demo campaign"
echo "the unpacked package ran simulate and planned its demo campaign"

# Its Python module sits where Debian's python3 finds packages of /usr (here under the unpacked
# root, so through PYTHONPATH), of the executable's version, and reads the packaged run's store.
site=$work/root/usr/lib/python3/dist-packages
python_out=$(PYTHONPATH=$site /usr/bin/python3 -c 'import spinshear
print("spinshear " + spinshear.__version__)
print(len(spinshear.open("run.sqlite").collisions))') || fail "the packaged Python module failed"
[[ $(sed -n 1p <<<"$python_out") == $("$bin" --version) ]] ||
  fail "the packaged module is $(sed -n 1p <<<"$python_out"), the executable $("$bin" --version)"
[[ $(sed -n 2p <<<"$python_out") == $(sqlite3 run.sqlite 'SELECT count(*) FROM collisions') ]] ||
  fail "the packaged module read $(sed -n 2p <<<"$python_out") collisions"
echo "the packaged Python module ($site) reads the run's $(sed -n 2p <<<"$python_out") collisions"
