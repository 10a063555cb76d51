#!/usr/bin/env bash
# The package as a user installs it (issue 29, docs/companion-computer.md): a
# fresh Debian 12 root made by debootstrap from the package registry, then
#   apt-get install ./uavloc_<version>_<arch>.deb
# and, inside that root, with no checkout anywhere:
#   uavloc --version                          version, commit, NN kernel level
#   uavloc eval --policy best --drones 1 ...  a shipped model found by name
#   uavloc eval --policy /usr/share/uavloc/deploy/models/two_drones.pb ...
#   uavloc-launch ... --eval-suite test       world + 2 agents over loopback DDS
# whose JSON must equal the in-process evaluation's (as integration.decentralized_eval).
#   tests/install/install_test.sh DEB [--vendor fastdds|cyclonedds] [--limit K] [--keep]
# As root (debootstrap, chroot, mounts). --keep leaves the root for a look
# (its path is printed). Prints the seconds each phase took.
set -euo pipefail
deb="" vendor=fastdds limit=10 keep=0
die() { echo "install_test: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --vendor) vendor="${2:?--vendor needs fastdds or cyclonedds}"; shift 2 ;;
    --limit) limit="${2:?--limit needs a number}"; shift 2 ;;
    --keep) keep=1; shift ;;
    -*) die "unknown option '$1' (expected --vendor V, --limit K, --keep)" ;;
    *) [ -z "$deb" ] || die "one package only (got '$deb' and '$1')"; deb="$1"; shift ;;
  esac
done
[ -n "$deb" ] || die "usage: install_test.sh DEB [--vendor fastdds|cyclonedds] [--limit K] [--keep]"
[ -f "$deb" ] || die "$deb: no such package"
case "$vendor" in fastdds | cyclonedds) ;; *) die "--vendor '$vendor': expected fastdds or cyclonedds" ;; esac
case "$limit" in '' | *[!0-9]*) die "--limit '$limit' is not a number" ;; esac
[ "$(id -u)" -eq 0 ] || die "needs root (debootstrap, chroot and mounts)"
command -v debootstrap >/dev/null || die "no debootstrap (apt-get install debootstrap)"
arch="$(dpkg-deb -f "$deb" Architecture)"
[ "$arch" = "$(dpkg --print-architecture)" ] ||
  die "$deb is for $arch; this test installs it on this machine's architecture only"

# The registry this machine's apt uses (its snapshot), else Debian's own.
mirror="$(sed -n 's/^URIs: *//p' /etc/apt/sources.list.d/debian.sources 2>/dev/null | head -1)"
mirror="${mirror:-http://deb.debian.org/debian}"
root="$(mktemp -d /var/tmp/uavloc-root.XXXXXX)"
cleanup() {
  for m in dev/shm dev/pts dev proc sys; do umount -l "$root/$m" 2>/dev/null || true; done
  if [ $keep = 1 ]; then echo "install_test: root kept in $root"; else rm -rf --one-file-system "$root"; fi
}
trap cleanup EXIT
t0=$SECONDS
phase() { echo "install_test: [$((SECONDS - t0)) s] $*"; }
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }

phase "debootstrap bookworm (minbase) from $mirror into $root"
# Twice at most: a download from the registry fails now and then (seen once here,
# with no message from debootstrap); the second try starts from an empty root.
for try in 1 2; do
  debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.debootstrap.log" 2>&1 && break
  tail -5 "$root.debootstrap.log"
  [ $try = 1 ] || { rm -f "$root.debootstrap.log"; fail "debootstrap (twice)"; }
  phase "debootstrap failed; once more"
  rm -rf --one-file-system "${root:?}"/* 
done
rm -f "$root.debootstrap.log"
# The same suites as this machine (updates, security): the package was linked
# against them.
[ -f /etc/apt/sources.list.d/debian.sources ] && cp /etc/apt/sources.list.d/debian.sources "$root/etc/apt/sources.list.d/" &&
  rm -f "$root/etc/apt/sources.list"
mount -t proc proc "$root/proc"
mount -t sysfs sys "$root/sys"
mount --bind /dev "$root/dev"
mount -t devpts devpts "$root/dev/pts"
mount -t tmpfs shm "$root/dev/shm"
cp "$deb" "$root/tmp/"
in_root() { chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }

phase "apt-get install ./$(basename "$deb")"
in_root apt-get update -qq > /dev/null
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
  "./tmp/$(basename "$deb")" > "$root/tmp/apt.log" 2>&1 || { tail -30 "$root/tmp/apt.log"; fail "apt-get install"; }
in_root test -x /usr/bin/uavloc || fail "/usr/bin/uavloc not installed"
in_root getent passwd uavloc > /dev/null || fail "postinst made no uavloc user"
for u in uavloc-agent@.service uavloc-world@.service uavloc-trainer.service; do
  grep -q "ExecStart=/usr/lib/uavloc/uavloc-node" "$root/lib/systemd/system/$u" || fail "$u: ExecStart is not the packaged uavloc-node"
done

phase "uavloc --version"
in_root uavloc --version | tee "$root/tmp/version.txt"
grep -q "^nn kernels " "$root/tmp/version.txt" || fail "--version names no kernel level"

phase "uavloc eval --policy best (a shipped model by name), 1 drone, $limit test scenarios"
in_root sh -c "cd / && uavloc eval --policy best --drones 1 --maps test --limit $limit" | tee "$root/tmp/best.txt"
grep -q "success" "$root/tmp/best.txt" || fail "uavloc eval --policy best printed no table"

model=/usr/share/uavloc/deploy/models/two_drones.pb
config=/usr/share/uavloc/deploy/configs/two_drones.textproto
# A domain of its own (unit tests draw 1..200; loopback integration tests use
# 211..219, 230..232; 221..229 live in network namespaces) and a generous
# member timeout.
dds=(--config "$config" --set topology.domain_id=220 --set topology.member_timeout_ms=6000)
phase "uavloc-launch: world + 2 agents over $vendor (loopback), $limit test scenarios"
in_root uavloc-launch "${dds[@]}" --vendor "$vendor" --checkpoint "$model" --eval-suite test \
  --limit "$limit" --run-dir /tmp/launch > "$root/tmp/launch.out" 2>&1 ||
  { tail -30 "$root/tmp/launch.out"; fail "uavloc-launch"; }
tail -5 "$root/tmp/launch.out"
# --force-config as integration.decentralized_eval: the shipped config has
# options (drone-cell masks, shared readings) two_drones.pb was trained without,
# and the DDS run above used the config as it is.
in_root uavloc eval "${dds[@]}" --force-config --policy "$model" --maps test --limit "$limit" --json > "$root/tmp/inproc.json" ||
  fail "uavloc eval $model"
echo "dds:     $(cut -c1-160 "$root/tmp/launch/eval.json")"
echo "inproc:  $(cut -c1-160 "$root/tmp/inproc.json")"
cmp -s "$root/tmp/launch/eval.json" "$root/tmp/inproc.json" || fail "the DDS evaluation differs from uavloc eval"
phase "PASS"
