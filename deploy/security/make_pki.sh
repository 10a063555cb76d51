#!/usr/bin/env bash
# Makes the PKI of one swarm for DDS Security (docs/security.md, DESIGN §7 "Trust"):
#   deploy/security/make_pki.sh DIR [--config F] [--set k=v]... [--worlds N --drones M]
#                               [--days D] [--without NAME]... [--data-protection KIND]
#                               [--uavloc PATH]
#   deploy/security/make_pki.sh DIR --revoke NAME [--days D]
#                                        revoke NAME without re-keying the swarm (below)
# Writes, with openssl (EC P-256 keys, SHA-256 signatures):
#   DIR/ca/identity_ca.key, DIR/ca/permissions_ca.key   the two CA keys (0600): keep them
#                                        off the drones; re-running reuses them
#   DIR/identity_ca.pem, DIR/permissions_ca.pem         the two CA certificates
#   DIR/governance.xml + .p7s            every topic access-controlled, discovery,
#                                        liveliness, RTPS messages and data encrypted
#                                        (data: see --data-protection)
#   DIR/NAME/identity.pem, identity.key  one identity per process (key 0600): trainer,
#                                        worldW, agentW.D for the config's topology, and
#                                        the operator tools' monitor (read-only) and ctl
#   DIR/NAME/permissions.xml + .p7s      what that role may publish / subscribe
# .xml files are the readable sources; processes load the signed .p7s (S/MIME,
# `openssl smime -sign -text`, signed by the permissions CA).
# The topology comes from --config (default deploy/configs/two_drones.textproto,
# read with `uavloc config`) or from --worlds / --drones. Certificates and
# permissions are valid for --days (default 365) from now. --without NAME skips
# an identity: revoking a drone is a new DIR (new CAs, so every old certificate
# is worthless) made --without it, copied to the others (docs/security.md;
# or, without re-keying, --revoke below).
# --revoke NAME (docs/security.md "Revoking a drone"): adds NAME's certificate
# to DIR/identity_crl.pem, a revocation list signed by the identity CA and valid
# --days, appends that list to DIR/identity_ca.pem (after the same CA
# certificate) and deletes DIR/NAME. No certificate changes: copying the two
# files to the other hosts and restarting their processes is enough. Cyclone
# DDS reads the list (org.eclipse.cyclonedds.sec.auth.crl), Fast DDS 2.9 the
# one in the CA file; both then refuse the revoked certificate at
# authentication. A later run without --revoke never re-issues a revoked
# name, and renews the list's validity.
# --data-protection ENCRYPT (default) | SIGN | NONE: what is done to each sample
# on top of RTPS protection, which encrypts every message anyway; NONE costs
# Fast DDS less (docs/security.md, "Cost").
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
uavloc="${UAVLOC_BIN:-$here/../../build/uavloc}"
config="$here/../configs/two_drones.textproto" sets=() worlds="" drones="" days=365 dir="" without=" " data_protection=ENCRYPT
revoke=""
die() { echo "make_pki: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --config) config="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --worlds) worlds="$2"; shift 2 ;;
    --drones) drones="$2"; shift 2 ;;
    --days) days="$2"; shift 2 ;;
    --without) without+="$2 "; shift 2 ;;
    --revoke) revoke="$2"; shift 2 ;;
    --data-protection) data_protection="$2"; shift 2 ;;
    --uavloc) uavloc="$2"; shift 2 ;;
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option '$1' (see --help)" ;;
    *) [ -z "$dir" ] || die "one DIR only ('$dir', then '$1')"; dir="$1"; shift ;;
  esac
done
[ -n "$dir" ] || die "usage: make_pki.sh DIR [--config F] [--worlds N --drones M] (see --help)"
command -v openssl > /dev/null || die "openssl not found (apt-get install openssl)"
[[ "$data_protection" =~ ^(ENCRYPT|SIGN|NONE)$ ]] || die "--data-protection is ENCRYPT, SIGN or NONE, not '$data_protection'"
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || die "--days takes a whole number >= 1, not '$days'"
if [ -z "$worlds" ] || [ -z "$drones" ]; then
  [ -x "$uavloc" ] || die "no uavloc binary at $uavloc to read $config (pass --uavloc, or --worlds and --drones)"
  get() { "$uavloc" config --config "$config" "${sets[@]}" --get "$1"; }
  [ -n "$worlds" ] || worlds="$(get topology.worlds)" || die "cannot read $config"
  [ -n "$drones" ] || drones="$(get topology.drones_per_world)" || die "cannot read $config"
fi
[[ "$worlds:$drones" =~ ^[0-9]+:[0-9]+$ ]] && [ "$worlds" -ge 1 ] && [ "$drones" -ge 1 ] ||
  die "--worlds and --drones take whole numbers >= 1"

umask 077  # keys are born private; certificates and documents are chmod 0644 below
mkdir -p "$dir/ca"
dir="$(cd "$dir" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
q() { "$@" > "$work/openssl.log" 2>&1 || { cat "$work/openssl.log" >&2; die "failed: $*"; }; }
public() { chmod 0644 "$@"; }

