#!/usr/bin/env python3
"""What a loopback capture of a uavloc run shows in plaintext (secure_capture.sh).

    secure_pcap.py FILE.pcap [--expect-plaintext]

Walks every RTPS message in the UDP datagrams of a pcap file (tcpdump -w) and
counts (1) DATA / DATA_FRAG submessages outside any SRTPS (RTPS-protection)
envelope, by writer: SPDP participant announcements and the stateless
authentication handshake are plaintext by design in DDS Security; any other
plaintext DATA is discovery or user data an eavesdropper can read; (2) the
topic names (uavloc/...) and type names (uavloc::wire::...) anywhere in a
datagram. Exits 0 when nothing but SPDP and handshakes is plaintext and no name
appears (or, with --expect-plaintext, when both do appear: the insecure
control), 1 otherwise, 2 on a bad file.
"""
import struct
import sys

DATA, DATA_FRAG, SRTPS_PREFIX = 0x15, 0x16, 0x33
BY_DESIGN = {0x000100C2: "spdp", 0x000201C3: "handshake"}  # SPDP writer, stateless writer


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
            ip = {1: 14, 113: 16, 101: 0, 0: 4}.get(link)  # EN10MB, LINUX_SLL, RAW, NULL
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
    n = rtps = protected = topic_hits = type_hits = 0
    plain = {}
    try:
        for d in datagrams(sys.argv[1]):
            n += 1
            topic_hits += d.count(b"uavloc/")
            type_hits += d.count(b"uavloc::wire")
            if not d.startswith(b"RTPS"):
                continue
            rtps += 1
            for sid, flags, body in submessages(d):
                if sid == SRTPS_PREFIX:
                    protected += 1
                    break  # the rest of this message is the encrypted envelope
                if sid in (DATA, DATA_FRAG) and len(body) >= 12:
                    writer = struct.unpack(">I", body[8:12])[0]
                    kind = BY_DESIGN.get(writer, "other")
                    plain[kind] = plain.get(kind, 0) + 1
    except (OSError, ValueError) as e:
        print(f"secure_pcap: {sys.argv[1]}: {e}", file=sys.stderr)
        return 2
    other = plain.get("other", 0)
    print(f"capture: {n} datagrams, {rtps} RTPS messages, {protected} RTPS-protected; plaintext "
          f"DATA: {plain.get('spdp', 0)} SPDP, {plain.get('handshake', 0)} handshake, "
          f"{other} other; topic names {topic_hits}, type names {type_hits}")
    if rtps == 0:
        print("secure_pcap: no RTPS traffic captured", file=sys.stderr)
        return 1
    leak = other > 0 or topic_hits > 0 or type_hits > 0
    if expect_plain:
        return 0 if other > 0 and topic_hits > 0 and type_hits > 0 else 1
    return 1 if leak else 0


if __name__ == "__main__":
    sys.exit(main())
