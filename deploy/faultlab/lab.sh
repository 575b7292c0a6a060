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
#   lab.sh profile [FILE [DS]]   write the multi-host Fast DDS profile for the current hosts;
#                                with DS: discovery through a Discovery Server on host DS
#                                (fastdds discovery -i 0 -l <DS address> -p 11811)
#   lab.sh loss NAME PCT         drop PCT % of the packets on NAME's link, each direction
#   lab.sh cap NAME RATE [EXEMPT...]  cap NAME's link in both directions (HTB), e.g. 64kbit;
#                                traffic with the EXEMPT hosts is not capped (a radio link
#                                beside a full-speed one, e.g. the simulator's)
#   lab.sh partition SECS NAME...  cut NAMEs off from the other hosts for SECS s, then heal
#                                  (SECS = 0: until `lab.sh heal`)
#   lab.sh heal                  remove every partition
#   lab.sh clear [NAME]          remove NAME's loss and cap (no NAME: every fault of the lab)
#   lab.sh status                show hosts and the faults in force
#   lab.sh bytes NAME            bytes NAME's link sent and received so far: "TX RX"
#
# Faults use nftables on the switch (numgen random for loss, address drops for partitions) and
# HTB on both ends of a link, which this kernel has; it has no netem, so delay and jitter come
# from firefleet's Fast DDS fault transport.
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
  local out=${1:-/dev/stdout} ds=${2:-} ds_addr=""
  [ -n "$(list_hosts)" ] || die "no lab hosts (lab.sh up first)"
  [ -z "$ds" ] || ds_addr=$(address_of "$ds")
  {
    cat <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<!-- firefleet multi-host profile for the fault lab (written by deploy/faultlab/lab.sh profile).
     UDPv4 only (shared memory would bypass the faults), unicast discovery to every lab host.
     One firefleet process per lab host, so participant id 0 is enough: a wider range would
     multiply the discovery announcements, which matters under a 64 kbit/s cap. The participant
     profile has firefleet's default name, so FIREFLEET_DDS_PROFILE alone selects it. Reliable
     writers send 50 ms heartbeats (as deploy/faultlab/firefleet_faults.xml) so that a lost
     sample costs a fraction of a step. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>firefleet_lab_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>1</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="firefleet_local" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>firefleet_lab_udp</transport_id></userTransports>
        <builtin>
          <discovery_config>
XML
    if [ -n "$ds_addr" ]; then
      # Clients talk to the server only; Fast DDS's Discovery Server (v2) forwards to each
      # client just the endpoints it matches, so agents never learn each other's endpoints.
      cat <<XML
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>$ds_addr</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
XML
    fi
    cat <<'XML'
            <leaseDuration><sec>30</sec></leaseDuration>
            <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
          </discovery_config>
XML
    if [ -z "$ds_addr" ]; then
      echo "          <initialPeersList>"
      list_hosts | while read -r _ addr; do
        echo "            <locator><udpv4><address>$addr</address></udpv4></locator>"
      done
      echo "          </initialPeersList>"
    fi
    cat <<'XML'
          <mutation_tries>1000</mutation_tries>
        </builtin>
      </rtps>
    </participant>
    <data_writer profile_name="firefleet_lab_writer" is_default_profile="true">
      <times>
        <initialHeartbeatDelay><nanosec>5000000</nanosec></initialHeartbeatDelay>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
        <nackResponseDelay><nanosec>2000000</nanosec></nackResponseDelay>
      </times>
    </data_writer>
    <data_reader profile_name="firefleet_lab_reader" is_default_profile="true">
      <times>
        <initialAcknackDelay><nanosec>2000000</nanosec></initialAcknackDelay>
        <heartbeatResponseDelay><nanosec>2000000</nanosec></heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
XML
  } > "$out"
}

# Loss and partitions live on the switch, as a radio channel's would: an nftables bridge table
# in the switch namespace drops frames between the ports. The sender's socket never sees an
# error (a drop in the host's own output hook would fail its sendmsg with EPERM, which no real
# lossy link does). Chain loss_NAME holds NAME's link loss, chain part the partitions.
ensure_switch_table() {
  nft_switch list table bridge fflab >/dev/null 2>&1 && return
  printf 'add table bridge fflab\nadd chain bridge fflab part { type filter hook forward priority 10; policy accept; }\n' |
    nft_switch -f -
}
nft_switch() { ip netns exec "$SWITCH" nft "$@"; }

