# Several "hosts" on one machine for the multi-host tests (sourced after
# common.sh). Each host is a network namespace with one address on a Linux
# bridge that lives in a namespace of its own: host i has eth0 = 10.R.D.i/24
# (D derived from UAVLOC_DOMAIN, R = 251), a veth pair whose other end is port
# hi of br0 in the bridge namespace, lo up, and a route 224.0.0.0/4 dev eth0
# so that multicast discovery works. Names and subnets are unique per test
# (derived from UAVLOC_DOMAIN), so `ctest -j2` can run two of them at once.
# Nothing is added outside the namespaces; everything started in them is
# killed and the namespaces are deleted on EXIT (and stale ones of the same
# test, left by a killed run, before they are made again).
#
#   netns_up N                   make hosts 1..N (exits 77 if this machine cannot)
#   nh_addr I                    host I's address
#   nh_exec I CMD...             run CMD on host I (foreground)
#   nh_start I NAME CMD...       start CMD on host I in the background, output in
#                                $tmp/NAME.log; its pid in NH_PID[NAME]
#   nh_wait NAME SECONDS         wait for NAME to exit (status in $nh_rc); 1 if it did not
#   nh_loss I PCT                drop PCT % of the UDP datagrams host I sends on eth0
#                                (nftables, output hook, numgen random; 0: none), and
#                                count them (resets both counters)
#   nh_block_multicast           the bridge drops IPv4 multicast between hosts
#                                (each host still reaches itself)
#   nh_link I down|up            unplug / replug host I (its bridge port; the host keeps
#                                its address and routes, packets to others are lost)
#   nh_counter host I [sent]     datagrams nh_loss dropped (sent: counted) on host I so far
#   nh_counter bridge            multicast packets nh_block_multicast dropped so far
#
# Fast DDS's shared-memory transport (and data sharing) would connect two
# namespaces through the shared /dev/shm and hide the network, so every Fast
# DDS process gets deploy/dds/fastdds_profile.xml; every Cyclone DDS process gets
# deploy/dds/cyclonedds.xml plus an inline fragment that pins it to eth0.
# Tests may override FASTRTPS_DEFAULT_PROFILES_FILE / CYCLONEDDS_URI after
# netns_up (unicast peer lists, discovery server).

NH_PREFIX="ul${domain}"
NH_SUBNET="10.251.$((domain % 256))"
NH_HOSTS=0
declare -A NH_PID
export FASTRTPS_DEFAULT_PROFILES_FILE="$src/deploy/dds/fastdds_profile.xml"
NH_CYCLONE_IFACE='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="eth0"/></Interfaces></General></Domain></CycloneDDS>'
export CYCLONEDDS_URI="file://$src/deploy/dds/cyclonedds.xml,$NH_CYCLONE_IFACE"

nh_skip() { echo "SKIP: $*"; exit 77; }
nh_ns() { echo "${NH_PREFIX}h$1"; }
nh_addr() { echo "$NH_SUBNET.$1"; }
nh_exec() { local i="$1"; shift; ip netns exec "$(nh_ns "$i")" "$@"; }

