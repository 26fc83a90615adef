#!/usr/bin/env python3
"""The enumerator naming check over host/, hil/, protocol/ and firmware/ (scripts/lint --naming).

clang-tidy's readability-identifier-naming (options in .clang-tidy: enumerators in snake_case)
runs on one translation unit per file that declares an enum: the file itself when it is a
compiled source, else the first compiled source that includes the header (the header filter
of .clang-tidy then reports what the header declares). A header that no compiled source
includes is named as an error, so the check cannot silently pass over a file.

usage: lint-naming.py BUILD_DIR... [-j N]

Several build folders may be given (the default preset's, then the firmware preset's for the
board code, which only the cross build compiles); a unit is taken from the first that compiles
it. For a cross build (arm-none-eabi-g++) clang-tidy is given the target and the cross
compiler's own include folders.
"""
import json
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

ROOTS = ("host/", "hil/", "protocol/", "firmware/")
ENUM = re.compile(r"^\s*enum\b", re.M)


def cross_arguments(db) -> list:
    """--target and the include folders of a cross compiler (none for the host's)."""
    if not db:
        return []
    first = db[0]
    command = first.get("arguments") or first["command"].split()
    compiler = command[0]
    if "arm-none-eabi" not in os.path.basename(compiler):
        return []
    flags = [a for a in command if a.startswith(("-mcpu", "-mthumb", "-mfloat-abi", "-mfpu"))]
    probe = subprocess.run([compiler, *flags, "-xc++", "-E", "-v", "-"], input="",
                           capture_output=True, text=True)
    lines = probe.stderr.splitlines()
    # GCC's arm_acle.h (fw/fixed.hpp's DSP path) does not parse under clang: the check reads
    # the portable path instead, which declares the same names.
    target = ["--extra-arg=--target=arm-none-eabi", "--extra-arg=-U__ARM_FEATURE_DSP"]
    try:
        start = lines.index("#include <...> search starts here:") + 1
        end = lines.index("End of search list.")
    except ValueError:
        return target
    return target + [
        f"--extra-arg=-isystem{line.strip()}" for line in lines[start:end]]


def main() -> int:
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if args else 2
    jobs = os.cpu_count() or 1
    if "-j" in args:
        at = args.index("-j")
        jobs = int(args[at + 1])
        del args[at:at + 2]
    builds = args
    root = subprocess.check_output(["git", "rev-parse", "--show-toplevel"], text=True).strip()
    compiled = {}  # source (relative to root) -> the build folder that compiles it
    extra = {}  # build folder -> clang-tidy arguments it needs
    for build in builds:
        db_path = os.path.join(build, "compile_commands.json")
        try:
            with open(db_path, encoding="utf-8") as f:
                db = json.load(f)
        except (OSError, ValueError) as e:
            print(f"lint-naming: cannot read {db_path}: {e} (configure and build that preset "
                  "first)", file=sys.stderr)
            return 2
        extra[build] = cross_arguments(db)
        for e in db:
            compiled.setdefault(os.path.relpath(os.path.realpath(e["file"]), root), build)
    tracked = subprocess.check_output(["git", "ls-files", *ROOTS], cwd=root, text=True).split()
    sources = [f for f in tracked if f.endswith((".cpp", ".hpp", ".h", ".c"))]
    declaring = []
    for f in sources:
        with open(os.path.join(root, f), encoding="utf-8", errors="replace") as fh:
            if ENUM.search(fh.read()):
                declaring.append(f)
    # Who includes what, by the path after include/ ("vergence/slam/filter.hpp"), over every
    # tracked file, so that a header reached only through other headers finds its unit too.
    includers = {}
    for f in sorted(set(sources) | set(compiled)):
        try:
            with open(os.path.join(root, f), encoding="utf-8", errors="replace") as fh:
                text = fh.read()
        except OSError:
            continue
        for inc in re.findall(r'^\s*#\s*include\s+"([^"]+)"', text, re.M):
            includers.setdefault(inc, []).append(f)

    def key_of(f: str) -> str:
        return f.split("/include/", 1)[1] if "/include/" in f else os.path.basename(f)

    def unit_for(f: str):
        seen, queue = {f}, [f]
        while queue:
            current = queue.pop(0)
            if current in compiled:
                return current
            for user in includers.get(key_of(current), []):
                if user not in seen:
                    seen.add(user)
                    queue.append(user)
        return None

    units, orphans = set(), []
    for f in declaring:
        unit = unit_for(f)
        if unit:
            units.add(unit)
        else:
            orphans.append(f)
    if orphans:
        for f in orphans:
            print(f"lint-naming: {f} declares an enum but no source compiled in "
                  f"{' or '.join(builds)} includes it", file=sys.stderr)
        return 1

    def tidy(unit: str):
        build = compiled[unit]
        r = subprocess.run(
            ["clang-tidy", "-p", build, "--quiet", "--checks=-*,readability-identifier-naming",
             *extra[build], os.path.join(root, unit)],
            cwd=root, capture_output=True, text=True)
        return unit, r.returncode, r.stdout + r.stderr

    failed = 0
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for unit, rc, out in pool.map(tidy, sorted(units)):
            if rc != 0:
                failed += 1
                print(f"lint-naming: {unit}:\n{out}", file=sys.stderr)
    print(f"lint-naming: enumerators checked in {len(declaring)} files through {len(units)} "
          f"translation units; {failed} with findings")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
