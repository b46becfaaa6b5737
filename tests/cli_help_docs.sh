#!/usr/bin/env bash
# The documentation agrees with the program:
#  1. every command of `vmrheo --help` (and every subcommand of `vmrheo model --help`,
#     `vmrheo fit --help`) has a section in docs/cli.md and vice versa;
#  2. the long options (--name) that `vmrheo CMD [SUB] --help` lists equal those of the
#     options tables of its section in docs/cli.md;
#  3. every option a --help lists is accepted by the command's parser (given with a dummy
#     value and followed by a bogus option, it is not reported as unknown);
#  4. docs/config.md has exactly the keys that `vmrheo config --defaults` prints, with the
#     same defaults.
# The conventions of docs/cli.md are written at its top. Every mismatch is listed.
# Usage: cli_help_docs.sh VMRHEO BUILD_DIR SOURCE_DIR
set -u
V=$1
B=$2
S=$3
command -v python3 >/dev/null || { echo "cli_help_docs: FAIL: python3 is needed"; exit 1; }
D=$(mktemp -d "$B/cli_help_docs.XXXXXX")
trap 'rm -rf "$D"' EXIT
# Sanitizer builds: library caches are not leaks of ours.

python3 - "$V" "$S" "$D" <<'PYEOF'
import os
import re
import subprocess
import sys

vmrheo, src, work = sys.argv[1], sys.argv[2], sys.argv[3]
vmrheo = os.path.abspath(vmrheo)
problems = []
SENTINEL = "--vmrheo-no-such-option"


def problem(msg):
    problems.append(msg)


def run(args, timeout=60):
    try:
        p = subprocess.run([vmrheo] + args, cwd=work, capture_output=True, text=True,
                           timeout=timeout, stdin=subprocess.DEVNULL)
        return p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        return None, "", "(timed out)"


# ---------------------------------------------------------------- help texts
# Option lines start with 1 to 4 spaces and '-'; the option column (options and
# their arguments) ends at the first run of two spaces. An argument ("metavar")
# has a capital letter, '=' or '|' ("DIR", "model.KEY=VALUE", "rate|stress|any").
OPTION_LINE = re.compile(r"^ {1,4}(-\S.*)$")
OPTION = re.compile(r"--?[A-Za-z0-9][A-Za-z0-9-]*")
LONG = re.compile(r"--[A-Za-z0-9][A-Za-z0-9-]*")


def is_metavar(tok):
    return bool(re.search(r"[A-Z=|]", tok))


def help_options(text, where):
    """{long option: metavar or None} of the option lines of a help text."""
    opts = {}
    for line in text.splitlines():
        m = OPTION_LINE.match(line)
        if not m:
            continue
        column = re.split(r"\s{2,}", m.group(1).rstrip(), maxsplit=1)[0]
        last = None
        for tok in column.split():
            tok = tok.rstrip(",")
            if tok in ("|", ""):
                continue
            if OPTION.fullmatch(tok):
                last = tok
                if tok.startswith("--"):
                    opts.setdefault(tok, None)
            elif last is not None and is_metavar(tok) and opts.get(last) is None:
                if last.startswith("--"):
                    opts[last] = tok
            else:
                problem(f"{where}: cannot tell the options from the description in the line "
                        f"'{line.strip()}' (separate them by two spaces)")
                break
    return opts


def command_list(text):
    """Names listed under 'commands:' or 'GROUP commands:' lines (2-space indent, first word)."""
    names, inside = [], False
    for line in text.splitlines():
        if re.fullmatch(r"([a-z]+ )?commands:\s*", line, re.I):
            inside = True
            continue
        if inside:
            if not line.strip() or not line.startswith(" "):
                if names:
                    inside = False
                continue
            m = re.match(r"^  ([a-z][a-z0-9_-]*)(\s|$)", line)
            if m:
                names.append(m.group(1))
    return names


def positionals(text, words):
    """Required arguments of the usage line after 'vmrheo WORDS' (STATE, CONFIG, FILE...)."""
    for line in text.splitlines():
        m = re.match(r"^\s*usage:\s*vmrheo\s+(.*)$", line)
        if not m:
            continue
        toks = m.group(1).split()
        toks = toks[len(words):] if toks[:len(words)] == words else toks[1:]
        if len(words) == 2 and toks and toks[0] == "COMMAND":
            toks = toks[1:]
        out = []
        for t in toks:
            if not re.fullmatch(r"[A-Z][A-Z0-9_.]*(\.\.\.)?", t):
                break
            out.append(t)
        return out
    return []


def get_help(words):
    rc, out, err = run(words + ["--help"])
    if rc != 0:
        problem(f"'vmrheo {' '.join(words)} --help' exits with {rc}: {err.strip()[:300]}")
    return out


top = get_help([])
commands = command_list(top)
if not commands:
    problem("'vmrheo --help' lists no commands (expected a 'commands:' block)")