# ---- the two CAs (reused when present, so that re-running adds identities to a swarm)
ca() {  # ca NAME SUBJECT
  if [ ! -f "$dir/ca/$1.key" ]; then
    q openssl ecparam -name prime256v1 -genkey -noout -out "$dir/ca/$1.key"
    q openssl req -x509 -new -sha256 -key "$dir/ca/$1.key" -subj "$2" -days $((days + 1)) \
      -addext basicConstraints=critical,CA:TRUE -addext keyUsage=critical,keyCertSign,cRLSign,digitalSignature \
      -out "$dir/$1.pem"
    public "$dir/$1.pem"
  fi
  chmod 0600 "$dir/ca/$1.key"
}
ca identity_ca "/O=uavloc swarm/CN=uavloc identity CA"
ca permissions_ca "/O=uavloc swarm/CN=uavloc permissions CA"
sign() {  # sign XML: XML -> XML.p7s (S/MIME clear-signed by the permissions CA)
  q openssl smime -sign -text -in "$1" -out "${1%.xml}.p7s" \
    -signer "$dir/permissions_ca.pem" -inkey "$dir/ca/permissions_ca.key"
  public "$1" "${1%.xml}.p7s"
}

# ---- revocation (--revoke): the identity CA's list of revoked certificates.
# ca/index.txt is openssl ca's database (one "R" line per revoked certificate).
revoked_names() { [ ! -f "$dir/ca/index.txt" ] || sed -n 's|.*/CN=||p' "$dir/ca/index.txt"; }
make_crl() {
  touch "$dir/ca/index.txt"
  [ -f "$dir/ca/crlnumber" ] || echo 01 > "$dir/ca/crlnumber"
  cat > "$work/ca.cnf" <<CNF
[ ca ]
default_ca = swarm
[ swarm ]
database = $dir/ca/index.txt
crlnumber = $dir/ca/crlnumber
default_md = sha256
default_crl_days = $days
CNF
  q openssl ca -batch -gencrl -config "$work/ca.cnf" -keyfile "$dir/ca/identity_ca.key" \
    -cert "$dir/identity_ca.pem" -out "$dir/identity_crl.pem"
  # Fast DDS 2.9's PKI-DH reads revocation lists only from the identity CA file
  # (and then checks every certificate against them): append it there too.
  q openssl x509 -in "$dir/identity_ca.pem" -out "$work/ca_only.pem"
  cat "$work/ca_only.pem" "$dir/identity_crl.pem" > "$dir/identity_ca.pem"
  public "$dir/identity_crl.pem" "$dir/identity_ca.pem"
}
if [ -n "$revoke" ]; then
  cert="$dir/$revoke/identity.pem"
  [ -f "$cert" ] || die "--revoke $revoke: no identity '$revoke' in $dir (revoked already?: $(revoked_names | tr '\n' ' '))"
  serial="$(openssl x509 -in "$cert" -noout -serial | cut -d= -f2)"
  expires="$(date -u -d "$(openssl x509 -in "$cert" -noout -enddate | cut -d= -f2)" +%y%m%d%H%M%SZ)"
  printf 'R\t%s\t%s\t%s\tunknown\t/CN=%s\n' "$expires" "$(date -u +%y%m%d%H%M%SZ)" "$serial" "$revoke" \
    >> "$dir/ca/index.txt"
  make_crl
  rm -rf "${dir:?}/$revoke"
  if [ -f "$dir/identities.txt" ]; then grep -vx -- "$revoke" "$dir/identities.txt" > "$work/ids" || true; cp "$work/ids" "$dir/identities.txt"; fi
  echo "make_pki: $dir: revoked $revoke (serial $serial) in $dir/identity_crl.pem, valid $days days;" \
    "no certificate changed: copy identity_crl.pem and identity_ca.pem (the CA certificate and the list)" \
    "to every host and restart their processes"
  exit 0
fi

# ---- governance: one rule for domains 0..230 (Cyclone DDS 0.10 rejects larger ids in
# governance and permissions documents; a secure config must keep topology.domain_id <= 230)
cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- uavloc swarm governance (deploy/security/make_pki.sh). Only authenticated
     participants join; discovery, liveliness and every RTPS message are encrypted;
     every topic is access-controlled; samples themselves: $data_protection. Metadata
     protection is off: RTPS protection already encrypts whole messages, submessage
     headers included. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>NONE</metadata_protection_kind>
          <data_protection_kind>$data_protection</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$dir/governance.xml"

