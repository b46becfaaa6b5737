#!/usr/bin/env python3
"""Generate docs/config.md, the reference of every configuration key.

Keys, defaults and meanings come from the program (`vmrheo config --defaults`),
types and allowed ranges from the key table of cli/config.c, units and extra
constraints from the UNITS and NOTES tables below.

    python3 scripts/gen_config_doc.py build/vmrheo            # rewrite docs/config.md
    python3 scripts/gen_config_doc.py build/vmrheo --check    # exit 1 if it is stale
    python3 scripts/gen_config_doc.py build/vmrheo --stdout   # print it

tests/cli_help_docs.sh checks that docs/config.md has exactly the keys and the
defaults that `vmrheo config --defaults` prints.
"""
import argparse
import difflib
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Units of each key, in the simulation units of docs/physics.md: lengths in
# sqrt(<A0>), time in 1/(xi KA <A0>), energies in KA <A0>^2; temperatures are
# energies (k_B = 1), 2D stresses energy / length^2. "-": a number, count or name
# without units.
UNITS = {
    "tissue.N": "cells",
    "tissue.p0": "-",
    "tissue.KA": "energy / length^4",
    "tissue.KP": "energy / length^2",
    "tissue.line_tension": "energy / length",
    "tissue.A0": "length^2",
    "tissue.seed": "-",
    "prepare.T_hot": "energy",
    "prepare.time_hot": "time",
    "prepare.force_tol": "energy / length",
    "prepare.max_iter": "iterations",
    "prepare.minimizer": "-",
    "prepare.t1_max_per_edge": "T1s",
    "prepare.t1_rounds": "-",
    "prepare.allow_unconverged": "-",
    "dynamics.T": "energy",
    "dynamics.dt": "time",
    "dynamics.xi": "energy time / length^2",
    "t1.threshold": "length",
    "t1.new_length": "thresholds (t1.threshold)",
    "shear.mode": "-",
    "shear.rate": "1 / time",
    "shear.stress": "energy / length^2",
    "shear.B": "1 / (stress time^2)",
    "stress.convention": "-",
    "run.steps": "steps",
    "run.strain": "strain",
    "run.output_every": "steps",
    "run.progress_every": "s (wall clock)",
    "run.checkpoint_every": "steps",
    "run.checkpoint_wall": "s (wall clock)",
    "run.check_every": "steps",
    "flowcurve.control": "-",
    "flowcurve.values": "1 / time (rate) or energy / length^2 (stress)",
    "flowcurve.min": "as flowcurve.values",
    "flowcurve.max": "as flowcurve.values",
    "flowcurve.points": "-",
    "flowcurve.start": "-",
    "flowcurve.ramp": "-",
    "flowcurve.point_strain": "strain",
    "flowcurve.point_steps": "steps",
    "flowcurve.transient_strain": "strain",
    "flowcurve.min_blocks": "blocks",
    "flowcurve.drift_threshold": "standard errors",
    "relax.p0": "-",
    "relax.runs": "runs",
    "relax.time": "time",
    "relax.equilibrate": "time",
    "relax.sample_every": "steps",
    "relax.samples": "samples",
    "relax.cutoff": "length",
    "relax.centre": "-",
    "relax.lags": "-",
    "relax.origins": "-",
    "observe.perimeter_threshold": "- (shape index)",
    "observe.stress_threshold": "energy / length^2",
    "observe.stress_measure": "-",
    "observe.hist_bins": "-",
    "observe.hist_min": "energy / length^2",
    "observe.hist_max": "energy / length^2",
    "observe.orient_bins": "-",
    "observe.from_strain": "strain",
    "observe.frame_every_strain": "strain",
    "observe.frame_field": "-",
    "observe.trajectory_format": "-",
    "observe.trajectory_every": "steps",
    "sweep.p0": "-",
    "sweep.T": "energy",
    "sweep.seeds": "-",
    "sweep.values": "as flowcurve.values",
    "sweep.workers": "processes",
}

