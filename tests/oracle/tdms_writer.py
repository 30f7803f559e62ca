"""A small NI TDMS writer, written from NI's published "TDMS file format internal
structure" (lead-in, ToC bits, metadata, raw data index, chunks), independent of
pdrig's reader, for its tests. Writes one of the cases below and prints, as JSON, what
a reader must find: per group its properties and per channel its values (as the
float64 the stored type converts to exactly).

usage: tdms_writer.py CASE OUT.tdms
cases:
  plain        one segment, non-interleaved, float64 x/y/z at 5 kHz (wf_increment,
               unit_string), group properties speed_rpm / filling_rate, a string
               channel in between (skipped by importers of numbers), two chunks
  interleaved  one segment, interleaved float32, four channels a1..a4 (-> 2 sensors)
  segments     five segments: new object list with int16 channels; raw data only
               (metadata repeated); big endian metadata changing the count (two
               chunks) and adding a property; raw index "same as before" (0); a new
               object list with a second group (a quote in its name)
  no_rate      float64 channels without wf_increment
Broken files: trunc_lead_in, bad_tag, bad_version, trunc_raw, bad_chunks, trunc_meta,
  incomplete (next segment offset all ones)
"""
import json
import struct
import sys

TOC_META, TOC_NEW_LIST, TOC_RAW, TOC_INTERLEAVED, TOC_BIG = 1 << 1, 1 << 2, 1 << 3, 1 << 5, 1 << 6
T_I16, T_I32, T_F32, T_F64, T_STR, T_U32 = 2, 3, 9, 10, 0x20, 7
FMT = {T_I16: "h", T_I32: "i", T_F32: "f", T_F64: "d", T_U32: "I"}


class Seg:
    def __init__(self, big=False):
        self.e = ">" if big else "<"
        self.big = big

    def u32(self, v):
        return struct.pack(self.e + "I", v)

    def u64(self, v):
        return struct.pack(self.e + "Q", v)

    def s(self, text):
        b = text.encode()
        return self.u32(len(b)) + b

    def prop(self, name, value):
        if isinstance(value, str):
            return self.s(name) + self.u32(T_STR) + self.s(value)
        if isinstance(value, int):
            return self.s(name) + self.u32(T_I32) + struct.pack(self.e + "i", value)
        return self.s(name) + self.u32(T_F64) + struct.pack(self.e + "d", value)

    def obj(self, path, index, props):
        """index: None (no raw data), 0 (same as before) or (type, count[, bytes])."""
        out = self.s(path)
        if index is None:
            out += self.u32(0xFFFFFFFF)
        elif index == 0:
            out += self.u32(0)
        elif index[0] == T_STR:
            out += self.u32(28) + self.u32(T_STR) + self.u32(1) + self.u64(index[1]) + self.u64(index[2])
        else:
            out += self.u32(20) + self.u32(index[0]) + self.u32(1) + self.u64(index[1])
        out += self.u32(len(props)) + b"".join(self.prop(k, v) for k, v in props.items())
        return out

    def values(self, type_, vals):
        return b"".join(struct.pack(self.e + FMT[type_], v) for v in vals)

    def build(self, toc, objects, raw, version=4713, next_override=None):
        meta = (self.u32(len(objects)) + b"".join(objects)) if objects is not None else b""
        if self.big:
            toc |= TOC_BIG
        if objects is not None:
            toc |= TOC_META
        if raw:
            toc |= TOC_RAW
        nxt = len(meta) + len(raw) if next_override is None else next_override
        lead = b"TDSm" + struct.pack("<IIQQ", toc, version, nxt, len(meta))
        return lead + meta + raw


def path(g, c=None):
    q = lambda n: "'" + n.replace("'", "''") + "'"
    return "/" + q(g) + ("" if c is None else "/" + q(c))


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def plain():
    s = Seg()
    n = 50
    x = [0.001 * k * k - 0.3 for k in range(2 * n)]
    y = [(-1) ** k * 0.25 * k for k in range(2 * n)]
    z = [1.0 / (k + 1) for k in range(2 * n)]
    g = "300rpm-88%"
    ch = {"wf_increment": 1.0 / 5000, "unit_string": "m/s^2", "wf_start_offset": 0.0}
    strings = [b"ok", b"note"]
    str_raw = s.u32(2) + s.u32(6) + b"".join(strings)
    objs = [s.obj("/", None, {"name": "bench"}),
            s.obj(path(g), None, {"speed_rpm": 300.0, "filling_rate": 0.88}),
            s.obj(path(g, "x"), (T_F64, n), ch),
            s.obj(path(g, "note"), (T_STR, 2, len(str_raw)), {}),
            s.obj(path(g, "y"), (T_F64, n), ch),
            s.obj(path(g, "z"), (T_F64, n), ch)]
    raw = b""
    for c in range(2):
        sl = slice(c * n, (c + 1) * n)
        raw += s.values(T_F64, x[sl]) + str_raw + s.values(T_F64, y[sl]) + s.values(T_F64, z[sl])
    data = s.build(TOC_NEW_LIST, objs, raw)
    return data, {g: {"props": {"speed_rpm": 300.0, "filling_rate": 0.88},
                      "channels": {"x": x, "y": y, "z": z}}}