# ---- per-role grants (common/bus/topics.h names the topics; DESIGN §7 the roles)
T_OBS=uavloc/world/obs T_ACT=uavloc/agent/action T_DELTA=uavloc/agent/map_delta
T_GRAD=uavloc/agent/gradient T_W=uavloc/trainer/weights T_STATS=uavloc/world/episode_stats
T_MEMBER=uavloc/member T_CTL=uavloc/control
# Everyone heartbeats (Member) and watches Control (the trainer's orders). A
# world that evaluates a checkpoint (no trainer) publishes the STOP that ends
# its agents, so worlds may publish Control too.
# Operator tools (DESIGN §7): `monitor` (uavloc status / watch) only reads;
# `ctl` (uavloc ctl) publishes Control and reads the acknowledgements in Member.
# Per-drone topics (common/bus/partition.h): agentW.D publishes its Action,
# MapDelta and Gradient in partition wW.dD alone (TOPIC@PARTITION below), so a
# captured drone cannot speak for another; their readers subscribe to every
# partition ("*", which also covers the default one the tools' writers use).
publish_of() {
  case "$1" in
    monitor) echo "" ;;
    ctl) echo "$T_CTL" ;;
    trainer) echo "$T_W $T_CTL $T_MEMBER" ;;
    world*) echo "$T_OBS $T_STATS $T_MEMBER $T_CTL" ;;
    agent*)
      local own="w${1#agent}"; own="${own/./.d}"
      echo "$T_ACT@$own $T_DELTA@$own $T_GRAD@$own $T_STATS $T_MEMBER" ;;
  esac
}
subscribe_of() {
  case "$1" in
    monitor) echo "$T_OBS $T_DELTA@* $T_STATS $T_MEMBER $T_CTL" ;;
    ctl) echo "$T_MEMBER $T_CTL" ;;
    trainer) echo "$T_GRAD@* $T_STATS $T_MEMBER $T_CTL" ;;
    world*) echo "$T_ACT@* $T_MEMBER $T_CTL" ;;
    agent*) echo "$T_OBS $T_DELTA@* $T_W $T_MEMBER $T_CTL" ;;
  esac
}
# rules publish|subscribe TOKEN...: one element per partition (TOPIC@PARTITION;
# a bare TOPIC is the default partition), nothing when no token (monitor).
rules() {
  local kind="$1" part t; shift
  [ $# -gt 0 ] || return 0
  for part in $(printf '%s\n' "$@" | sed -n 's/.*@//p' | sort -u) ""; do
    local topics=()
    for t in "$@"; do
      if [ -z "$part" ] && [[ "$t" != *@* ]]; then topics+=("$t")
      elif [ -n "$part" ] && [ "${t#*@}" = "$part" ] && [[ "$t" == *@* ]]; then topics+=("${t%@*}"); fi
    done
    [ "${#topics[@]}" -gt 0 ] || continue
    printf '        <%s>\n          <topics>\n' "$kind"
    printf '            <topic>%s</topic>\n' "${topics[@]}"
    printf '          </topics>\n'
    [ -z "$part" ] || printf '          <partitions><partition>%s</partition></partitions>\n' "$part"
    printf '        </%s>\n' "$kind"
  done
}
not_before="$(date -u +%Y-%m-%dT%H:%M:%S)"
not_after="$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)"

identity() {  # identity NAME: key, certificate and signed permissions of one process
  local n="$1" d="$dir/$1"
  mkdir -p "$d"
  [ -f "$d/identity.key" ] || q openssl ecparam -name prime256v1 -genkey -noout -out "$d/identity.key"
  chmod 0600 "$d/identity.key"
  q openssl req -new -sha256 -key "$d/identity.key" -subj "/CN=$n" -out "$work/$n.csr"
  printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' \
    > "$work/ext"
  q openssl x509 -req -sha256 -in "$work/$n.csr" -CA "$dir/identity_ca.pem" \
    -CAkey "$dir/ca/identity_ca.key" -set_serial "0x$(openssl rand -hex 8)" -days "$days" \
    -extfile "$work/ext" -out "$d/identity.pem"
  public "$d/identity.pem"
  cat > "$d/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- Permissions of $n (deploy/security/make_pki.sh): only what its role needs. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$n">
      <subject_name>CN=$n</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
$(set -f; rules publish $(publish_of "$n"))
$(set -f; rules subscribe $(subscribe_of "$n"))
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$d/permissions.xml"
}

names=(trainer monitor ctl)
for ((w = 0; w < worlds; w++)); do
  names+=("world$w")
  for ((k = 0; k < drones; k++)); do names+=("agent$w.$k"); done
done
kept=()
revoked=" $(revoked_names | tr '\n' ' ') "
for n in "${names[@]}"; do
  if [[ "$without" == *" $n "* ]]; then rm -rf "${dir:?}/$n"; continue; fi  # not wanted
  if [[ "$revoked" == *" $n "* ]]; then echo "make_pki: $n is revoked (ca/index.txt): not re-issued" >&2; continue; fi
  identity "$n"; kept+=("$n")
done
names=("${kept[@]}")
[ ! -s "$dir/ca/index.txt" ] || make_crl  # renew the list's validity
printf '%s\n' "${names[@]}" > "$dir/identities.txt"
public "$dir/identities.txt"
echo "make_pki: $dir: identity CA, permissions CA, governance and ${#names[@]} identities" \
  "(${names[*]}), valid $days days; CA keys in $dir/ca (keep them off the drones)"
