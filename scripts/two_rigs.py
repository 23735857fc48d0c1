#!/usr/bin/env python3
# Two rigs scanning a room at once, from a one-rig scan (scripts/quality.sh sets writes OUT/two
# with it): a second rig "rg2" walks every pass backwards, the same frames in reverse order
# stamped with the forward frames' utime and seq, its frames interleaved with the first rig's on
# one bus. The room, its changes and so the ground truth stay the scan's.
#
#   scripts/two_rigs.py IN.lcmlog OUT.lcmlog
#
# Reads and writes the LCM log format directly (sync word, event number, utime, channel and
# data lengths); rgbd_frame_t begins with its fingerprint, utime, rig_id, session_id and seq,
# so the second rig's fields are rewritten in place (rig ids of three characters).
import struct, sys, collections
src, dst = sys.argv[1], sys.argv[2]
ev = []
with open(src, 'rb') as f:
    data = f.read()
i = 0
while i < len(data):
    sync, num, ut, clen, dlen = struct.unpack('>IqqII', data[i:i+28]); i += 28
    ch = data[i:i+clen]; i += clen
    msg = data[i:i+dlen]; i += dlen
    ev.append((ut, ch, msg))
def fields(msg):
    o = 8
    utime = struct.unpack('>q', msg[o:o+8])[0]; o += 8
    n = struct.unpack('>i', msg[o:o+4])[0]; rig = msg[o+4:o+4+n-1]; rig_at = o; o += 4 + n
    n = struct.unpack('>i', msg[o:o+4])[0]; ses = msg[o+4:o+4+n-1]; o += 4 + n
    seq_at = o
    return utime, rig, rig_at, ses, seq_at
bypass = collections.OrderedDict()
for ut, ch, msg in ev:
    u, rig, rig_at, ses, seq_at = fields(msg)
    assert rig == b'sim', rig
    bypass.setdefault(ses, []).append((ut, ch, msg))
out = []
for ses, frames in bypass.items():
    rev = frames[::-1]
    for (ut, ch, msg), (_, _, rmsg) in zip(frames, rev):
        out.append((ut, ch, msg))
        u, rig, rig_at, s2, seq_at = fields(rmsg)
        fu, _, _, _, fseq_at = fields(msg)
        m = bytearray(rmsg)
        m[8:16] = struct.pack('>q', fu)
        m[rig_at+4:rig_at+7] = b'rg2'
        m[seq_at:seq_at+8] = msg[fseq_at:fseq_at+8]
        out.append((ut, ch, bytes(m)))
with open(dst, 'wb') as f:
    for n, (ut, ch, msg) in enumerate(out):
        f.write(struct.pack('>IqqII', 0xEDA1DA01, n, ut, len(ch), len(msg)) + ch + msg)
print(len(out), 'events,', len(bypass), 'passes')
