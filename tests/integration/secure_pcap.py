#!/usr/bin/env python3
"""What a loopback capture of a uavloc run shows in plaintext (secure_capture.sh).

    secure_pcap.py FILE.pcap [--expect-plaintext]

Walks every RTPS message in the UDP datagrams of a pcap file (tcpdump -w) and
counts (1) DATA / DATA_FRAG submessages outside any SRTPS (RTPS-protection)
envelope, by writer: SPDP participant announcements and the stateless
authentication handshake are plaintext by design in DDS Security; any other
plaintext DATA is discovery or user data an eavesdropper can read, except
key-only notices (dispose / unregister: a GUID) and participant liveliness
messages (a GUID prefix), counted apart (Cyclone DDS 0.10 sends a few of both
outside RTPS protection); (2) the
topic names (uavloc/...) and type names (uavloc::wire::...) in a datagram. Exits 0 when nothing but SPDP and handshakes is plaintext and no name
appears (or, with --expect-plaintext, when both do appear: the insecure
control), 1 otherwise, 2 on a bad file.
"""
import struct
import sys

DATA, DATA_FRAG, SRTPS_PREFIX, SEC_PREFIX = 0x15, 0x16, 0x33, 0x31
BY_DESIGN = {0x000100C2: "spdp", 0x000201C3: "handshake"}  # SPDP writer, stateless writer
P2P_LIVELINESS = 0x000200C2  # ParticipantMessageData: a participant GUID prefix and a kind


def datagrams(path):
    with open(path, "rb") as f:
        head = f.read(24)
        if len(head) < 24:
            raise ValueError("not a pcap file")
        magic = struct.unpack("<I", head[:4])[0]
        endian = {0xA1B2C3D4: "<", 0xA1B23C4D: "<", 0xD4C3B2A1: ">", 0x4D3CB2A1: ">"}.get(magic)
        if endian is None:
            raise ValueError("not a pcap file (pcapng? use tcpdump -w)")
        link = struct.unpack(endian + "I", head[20:24])[0]
        while True:
            rec = f.read(16)
            if len(rec) < 16:
                return
            incl = struct.unpack(endian + "IIII", rec)[2]
            pkt = f.read(incl)
            ip = {1: 14, 113: 16, 276: 20, 101: 0, 0: 4}.get(link)  # EN10MB, LINUX_SLL(2), RAW, NULL
            if ip is None:
                raise ValueError(f"link type {link} not handled")
            pkt = pkt[ip:]
            if not pkt:
                continue
            if pkt[0] >> 4 == 4:
                ihl, proto = (pkt[0] & 15) * 4, pkt[9]
            elif pkt[0] >> 4 == 6:
                ihl, proto = 40, pkt[6]
            else:
                continue
            if proto == 17:
                yield pkt[ihl + 8:]


def submessages(msg):
    """(id, flags, body) of each submessage of one RTPS message."""
    at = 20
    while at + 4 <= len(msg):
        sid, flags = msg[at], msg[at + 1]
        length = struct.unpack("<H" if flags & 1 else ">H", msg[at + 2:at + 4])[0]
        end = len(msg) if length == 0 else at + 4 + length
        yield sid, flags, msg[at + 4:end]
        at = end


def main():
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    expect_plain = "--expect-plaintext" in sys.argv[2:]
    n = rtps = protected = sec_sub = topic_hits = type_hits = handshake_names = 0
    plain = {}
    try:
        for d in datagrams(sys.argv[1]):
            n += 1
            kinds = set()
            if d.startswith(b"RTPS"):
                rtps += 1
                for sid, flags, body in submessages(d):
                    if sid == SRTPS_PREFIX:
                        protected += 1
                        break  # the rest of this message is the encrypted envelope
                    if sid == SEC_PREFIX:  # an encrypted submessage follows (key exchange)
                        sec_sub += 1
                    if sid in (DATA, DATA_FRAG) and len(body) >= 12:
                        writer = struct.unpack(">I", body[8:12])[0]
                        kind = BY_DESIGN.get(writer, "other")
                        if kind == "other" and sid == DATA and not flags & 0x04:
                            kind = "key-only"  # dispose / unregister: a key hash (a GUID), no data
                        elif kind == "other" and writer == P2P_LIVELINESS:
                            kind = "liveliness"
                        plain[kind] = plain.get(kind, 0) + 1
                        kinds.add(kind)
            names = d.count(b"uavloc/"), d.count(b"uavloc::wire")
            if kinds and kinds <= {"handshake"}:
                # The handshake carries each side's signed permissions document
                # (c.perm, DDS Security 1.1 §9.3.2): the topic names it grants.
                handshake_names += sum(names)
            else:
                topic_hits += names[0]
                type_hits += names[1]
    except (OSError, ValueError) as e:
        print(f"secure_pcap: {sys.argv[1]}: {e}", file=sys.stderr)
        return 2
    other = plain.get("other", 0)
    print(f"capture: {n} datagrams, {rtps} RTPS messages, {protected} RTPS-protected, "
          f"{sec_sub} encrypted submessages elsewhere; plaintext "
          f"DATA: {plain.get('spdp', 0)} SPDP, {plain.get('handshake', 0)} handshake, "
          f"{plain.get('key-only', 0)} key-only, {plain.get('liveliness', 0)} liveliness, "
          f"{other} other; topic names {topic_hits}, type names {type_hits} (and {handshake_names} "
          f"topic names in the permissions documents the handshakes carry)")
    if rtps == 0:
        print("secure_pcap: no RTPS traffic captured", file=sys.stderr)
        return 1
    leak = other > 0 or topic_hits > 0 or type_hits > 0
    if expect_plain:
        return 0 if other > 0 and topic_hits > 0 and type_hits > 0 else 1
    return 1 if leak else 0


if __name__ == "__main__":
    sys.exit(main())