# Constraints checked outside the key table (vmr_params_check, vmr_cli_config_validate,
# the commands) and other remarks, appended to the meaning.
NOTES = {
    "tissue.A0": "Species are assigned in equal shares at random positions; the mean of A0 "
                 "is the unit of area.",
    "tissue.seed": "Read by strtoull: decimal, hexadecimal with `0x`, octal with a leading 0.",
    "t1.threshold": "0 disables T1s. Must be below 0.3 sqrt(min A0) (typical edges are "
                    "0.62 sqrt(A0)).",
    "t1.new_length": "Strictly between 1 and 20.",
    "prepare.t1_max_per_edge": "A frozen edge that collapses below 0.5 t1.threshold is held as a "
                               "fourfold vertex (docs/physics.md).",
    "prepare.allow_unconverged": "Without it `prepare` exits 1 and `run`, `flowcurve` and `sweep` refuse "
                                 "(exit 2) a state whose minimisation did not converge; with it they go on "
                                 "and the tables say `prepared_converged = 0`.",
    "shear.mode": "See docs/physics.md.",
    "stress.convention": "See docs/physics.md.",
    "run.steps": "`run.steps` and `run.strain` must not both be 0.",
    "run.strain": "Must not be the only stop when the rate is 0 under rate control.",
    "flowcurve.values": "`vmrheo flowcurve` refuses entries <= 0.",
    "flowcurve.min": "Must not exceed `flowcurve.max`.",
    "flowcurve.point_steps": "`point_strain` and `point_steps` must not both be 0.",
    "observe.hist_min": "Must be below `observe.hist_max`.",
    "observe.trajectory_every": "Must be a multiple of `run.output_every`.",
    "sweep.seeds": "Entries must be non-negative integers.",
}

SECTION_TEXT = {
    "tissue": "The tissue and its energy H = sum_i [KA (A_i - A0_i)^2 + KP (P_i - P0_i)^2], "
              "P0_i = p0 sqrt(A0_i) (docs/physics.md).",
    "prepare": "The preparation protocol: hot run, quench to T = 0, FIRE minimisation "
               "(`run`, `prepare`, `flowcurve`, `sweep`, `relax`).",
    "dynamics": "Overdamped Langevin dynamics of the vertices.",
    "t1": "T1 transitions.",
    "shear": "Simple shear with Lees-Edwards boundaries, under rate or stress control (`run`).",
    "stress": "The stress reported in the outputs.",
    "run": "Length, output and checkpoints of a run (also of each flow-curve and sweep point).",
    "flowcurve": "The points of `vmrheo flowcurve` (and the values, point length and averaging "
                 "of `vmrheo sweep`; docs/steady.md).",
    "relax": "`vmrheo relax`: the overlap function Q(t), the MSD and tau.",
    "observe": "Observers of runs and flow-curve points: solid-like cell classes, histograms, "
               "frames, trajectories (docs/observables.md, docs/pictures.md).",
    "sweep": "`vmrheo sweep`: the lists whose product gives the points.",
}

MAXLIST = 64  # VMR_CLI_MAXLIST (cli/config.h)
MAX_SPECIES = 8  # VMR_MAX_SPECIES (include/vmrheo/sim.h)


def read_defaults(vmrheo):
    """[(section, key, default, comment)] in the order the program prints them."""
    out = subprocess.run([vmrheo, "config", "--defaults"], check=True, capture_output=True,
                         text=True).stdout
    rows, section, comment = [], None, []
    for line in out.splitlines():
        s = line.strip()
        if not s:
            comment = []
        elif s.startswith("#") or s.startswith(";"):
            comment.append(s[1:].strip())
        elif s.startswith("[") and s.endswith("]"):
            section, comment = s[1:-1], []
        elif "=" in s:
            key, value = s.split("=", 1)
            rows.append((section, key.strip(), value.strip(), " ".join(comment)))
            comment = []
    return rows


def c_string(text):
    """Concatenate adjacent C string literals."""
    return "".join(re.findall(r'"((?:[^"\\]|\\.)*)"', text))


def read_key_table():
    """{section.key: (type, lo, hi, choices)} from cli/config.c."""
    src = open(os.path.join(ROOT, "cli", "config.c"), encoding="utf-8").read()
    m = re.search(r"static const cfg_key keys\[\] = \{(.*?)\n\};", src, re.S)
    if not m:
        sys.exit("gen_config_doc: cannot find the key table in cli/config.c")
    table = {}
    entry = re.compile(r'\{\s*"(\w+)",\s*"(\w+)",\s*(K_\w+),\s*[PC]\([\w\[\]]+\),\s*([^,]+),\s*([^,]+),'
                       r'\s*((?:"(?:[^"\\]|\\.)*"\s*)+),\s*(NULL|(?:"(?:[^"\\]|\\.)*"\s*)+)\s*\}', re.S)
    for e in entry.finditer(m.group(1)):
        sec, key, typ, lo, hi, _doc, choices = e.groups()
        table[f"{sec}.{key}"] = (typ, lo.strip(), hi.strip(),
                                 None if choices == "NULL" else c_string(choices))
    if len(table) != m.group(1).count('{"'):
        sys.exit("gen_config_doc: could not parse every entry of the key table in cli/config.c")
    return table


def number(text):
    text = text.replace("VMR_CLI_MAXLIST", str(MAXLIST))
    if text == "9007199254740992.0":
        return "2^53"
    return text


