#!/usr/bin/env python3
"""Where llvmpipe's JIT code spends its time, without symbols.

llvmpipe compiles a kernel to anonymous executable memory, which `perf`
samples but cannot name. This script reads that code out of the running
process and attributes perf's samples to its loops and instructions:

    jit_profile.py dump PID DIR      copy PID's anonymous executable
                                     mappings to DIR (one .bin per mapping)
    jit_profile.py report DIR IPS    fold the samples in IPS (lines of
                                     `perf script -F ip`) onto the code in DIR

The report finds the kernel's copies (llvmpipe emits several identical
copies of a compute kernel; they are found by their outermost loop, the
largest backward jump that occurs at least three times), folds every copy's
samples onto the first, and prints each loop of the kernel (a backward jump
over more than 200 bytes) with its share of the samples, then the share of
the samples on four kinds of instruction: the lane-by-lane gathers that
llvmpipe emits for an indexed load (`vpextrd`/`vpinsrd`/`vmovd` chains),
stack traffic (spills and reloads), branches, and the rest (arithmetic).
scripts/lavapipe_profile.sh runs the whole procedure on a scene.
"""

import bisect
import collections
import os
import re
import subprocess
import sys


def dump(pid, out):
    os.makedirs(out, exist_ok=True)
    regions = []
    with open(f"/proc/{pid}/maps") as maps:
        for line in maps:
            f = line.split()
            # Anonymous executable mappings: no file name, or [anon:...].
            if "x" in f[1] and (len(f) < 6 or f[5].startswith("[anon")):
                lo, hi = (int(x, 16) for x in f[0].split("-"))
                regions.append((lo, hi))
    with open(f"/proc/{pid}/mem", "rb") as mem:
        for lo, hi in regions:
            mem.seek(lo)
            with open(os.path.join(out, f"{lo:x}.bin"), "wb") as b:
                b.write(mem.read(hi - lo))
            print(f"{lo:#x}-{hi:#x} {hi - lo} bytes")


def disassemble(path, vma):
    text = subprocess.run(
        ["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", f"--adjust-vma={vma:#x}", path],
        capture_output=True, text=True, check=True,
    ).stdout
    for line in text.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\t[0-9a-f ]+\t(.*)", line)
        if m:
            yield int(m.group(1), 16), m.group(2).strip()


def kind(ins):
    op = ins.split()[0]
    if op in ("vpextrd", "vpinsrd", "vinserti32x4", "vextracti128"):
        return "indexed loads (lane by lane)"
    if op == "vmovd" and ("(%r" in ins or re.search(r"%xmm\d+,%r", ins)):
        return "indexed loads (lane by lane)"
    if op.startswith("j") or op in ("test", "cmp"):
        return "branches"
    if "(%rsp)" in ins:
        return "stack (spills, reloads)"
    return "arithmetic and other"


def report(code_dir, ips_path):
    regions = {int(f.split(".")[0], 16): os.path.join(code_dir, f) for f in os.listdir(code_dir) if f.endswith(".bin")}
    spans = sorted((lo, lo + os.path.getsize(p)) for lo, p in regions.items())
    samples = collections.Counter()
    total = 0
    with open(ips_path) as ips:
        for line in ips:
            if not line.strip():
                continue
            ip = int(line.split()[0], 16)
            total += 1
            k = bisect.bisect_right(spans, (ip, float("inf"))) - 1
            if k >= 0 and spans[k][0] <= ip < spans[k][1]:
                samples[ip] += 1
    code = {}
    for lo, p in regions.items():
        code.update(disassemble(p, lo))
    addrs = sorted(code)
    loops = []
    for a in addrs:
        m = re.match(r"j\w+\s+0x([0-9a-f]+)", code[a])
        target = int(m.group(1), 16) if m else a
        if a - target > 200:
            loops.append((target, a))
    sizes = collections.Counter(a - t for t, a in loops)
    outer = max((s for s, n in sizes.items() if n >= 3), default=None)
    print(f"{total} samples, {sum(samples.values())} in the dumped JIT code")
    if outer is not None:
        # Copies of the kernel hold most samples; a small loop that merely
        # repeats (as on Mesa 25) does not.
        starts = sorted(t for t, a in loops if a - t == outer)
        held = sum(n for ip, n in samples.items() if any(t <= ip < t + outer for t in starts))
        if held < 0.5 * sum(samples.values()):
            outer = None
    if outer is None:
        # Mesa 25's llvmpipe maps fewer copies: no loop repeats three
        # times. Report the sampled code as it is, by loop and by kind.
        print("no repeated kernel copies (as on Mesa 25): the samples unfolded")
        n_all = sum(samples.values())
        for t, a in sorted(set(loops)):
            n = sum(v for ip, v in samples.items() if t <= ip < a)
            if n >= 0.02 * n_all:
                count = sum(1 for x in addrs if t <= x < a)
                print(f"  loop {t:x}..{a:x} ({a - t:6d} bytes, {count:5d} instructions): {100 * n / n_all:5.1f} %")
        kinds = collections.Counter()
        ops = collections.Counter()
        for ip, n in samples.items():
            if ip in code:
                kinds[kind(code[ip])] += n
                ops[code[ip].split()[0]] += n
        for k, n in kinds.most_common():
            print(f"  {k:<30} {100 * n / n_all:5.1f} %")
        print("  most sampled instructions: " + ", ".join(f"{o} {100 * n / n_all:.1f} %" for o, n in ops.most_common(12)))
        gathers = sum(n for o, n in ops.items() if o.startswith("vpgather") or o.startswith("vgather"))
        print(f"  hardware gathers (vpgather*/vgather*): {100 * gathers / max(n_all, 1):.1f} % of the samples")
        return
    starts = sorted(t for t, a in loops if a - t == outer)
    folded = collections.Counter()
    for ip, n in samples.items():
        k = bisect.bisect_right(starts, ip) - 1
        if k >= 0 and ip - starts[k] < outer:
            folded[ip - starts[k]] += n
    s0 = starts[0]
    n_all = sum(folded.values())
    print(f"{len(starts)} copies of a kernel loop of {outer} bytes; {n_all} samples in them")
    for t, a in sorted({(t - s0, a - s0) for t, a in loops if s0 <= t < s0 + outer}):
        n = sum(v for o, v in folded.items() if t <= o < a)
        if n >= 0.01 * n_all:
            count = sum(1 for x in addrs if s0 + t <= x < s0 + a)
            print(f"  loop +{t:05x}..+{a:05x} ({a - t:6d} bytes, {count:5d} instructions): {100 * n / n_all:5.1f} %")
    kinds = collections.Counter()
    for o, n in folded.items():
        if s0 + o in code:
            kinds[kind(code[s0 + o])] += n
    for k, n in kinds.most_common():
        print(f"  {k:<30} {100 * n / n_all:5.1f} %")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "dump":
        dump(int(sys.argv[2]), sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "report":
        report(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
