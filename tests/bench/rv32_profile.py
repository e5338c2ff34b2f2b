"""Where an estimator update's instructions go on RV32IMC: a flat and inclusive profile per
function, and the soft-float calls (libgcc's __mulsf3, __addsf3, __divsf3, ..., libm's sqrtf)
per update, by the function that makes them.

It runs the benchmark of tests/bench/rv32_bench.py (the same build, rv32_qemu.build(): -Os,
rv32imc, soft-float) in qemu-system-riscv32 on the first samples of BROAD trial 01 (9D; the
estimator reads only the first --samples), with QEMU's log of every translation block it
translates (`-d in_asm`: how many guest instructions each one holds) and of every one it executes
(`-d exec,nochain`: chaining off, so that every block executed is logged). The log goes through a
named pipe into this script, never onto the disk. Each executed block's instructions are
attributed to the function (symbol table of the ELF, riscv64-unknown-elf-nm) that holds its
first address; a shadow call stack (a block starting at a function's first address is a call;
one in a function further down the stack is the return to it) gives the inclusive counts and who
called each float routine. Only what runs inside the estimator's update counts (the root
function: the update the benchmark calls, e.g. AquaKalmanFilterT<float>::update), divided by the
number of its calls. Without -icount (its budgeted blocks would make a block's size ambiguous);
the counts are QEMU's executed guest instructions, the same quantity rv32_bench.py measures with
instret (a few instructions differ: the bench also counts the call and the counter reads).

Functions that -Os inlines into their caller are counted as that caller: the tables show what
the compiled code is made of, by the functions that survive inlining (at -Os most of the core's
template functions and Eigen's kernels stay out of line). Two float tables: the calls each
function makes itself, and the calls made beneath it (inclusive: scalarUpdate's own plus those
of the Eigen kernels it calls), for the functions with the most instructions.

usage (from the repository root, with the project's .venv):
    python tests/bench/rv32_profile.py                         AQUA-KF, the first 100 updates of trial 01 (~1 min)
    python tests/bench/rv32_profile.py --estimator mekf --samples 400 --top 40
    python tests/bench/rv32_profile.py --json profile.json     the table also as JSON
"""

from __future__ import annotations

import argparse
import bisect
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "support"))

import rv32_qemu  # noqa: E402

TRIAL = "01_undisturbed_slow_rotation_A.mat"
# The update the benchmark calls, by estimator (rv32_estimator_bench.cpp); a regular expression on
# the demangled name (both update overloads match; the bench calls the 9D one).
ROOTS = {
    "aqua-kf": r"AquaKalmanFilterT<float>::update\(",
    "mekf": r"MultiplicativeKalmanFilterT<float>::update\(",
}
# The float routines whose calls are counted (libgcc soft-float, picolibc libm).
FLOAT_ROUTINES = re.compile(r"^(__(add|sub|mul|div|neg)sf3|__(eq|ne|lt|le|gt|ge|unord)sf2|__fix(uns)?sfsi|"
                            r"__float(un)?sisf|__extendsfdf2|__truncdfsf2|(__ieee754_)?(sqrt|exp|log|atan2|asin|acos|sin|cos|"
                            r"atan|pow|fabs|floor)f?)$")
NM = "riscv64-unknown-elf-nm"

TRACE = re.compile(rb"^Trace \d+: (0x[0-9a-f]+) \[[0-9a-f]+/([0-9a-f]+)/")
INSN = re.compile(rb"^0x([0-9a-f]+):\s")


def symbols(elf: Path):
    """(starts, ends, names) of the ELF's functions sorted by address, names demangled."""
    out = subprocess.run([NM, "-C", "-S", "-n", "--defined-only", str(elf)], capture_output=True, text=True,
                         check=True).stdout
    table = {}
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) != 4 or parts[2] not in "tTwW":
            continue
        start, size = int(parts[0], 16), int(parts[1], 16)
        name = parts[3]
        if start not in table or size > table[start][0]:
            table[start] = (size, name)
    starts = sorted(table)
    return starts, [s + table[s][0] for s in starts], [table[s][1] for s in starts]