def type_text(typ, lo, hi, choices):
    lo, hi = number(lo), number(hi)
    if typ in ("K_INT", "K_LONG"):
        return f"integer in [{lo}, {hi}]"
    if typ == "K_DBL":
        return f"number in [{lo}, {hi}]"
    if typ == "K_U64":
        return "integer in [0, 2^64 - 1]"
    if typ == "K_A0":
        return f"list of 1 to {MAX_SPECIES} numbers in [{lo}, {hi}]"
    if typ == "K_LIST":
        return f"list of 0 to {MAXLIST} numbers in [{lo}, {hi}]"
    if typ == "K_CHOICE":
        return "one of " + ", ".join(f"`{c}`" for c in choices.split("|"))
    return typ


def cell(text):
    return text.replace("|", "\\|")


def generate(vmrheo):
    defaults = read_defaults(vmrheo)
    table = read_key_table()
    lines = [
        "# Configuration keys",
        "",
        "<!-- Generated by scripts/gen_config_doc.py from `vmrheo config --defaults` and the key",
        "     table of cli/config.c; do not edit by hand: change those (or the UNITS and NOTES of",
        "     the script) and run `python3 scripts/gen_config_doc.py build/vmrheo`. -->",
        "",
        "A configuration is an INI file (parsed with inih): `[section]` headers, `key = value`,",
        "comments on their own lines starting with `#` or `;`. Every key is optional; a missing key",
        "keeps its default. `--set SECTION.KEY=VALUE` overrides a key after the file. Unknown sections",
        "or keys, values that are not numbers, NaN, infinities, non-integers for integer keys and",
        "out-of-range values are rejected with the file, line and key (exit status 2); so are the",
        "combinations that the notes below exclude, before a run starts. A key may appear once per",
        "file (a second `key = value` is refused, naming both lines), and a line may not start with a",
        "blank after a key: inih would take it as a continuation that replaces the key's value, so",
        "it is refused too (`--set` may repeat a key: the last one wins). Values beyond a double",
        "(`1e400`, `1e-310`) are \"out of range\". The file must be a regular file of at most 1 MiB.",
        "Choices are case-insensitive;",
        "lists are comma-separated and may be empty. `vmrheo config --defaults` prints every key with",
        "its default and a comment (a valid configuration file), `vmrheo config CONFIG` the resolved",
        "configuration; `run.json` and checkpoints store the resolved configuration.",
        "",
        "Units are the simulation units of [physics.md](physics.md): lengths in sqrt(<A0>), time in",
        "1/(xi KA <A0>), energies (and temperatures, k_B = 1) in KA <A0>^2; stresses are 2D stresses",
        "(energy / length^2). \"-\" marks numbers, counts and names without units.",
        "",
        "`tests/cli_help_docs.sh` checks that this page has exactly the keys, and the defaults, that",
        "`vmrheo config --defaults` prints.",
    ]
    section = None
    missing = []
    for sec, key, value, comment in defaults:
        name = f"{sec}.{key}"
        if sec != section:
            section = sec
            lines += ["", f"## [{sec}]"]
            if sec in SECTION_TEXT:
                lines += [SECTION_TEXT[sec]]
            lines += ["", "| key | type and allowed values | default | meaning | units |",
                      "|---|---|---|---|---|"]
        if name not in table:
            missing.append(name)
            continue
        meaning = comment
        if name in NOTES:
            meaning += ("." if meaning and not meaning.endswith(".") else "") + " " + NOTES[name]
        default = f"`{value}`" if value else "(empty)"
        lines.append(f"| `{name}` | {cell(type_text(*table[name]))} | {cell(default)} | "
                     f"{cell(meaning)} | {cell(UNITS.get(name, ''))} |")
    if missing:
        sys.exit("gen_config_doc: keys printed by the program but not in cli/config.c: "
                 + ", ".join(missing))
    nounits = [f"{s}.{k}" for s, k, _v, _c in defaults if f"{s}.{k}" not in UNITS]
    if nounits:
        print("gen_config_doc: warning: no units for " + ", ".join(nounits)
              + " (add them to UNITS)", file=sys.stderr)
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vmrheo", help="the vmrheo program (e.g. build/vmrheo)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "config.md"))
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--check", action="store_true", help="exit 1 if OUT differs from the output")
    g.add_argument("--stdout", action="store_true", help="print instead of writing OUT")
    a = ap.parse_args()
    text = generate(a.vmrheo)
    if a.stdout:
        sys.stdout.write(text)
        return 0
    if a.check:
        try:
            old = open(a.out, encoding="utf-8").read()
        except OSError:
            old = ""
        if old != text:
            sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), text.splitlines(True),
                                                       a.out, "generated"))
            print(f"{a.out} is out of date: run python3 scripts/gen_config_doc.py {a.vmrheo}",
                  file=sys.stderr)
            return 1
        return 0
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(text)
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