# Kills whatever runs in namespace $1 and deletes it (quietly if absent).
nh_del_ns() {
  local p
  [ -e "/run/netns/$1" ] || return 0
  for p in $(ip netns pids "$1" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  ip netns del "$1" 2>/dev/null
}
nh_cleanup() {
  local n p
  for n in "${!NH_PID[@]}"; do kill -TERM "${NH_PID[$n]}" 2>/dev/null; done
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    p=0
    for n in "${!NH_PID[@]}"; do kill -0 "${NH_PID[$n]}" 2>/dev/null && p=1; done
    [ "$p" -eq 0 ] && break
    sleep 0.2
  done
  for n in "${!NH_PID[@]}"; do kill -KILL "${NH_PID[$n]}" 2>/dev/null; done
  for ns in $(ip netns list 2>/dev/null | awk '{ print $1 }' | grep -E "^${NH_PREFIX}(h[0-9]+|br)$"); do
    nh_del_ns "$ns"
  done
}

netns_up() {
  local n="$1" i br="${NH_PREFIX}br"
  [ "$(id -u)" -eq 0 ] || nh_skip "multi-host tests need root (network namespaces); running as uid $(id -u)"
  command -v ip > /dev/null || nh_skip "no 'ip' command (Debian package iproute2)"
  command -v nft > /dev/null || nh_skip "no 'nft' command (Debian package nftables)"
  trap nh_cleanup EXIT
  trap 'exit 130' INT TERM
  nh_cleanup  # stale namespaces of an earlier, killed run of this test
  if ! err="$(ip netns add "$br" 2>&1)"; then nh_skip "cannot create a network namespace: $err"; fi
  ip -n "$br" link set lo up
  ip -n "$br" link add br0 type bridge mcast_snooping 0 || nh_skip "cannot create a bridge in $br"
  ip -n "$br" link set br0 up
  for ((i = 1; i <= n; i++)); do
    local h; h="$(nh_ns "$i")"
    ip netns add "$h" || nh_skip "cannot create network namespace $h"
    ip link add eth0 netns "$h" type veth peer name "h$i" netns "$br" ||
      nh_skip "cannot create a veth pair into $h"
    ip -n "$br" link set "h$i" master br0 up
    ip -n "$h" link set lo up
    ip -n "$h" addr add "$(nh_addr "$i")/24" dev eth0
    ip -n "$h" link set eth0 up
    ip -n "$h" route add 224.0.0.0/4 dev eth0
  done
  NH_HOSTS="$n"
  # The bridge forwards once its ports are up: host 1 must resolve every other
  # host's MAC address (ARP) after sending it a datagram (no ping needed).
  for ((i = 2; i <= n; i++)); do
    local ok=0
    for _ in $(seq 50); do
      nh_exec 1 bash -c "echo probe > /dev/udp/$(nh_addr "$i")/9" 2> /dev/null
      ip -n "$(nh_ns 1)" neigh show "$(nh_addr "$i")" | grep -q lladdr && { ok=1; break; }
      sleep 0.1
    done
    [ "$ok" -eq 1 ] || fail "host 1 cannot reach host $i ($(nh_addr "$i")) over the bridge"
  done
  echo "netns: $n hosts ${NH_PREFIX}h1..h$n on $NH_SUBNET.0/24, bridge ${NH_PREFIX}br"
}

nh_start() {
  local i="$1" name="$2"; shift 2
  ip netns exec "$(nh_ns "$i")" "$@" > "$tmp/$name.log" 2>&1 &
  NH_PID[$name]=$!
}
nh_wait() {
  local name="$1" secs="$2" p="${NH_PID[$1]}"
  for _ in $(seq $((secs * 10))); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$p" 2>/dev/null && return 1
  wait "$p"
  nh_rc=$?
  return 0
}

nh_loss() {
  local i="$1" pct="$2"
  nh_exec "$i" nft delete table inet uavloc_loss 2> /dev/null
  nh_exec "$i" nft -f - <<EOF
table inet uavloc_loss {
  counter sent {}
  counter drops {}
  chain out {
    type filter hook output priority 0; policy accept;
    oifname "eth0" meta l4proto udp counter name sent
    oifname "eth0" meta l4proto udp numgen random mod 100 < $pct counter name drops drop
  }
}
EOF
}
nh_block_multicast() {
  ip netns exec "${NH_PREFIX}br" nft -f - <<EOF
table bridge uavloc_mcast {
  counter drops {}
  chain forward_filter {
    type filter hook forward priority 0; policy accept;
    ether type ip ip daddr 224.0.0.0/4 counter name drops drop
  }
}
EOF
  # Prove the block: a multicast datagram from host 1 must be counted as dropped.
  local n
  for _ in $(seq 20); do
    nh_exec 1 bash -c 'echo probe > /dev/udp/239.255.0.1/7400' 2> /dev/null
    n="$(nh_counter bridge)"
    [ "${n:-0}" -gt 0 ] && return 0
    sleep 0.1
  done
  fail "the bridge does not drop multicast (nft counter ${n:-none})"
}
nh_counter() {  # nh_counter host I [drops|sent] | nh_counter bridge
  if [ "$1" = host ]; then
    nh_exec "$2" nft list counter inet uavloc_loss "${3:-drops}"
  else
    ip netns exec "${NH_PREFIX}br" nft list counter bridge uavloc_mcast drops
  fi | grep -o 'packets [0-9]*' | awk '{ print $2 }'
}
nh_link() { ip -n "${NH_PREFIX}br" link set "h$1" "$2"; }