def interleaved():
    s = Seg()
    n = 40
    chans = {"a%d" % i: [f32(0.1 * i + 0.01 * k) for k in range(n)] for i in range(1, 5)}
    g = "run b"
    ch = {"wf_increment": 1.0 / 2560, "unit_string": "V"}
    objs = [s.obj(path(g), None, {})] + [s.obj(path(g, c), (T_F32, n), ch) for c in chans]
    raw = b"".join(s.values(T_F32, [chans[c][k] for c in chans]) for k in range(n))
    return s.build(TOC_NEW_LIST | TOC_INTERLEAVED, objs, raw), {g: {"props": {}, "channels": chans}}


def segments():
    out = b""
    g1, g2 = "g1", "g'2"
    a, b = [], []
    ch = {"wf_increment": 0.001, "unit_string": "g"}
    s = Seg()
    a1, b1 = list(range(0, 10)), list(range(100, 110))
    out += s.build(TOC_NEW_LIST, [s.obj(path(g1), None, {}), s.obj(path(g1, "a"), (T_I16, 10), ch),
                                  s.obj(path(g1, "b"), (T_I16, 10), ch)],
                   s.values(T_I16, a1) + s.values(T_I16, b1))
    a += a1
    b += b1
    a2, b2 = list(range(10, 20)), list(range(110, 120))
    out += s.build(0, None, s.values(T_I16, a2) + s.values(T_I16, b2))
    a += a2
    b += b2
    sb = Seg(big=True)
    a3, b3 = list(range(-5, 5)), list(range(-300, -290))
    # chunked twice: each chunk holds 5 values of a and 5 of b
    objs = [sb.obj(path(g1, "a"), (T_I16, 5), {"note": "changed count"}), sb.obj(path(g1, "b"), (T_I16, 5), {})]
    raw = sb.values(T_I16, a3[:5]) + sb.values(T_I16, b3[:5]) + sb.values(T_I16, a3[5:]) + sb.values(T_I16, b3[5:])
    out += sb.build(0, objs, raw)
    a += a3
    b += b3
    a4, b4 = list(range(1000, 1005)), list(range(2000, 2005))
    # metadata naming both with raw index "same as before" (5 values from segment 3)
    out += s.build(0, [s.obj(path(g1, "a"), 0, {}), s.obj(path(g1, "b"), 0, {})],
                   s.values(T_I16, a4) + s.values(T_I16, b4))
    a += a4
    b += b4
    c = [float(k) for k in range(8)]
    d = [float(-k) for k in range(8)]
    out += s.build(TOC_NEW_LIST, [s.obj(path(g2), None, {"speed_rpm": 600.0}),
                                  s.obj(path(g2, "a"), (T_F64, 8), ch), s.obj(path(g2, "b"), (T_F64, 8), ch)],
                   s.values(T_F64, c) + s.values(T_F64, d))
    return out, {g1: {"props": {}, "channels": {"a": a, "b": b}},
                 g2: {"props": {"speed_rpm": 600.0}, "channels": {"a": c, "b": d}}}


def no_rate():
    s = Seg()
    x = [1.5, 2.5, 3.5]
    objs = [s.obj(path("g"), None, {}), s.obj(path("g", "x"), (T_F64, 3), {})]
    return s.build(TOC_NEW_LIST, objs, s.values(T_F64, x)), {"g": {"props": {}, "channels": {"x": x}}}


def broken(case):
    data, _ = plain()
    if case == "trunc_lead_in":
        return data[:20]
    if case == "bad_tag":
        return b"TDSh" + data[4:]
    if case == "bad_version":
        return data[:8] + struct.pack("<I", 4711) + data[12:]
    if case == "trunc_raw":
        return data[:-100]
    if case == "trunc_meta":
        meta_len = struct.unpack("<Q", data[20:28])[0]
        return data[:28 + meta_len // 2]
    if case == "bad_chunks":
        nxt = struct.unpack("<Q", data[12:20])[0]
        return data[:12] + struct.pack("<Q", nxt - 8) + data[20:-8]
    if case == "incomplete":
        return data[:12] + struct.pack("<Q", 0xFFFFFFFFFFFFFFFF) + data[20:]
    raise SystemExit("unknown case " + case)


def main(case, out):
    makers = {"plain": plain, "interleaved": interleaved, "segments": segments, "no_rate": no_rate}
    if case in makers:
        data, want = makers[case]()
    else:
        data, want = broken(case), {}
    with open(out, "wb") as f:
        f.write(data)
    print(json.dumps(want))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