class Profile:
    """Consumes QEMU's in_asm/exec log line by line and keeps the counts."""

    def __init__(self, elf: Path, root: str):
        self.starts, self.ends, self.names = symbols(elf)
        self.root_ids = {i for i, n in enumerate(self.names) if re.search(root, n)}
        if not self.root_ids:
            raise RuntimeError(f"no function matching {root!r} in {elf}")
        self.pending = {}          # pc -> instructions of its latest translation (in_asm)
        self.block_size = {}       # host code pointer of a block -> instructions
        self.block_size_by_pc = {}
        self.stack = []            # shadow call stack of function ids
        self.enter_total = []      # the total when each frame was entered
        self.total = 0             # instructions inside the root
        self.self_count = defaultdict(int)
        self.inclusive = defaultdict(int)
        self.calls = defaultdict(int)
        self.float_calls = defaultdict(int)  # (caller id, routine id) -> calls
        self.float_calls_beneath = defaultdict(int)  # (function on the stack, routine id) -> calls
        self.updates = 0
        self.unknown = 0           # blocks executed whose translation was not seen
        self.stray = 0             # blocks that left the root other than by returning to main
        self._block_pc = None
        self._block_len = 0

    def function_of(self, pc: int) -> int:
        i = bisect.bisect_right(self.starts, pc) - 1
        if i < 0 or pc >= max(self.ends[i], self.starts[i] + 1):
            return -1
        return i

    def _end_translation(self):
        if self._block_pc is not None:
            self.pending[self._block_pc] = self._block_len
            self._block_pc = None

    def line(self, line: bytes):
        m = TRACE.match(line)
        if m is None:
            im = INSN.match(line)
            if im is not None:
                if self._block_pc is None:
                    self._block_pc, self._block_len = int(im.group(1), 16), 0
                self._block_len += 1
            elif line.startswith(b"IN:") or not line.strip():
                self._end_translation()
            return
        self._end_translation()
        host, pc = m.group(1), int(m.group(2), 16)
        size = self.block_size.get(host)
        if size is None or self.pending.get(pc) is not None:
            # First execution of this block since it was (re)translated.
            size = self.pending.pop(pc, None)
            if size is None:
                size = self.block_size_by_pc.get(pc, 1)
                self.unknown += 1
            self.block_size[host] = size
            self.block_size_by_pc[pc] = size
        self.execute(pc, size)

    def execute(self, pc: int, size: int):
        f = self.function_of(pc)
        stack = self.stack
        if f >= 0 and pc == self.starts[f]:
            if not stack and f not in self.root_ids:
                return
            caller = stack[-1] if stack else -1
            if caller == f and f not in self.root_ids:
                pass  # a loop back to the function's first instruction, not a call
            else:
                if not stack:
                    self.updates += 1
                self.calls[f] += 1
                if caller >= 0 and FLOAT_ROUTINES.match(self.names[f]):
                    self.float_calls[(caller, f)] += 1
                    for g in set(stack):
                        self.float_calls_beneath[(g, f)] += 1
                stack.append(f)
                self.enter_total.append(self.total)
        elif not stack:
            return
        elif f != stack[-1]:
            if f in stack:  # the return to a caller further down
                while stack[-1] != f:
                    self._pop()
            elif f >= 0:
                # Not a call and no caller on the stack: the root has returned (into the benchmark's
                # loop). A jump into the middle of another function would look the same; counted.
                if f not in self.root_ids and self.names[f] != "main":
                    self.stray += 1
                while stack:
                    self._pop()
                return
        if not stack:
            return
        self.total += size
        self.self_count[stack[-1]] += size

    def _pop(self):
        f = self.stack.pop()
        entered = self.enter_total.pop()
        if f not in self.stack:  # recursion: count the outermost frame only
            self.inclusive[f] += self.total - entered

    def finish(self):
        while self.stack:
            self._pop()


