#!/usr/bin/env bash
# A missing, expired, tampered or mismatched security file stops a process at
# start with ONE error line naming the file and what is wrong (docs/security.md);
# so does a governance the vendor itself refuses (never an insecure fallback).
# Each case breaks one file in a copy of a good PKI and starts the trainer (or a
# world) with it; the vendors alternate (the checks run before either sees a file).
source "$(dirname "$0")/common.sh"
good="$tmp/good"
"$src/deploy/security/make_pki.sh" "$good" --worlds 1 --drones 2 > /dev/null || fail "make_pki.sh"
"$src/deploy/security/make_pki.sh" "$tmp/other" --worlds 1 --drones 1 > /dev/null || fail "make_pki.sh"
resign() {  # resign DIR XML: sign DIR/XML again with DIR's permissions CA
  openssl smime -sign -text -in "$1/$2" -out "$1/${2%.xml}.p7s" -signer "$1/permissions_ca.pem" \
    -inkey "$1/ca/permissions_ca.key" || fail "resign $2"
}
n=0 vendors=(fastdds cyclonedds)
# check NAME PATTERN [ROLE ARGS...]: the broken copy $tmp/NAME makes the process
# exit non-zero within 20 s, printing exactly one error line that matches PATTERN.
check() {
  local name="$1" pattern="$2" role="${3:-trainer}"; shift 3 2>/dev/null || shift $#
  local vendor="${vendors[$((n++ % 2))]}" out="$tmp/$name.out" rc start=$SECONDS
  timeout 20 "$bin" "$role" --config "$config" "${TINY[@]}" --set topology.vendor="$vendor" \
    --set security.enabled=true --set security.dir="$tmp/$name" "$@" > "$out" 2>&1
  rc=$?
  [ "$rc" -ne 0 ] || fail "$name: the process started ($vendor)"
  [ "$rc" -ne 124 ] || fail "$name: the process hung instead of failing ($vendor)"
  local errors; errors="$(grep -c "^uavloc [a-z]*: error: " "$out")"
  [ "$errors" -eq 1 ] || { cat "$out"; fail "$name: $errors error lines, want 1 ($vendor)"; }
  grep -q -- "$pattern" "$out" || { cat "$out"; fail "$name: no /$pattern/ ($vendor)"; }
  printf '%-22s %-10s %2d s  %s\n' "$name" "$vendor" $((SECONDS - start)) "$(grep "^uavloc [a-z]*: error: " "$out")"
}
copy() { rm -rf "$tmp/$1"; cp -a "$good" "$tmp/$1"; }

copy missing_permissions; rm "$tmp/missing_permissions/trainer/permissions.p7s"
check missing_permissions "missing_permissions/trainer/permissions.p7s: missing"

copy missing_ca; rm "$tmp/missing_ca/identity_ca.pem"
check missing_ca "security.dir .* has no identity_ca.pem"

copy no_identity
check no_identity "no_identity/world5: missing: no identity 'world5'" world --world-id 5

copy expired_certificate
d="$tmp/expired_certificate/trainer"
openssl req -new -key "$d/identity.key" -subj "/CN=trainer" -out "$tmp/t.csr" 2>/dev/null
openssl x509 -req -in "$tmp/t.csr" -CA "$good/identity_ca.pem" -CAkey "$good/ca/identity_ca.key" \
  -set_serial 7 -days -1 -out "$d/identity.pem" 2>/dev/null || fail "expired certificate"
check expired_certificate "trainer/identity.pem: certificate expired on"

copy expired_permissions
sed -i 's|<not_after>[^<]*</not_after>|<not_after>2020-01-01T00:00:00</not_after>|' \
  "$tmp/expired_permissions/trainer/permissions.xml"
resign "$tmp/expired_permissions" trainer/permissions.xml
check expired_permissions "trainer/permissions.p7s: permissions expired on 2020-01-01"

copy tampered_permissions  # agent topics granted to the trainer, signature left as it was
sed -i 's|<topic>uavloc/agent/gradient</topic>|<topic>uavloc/agent/action</topic>|' \
  "$tmp/tampered_permissions/trainer/permissions.p7s"
check tampered_permissions "trainer/permissions.p7s: signature does not verify"

copy tampered_governance  # encryption switched off
sed -i 's|<rtps_protection_kind>ENCRYPT|<rtps_protection_kind>NONE|' \
  "$tmp/tampered_governance/governance.p7s"
check tampered_governance "governance.p7s: signature does not verify"

copy mismatched_key; cp -p "$good/agent0.0/identity.key" "$tmp/mismatched_key/trainer/identity.key"
check mismatched_key "trainer/identity.key: does not match the certificate"

copy mismatched_certificate; cp -p "$good/agent0.0/identity."* "$tmp/mismatched_certificate/trainer/"
check mismatched_certificate "trainer/identity.pem: is the certificate of 'agent0.0', not of 'trainer'"

copy mismatched_permissions; cp -p "$good/agent0.0/permissions.p7s" "$tmp/mismatched_permissions/trainer/"
check mismatched_permissions "trainer/permissions.p7s: grants subject 'CN=agent0.0'"

copy foreign_ca; cp "$tmp/other/identity_ca.pem" "$tmp/foreign_ca/identity_ca.pem"
check foreign_ca "trainer/identity.pem: not issued by .*identity_ca.pem"

copy foreign_permissions_ca; cp "$tmp/other/permissions_ca.pem" "$tmp/foreign_permissions_ca/"
check foreign_permissions_ca "governance.p7s: signature does not verify against"

copy open_key; chmod 0644 "$tmp/open_key/trainer/identity.key"
check open_key "trainer/identity.key: private key readable by group or others (mode 0644)"

copy other_domain  # Fast DDS 2.9 would run such a participant unprotected
sed -i 's|<min>0</min><max>230</max>|<min>0</min><max>9</max>|' "$tmp/other_domain/governance.xml"
resign "$tmp/other_domain" governance.xml
check other_domain "governance.p7s: no rule for domain $domain (its rules name domains 0..9)"

# Files that pass these checks but that the vendor refuses: a governance with a
# protection kind that does not exist. The participant is not created, and that
# is an error (never an insecure participant instead).
for v in fastdds cyclonedds; do
  copy "vendor_refuses_$v"
  sed -i 's|<rtps_protection_kind>ENCRYPT|<rtps_protection_kind>STRONG|' "$tmp/vendor_refuses_$v/governance.xml"
  resign "$tmp/vendor_refuses_$v" governance.xml
  n=$([ $v = fastdds ] && echo 0 || echo 1)
  check "vendor_refuses_$v" "refused the security files of 'trainer'"
done

# A config that turns security on without a directory names the file and field.
"$bin" trainer --config "$config" --set security.enabled=true > "$tmp/nodir.out" 2>&1 &&
  fail "security.enabled without security.dir started"
grep -q "field security.dir is empty" "$tmp/nodir.out" || { cat "$tmp/nodir.out"; fail "no dir error"; }
echo "PASS: every broken security file stops the process at start with one error"