helps = {}      # (cmd,) or (cmd, sub) -> help text
subs = {}       # cmd -> [sub]
for c in commands:
    h = get_help([c])
    helps[(c,)] = h
    s = command_list(h)
    if s:
        subs[c] = s
        for sub in s:
            helps[(c, sub)] = get_help([c, sub])

# ---------------------------------------------------------------- docs/cli.md
CLI_MD = os.path.join(src, "docs", "cli.md")
doc_sections = {}   # key -> set of long options
doc_lines = {}
current = None
in_fence = False
lines = open(CLI_MD, encoding="utf-8").read().splitlines()
i = 0
while i < len(lines):
    line = lines[i]
    n = i + 1
    i += 1
    if line.startswith("```"):
        in_fence = not in_fence
        continue
    if in_fence:
        continue
    h = re.match(r"^(#+)\s+(.*?)\s*$", line)
    if h:
        level, title = len(h.group(1)), h.group(2)
        new = None
        if level <= 2:
            current = None
            if level == 2 and re.fullmatch(r"[a-z][a-z0-9_-]*", title):
                new = (title,)
        elif level == 3:
            m = re.fullmatch(r"([a-z][a-z0-9_-]*) ([a-z][a-z0-9_-]*)", title)
            if m and m.group(1) in subs:
                new = (m.group(1), m.group(2))
        if new:
            if new in doc_sections:
                problem(f"docs/cli.md:{n}: a second section for '{' '.join(new)}'")
            doc_sections.setdefault(new, set())
            doc_lines.setdefault(new, n)
            current = new
        continue
    cells = re.split(r"(?<!\\)\|", line.strip())
    if line.lstrip().startswith("|") and len(cells) > 2 and cells[1].strip().lower() in ("option", "options"):
        if current is None:
            problem(f"docs/cli.md:{n}: an options table outside a command section")
        # skip the separator, read the rows
        if i < len(lines) and re.fullmatch(r"\s*\|[-:| ]+\|\s*", lines[i]):
            i += 1
        while i < len(lines) and lines[i].lstrip().startswith("|"):
            first = re.split(r"(?<!\\)\|", lines[i].strip())[1]
            found = LONG.findall(first)
            if not found:
                problem(f"docs/cli.md:{i + 1}: no option in the first cell of '{lines[i].strip()}'")
            if current is not None:
                doc_sections[current].update(found)
            i += 1

# ---------------------------------------------------------------- compare
def name(key):
    return "vmrheo " + " ".join(key)


doc_cmds = [k[0] for k in doc_sections if len(k) == 1]
for c in commands:
    if (c,) not in doc_sections:
        problem(f"docs/cli.md has no '## {c}' section ('{c}' is in 'vmrheo --help')")
for c in doc_cmds:
    if c not in commands:
        problem(f"docs/cli.md:{doc_lines[(c,)]}: section '## {c}', but 'vmrheo --help' lists no command '{c}'")
for key in doc_sections:
    if len(key) == 2 and key[1] not in subs.get(key[0], []):
        problem(f"docs/cli.md:{doc_lines[key]}: section '### {' '.join(key)}', but "
                f"'vmrheo {key[0]} --help' lists no subcommand '{key[1]}'")


def compare(key, help_opts, doc_opts, where):
    for o in sorted(set(help_opts) - doc_opts):
        problem(f"{name(key)}: {o} is in --help but not in docs/cli.md ({where})")
    for o in sorted(doc_opts - set(help_opts)):
        problem(f"{name(key)}: {o} is in docs/cli.md ({where}) but not in --help")


options = {}   # key -> {option: metavar}
for c in commands:
    if (c,) not in doc_sections:
        continue
    if c in subs:
        parent = help_options(helps[(c,)], f"vmrheo {c} --help")
        every = set(doc_sections[(c,)])
        for s in subs[c]:
            every |= doc_sections.get((c, s), set())
        for o in sorted(set(parent) - every):
            problem(f"vmrheo {c}: {o} is in 'vmrheo {c} --help' but in no section of {c} in docs/cli.md")
        for s in subs[c]:
            if (c, s) not in doc_sections:
                problem(f"docs/cli.md has no '### {c} {s}' section ('{s}' is in 'vmrheo {c} --help')")
                continue
            opts = help_options(helps[(c, s)], f"vmrheo {c} {s} --help")
            options[(c, s)] = opts
            compare((c, s), opts, doc_sections[(c,)] | doc_sections[(c, s)],
                    f"sections '## {c}' and '### {c} {s}'")
    else:
        opts = help_options(helps[(c,)], f"vmrheo {c} --help")
        options[(c,)] = opts
        compare((c,), opts, doc_sections[(c,)], f"section '## {c}'")

# ---------------------------------------------------------------- parsers
def dummy(metavar):
    if metavar is None:
        return []
    if "|" in metavar:
        return [metavar.split("|")[0]]
    if metavar.startswith("model."):
        return ["model.A=1"]
    if "=" in metavar and "." in metavar.split("=")[0]:
        return ["tissue.seed=1"]
    if "=" in metavar:
        return ["x=1"]
    return ["2"]


