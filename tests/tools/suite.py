#!/usr/bin/env python3
"""suite.py: sdgc and its companion tools behave as one suite.

Every program of the suite, run as built:
  - --version prints "PROGRAM VERSION" alone on standard output, exit 0;
  - --help prints "usage: PROGRAM ..." on standard output, naming
    --version and --help, with nothing on standard error, exit 0;
  - an unknown option, a missing value and no arguments at all are usage
    errors: exit 2, nothing on standard output, and on standard error
    "PROGRAM: ..." then "Try 'PROGRAM --help' for more information.";
  - a short letter means the same long option in every program that has
    it (read from the --help texts: "-s, --split" in one and
    "-s, --segment" in another is a failure);
and every man page: its EXIT STATUS lists only statuses of the one table
all programs share (sdgc(1)), each page lists the ones its program uses,
and sdgc(1)'s SEE ALSO names every program's page."""
import os
import re
import subprocess
import sys

ROOT = os.environ.get("SDGC_SOURCE_ROOT", ".")
VERSION = os.environ.get("SDGC_VERSION")
SDGC = os.environ.get("SDGC")
TOOLS = os.environ.get("SDGC_TOOLS")
PROGRAMS = ["sdgc", "sdgc-merge", "sdgc-bench", "sdgc-eval", "sdgc-coco", "sdgc-yolo", "sdgc-preview",
            "sdgc-report", "sdgc-split"]
# The statuses every program shares (cli.h, sdgc(1)).
SHARED_STATUSES = {0, 1, 2, 65, 66, 73, 74, 75, 130, 141, 143}
# Each program's own statuses, as its page must list them.
USES = {
    "sdgc": {0, 1, 2, 65, 73, 74, 130, 141, 143},
    "sdgc-merge": {0, 2, 65, 66, 73, 74, 75},
    "sdgc-bench": {0, 1, 2, 65, 66, 74},
    "sdgc-eval": {0, 1, 2, 65, 66, 74},
    "sdgc-coco": {0, 1, 2, 65, 66, 74},
    "sdgc-yolo": {0, 1, 2, 65, 66, 74},
    "sdgc-preview": {0, 1, 2, 65, 66, 74},
    "sdgc-report": {0, 1, 2, 65, 66, 74},
    "sdgc-split": {0, 1, 2, 65, 66, 74},
}


# An option of each program that needs a value.
VALUED = {"sdgc": "-o", "sdgc-merge": "-n", "sdgc-bench": "-n", "sdgc-eval": "-c", "sdgc-coco": "-o",
          "sdgc-yolo": "-o", "sdgc-preview": "-o", "sdgc-report": "-o", "sdgc-split": "-o"}


def path_of(program):
    return SDGC if program == "sdgc" else os.path.join(TOOLS, program)


def run(program, *args):
    return subprocess.run([path_of(program), *args], capture_output=True, text=True, timeout=60)


def every_program_prints_its_version(problems):
    for p in PROGRAMS:
        r = run(p, "--version")
        if (r.returncode, r.stdout, r.stderr) != (0, f"{p} {VERSION}\n", ""):
            problems.append(f"{p} --version: {r.returncode}, {r.stdout!r}, {r.stderr!r}")


def every_program_prints_its_help_on_stdout(problems):
    for p in PROGRAMS:
        r = run(p, "--help")
        if r.returncode != 0 or r.stderr or not r.stdout.startswith(f"usage: {p} "):
            problems.append(f"{p} --help: {r.returncode}, {r.stdout[:60]!r}, {r.stderr!r}")
        for option in ("--version", "--help"):
            if option not in r.stdout:
                problems.append(f"{p} --help does not name {option}")


def usage_errors_exit_2_the_same_way(problems):
    for p in PROGRAMS:
        cases = [(["--no-such-option"], "unknown option '--no-such-option'"),
                 ([VALUED[p]], f"option '{VALUED[p]}' needs a value")]
        if p != "sdgc-bench":  # which, given nothing, benchmarks the office example
            cases.append(([], ""))
        for args, what in cases:
            r = run(p, *args)
            lines = r.stderr.splitlines()
            ok = (r.returncode == 2 and r.stdout == "" and len(lines) == 2 and lines[0].startswith(f"{p}: ")
                  and what in lines[0] and lines[1] == f"Try '{p} --help' for more information.")
            if not ok:
                problems.append(f"{p} {' '.join(args)}: {r.returncode}, {r.stdout!r}, {r.stderr!r}")


def each_letter_means_one_option_everywhere(problems):
    meaning = {}
    for p in PROGRAMS:
        for letter, long in re.findall(r"^\s+-(\w), --([\w-]+)", run(p, "--help").stdout, re.M):
            meaning.setdefault(letter, {}).setdefault(long, []).append(p)
    for letter, longs in sorted(meaning.items()):
        if len(longs) > 1:
            problems.append(f"-{letter} means " + " and ".join(f"--{k} in {', '.join(v)}"
                                                              for k, v in sorted(longs.items())))
    if "j" not in meaning or "n" not in meaning:
        problems.append("no -j or -n found in the help texts: the pattern no longer reads them")


def man_section(text, name):
    m = re.search(rf"^\.SH {name}\n(.*?)(?=^\.SH |\Z)", text, re.M | re.S)
    return m[1] if m else ""


def man_pages_share_one_exit_status_table(problems):
    for p in PROGRAMS:
        with open(os.path.join(ROOT, "man", p + ".1")) as f:
            section = man_section(f.read(), "EXIT STATUS")
        listed = {int(s) for s in re.findall(r"^\.B (\d+)$", section, re.M)}
        if not listed <= SHARED_STATUSES:
            problems.append(f"{p}(1) lists statuses outside the shared table: {sorted(listed - SHARED_STATUSES)}")
        if listed != USES[p]:
            problems.append(f"{p}(1) EXIT STATUS lists {sorted(listed)}, the program uses {sorted(USES[p])}")


def sdgc_see_also_names_every_program(problems):
    with open(os.path.join(ROOT, "man", "sdgc.1")) as f:
        see_also = man_section(f.read(), "SEE ALSO")
    for p in PROGRAMS[1:]:
        if f".BR {p} (1)" not in see_also:
            problems.append(f"sdgc(1) SEE ALSO does not name {p}(1)")


CHECKS = [every_program_prints_its_version, every_program_prints_its_help_on_stdout,
          usage_errors_exit_2_the_same_way, each_letter_means_one_option_everywhere,
          man_pages_share_one_exit_status_table, sdgc_see_also_names_every_program]


def main():
    if not (SDGC and TOOLS and VERSION):
        print("suite: SDGC, SDGC_TOOLS and SDGC_VERSION are not set (run it through meson test)")
        return 77
    failed = 0
    for check in CHECKS:
        problems = []
        check(problems)
        print(("FAIL " if problems else "ok   ") + check.__name__)
        for problem in problems:
            print("     " + problem)
        failed += bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
