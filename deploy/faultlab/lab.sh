#!/usr/bin/env bash
# firefleet fault lab: virtual hosts on one machine (network namespaces joined by veth pairs to a
# bridge that itself lives in a namespace), and the faults to apply to them during a run.
# Every address is private to these namespaces (10.231.0.0/24); nothing touches the host's own
# interfaces or routes.
#
#   lab.sh up NAME...            make one host per NAME (ff-NAME, address 10.231.0.<i+1>)
#   lab.sh down                  remove every lab host and the switch
#   lab.sh hosts                 list "NAME ADDRESS"
#   lab.sh exec NAME CMD...      run CMD inside host NAME
#   lab.sh profile [FILE]        write the multi-host Fast DDS profile for the current hosts
#   lab.sh loss NAME PCT         drop PCT % of the packets on NAME's link, each direction
#   lab.sh cap NAME RATE         cap NAME's egress bandwidth (HTB), e.g. 64kbit
#   lab.sh partition SECS NAME...  cut NAMEs off from the other hosts for SECS s, then heal
#                                  (SECS = 0: until `lab.sh heal`)
#   lab.sh heal                  remove every partition
#   lab.sh clear [NAME]          remove loss, caps and partitions (of NAME, or of all hosts)
#   lab.sh status                show hosts and the faults in force
#
# Faults use nftables (numgen random for loss, address drops for partitions) and HTB, which this
# kernel has; it has no netem, so delay and jitter come from firefleet's Fast DDS fault transport.
set -euo pipefail

readonly PREFIX=ff-
readonly SWITCH=ff-switch
readonly SUBNET=10.231.0
readonly STATE_DIR=${FIREFLEET_LAB_STATE:-/run/firefleet-lab}

die() { echo "lab.sh: error: $*" >&2; exit 1; }
need_root() { [ "$(id -u)" -eq 0 ] || die "must run as root (network namespaces)"; }
hosts_file() { echo "$STATE_DIR/hosts"; }
list_hosts() { [ -f "$(hosts_file)" ] && cat "$(hosts_file)" || true; }
address_of() {
  local a
  a=$(awk -v n="$1" '$1 == n {print $2}' "$(hosts_file)" 2>/dev/null || true)
  [ -n "$a" ] || die "no lab host named '$1' (see lab.sh hosts)"
  echo "$a"
}
valid_name() { [[ "$1" =~ ^[a-z0-9]{1,10}$ ]] || die "host name '$1' must be 1-10 of [a-z0-9]"; }

