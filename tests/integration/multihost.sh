#!/usr/bin/env bash
# The DDS runtime on several hosts: each host a network namespace on one
# bridge (netns.sh). The trainer runs on host 1, world 0 and its 2 agents on
# host 2, so gradients, weights, stats and heartbeats cross the "network"
# (UDP only) while observations and actions stay on host 2. $1:
#   fastdds | cyclonedds   multicast discovery (the default configuration)
#   mixed                  trainer and world on Cyclone DDS, agents on Fast DDS:
#                          gradients and weights cross vendors and hosts
#   unicast_fastdds        the bridge drops multicast; Fast DDS finds its peers
#                          through an initialPeersList of both hosts
#   unicast_cyclonedds     same, Cyclone DDS <Peers> with AllowMulticast false
#   discovery_server       the bridge drops multicast; a Fast DDS discovery server
#                          (`fastdds discovery`) on host 1, ROS_DISCOVERY_SERVER
#   loss                   10 % of the UDP datagrams every host sends are dropped
#                          (nftables); Fast DDS, then Cyclone DDS
# In every case training completes with both agents in every round and every
# process exits 0.
source "$(dirname "$0")/common.sh"
source "$(dirname "$0")/netns.sh"
mode="${1:-}"
case "$mode" in
  fastdds | cyclonedds | mixed | unicast_fastdds | unicast_cyclonedds | discovery_server | loss) ;;
  *) fail "usage: multihost.sh fastdds|cyclonedds|mixed|unicast_fastdds|unicast_cyclonedds|discovery_server|loss" ;;
esac
updates=4
netns_up 2

# run_split TAG TRAINER_VENDOR WORLD_VENDOR AGENT_VENDOR: trainer on host 1, world
# + 2 agents on host 2; waits (bounded) and checks the outcome.
run_split() {
  local tag="$1" tv="$2" wv="$3" av="$4" p
  local c=(--config "$config" "${TINY[@]}" --set topology.drones_per_world=2
           --set learner.total_env_steps=$((updates * 64)))
  nh_start 1 "$tag.trainer" "$bin" trainer "${c[@]}" --vendor "$tv" --set logging.run_name="$tag"
  nh_start 2 "$tag.world0" "$bin" world "${c[@]}" --vendor "$wv"
  nh_start 2 "$tag.agent0.0" "$bin" agent "${c[@]}" --vendor "$av" --drone 0
  nh_start 2 "$tag.agent0.1" "$bin" agent "${c[@]}" --vendor "$av" --drone 1
  nh_wait "$tag.trainer" 60 || { tail -n 5 "$tmp/$tag".*.log; fail "$tag: trainer still running after 60 s"; }
  [ "$nh_rc" -eq 0 ] || { tail -n 20 "$tmp/$tag.trainer.log"; fail "$tag: trainer exited $nh_rc"; }
  for p in world0 agent0.0 agent0.1; do
    nh_wait "$tag.$p" 15 || fail "$tag: $p still running 15 s after the trainer"
    [ "$nh_rc" -eq 0 ] || { tail -n 20 "$tmp/$tag.$p.log"; fail "$tag: $p exited $nh_rc"; }
  done
  local m="$tmp/runs/$tag/metrics.csv"
  [ "$(csv_rows "$m")" -eq "$updates" ] || fail "$tag: expected $updates metrics rows"
  [ "$(csv_last "$m" env_steps)" = $((updates * 64)) ] || fail "$tag: env_steps"
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "runtime/agents_per_round") k = i; next }
           $k != 2 { bad = 1 } END { exit bad }' "$m" || fail "$tag: both agents in every round"
  expect_in "$tmp/$tag.trainer.log" "on $tv domain $domain" "$tag: trainer on $tv"
  expect_in "$tmp/$tag.world0.log" "on $wv domain $domain" "$tag: world on $wv"
  expect_in "$tmp/$tag.agent0.0.log" "on $av domain $domain" "$tag: agent on $av"
  expect_in "$tmp/$tag.trainer.log" "trained $((updates * 64)) env steps" "$tag: trainer completes"
  grep -h -E -o "[0-9]+ rounds: gradient.*" "$tmp/$tag".agent*.log | sed "s/^/$tag: /"
}

peers_fastdds() {  # a UDP-only profile whose initial peers are both hosts (no multicast)
  sed "s#<sendSocketBufferSize>#<builtin><initialPeersList>\
<locator><udpv4><address>$(nh_addr 1)</address></udpv4></locator>\
<locator><udpv4><address>$(nh_addr 2)</address></udpv4></locator>\
</initialPeersList></builtin><sendSocketBufferSize>#" "$src/deploy/dds/fastdds_profile.xml" > "$tmp/fastdds_peers.xml"
  grep -q initialPeersList "$tmp/fastdds_peers.xml" || fail "could not add peers to fastdds_profile.xml"
  export FASTRTPS_DEFAULT_PROFILES_FILE="$tmp/fastdds_peers.xml"
}
peers_cyclonedds() {  # the peer file of docs/multihost.md, after cyclonedds.xml
  cat > "$tmp/cyclone_peers.xml" <<EOF
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General><AllowMulticast>false</AllowMulticast></General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <Peers>
        <Peer address="$(nh_addr 1)"/>
        <Peer address="$(nh_addr 2)"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
EOF
  export CYCLONEDDS_URI="$CYCLONEDDS_URI,file://$tmp/cyclone_peers.xml"
}
multicast_blocked() {  # report what the bridge dropped (nh_block_multicast proved it drops)
  echo "$mode: the bridge dropped $(nh_counter bridge) multicast packets (1 of them the probe)"
}

case "$mode" in
  fastdds | cyclonedds) run_split "$mode" "$mode" "$mode" "$mode" ;;
  mixed) run_split mixed cyclonedds cyclonedds fastdds ;;
  unicast_fastdds)
    nh_block_multicast
    peers_fastdds
    run_split "$mode" fastdds fastdds fastdds
    multicast_blocked ;;
  unicast_cyclonedds)
    nh_block_multicast
    peers_cyclonedds
    run_split "$mode" cyclonedds cyclonedds cyclonedds
    multicast_blocked ;;
  discovery_server)
    command -v fastdds > /dev/null || nh_skip "no 'fastdds' command (Debian package fastdds-tools)"
    nh_block_multicast
    nh_start 1 server fastdds discovery -i 0 -l "$(nh_addr 1)" -p 11811
    export ROS_DISCOVERY_SERVER="$(nh_addr 1):11811"
    run_split "$mode" fastdds fastdds fastdds
    kill -0 "${NH_PID[server]}" 2>/dev/null || { cat "$tmp/server.log"; fail "the discovery server died"; }
    multicast_blocked ;;
  loss)
    nh_loss 1 10
    nh_loss 2 10
    run_split loss_fastdds fastdds fastdds fastdds
    run_split loss_cyclonedds cyclonedds cyclonedds cyclonedds
    d1="$(nh_counter host 1)" d2="$(nh_counter host 2)"
    [ "${d1:-0}" -gt 0 ] && [ "${d2:-0}" -gt 0 ] || fail "no datagram was dropped ($d1, $d2)"
    echo "loss: dropped $d1 datagrams sent by host 1, $d2 sent by host 2" ;;
esac
echo "PASS: multihost $mode"
