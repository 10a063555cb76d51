#!/usr/bin/env bash
# The NN kernels per instruction-set level (cmake/nn_kernels.cmake): the loader
# picks the best level this CPU has, `uavloc --version` says which, and what
# must hold between levels does:
#  - one level, two runs: bit-identical weights (training is deterministic);
#  - baseline x86-64 (SSE2) against the level chosen (AVX2 + FMA here): the
#    same training up to rounding — fused multiply-adds and wider packets sum
#    in another order, so the weights differ in the last bits, never by more
#    than --tol.
# Baseline is forced with GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2 (the loader then
# takes x86-64-v3 and v4 for unsupported). Skipped (77) where the build has
# one level only (UAVLOC_NATIVE, arm64) or the CPU has no AVX2.
source "$(dirname "$0")/common.sh"
"$bin" --version > "$tmp/version.txt" || fail "uavloc --version"
cat "$tmp/version.txt"
expect_in "$tmp/version.txt" "^uavloc [0-9]+\.[0-9]+\.[0-9]+$" "the version"
expect_in "$tmp/version.txt" "^commit [0-9a-f]+" "the commit"
level="$(sed -n 's/^nn kernels \([^ ]*\) .*/\1/p' "$tmp/version.txt")"
case "$level" in
  x86-64-v3 | x86-64-v4) ;;
  *) echo "kernel level '$level': one level in this build or no AVX2; nothing to compare"; exit 77 ;;
esac
GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2 "$bin" --version > "$tmp/version_base.txt" || fail "uavloc --version (baseline)"
expect_in "$tmp/version_base.txt" "^nn kernels x86-64 " "the baseline kernels when AVX2 is masked"
# The CPU's own flags decide the level: v4 needs AVX-512 F/BW/CD/DQ/VL.
flags="$(grep -m1 '^flags' /proc/cpuinfo)"
want=x86-64-v4
for f in avx512f avx512bw avx512cd avx512dq avx512vl; do [[ " $flags " == *" $f "* ]] || want=x86-64-v3; done
[ "$level" = "$want" ] || fail "loaded $level, the CPU supports $want"

# Two updates of the single-drone config: LSTM forward / backward, PPO gradient, Adam.
train() {  # train NAME [env...]
  local name="$1"; shift
  env "$@" "$bin" train --config "$src/deploy/configs/single.textproto" "${TINY[@]}" \
    --set learner.total_env_steps=128 --set logging.run_name="$name" > "$tmp/$name.out" 2>&1 ||
    { tail -20 "$tmp/$name.out"; fail "uavloc train ($name)"; }
}
train best_a
train best_b
train base GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2
diff_of() { "$UAVLOC_POLICY_DIFF" "$tmp/runs/$1/policy.pb" "$tmp/runs/$2/policy.pb" "${@:3}"; }
diff_of best_a best_b | tee "$tmp/same.txt" || fail "two runs on $level differ"
expect_in "$tmp/same.txt" "identical" "bit-identical weights on one level"
echo "baseline x86-64 against $level:"
diff_of base best_a | tee "$tmp/cross.txt" || true
# After two Adam steps of a few thousand parameters per tensor, rounding
# differences stay far below the learning rate's 3e-4 per step.
diff_of base best_a --tol 1e-4 > /dev/null || fail "baseline and $level weights differ by more than 1e-4"
echo "PASS"