checked, unreached = 0, []
for key, opts in options.items():
    pos = ["vmrheo-dummy"] * len(positionals(helps[key], list(key)))
    for o, metavar in sorted(opts.items()):
        if o == "--help":
            continue
        args = list(key) + pos + [o] + dummy(metavar) + [SENTINEL]
        rc, out, err = run(args, timeout=30)
        shown = "vmrheo " + " ".join(args)
        if rc is None:
            problem(f"'{shown}' did not stop (the bogus {SENTINEL} should have been refused)")
        elif re.search(r"(unknown|unrecognized|invalid) option[^\n]*'" + re.escape(o) + r"'", err):
            problem(f"{name(key)}: --help lists {o} but the parser refuses it: {err.strip()[:200]}")
        elif rc == 0:
            problem(f"'{shown}' succeeded: the parser ignores the bogus {SENTINEL}")
        elif SENTINEL in err:
            checked += 1
        else:
            unreached.append(f"{shown}: {err.strip()[:120]}")

# ---------------------------------------------------------------- docs/config.md
rc, out, err = run(["config", "--defaults"])
printed = {}
section = None
for line in out.splitlines():
    s = line.strip()
    if not s or s[0] in "#;":
        continue
    if s.startswith("[") and s.endswith("]"):
        section = s[1:-1]
    elif "=" in s:
        k, v = s.split("=", 1)
        printed[f"{section}.{k.strip()}"] = v.strip()
if rc != 0 or not printed:
    problem(f"'vmrheo config --defaults' failed or printed no key: {err.strip()[:200]}")

CONFIG_MD = os.path.join(src, "docs", "config.md")
documented = {}
try:
    cfg_lines = open(CONFIG_MD, encoding="utf-8").read().splitlines()
except OSError:
    cfg_lines = []
    problem("docs/config.md is missing")
section = None
i = 0
while i < len(cfg_lines):
    line = cfg_lines[i]
    i += 1
    h = re.match(r"^##\s+\[(\w+)\]\s*$", line)
    if h:
        section = h.group(1)
        continue
    if line.startswith("#"):
        section = None
        continue
    cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())]
    if line.lstrip().startswith("|") and len(cells) > 2 and cells[1].lower() == "key":
        head = [c.lower() for c in cells]
        if "default" not in head:
            problem(f"docs/config.md:{i}: a key table without a 'default' column")
            continue
        col = head.index("default")
        if i < len(cfg_lines) and re.fullmatch(r"\s*\|[-:| ]+\|\s*", cfg_lines[i]):
            i += 1
        while i < len(cfg_lines) and cfg_lines[i].lstrip().startswith("|"):
            row = [c.strip() for c in re.split(r"(?<!\\)\|", cfg_lines[i].strip())]
            i += 1
            k = row[1].strip("`")
            if "." not in k:
                if section is None:
                    problem(f"docs/config.md:{i}: key '{k}' outside a '## [section]'")
                    continue
                k = f"{section}.{k}"
            elif section is not None and not k.startswith(section + "."):
                problem(f"docs/config.md:{i}: key '{k}' under '## [{section}]'")
            if k in documented:
                problem(f"docs/config.md:{i}: key '{k}' documented twice")
            documented[k] = row[col] if col < len(row) else ""


def norm(v):
    v = v.strip().replace("\\|", "|")
    if v.startswith("`") and v.endswith("`"):
        v = v[1:-1]
    if v.lower() in ("(empty)", "empty", ""):
        return ()
    out = []
    for part in v.split(","):
        part = part.strip()
        try:
            out.append(float(part))
        except ValueError:
            out.append(part)
    return tuple(out)


for k in sorted(set(printed) - set(documented)):
    problem(f"config key {k} (printed by 'vmrheo config --defaults') is not in docs/config.md")
for k in sorted(set(documented) - set(printed)):
    problem(f"docs/config.md documents {k}, which 'vmrheo config --defaults' does not print")
for k in sorted(set(printed) & set(documented)):
    if norm(printed[k]) != norm(documented[k]):
        problem(f"docs/config.md: default of {k} is {documented[k]}, the program's is '{printed[k]}'")

if problems:
    print(f"cli_help_docs: FAIL: {len(problems)} problem(s) (conventions: top of docs/cli.md; "
          f"docs/config.md: vmrheo config --doc > docs/config.md)")
    for p in problems:
        print("  " + p)
    sys.exit(1)
n_opts = sum(len(o) for o in options.values())
print(f"cli_help_docs: ok ({len(commands)} commands, {len(options)} help texts, {n_opts} options, "
      f"{checked} parsed up to the bogus option, {len(printed)} config keys)")
# An option whose dummy value stopped the parser before the bogus option is not
# reported as unknown either, but only partly checked: list them.
for u in unreached:
    print("  (stopped before the bogus option) " + u)
PYEOF
