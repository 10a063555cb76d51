# Loopback integration tests of the DDS runtime: real `uavloc` processes over
# real Fast DDS / Cyclone DDS on this machine (DESIGN §4-§5; STYLE "end to end
# on a tiny budget"). Most take seconds (60 s is the default ctest timeout;
# restart, chaos and multi-host tests set longer ones). Each runs on a DDS
# domain of its own (201..232, outside the 1..200 the bus unit tests draw
# from) or holds a RESOURCE_LOCK on a shared one, so `ctest -j2` never lets two
# of them talk. Never run two ctest runs of this tree at once: they would.
add_executable(uavloc_policy_diff policy_diff.cc)
uavloc_target_defaults(uavloc_policy_diff)
target_link_libraries(uavloc_policy_diff PRIVATE uavloc_trainer)
add_executable(uavloc_inject inject.cc)
uavloc_target_defaults(uavloc_inject)
target_link_libraries(uavloc_inject PRIVATE uavloc_bus)

if(UAVLOC_WITH_DDS)
  function(uavloc_integration name domain script)
    add_test(NAME integration.${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
    set_tests_properties(integration.${name} PROPERTIES
      TIMEOUT 60
      ENVIRONMENT "UAVLOC_BIN=$<TARGET_FILE:uavloc>;UAVLOC_POLICY_DIFF=$<TARGET_FILE:uavloc_policy_diff>;UAVLOC_INJECT=$<TARGET_FILE:uavloc_inject>;UAVLOC_SOURCE_DIR=${PROJECT_SOURCE_DIR};UAVLOC_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/${name};UAVLOC_DOMAIN=${domain}")
  endfunction()
  uavloc_integration(train_fastdds 211 train.sh fastdds)
  uavloc_integration(train_cyclonedds 212 train.sh cyclonedds)
  uavloc_integration(train_mixed_vendors 213 train.sh mixed)
  uavloc_integration(decentralized_eval 214 eval.sh cyclonedds)
  # The same with shared readings and the drone-cell mask (the swarm configs'
  # options): the DDS agents' searchers hear each other's readings as in-process.
  uavloc_integration(decentralized_eval_shared_readings 214 eval.sh fastdds shared)
  # And with joint plans behind the belief inputs (env.input_searcher_joint):
  # each agent plans the whole swarm from its replica, peers where their
  # MapDeltas put them, as in-process.
  uavloc_integration(decentralized_eval_joint 214 eval.sh cyclonedds joint)
  # Both plans as inputs (env.joint_belief_inputs, swarm_both.pb), on Fast DDS.
  uavloc_integration(decentralized_eval_both 214 eval.sh fastdds both)
  # Two moving targets (env.targets, env.target_speed) on test-multi.
  uavloc_integration(decentralized_eval_targets 214 eval.sh cyclonedds targets)
  # Links limited by range (env.links, issue 28), four drones relaying, on both vendors.
  uavloc_integration(decentralized_eval_links 214 eval.sh fastdds links)
  uavloc_integration(decentralized_eval_links_cyclonedds 214 eval.sh cyclonedds links)
  # A floor plan (env.floor_plan, issue 27): the world sends each env's walls
  # with the episode's first reading, on both vendors.
  uavloc_integration(decentralized_eval_plan 214 eval.sh fastdds plan)
  uavloc_integration(decentralized_eval_plan_cyclonedds 214 eval.sh cyclonedds plan)
  set_tests_properties(integration.decentralized_eval integration.decentralized_eval_shared_readings
                       integration.decentralized_eval_targets integration.decentralized_eval_joint
                       integration.decentralized_eval_both integration.decentralized_eval_links
                       integration.decentralized_eval_links_cyclonedds
                       integration.decentralized_eval_plan integration.decentralized_eval_plan_cyclonedds
                       PROPERTIES RESOURCE_LOCK domain214)
  uavloc_integration(equivalence_in_process 215 equivalence.sh fastdds)
  uavloc_integration(equivalence_in_process_cyclonedds 215 equivalence.sh cyclonedds)
  # Expert iteration with a floor plan through the DDS runtime (issue 27).
  uavloc_integration(equivalence_distill_plan 215 equivalence.sh fastdds distill)
  uavloc_integration(equivalence_distill_plan_cyclonedds 215 equivalence.sh cyclonedds distill)
  # ... and with two drones, the same weights on either vendor.
  uavloc_integration(distill_plan_two_drones 215 distill.sh)
  # The solo agent's local step belied by the trainer's weights: its rollout dropped.
  uavloc_integration(solo_mismatch_fastdds 215 solo_mismatch.sh fastdds)
  uavloc_integration(solo_mismatch_cyclonedds 215 solo_mismatch.sh cyclonedds)
  set_tests_properties(integration.equivalence_in_process integration.equivalence_in_process_cyclonedds
                       integration.equivalence_distill_plan integration.equivalence_distill_plan_cyclonedds
                       integration.distill_plan_two_drones
                       integration.solo_mismatch_fastdds integration.solo_mismatch_cyclonedds
                       PROPERTIES RESOURCE_LOCK domain215)
  uavloc_integration(agent_killed 216 crash.sh)
  uavloc_integration(hostile_messages 217 hostile.sh)
  # --- restart any role (crash-recovery, DESIGN §7) ---
  # One domain for all ten: RESOURCE_LOCK runs them one after another. The
  # solo ones have one drone, whose agent steps the optimiser itself.
  foreach(vendor fastdds cyclonedds)
    foreach(role world trainer agent)
      # 240 s: restart.sh waits up to 180 s for the run's end (the agent
      # restart's two-agent run took over 60 s beside another test).
      uavloc_integration(restart_${role}_${vendor} 218 restart.sh ${role} ${vendor})
      set_tests_properties(integration.restart_${role}_${vendor} PROPERTIES TIMEOUT 240
                           RESOURCE_LOCK domain218)
    endforeach()
    foreach(role world trainer)
      uavloc_integration(restart_${role}_solo_${vendor} 218 restart.sh ${role} ${vendor} 1)
      set_tests_properties(integration.restart_${role}_solo_${vendor} PROPERTIES TIMEOUT 120
                           RESOURCE_LOCK domain218)
    endforeach()
  endforeach()
  # Chaos: 2 worlds x 2 drones under the supervisor, kill -9 every ~10 s (a few
  # minutes each on 2 cores; one domain, run one after the other).
  foreach(vendor fastdds cyclonedds)
    uavloc_integration(chaos_${vendor} 219 chaos.sh ${vendor})
    set_tests_properties(integration.chaos_${vendor} PROPERTIES TIMEOUT 660 RESOURCE_LOCK domain219)
  endforeach()

  # Soak, the short form (tests/integration/soak.sh; docs/soak.md):
  # the same 2 x 2 chaos on a budget of 120,000 env steps with
  # a kill every ~8 s, sampled every 3 s. So short a run is still warming up, hence
  # a 50 % bound here, judged per role (a window holds about one life of each
  # process; see bench/soak_check.sh); the 30-minute form (10 %) is run by hand. Shares the
  # chaos tests' domain. Alone (RUN_SERIAL): five processes killed and
  # restarted load both cores, and next to them the timed multi-host tests
  # missed their deadlines. It took 70-252 s on 2026-12-24 (the kills are
  # not the same from run to run), hence a timeout of 480 s.
  foreach(vendor fastdds cyclonedds)
    uavloc_integration(soak_${vendor} 219 soak.sh ${vendor} --minutes 0 --steps 120000 --kill 8
                       --sample 3 --warmup 9 --settle 6 --limit 50 --by-role)
    set_tests_properties(integration.soak_${vendor} PROPERTIES TIMEOUT 480 RESOURCE_LOCK domain219
                         RUN_SERIAL TRUE)
  endforeach()
  # A full disk (tests/integration/disk_full.sh, docs/faults.md): a 48 MB tmpfs of
  # the test's own (root; else skipped, exit 77). Shares agent_killed's domain.
  uavloc_integration(disk_full_train 216 disk_full.sh train)
  foreach(vendor fastdds cyclonedds)
    uavloc_integration(disk_full_${vendor} 216 disk_full.sh dds ${vendor})
  endforeach()
  uavloc_integration(disk_full_eval 216 disk_full.sh eval cyclonedds)
  set_tests_properties(integration.disk_full_train integration.disk_full_fastdds
                       integration.disk_full_cyclonedds integration.disk_full_eval
                       PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  set_tests_properties(integration.disk_full_train integration.disk_full_fastdds
                       integration.disk_full_cyclonedds integration.disk_full_eval
                       integration.agent_killed PROPERTIES RESOURCE_LOCK domain216)

  # --- multi-host (netns) tests ---
  # Each "host" is a network namespace on a Linux bridge (netns.sh): needs root,
  # iproute2 and nftables; where namespaces cannot be made the script says why
  # and exits 77, which ctest shows as skipped. DDS domains 221..229 (the
  # namespaces and their subnets are named after the domain).
  function(uavloc_multihost name domain script)
    uavloc_integration(${name} ${domain} ${script} ${ARGN})
    set_tests_properties(integration.${name} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  endfunction()
  uavloc_multihost(multihost_fastdds 221 multihost.sh fastdds)
  uavloc_multihost(multihost_cyclonedds 222 multihost.sh cyclonedds)
  uavloc_multihost(multihost_mixed_vendors 223 multihost.sh mixed)
  uavloc_multihost(multihost_unicast_fastdds 224 multihost.sh unicast_fastdds)
  uavloc_multihost(multihost_unicast_cyclonedds 225 multihost.sh unicast_cyclonedds)
  uavloc_multihost(multihost_discovery_server 226 multihost.sh discovery_server)
  uavloc_multihost(multihost_loss 227 multihost.sh loss)
  uavloc_multihost(multihost_partition_heal 228 partition.sh heal)
  uavloc_multihost(multihost_partition_rejoin 229 partition.sh rejoin)
  # --- end of multi-host (netns) tests ---
  # --- supervisor tests ---
  # deploy/launch --restart on-failure (supervise.sh, docs/supervision.md): kill -9
  # of an agent and of the trainer mid-run, a process that keeps failing.
  # topology.domain_id stops at 232 (Fast DDS' port formula), so of 231..235
  # only 231 and 232 exist: the two tests on 232 hold a RESOURCE_LOCK on it.
  # systemd_units.sh (no DDS) runs `systemd-analyze verify` on the units in
  # deploy/systemd/ (exit 77 = skipped where systemd-analyze is missing).
  uavloc_integration(supervise_agent_restart 231 supervise.sh agent)
  uavloc_integration(supervise_trainer_restart 232 supervise.sh trainer)
  uavloc_integration(supervise_give_up 232 supervise.sh give-up)
  uavloc_integration(systemd_units 0 systemd_units.sh)
  # The NN kernels per x86-64 level (cmake/nn_kernels.cmake): level chosen, reported,
  # bit-identical on one level, within rounding across levels. No DDS.
  uavloc_integration(kernel_levels 0 kernel_levels.sh)
  set_tests_properties(integration.kernel_levels PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  set_tests_properties(integration.supervise_agent_restart integration.supervise_trainer_restart
    integration.supervise_give_up integration.systemd_units PROPERTIES TIMEOUT 90 SKIP_RETURN_CODE 77)
  set_tests_properties(integration.supervise_trainer_restart integration.supervise_give_up
    PROPERTIES RESOURCE_LOCK domain232)
  # --- end of supervisor tests ---
endif()
# --- security tests ---
# DDS Security (docs/security.md): a PKI from deploy/security/make_pki.sh, secure
# training, an outsider and a process with an agent's permissions attacking the
# run, bad security files, a loopback capture (tcpdump), the mixed-vendor refusal.
# DDS domains 201..210 and 220 (the bus unit tests draw from 1..200, the tests
# above from 211..232). uavloc_secure_probe is the attacker (secure_probe.cc).
add_executable(uavloc_secure_probe secure_probe.cc)
uavloc_target_defaults(uavloc_secure_probe)
target_link_libraries(uavloc_secure_probe PRIVATE uavloc_bus)
if(UAVLOC_WITH_DDS)
  function(uavloc_secure name domain script)
    uavloc_integration(${name} ${domain} ${script} ${ARGN})
    set_property(TEST integration.${name} APPEND PROPERTY ENVIRONMENT
      "UAVLOC_SECURE_PROBE=$<TARGET_FILE:uavloc_secure_probe>")
    set_tests_properties(integration.${name} PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
  endfunction()
  uavloc_secure(secure_train_fastdds 201 secure.sh train fastdds)
  uavloc_secure(secure_train_cyclonedds 202 secure.sh train cyclonedds)
  uavloc_secure(secure_rejoin_fastdds 201 secure.sh rejoin fastdds)
  set_tests_properties(integration.secure_train_fastdds integration.secure_rejoin_fastdds
                       PROPERTIES RESOURCE_LOCK domain201)
  uavloc_secure(secure_outsider_fastdds 203 secure.sh outsider fastdds)
  uavloc_secure(secure_outsider_cyclonedds 204 secure.sh outsider cyclonedds)
  uavloc_secure(secure_agent_permissions_fastdds 205 secure.sh rogue fastdds)
  uavloc_secure(secure_agent_permissions_cyclonedds 206 secure.sh rogue cyclonedds)
  # Revocation without re-keying (Cyclone DDS reads the CRL).
  uavloc_secure(secure_revoke_cyclonedds 204 secure.sh revoke cyclonedds)
  uavloc_secure(secure_revoke_fastdds 203 secure.sh revoke fastdds)
  set_tests_properties(integration.secure_outsider_cyclonedds integration.secure_revoke_cyclonedds
                       PROPERTIES RESOURCE_LOCK domain204)
  # Per-drone permissions: agent0.1's identity writing drone 0's samples.
  uavloc_secure(secure_impersonate_fastdds 205 secure.sh impersonate fastdds)
  uavloc_secure(secure_impersonate_cyclonedds 206 secure.sh impersonate cyclonedds)
  set_tests_properties(integration.secure_agent_permissions_fastdds integration.secure_impersonate_fastdds
                       PROPERTIES RESOURCE_LOCK domain205)
  set_tests_properties(integration.secure_agent_permissions_cyclonedds integration.secure_impersonate_cyclonedds
                       PROPERTIES RESOURCE_LOCK domain206)
  uavloc_secure(secure_bad_files 207 secure_files.sh)
  uavloc_secure(secure_capture_fastdds 208 secure_capture.sh fastdds)
  uavloc_secure(secure_capture_cyclonedds 209 secure_capture.sh cyclonedds)
  uavloc_secure(secure_mixed_vendors 210 secure_mixed.sh)
  uavloc_secure(secure_operate_fastdds 220 secure.sh operate fastdds)
  uavloc_secure(secure_operate_cyclonedds 220 secure.sh operate cyclonedds)
  set_tests_properties(integration.secure_operate_fastdds integration.secure_operate_cyclonedds
    PROPERTIES RESOURCE_LOCK domain220)
endif()
# --- end of security tests ---
# --- operator tools (docs/operating.md) ---
# uavloc status / ctl / watch against a running two-drone swarm, and the
# launcher on an INPROC config. One domain (230), one test at a time.
if(UAVLOC_WITH_DDS)
  foreach(vendor fastdds cyclonedds)
    foreach(mode status ctl watch)
      uavloc_integration(operating_${mode}_${vendor} 230 operating.sh ${mode} ${vendor})
      set_tests_properties(integration.operating_${mode}_${vendor} PROPERTIES TIMEOUT 120 RESOURCE_LOCK domain230)
    endforeach()
  endforeach()
  uavloc_integration(operating_launch_inproc 230 operating.sh launch_inproc fastdds)
  set_tests_properties(integration.operating_launch_inproc PROPERTIES TIMEOUT 120 RESOURCE_LOCK domain230)
endif()
# --- end of operator tools ---
# --- uavloc serve in a browser (docs/serve-api.md) ---
# serve.sh starts a two-drone training run and `uavloc serve --control`;
# serve_browser.py drives headless Chromium (selenium) through the page. On the
# operator tools' domain 230, one at a time with them; exit 77 = skipped where
# chromium, chromedriver or python3-selenium are missing.
if(UAVLOC_WITH_DDS)
  foreach(vendor fastdds cyclonedds)
    uavloc_integration(serve_browser_${vendor} 230 serve.sh ${vendor})
    set_tests_properties(integration.serve_browser_${vendor} PROPERTIES TIMEOUT 180
                         RESOURCE_LOCK domain230 SKIP_RETURN_CODE 77)
  endforeach()
endif()
# --- end of uavloc serve in a browser ---
# --- uavloc serve under hostile HTTP (docs/serve-api.md) ---
# serve_fuzz.sh: http_fuzz.py's 3000 seeded hostile requests at `uavloc serve
# --control` beside decentralized evaluations (eval.sh's, on its domain 214,
# one at a time with them): only refusals, no command without the token, no
# world paused, each eval.json equal to uavloc eval's. Exit 77 without python3.
if(UAVLOC_WITH_DDS)
  foreach(vendor fastdds cyclonedds)
    uavloc_integration(serve_fuzz_${vendor} 214 serve_fuzz.sh ${vendor})
    set_tests_properties(integration.serve_fuzz_${vendor} PROPERTIES TIMEOUT 240
                         RESOURCE_LOCK domain214 SKIP_RETURN_CODE 77)
  endforeach()
endif()
# --- end of uavloc serve under hostile HTTP ---