cmd_up() {
  need_root
  [ $# -ge 1 ] || die "usage: lab.sh up NAME..."
  mkdir -p "$STATE_DIR"
  if ! ip netns list | grep -qw "$SWITCH"; then
    ip netns add "$SWITCH"
    ip -n "$SWITCH" link set lo up
    ip -n "$SWITCH" link add br0 type bridge
    ip -n "$SWITCH" link set br0 up
  fi
  local i
  i=$(list_hosts | wc -l)
  for name in "$@"; do
    valid_name "$name"
    if list_hosts | awk '{print $1}' | grep -qx "$name"; then continue; fi
    i=$((i + 1))
    [ "$i" -le 250 ] || die "at most 250 lab hosts"
    local ns="$PREFIX$name" addr="$SUBNET.$i"
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    ip -n "$SWITCH" link add "v-$name" type veth peer name eth0 netns "$ns"
    ip -n "$SWITCH" link set "v-$name" master br0
    ip -n "$SWITCH" link set "v-$name" up
    ip -n "$ns" addr add "$addr/24" dev eth0
    ip -n "$ns" link set eth0 up
    # Multicast stays inside the lab subnet (Fast DDS discovery may use it here).
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
    echo "$name $addr" >> "$(hosts_file)"
  done
}

cmd_down() {
  need_root
  for name in $(list_hosts | awk '{print $1}'); do
    ip netns del "$PREFIX$name" 2>/dev/null || true
  done
  ip netns del "$SWITCH" 2>/dev/null || true
  rm -rf "$STATE_DIR"
}

cmd_exec() {
  [ $# -ge 2 ] || die "usage: lab.sh exec NAME CMD..."
  local name=$1
  shift
  address_of "$name" >/dev/null
  exec ip netns exec "$PREFIX$name" "$@"
}

cmd_profile() {
  local out=${1:-/dev/stdout}
  [ -n "$(list_hosts)" ] || die "no lab hosts (lab.sh up first)"
  {
    cat <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<!-- firefleet multi-host profile for the fault lab (written by deploy/faultlab/lab.sh profile).
     UDPv4 only (shared memory would bypass the faults), unicast discovery to every lab host. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>firefleet_lab_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>40</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="firefleet_lab" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>firefleet_lab_udp</transport_id></userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>6</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
          <initialPeersList>
XML
    list_hosts | while read -r _ addr; do
      echo "            <locator><udpv4><address>$addr</address></udpv4></locator>"
    done
    cat <<'XML'
          </initialPeersList>
          <mutation_tries>1000</mutation_tries>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
XML
  } > "$out"
}

# One nftables table per host holds that host's faults: chains "loss" and "partition".
ensure_table() {
  local ns="$PREFIX$1"
  ip netns exec "$ns" nft list table inet fflab >/dev/null 2>&1 && return
  ip netns exec "$ns" nft -f - <<'NFT'
table inet fflab {
  chain loss_in { type filter hook input priority 0; policy accept; }
  chain loss_out { type filter hook output priority 0; policy accept; }
  chain part_in { type filter hook input priority 10; policy accept; }
  chain part_out { type filter hook output priority 10; policy accept; }
}
NFT
}

cmd_loss() {
  need_root
  [ $# -eq 2 ] || die "usage: lab.sh loss NAME PCT"
  local name=$1 pct=$2
  address_of "$name" >/dev/null
  [[ "$pct" =~ ^[0-9]+$ ]] && [ "$pct" -le 100 ] || die "loss must be an integer 0..100, got '$pct'"
  ensure_table "$name"
  local ns="$PREFIX$name"
  ip netns exec "$ns" nft flush chain inet fflab loss_in
  ip netns exec "$ns" nft flush chain inet fflab loss_out
  if [ "$pct" -gt 0 ]; then
    # Each packet leaving or entering the host's link is dropped with probability pct %, so a
    # round trip through this host alone survives with (1 - pct/100)^2. Never on lo.
    ip netns exec "$ns" nft add rule inet fflab loss_out oifname eth0 numgen random mod 100 \< "$pct" drop
    ip netns exec "$ns" nft add rule inet fflab loss_in iifname eth0 numgen random mod 100 \< "$pct" drop
  fi
}

cmd_cap() {
  need_root
  [ $# -eq 2 ] || die "usage: lab.sh cap NAME RATE (e.g. 64kbit)"
  local name=$1 rate=$2
  address_of "$name" >/dev/null
  [[ "$rate" =~ ^[0-9]+(bit|kbit|mbit)$ ]] || die "rate must look like 64kbit, got '$rate'"
  local ns="$PREFIX$name"
  ip netns exec "$ns" tc qdisc del dev eth0 root 2>/dev/null || true
  ip netns exec "$ns" tc qdisc add dev eth0 root handle 1: htb default 10
  ip netns exec "$ns" tc class add dev eth0 parent 1: classid 1:10 htb rate "$rate" ceil "$rate"
}

cmd_partition() {
  need_root
  [ $# -ge 2 ] || die "usage: lab.sh partition SECS NAME..."
  local secs=$1
  shift
  [[ "$secs" =~ ^[0-9]+$ ]] || die "SECS must be a non-negative integer, got '$secs'"
  local inside=("$@") name
  for name in "${inside[@]}"; do address_of "$name" >/dev/null; done
  # Every host in the group drops traffic to and from every host outside it.
  while read -r other addr; do
    local in_group=0
    for name in "${inside[@]}"; do [ "$name" = "$other" ] && in_group=1; done
    [ $in_group -eq 1 ] && continue
    for name in "${inside[@]}"; do
      ensure_table "$name"
      ip netns exec "$PREFIX$name" nft add rule inet fflab part_out ip daddr "$addr" drop
      ip netns exec "$PREFIX$name" nft add rule inet fflab part_in ip saddr "$addr" drop
    done
  done < <(list_hosts)
  if [ "$secs" -gt 0 ]; then
    sleep "$secs"
    for name in "${inside[@]}"; do heal_host "$name"; done
  fi
}

heal_host() {
  local ns="$PREFIX$1"
  ip netns exec "$ns" nft list table inet fflab >/dev/null 2>&1 || return 0
  ip netns exec "$ns" nft flush chain inet fflab part_in
  ip netns exec "$ns" nft flush chain inet fflab part_out
}

cmd_heal() {
  need_root
  for name in $(list_hosts | awk '{print $1}'); do heal_host "$name"; done
}

cmd_clear() {
  need_root
  local names
  if [ $# -ge 1 ]; then names=$1; else names=$(list_hosts | awk '{print $1}'); fi
  for name in $names; do
    local ns="$PREFIX$name"
    address_of "$name" >/dev/null
    ip netns exec "$ns" nft delete table inet fflab 2>/dev/null || true
    ip netns exec "$ns" tc qdisc del dev eth0 root 2>/dev/null || true
  done
}

cmd_status() {
  list_hosts | while read -r name addr; do
    echo "== $name $addr"
    ip netns exec "$PREFIX$name" nft list table inet fflab 2>/dev/null | grep -E 'drop' | sed 's/^\s*/   nft: /' || true
    ip netns exec "$PREFIX$name" tc qdisc show dev eth0 2>/dev/null | grep htb | sed 's/^/   tc: /' || true
  done
}

main() {
  [ $# -ge 1 ] || { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
  local cmd=$1
  shift
  case "$cmd" in
    up) cmd_up "$@" ;;
    down) cmd_down ;;
    hosts) list_hosts ;;
    exec) cmd_exec "$@" ;;
    profile) cmd_profile "$@" ;;
    loss) cmd_loss "$@" ;;
    cap) cmd_cap "$@" ;;
    partition) cmd_partition "$@" ;;
    heal) cmd_heal ;;
    clear) cmd_clear "$@" ;;
    status) cmd_status ;;
    -h|--help|help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//' ;;
    *) die "unknown command '$cmd' (lab.sh --help)" ;;
  esac
}
main "$@"