cmd_loss() {
  need_root
  [ $# -eq 2 ] || die "usage: lab.sh loss NAME PCT"
  local name=$1 pct=$2
  address_of "$name" >/dev/null
  [[ "$pct" =~ ^[0-9]+$ ]] && [ "$pct" -le 100 ] || die "loss must be an integer 0..100, got '$pct'"
  ensure_switch_table
  local chain="loss_$name"
  nft_switch list chain bridge fflab "$chain" >/dev/null 2>&1 ||
    nft_switch add chain bridge fflab "$chain" '{ type filter hook forward priority 0; policy accept; }'
  nft_switch flush chain bridge fflab "$chain"
  if [ "$pct" -gt 0 ]; then
    # Each frame from or to NAME is lost with probability pct %, independently per direction,
    # so a round trip through NAME's link alone survives with (1 - pct/100)^2.
    printf 'add rule bridge fflab %s iifname "v-%s" numgen random mod 100 < %s drop\nadd rule bridge fflab %s oifname "v-%s" numgen random mod 100 < %s drop\n' \
      "$chain" "$name" "$pct" "$chain" "$name" "$pct" | nft_switch -f -
  fi
}

cmd_cap() {
  need_root
  [ $# -ge 2 ] || die "usage: lab.sh cap NAME RATE [EXEMPT...] (e.g. 64kbit)"
  local name=$1 rate=$2
  shift 2
  address_of "$name" >/dev/null
  [[ "$rate" =~ ^[0-9]+(bit|kbit|mbit)$ ]] || die "rate must look like 64kbit, got '$rate'"
  local exempt=() e
  for e in "$@"; do exempt+=("$(address_of "$e")"); done
  # Both directions, like a radio link: the host's own egress (eth0, by destination) and the
  # switch port's egress towards the host (v-NAME, by source). HTB queues what exceeds the rate.
  htb_cap "$PREFIX$name" eth0 "$rate" dst "${exempt[@]}"
  htb_cap "$SWITCH" "v-$name" "$rate" src "${exempt[@]}"
}

htb_cap() {
  local ns=$1 dev=$2 rate=$3 side=$4 bits
  shift 4
  case "$rate" in
    *mbit) bits=$((${rate%mbit} * 1000000)) ;;
    *kbit) bits=$((${rate%kbit} * 1000)) ;;
    *) bits=${rate%bit} ;;
  esac
  # A radio modem's buffer is small: at most half a second of the link's rate (at least two
  # full frames) waits; what does not fit is dropped. A deep queue (the veth default holds 1000
  # packets, a minute at 64 kbit/s) would hold samples far past every DDS timer instead.
  local queue=$((bits / 16))
  [ "$queue" -ge 3000 ] || queue=3000
  ip netns exec "$ns" tc qdisc del dev "$dev" root 2>/dev/null || true
  ip netns exec "$ns" tc qdisc add dev "$dev" root handle 1: htb default 10
  ip netns exec "$ns" tc class add dev "$dev" parent 1: classid 1:10 htb rate "$rate" ceil "$rate"
  ip netns exec "$ns" tc qdisc add dev "$dev" parent 1:10 handle 10: bfifo limit "$queue"
  # Exempt peers: their own class at full speed.
  [ $# -gt 0 ] || return 0
  ip netns exec "$ns" tc class add dev "$dev" parent 1: classid 1:20 htb rate 10gbit
  local addr
  for addr in "$@"; do
    ip netns exec "$ns" tc filter add dev "$dev" parent 1: protocol ip prio 1 u32 \
      match ip "$side" "$addr/32" flowid 1:20
  done
}

cmd_partition() {
  need_root
  [ $# -ge 2 ] || die "usage: lab.sh partition SECS NAME..."
  local secs=$1
  shift
  [[ "$secs" =~ ^[0-9]+$ ]] || die "SECS must be a non-negative integer, got '$secs'"
  local name group=""
  for name in "$@"; do group+="${group:+, }$(address_of "$name")"; done
  ensure_switch_table
  # No frame crosses between the group and the other hosts; inside each side all is well.
  printf 'add rule bridge fflab part ip saddr { %s } ip daddr != { %s } drop\nadd rule bridge fflab part ip daddr { %s } ip saddr != { %s } drop\n' \
    "$group" "$group" "$group" "$group" | nft_switch -f -
  if [ "$secs" -gt 0 ]; then
    sleep "$secs"
    cmd_heal
  fi
}

cmd_heal() {
  need_root
  nft_switch flush chain bridge fflab part 2>/dev/null || true
}

cmd_clear() {
  need_root
  if [ $# -ge 1 ]; then
    local name=$1
    address_of "$name" >/dev/null
    nft_switch delete chain bridge fflab "loss_$name" 2>/dev/null || true
    ip netns exec "$PREFIX$name" tc qdisc del dev eth0 root 2>/dev/null || true
    ip netns exec "$SWITCH" tc qdisc del dev "v-$name" root 2>/dev/null || true
    return
  fi
  nft_switch delete table bridge fflab 2>/dev/null || true
  for name in $(list_hosts | awk '{print $1}'); do
    ip netns exec "$PREFIX$name" tc qdisc del dev eth0 root 2>/dev/null || true
    ip netns exec "$SWITCH" tc qdisc del dev "v-$name" root 2>/dev/null || true
  done
}

cmd_status() {
  list_hosts | while read -r name addr; do
    echo "== $name $addr"
    nft_switch list chain bridge fflab "loss_$name" 2>/dev/null | grep -E 'drop' | sed 's/^\s*/   loss: /' || true
    ip netns exec "$PREFIX$name" tc qdisc show dev eth0 2>/dev/null | grep htb | sed 's/^/   cap out: /' || true
    ip netns exec "$SWITCH" tc qdisc show dev "v-$name" 2>/dev/null | grep htb | sed 's/^/   cap in: /' || true
  done
  echo "== partitions"
  nft_switch list chain bridge fflab part 2>/dev/null | grep -E 'drop' | sed 's/^\s*/   /' || true
}

cmd_bytes() {
  [ $# -eq 1 ] || die "usage: lab.sh bytes NAME"
  address_of "$1" >/dev/null
  ip netns exec "$PREFIX$1" sh -c \
    'echo "$(cat /sys/class/net/eth0/statistics/tx_bytes) $(cat /sys/class/net/eth0/statistics/rx_bytes)"'
}

main() {
  [ $# -ge 1 ] || { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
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
    bytes) cmd_bytes "$@" ;;
    -h|--help|help) sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//' ;;
    *) die "unknown command '$cmd' (lab.sh --help)" ;;
  esac
}
main "$@"
