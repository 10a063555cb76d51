#!/usr/bin/env bash
# A packet capture (tcpdump, this host only) of a secure 2-drone run shows no topic
# name, type name or payload in plaintext: every RTPS message but the SPDP
# announcements and the authentication handshake (plaintext by design) is
# RTPS-protected (secure_pcap.py). The same capture of an insecure run shows
# all three, so the analyser is not blind. $1: fastdds | cyclonedds. Needs
# root and tcpdump (deploy/setup.sh installs it); exit 77 = skipped without.
# (The permissions documents that the handshakes carry name the granted topics:
# secure_pcap.py counts those apart; docs/security.md says so.)
# The runs and tcpdump share one network namespace (netns.sh) that nothing
# else uses: on the host's own interfaces the other tests that `ctest -j2`
# runs beside this one can send from random ports inside this domain's port
# range (Cyclone DDS's unicast ports are ephemeral), and their insecure
# traffic then showed up as plaintext in this capture.
source "$(dirname "$0")/common.sh"
source "$(dirname "$0")/netns.sh"
vendor="${1:-}"
case "$vendor" in fastdds | cyclonedds) ;; *) fail "usage: secure_capture.sh fastdds|cyclonedds" ;; esac
command -v tcpdump > /dev/null || { echo "SKIP: no tcpdump (apt-get install tcpdump)"; exit 77; }
[ "$(id -u)" -eq 0 ] || { echo "SKIP: capturing needs root"; exit 77; }
netns_up 1
pcap_py="$(dirname "$0")/secure_pcap.py"
pki="$tmp/pki"
"$src/deploy/security/make_pki.sh" "$pki" --worlds 1 --drones 2 > /dev/null || fail "make_pki.sh"
# RTPS ports of this domain only (7400 + 250 * domain + up to 250).
ports="$((7400 + 250 * domain))-$((7400 + 250 * domain + 249))"
# Cyclone DDS picks random unicast ports unless participants take an index.
if [ "$vendor" = cyclonedds ]; then
  export CYCLONEDDS_URI="$CYCLONEDDS_URI,<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex></Discovery>"
fi
updates=3

# capture NAME [launch args...]: a 2-drone run while tcpdump writes $tmp/NAME.pcap.
capture() {
  local name="$1" tpid rc; shift
  # Every interface of the namespace: Cyclone DDS sends to its multicast-
  # capable interface (looped-back multicast shows on eth0, not lo).
  # (ip netns exec becomes tcpdump: $! is the pid to interrupt.)
  ip netns exec "$(nh_ns 1)" tcpdump -i any -U -s 0 -w "$tmp/$name.pcap" udp portrange "$ports" \
    > "$tmp/$name.tcpdump" 2>&1 &
  tpid=$!
  sleep 1
  nh_exec 1 "$launch" --uavloc "$bin" --config "$config" "${TINY[@]}" --set topology.drones_per_world=2 \
    --set learner.total_env_steps=$((updates * 64)) --vendor "$vendor" --run-dir "$tmp/$name" \
    --grace 10 "$@" > "$tmp/$name.out" 2>&1
  rc=$?
  sleep 0.5
  kill -INT $tpid; wait $tpid
  tail -n 3 "$tmp/$name.out"
  [ "$rc" -eq 0 ] || fail "$name run exited $rc"
  [ "$(csv_rows "$tmp/$name/metrics.csv")" -eq "$updates" ] || fail "$name: expected $updates updates"
}

# GIVEN tcpdump on this host's interfaces WHEN a secure run trains
capture secure --secure "$pki"
# THEN nothing but SPDP and handshakes is readable
python3 "$pcap_py" "$tmp/secure.pcap" || fail "plaintext in the secure capture"
# AND the same run without security is readable (the check can see a leak)
capture insecure
python3 "$pcap_py" "$tmp/insecure.pcap" --expect-plaintext ||
  fail "the insecure capture shows no plaintext: the analyser would miss a leak"
echo "PASS: secure capture $vendor shows no topic, type or payload in plaintext"
