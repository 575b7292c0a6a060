#!/usr/bin/env bash
# The Debian packages, as an operator gets them: builds them with cpack from the build tree,
# checks what each ships (no file in two packages, a DEP-5 copyright file each, dependencies on
# firefleet-common, conffiles, man pages, the bash completion, the systemd units) and installs
# all five together with dpkg into the scratch root ROOT (`dpkg --root`, its own database
# there; dpkg refuses a package that ships a file another installed package owns). The Debian
# libraries they depend on are the host's, not in that database: --force-depends for those
# alone (checked: every unmet dependency is a Debian package installed on the host). The
# installed fleet in ROOT is then run by installed_fleet_test.
# Usage: packages_test.sh BUILD_DIR ROOT VERSION
set -euo pipefail
build="$1"
root="$2"
version="$3"
out="$root.debs"
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$root" "$out"
mkdir -p "$root" "$out"

start=$(date +%s%N)
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$out" > "$out/cpack.log" 2>&1 ||
  { tail -20 "$out/cpack.log" >&2; fail "cpack"; }
echo "cpack: $(( ($(date +%s%N) - start) / 1000000 )) ms"

arch="$(dpkg --print-architecture)"
declare -A deb=(
  [firefleet-common]="$out/firefleet-common_${version}_all.deb"
  [firefleet-uav-agent]="$out/firefleet-uav-agent_${version}_${arch}.deb"
  [firefleet-fire-server]="$out/firefleet-fire-server_${version}_${arch}.deb"
  [firefleet-base-station]="$out/firefleet-base-station_${version}_${arch}.deb"
  [firefleet-tools]="$out/firefleet-tools_${version}_${arch}.deb"
)
[ "$(ls "$out"/*.deb | wc -l)" -eq ${#deb[@]} ] || fail "expected ${#deb[@]} packages: $(ls "$out")"
for p in "${!deb[@]}"; do
  [ -f "${deb[$p]}" ] || fail "no package file ${deb[$p]}"
  [ "$(dpkg-deb -f "${deb[$p]}" Package)" = "$p" ] || fail "${deb[$p]} is not package $p"
  # Regular files and symlinks (directories may be shared): "PACKAGE PATH".
  dpkg-deb -c "${deb[$p]}" | awk -v p="$p" '$1 !~ /^d/ { print p, $6 }' >> "$out/files.txt"
done

# One shared file belongs to one package: dpkg refuses to install two that ship the same path.
dups="$(awk '{ print $2 }' "$out/files.txt" | sort | uniq -d)"
[ -z "$dups" ] || fail "shipped by more than one package: $(grep -F -f <(echo "$dups") "$out/files.txt" | tr '\n' ';')"

has() { grep -qx "$1 ./$2" "$out/files.txt" || fail "$1 does not ship /$2"; }
for p in "${!deb[@]}"; do
  has "$p" "usr/share/doc/$p/copyright"
  if [ "$p" != firefleet-common ]; then
    dpkg-deb -f "${deb[$p]}" Depends | grep -qF "firefleet-common (= $version)" ||
      fail "$p does not depend on firefleet-common (= $version)"
  fi
done
dpkg-deb -f "${deb[firefleet-common]}" Architecture | grep -qx all || fail "firefleet-common is not Architecture: all"
dpkg-deb -f "${deb[firefleet-uav-agent]}" Depends | grep -q libfastrtps || fail "uav-agent: no Fast DDS dependency (shlibdeps)"
has firefleet-common etc/firefleet/firefleet_local.xml
has firefleet-common usr/share/firefleet/profiles/firefleet_local.xml
has firefleet-common usr/share/firefleet/profiles/firefleet_multihost.xml
has firefleet-common usr/share/firefleet/models/madqn_default.ffm
has firefleet-common usr/share/firefleet/models/madqn_wind.ffm
has firefleet-common usr/share/firefleet/terrains/ridge.pgm
has firefleet-common usr/share/firefleet/terrains/hill_valley.csv
has firefleet-tools usr/share/bash-completion/completions/firefleet
declare -A bin=([firefleet-uav-agent]=uav_agent [firefleet-fire-server]=fire_server
                [firefleet-base-station]=base_station [firefleet-tools]=firefleet)
for p in "${!bin[@]}"; do
  has "$p" "usr/bin/${bin[$p]}"
  has "$p" "usr/share/man/man1/${bin[$p]}.1.gz"
done
has firefleet-uav-agent "usr/lib/systemd/system/firefleet-uav-agent@.service"
has firefleet-fire-server usr/lib/systemd/system/firefleet-fire-server.service
has firefleet-base-station usr/lib/systemd/system/firefleet-base-station.service

# conffiles: every file under /etc, and nothing else.
for p in "${!deb[@]}"; do
  listed="$(dpkg-deb -I "${deb[$p]}" conffiles 2>/dev/null | sort || true)"
  shipped="$(awk -v p="$p" '$1 == p && $2 ~ /^\.\/etc\// { print substr($2, 2) }' "$out/files.txt" | sort)"
  [ "$listed" = "$shipped" ] || fail "$p conffiles '$listed' != files under /etc '$shipped'"
done

# The copyright file is machine-readable (DEP-5) and carries the licence of LICENSE.
c="$(dpkg-deb --fsys-tarfile "${deb[firefleet-tools]}" | tar -xO ./usr/share/doc/firefleet-tools/copyright)"
head -1 <<<"$c" | grep -qx 'Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' ||
  fail "copyright: not DEP-5"
grep -q '^Files: \*$' <<<"$c" && grep -q '^License: BSD-3-Clause$' <<<"$c" || fail "copyright: no Files/License"

mkdir -p "$root/var/lib/dpkg/info" "$root/var/lib/dpkg/updates"
touch "$root/var/lib/dpkg/status" "$root/var/lib/dpkg/available"
dpkg --root="$root" --force-depends --force-not-root --log=/dev/null -i "${deb[@]}" > "$out/dpkg.log" 2>&1 ||
  { cat "$out/dpkg.log" >&2; fail "dpkg -i of the five packages into the scratch root"; }
for p in "${!deb[@]}"; do
  [ "$(dpkg-query --root="$root" -W -f='${db:Status-Abbrev}' "$p")" = "ii " ] || fail "$p is not installed"
done
# The dependencies dpkg was told to overlook: each is a firefleet package or on the host.
for d in $(grep -oE 'depends on [a-z0-9.+-]+' "$out/dpkg.log" | awk '{ print $3 }' | sort -u); do
  dpkg-query -W -f='${db:Status-Abbrev}' "$d" 2>/dev/null | grep -q '^ii' ||
    fail "dependency $d is neither installed here nor a firefleet package"
done

# Installed binaries: stripped, and they answer --version (nodes in the GNU form help2man reads).
for b in uav_agent fire_server base_station firefleet; do
  readelf -S "$root/usr/bin/$b" | grep -q "\.symtab" && fail "$b is not stripped"
  want="$b (firefleet) $version"
  [ "$b" = firefleet ] && want="firefleet $version"
  [ "$("$root/usr/bin/$b" --version)" = "$want" ] || fail "$b --version: $("$root/usr/bin/$b" --version)"
done

# Man pages: help2man's, from the binary's --help (an option of each) and --version.
man_has() { zcat "$root/usr/share/man/man1/$1.1.gz" | grep -q -- "$2" || fail "man $1 lacks '$2'"; }
for b in uav_agent fire_server base_station firefleet; do
  zcat "$root/usr/share/man/man1/$b.1.gz" | grep -q "^\.TH \"\?${b^^}\"\? \"\?1\"\?.*$version" ||
    fail "man $b: no .TH with section 1 and version $version"
done
man_has uav_agent 'policy'
man_has fire_server 'tau\\-period'
man_has base_station 'stock'
man_has firefleet 'launch'

# bash completion from the installed file, asking the installed binary.
complete_words() {
  bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _firefleet; printf "%s\n" "${COMPREPLY[@]}"' \
    sh "$root/usr/share/bash-completion/completions/firefleet" "$@"
}
complete_words "$root/usr/bin/firefleet" si | grep -qx sim || fail "completion: firefleet si -> sim"
[ "$(complete_words "$root/usr/bin/firefleet" t | sort | tr '\n' ' ')" = "table2 topic train " ] ||
  fail "completion: firefleet t -> $(complete_words "$root/usr/bin/firefleet" t | tr '\n' ' ')"
complete_words "$root/usr/bin/firefleet" sim --fo | grep -qx -- --forest || fail "completion: sim --fo"
complete_words "$root/usr/bin/firefleet" launch --ag | grep -qx -- --agents || fail "completion: launch --ag"
[ "$(complete_words "$root/usr/bin/firefleet" sim --policy '' | sort | tr '\n' ' ')" = "central heuristic madqn none " ] ||
  fail "completion: sim --policy -> $(complete_words "$root/usr/bin/firefleet" sim --policy '' | tr '\n' ' ')"
complete_words "$root/usr/bin/firefleet" topic e | grep -qx echo || fail "completion: topic e -> echo"
complete_words "$root/usr/bin/firefleet" topic echo --cou | grep -qx -- --count || fail "completion: topic echo --cou"
complete_words "$root/usr/bin/firefleet" launch --refill n | grep -qx never || fail "completion: launch --refill n"

# The systemd units as systemd reads them on a system with these packages: a copy of the scratch
# root (hard links) plus the host's own units (the targets the units name). Any complaint fails,
# also the warnings (an unknown key) for which verify still exits 0.
if command -v systemd-analyze >/dev/null; then
  v="$out/verify-root"
  mkdir -p "$v"
  cp -al "$root/." "$v/"
  cp -rn /usr/lib/systemd/system/. "$v/usr/lib/systemd/system/" 2>/dev/null || true
  for u in firefleet-fire-server.service firefleet-base-station.service firefleet-uav-agent@3.service; do
    systemd-analyze verify --man=no --root="$v" "$u" > "$out/verify.log" 2>&1 && [ ! -s "$out/verify.log" ] ||
      { cat "$out/verify.log" >&2; fail "systemd-analyze verify $u"; }
  done
  rm -rf "$v"
fi
echo "packages: ${#deb[@]}, files: $(wc -l < "$out/files.txt"), root: $root"