def run(elf: Path, estimator: str, samples: int, root: str) -> Profile:
    from strapdown.eval import broad  # noqa: E402 (needs the project's .venv)
    directory = broad.default_broad_dir()
    if directory is None or not (directory / TRIAL).exists():
        raise RuntimeError("BROAD not found (STRAPDOWN_BROAD_DIR or ../shared/data/broad)")
    trial = broad.load_trial(directory / TRIAL)
    profile = Profile(elf, root)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        rv32_qemu.write_input(work, estimator, trial.gyr[:samples], trial.acc[:samples], trial.mag[:samples],
                              trial.rate)
        fifo = work / "qemu.log"
        os.mkfifo(fifo)
        command = ["qemu-system-riscv32", "-machine", "virt", "-bios", "none", "-kernel", str(elf), "-nographic",
                   "-monitor", "none", "-serial", "none", "-semihosting-config", "enable=on,target=native",
                   "-d", "in_asm,exec,nochain", "-D", str(fifo)]
        qemu = subprocess.Popen(command, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        outputs = {}
        reader = threading.Thread(target=lambda: outputs.update(zip(("out", "err"), qemu.communicate())))
        reader.start()
        with open(fifo, "rb", buffering=1 << 20) as log:
            for line in log:
                profile.line(line)
        reader.join()
        profile.finish()
        text = (outputs.get("out", b"") + outputs.get("err", b"")).decode(errors="replace")
        if qemu.returncode != 0 or "instructions total=" not in text:
            raise RuntimeError(f"qemu run failed ({qemu.returncode}): {text}")
    return profile


def report(profile: Profile, top: int):
    n = max(profile.updates, 1)
    names = profile.names
    rows = []
    for f in set(profile.self_count) | set(profile.inclusive):
        rows.append({"function": names[f], "calls_per_update": profile.calls[f] / n,
                     "self_per_update": profile.self_count[f] / n, "inclusive_per_update": profile.inclusive[f] / n})
    rows.sort(key=lambda r: -r["inclusive_per_update"])
    floats = defaultdict(lambda: defaultdict(float))
    for (caller, routine), count in profile.float_calls.items():
        floats[names[caller]][names[routine]] += count / n
    beneath = defaultdict(lambda: defaultdict(float))
    for (function, routine), count in profile.float_calls_beneath.items():
        beneath[names[function]][names[routine]] += count / n
    routine_totals = defaultdict(float)
    for per in floats.values():
        for r, c in per.items():
            routine_totals[r] += c
    return {"updates": profile.updates, "instructions_per_update": profile.total / n, "functions": rows,
            "float_calls_by_caller": {k: dict(v) for k, v in floats.items()},
            "float_calls_beneath": {k: dict(v) for k, v in beneath.items()},
            "float_calls_per_update": dict(routine_totals), "blocks_of_unknown_size": profile.unknown,
            "stray_exits": profile.stray}


def short(name: str, width: int = 70) -> str:
    """A readable name: namespaces and Eigen's fixed-size types shortened, parameters dropped."""
    for long, brief in (("strapdown::", ""), ("Eigen::", ""), ("internal::", ""), ("(anonymous namespace)::", ""),
                        ("Matrix<float, 3, 1, 0, 3, 1>", "V3"), ("Matrix<float, 4, 1, 0, 4, 1>", "V4"),
                        ("Matrix<float, 4, 4, 0, 4, 4>", "M4"), ("Matrix<float, 3, 3, 0, 3, 3>", "M3"),
                        (" const", ""), ("generic_dense_assignment_kernel", "assign"), ("evaluator", "ev")):
        name = name.replace(long, brief)
    if name.endswith(")") and "(" in name:  # drop the parameter list (a function's own, the last one)
        depth = 0
        for i in range(len(name) - 1, -1, -1):
            depth += {")": 1, "(": -1}.get(name[i], 0)
            if depth == 0:
                name = name[:i]
                break
    return name if len(name) <= width else name[: width - 1] + "…"


def print_report(result: dict, top: int):
    print(f"updates profiled: {result['updates']}   instructions per update: {result['instructions_per_update']:,.0f}")
    print(f"\n{'inclusive':>10} {'self':>9} {'calls':>7}  function (per update, sorted by inclusive)")
    for row in result["functions"][:top]:
        print(f"{row['inclusive_per_update']:10,.0f} {row['self_per_update']:9,.0f} {row['calls_per_update']:7.2f}  "
              f"{short(row['function'])}")
    routines = sorted(result["float_calls_per_update"].items(), key=lambda kv: -kv[1])
    print("\nfloat routine calls per update:  " + ", ".join(f"{short(r, 30)} {c:.1f}" for r, c in routines))
    columns = [r for r, _ in routines][:9]
    print(f"\nfloat calls per update by caller\n{'caller':70}" + "".join(f"{c.replace('__', '')[:9]:>10}" for c in columns))
    callers = sorted(result["float_calls_by_caller"].items(), key=lambda kv: -sum(kv[1].values()))
    for caller, per in callers:
        print(f"{short(caller, 70):70}" + "".join(f"{per.get(c, 0):10.1f}" for c in columns))
    print(f"\nfloat calls per update made beneath each function (inclusive), the {top} with the most instructions")
    print(f"{'function':70}" + "".join(f"{c.replace('__', '')[:9]:>10}" for c in columns))
    for row in result["functions"][:top]:
        per = result["float_calls_beneath"].get(row["function"])
        if per and not FLOAT_ROUTINES.match(row["function"]):
            print(f"{short(row['function'], 70):70}" + "".join(f"{per.get(c, 0):10.1f}" for c in columns))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--estimator", choices=sorted(ROOTS), default="aqua-kf")
    parser.add_argument("--samples", type=int, default=100, help="first samples of trial 01 (default 100, ~1 min)")
    parser.add_argument("--root", help="regular expression for the root function's demangled name")
    parser.add_argument("--top", type=int, default=30, help="rows of the function table")
    parser.add_argument("--elf", type=Path, help="an ELF already built (default: rv32_qemu's)")
    parser.add_argument("--json", type=Path, help="write the result as JSON too")
    args = parser.parse_args()
    missing = rv32_qemu.missing_tools()
    if missing:
        print(f"rv32_profile: tools missing: {', '.join(missing)}", file=sys.stderr)
        return 1
    if args.elf is not None:
        elf = args.elf
    else:
        rv32_qemu.build()
        elf = rv32_qemu.ELF
    profile = run(elf, args.estimator, args.samples, args.root or ROOTS[args.estimator])
    result = report(profile, args.top)
    print_report(result, args.top)
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
