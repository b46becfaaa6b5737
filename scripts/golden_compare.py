#!/usr/bin/env python3
"""Manifest and comparison of golden recordings (scripts/golden.sh, docs/redesign.md).

  golden_compare.py manifest DIR
      write DIR/MANIFEST: "sha256  path" for every file under DIR
  golden_compare.py compare DIR_A DIR_B [--allow-state-format] [--max-report N]
      B must reproduce A; exit 0 if it does, 1 if not (every difference is
      printed as "FAIL path: ..."), 2 on bad usage

Rules, by kind of file (paths relative to the recording):
  *.csv    by column NAME: every column of A must be in B with the same
           number of rows and identical cell text; B may add columns
  *.json   by key, recursively (lists by index, same length); values compared
           as their literal text (numbers are not re-parsed); B may add keys;
           volatile keys (VOLATILE_JSON) are skipped; a string key
           "config_text" holding INI text is compared as INI (below)
  *.ini    by [section] key (inline comments and comment lines ignored);
           B may add keys and sections
  *.vtp    by DataArray Name: every array of A in B with identical
           whitespace-separated tokens, and the Piece attributes; B may add arrays
  *.state  byte for byte; with --allow-state-format a byte difference is
           accepted when the state's export in states/ (.vtp and .cells.csv,
           compared as above) matches, i.e. the format gained records but
           geometry, topology, clock and per-cell fields are the same
  log/commands.tsv  the exit status of every command of A, by command name
  log/*.stdout  every line of A, after masking wall times, must appear in B
           in the same order (B may add lines); INI text is compared as INI
  log/*.stderr  not compared (messages may be reworded)
  *.png, *.svg  must exist in B, contents not compared (rendering may change)
  .lock    skipped (pid, host, time of the writer)
  MANIFEST skipped (each side's own checksums)
  anything else  byte for byte
Files only in B are listed as added, which is allowed.
"""
import configparser
import csv
import hashlib
import io
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

# JSON keys whose values depend on the machine, the load or the build, not on
# the science: wall times, speeds, versions, CPUs the process may use.
VOLATILE_JSON = {
    "wall_seconds", "dynamics_wall_seconds", "steps_per_second", "vertex_steps_per_second",
    "version", "cpus_affinity", "cpus_cgroup_quota", "timestamp", "started", "finished",
    "pid", "host", "hostname", "elapsed", "eta_seconds",
}
VOLATILE_JSON_SUFFIX = ("_wall_seconds", "_timestamp", "_pid")
# stdout text that is a wall time ("time=0.008 s")
VOLATILE_STDOUT = [re.compile(r"time=[0-9.eE+-]+ s\b"), re.compile(r"[0-9.eE+-]+ steps/s")]


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def files_under(d):
    out = []
    for root, dirs, files in os.walk(d):
        dirs.sort()
        for f in sorted(files):
            out.append(os.path.relpath(os.path.join(root, f), d))
    return sorted(out)


def manifest(d):
    rows = ["%s  %s\n" % (sha256(os.path.join(d, r)), r) for r in files_under(d) if r != "MANIFEST"]
    tmp = os.path.join(d, "MANIFEST.tmp")
    with open(tmp, "w") as fh:
        fh.writelines(rows)
    os.replace(tmp, os.path.join(d, "MANIFEST"))
    return 0


class Report:
    def __init__(self, max_report):
        self.max = max_report
        self.fails = 0
        self.files_failed = set()
        self.per_file = {}

    def fail(self, path, msg):
        self.fails += 1
        self.files_failed.add(path)
        k = self.per_file.get(path, 0) + 1
        self.per_file[path] = k
        if k <= self.max:
            print("FAIL %s: %s" % (path, msg))
        elif k == self.max + 1:
            print("FAIL %s: ... (more differences not shown)" % path)


def short(s, n=60):
    s = repr(s)
    return s if len(s) <= n else s[: n - 3] + "..."


# ---- CSV ----
def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return [], []
    return rows[0], rows[1:]


def compare_csv(rel, pa, pb, rep):
    ha, ra = read_csv(pa)
    hb, rb = read_csv(pb)
    ib = {}
    for j, name in enumerate(hb):
        ib.setdefault(name, j)
    extra = [c for c in hb if c not in ha]
    if extra:
        print("added in B: %s: column(s) %s" % (rel, ", ".join(extra)))
    missing = [c for c in ha if c not in ib]
    for c in missing:
        rep.fail(rel, "column %r of A is missing in B" % c)
    if len(ra) != len(rb):
        rep.fail(rel, "%d data rows in A, %d in B" % (len(ra), len(rb)))
    for i in range(min(len(ra), len(rb))):
        for ja, name in enumerate(ha):
            if name not in ib:
                continue
            a = ra[i][ja] if ja < len(ra[i]) else None
            jb = ib[name]
            b = rb[i][jb] if jb < len(rb[i]) else None
            if a != b:
                rep.fail(rel, "column %r row %d (line %d): A %s, B %s" % (name, i + 1, i + 2, short(a), short(b)))


# ---- INI ----
def read_ini_text(text):
    cp = configparser.ConfigParser(interpolation=None, inline_comment_prefixes=("#", ";"),
                                   strict=False, delimiters=("=",))
    cp.optionxform = str
    cp.read_string(text)
    return cp


def compare_ini_text(rel, ta, tb, rep, where=""):
    try:
        a, b = read_ini_text(ta), read_ini_text(tb)
    except configparser.Error as e:
        if ta != tb:
            rep.fail(rel, "%snot INI (%s) and not identical" % (where, str(e).splitlines()[0]))
        return
    for sec in a.sections():
        if not b.has_section(sec):
            rep.fail(rel, "%ssection [%s] of A is missing in B" % (where, sec))
            continue
        for k, v in a.items(sec):
            if not b.has_option(sec, k):
                rep.fail(rel, "%skey %s.%s of A is missing in B" % (where, sec, k))
            elif b.get(sec, k) != v:
                rep.fail(rel, "%skey %s.%s: A %s, B %s" % (where, sec, k, short(v), short(b.get(sec, k))))


def is_ini(text):
    try:
        return len(read_ini_text(text).sections()) > 0
    except configparser.Error:
        return False


# ---- JSON ----
def load_json(path):
    with open(path) as fh:
        # literal text of every number: 0.1 and 0.10000000000000001 differ
        return json.load(fh, parse_float=lambda s: ("<num>", s), parse_int=lambda s: ("<num>", s),
                         parse_constant=lambda s: ("<num>", s))


def volatile(key):
    return key in VOLATILE_JSON or key.endswith(VOLATILE_JSON_SUFFIX)


def show(v):
    if isinstance(v, tuple) and len(v) == 2 and v[0] == "<num>":
        return v[1]
    return short(v)


def compare_json_value(rel, where, a, b, rep):
    if isinstance(a, dict):
        if not isinstance(b, dict):
            rep.fail(rel, "%s: an object in A, %s in B" % (where or "/", type(b).__name__))
            return
        for k, va in a.items():
            if volatile(k):
                continue
            w = "%s/%s" % (where, k)
            if k not in b:
                rep.fail(rel, "key %s of A is missing in B" % w)
            elif k == "config_text" and isinstance(va, str) and isinstance(b[k], str) and va != b[k]:
                compare_ini_text(rel, va, b[k], rep, "%s: " % w)
            else:
                compare_json_value(rel, w, va, b[k], rep)
    elif isinstance(a, list):
        if not isinstance(b, list):
            rep.fail(rel, "%s: a list in A, %s in B" % (where, type(b).__name__))
            return
        if len(a) != len(b):
            rep.fail(rel, "%s: %d entries in A, %d in B" % (where, len(a), len(b)))
        for i in range(min(len(a), len(b))):
            compare_json_value(rel, "%s[%d]" % (where, i), a[i], b[i], rep)
    elif a != b:
        rep.fail(rel, "key %s: A %s, B %s" % (where or "/", show(a), show(b)))


def compare_json(rel, pa, pb, rep):
    try:
        a, b = load_json(pa), load_json(pb)
    except ValueError as e:
        rep.fail(rel, "not JSON (%s)" % e)
        return
    compare_json_value(rel, "", a, b, rep)


# ---- VTP ----
def read_vtp(path):
    root = ET.parse(path).getroot()
    arrays, pieces = {}, []
    for el in root.iter():
        if el.tag == "DataArray":
            arrays[el.get("Name")] = ((el.text or "").split(), dict(el.attrib))
        elif el.tag == "Piece":
            pieces.append(dict(el.attrib))
    return arrays, pieces


def compare_vtp(rel, pa, pb, rep):
    try:
        aa, pa_ = read_vtp(pa)
        ab, pb_ = read_vtp(pb)
    except ET.ParseError as e:
        rep.fail(rel, "not XML (%s)" % e)
        return
    if len(pa_) != len(pb_):
        rep.fail(rel, "%d Pieces in A, %d in B" % (len(pa_), len(pb_)))
    for i, (x, y) in enumerate(zip(pa_, pb_)):
        for k, v in x.items():
            if y.get(k) != v:
                rep.fail(rel, "Piece %d attribute %s: A %s, B %s" % (i, k, short(v), short(y.get(k))))
    for name, (ta, _) in aa.items():
        if name not in ab:
            rep.fail(rel, "DataArray %r of A is missing in B" % name)
            continue
        tb = ab[name][0]
        if len(ta) != len(tb):
            rep.fail(rel, "DataArray %r: %d values in A, %d in B" % (name, len(ta), len(tb)))
        for i, (x, y) in enumerate(zip(ta, tb)):
            if x != y:
                rep.fail(rel, "DataArray %r value %d: A %s, B %s" % (name, i, x, y))
                break


# ---- logs ----
def read_commands(path):
    out = {}
    with open(path) as fh:
        for line in fh:
            parts = line.rstrip("\n").split("\t")
            if len(parts) >= 2:
                out[parts[0]] = (parts[1], parts[2] if len(parts) > 2 else "")
    return out


def compare_commands(rel, pa, pb, rep):
    a, b = read_commands(pa), read_commands(pb)
    for name, (rc, line) in a.items():
        if name not in b:
            rep.fail(rel, "command %s of A was not run in B" % name)
        elif b[name][0] != rc:
            rep.fail(rel, "command %s: exit %s in A, %s in B (%s)" % (name, rc, b[name][0], line))


def mask(line):
    for r in VOLATILE_STDOUT:
        line = r.sub("<volatile>", line)
    return line


def compare_stdout(rel, pa, pb, rep):
    with open(pa, errors="replace") as fh:
        ta = fh.read()
    with open(pb, errors="replace") as fh:
        tb = fh.read()
    if ta == tb:
        return
    if is_ini(ta):
        compare_ini_text(rel, ta, tb, rep)
        return
    la = [mask(x) for x in ta.splitlines()]
    lb = [mask(x) for x in tb.splitlines()]
    j = 0
    for i, line in enumerate(la):
        while j < len(lb) and lb[j] != line:
            j += 1
        if j == len(lb):
            rep.fail(rel, "line %d of A not found in B (in order): %s" % (i + 1, short(line, 120)))
            return
        j += 1


# ---- driver ----
def check_manifest(d, label):
    m = os.path.join(d, "MANIFEST")
    if not os.path.exists(m):
        print("note: %s has no MANIFEST (recording incomplete?)" % label)
        return
    changed = []
    with open(m) as fh:
        for line in fh:
            h, _, rel = line.rstrip("\n").partition("  ")
            p = os.path.join(d, rel)
            if not os.path.exists(p) or sha256(p) != h:
                changed.append(rel)
    if changed:
        print("note: %s: %d file(s) differ from its MANIFEST, e.g. %s" % (label, len(changed), changed[0]))


def compare(da, db, allow_state_format=False, max_report=5):
    for d in (da, db):
        if not os.path.isdir(os.path.join(d, "out")):
            print("golden: %s is not a recording (no out/)" % d, file=sys.stderr)
            return 2
    check_manifest(da, "A")
    check_manifest(db, "B")
    rep = Report(max_report)
    fa, fb = files_under(da), set(files_under(db))
    counts = {"identical": 0, "compared": 0, "plots": 0, "skipped": 0}
    for rel in fa:
        base = os.path.basename(rel)
        if rel == "MANIFEST" or base == ".lock" or base.endswith(".lock"):
            counts["skipped"] += 1
            continue
        pa, pb = os.path.join(da, rel), os.path.join(db, rel)
        if rel not in fb:
            rep.fail(rel, "missing in B")
            continue
        ext = os.path.splitext(rel)[1]
        if ext in (".png", ".svg"):
            counts["plots"] += 1
            continue
        if rel.startswith("log/") and ext == ".stderr":
            counts["skipped"] += 1
            continue
        if sha256(pa) == sha256(pb):
            counts["identical"] += 1
            continue
        counts["compared"] += 1
        if rel == "log/commands.tsv":
            compare_commands(rel, pa, pb, rep)
        elif rel.startswith("log/") and ext == ".stdout":
            compare_stdout(rel, pa, pb, rep)
        elif ext == ".csv":
            compare_csv(rel, pa, pb, rep)
        elif ext == ".json":
            compare_json(rel, pa, pb, rep)
        elif ext == ".ini":
            with open(pa) as x, open(pb) as y:
                compare_ini_text(rel, x.read(), y.read(), rep)
        elif ext == ".vtp":
            compare_vtp(rel, pa, pb, rep)
        elif ext == ".state" and allow_state_format and rel.startswith("out/"):
            s = "states/" + rel[len("out/"):]
            ok = all(os.path.exists(os.path.join(d, s + x)) for d in (da, db) for x in (".vtp", ".cells.csv"))
            if not ok:
                rep.fail(rel, "bytes differ and its export %s.{vtp,cells.csv} is missing" % s)
            else:
                print("note: %s: bytes differ; accepted if %s.vtp and %s.cells.csv match" % (rel, s, s))
        else:
            rep.fail(rel, "bytes differ (%s: compared byte for byte)" % (ext or "no extension"))
    added = sorted(r for r in fb - set(fa) if not r.endswith(".lock"))
    for r in added[:20]:
        print("added in B: %s" % r)
    if len(added) > 20:
        print("added in B: ... %d more" % (len(added) - 20))
    print("golden compare: %d files identical, %d compared by content, %d plots (existence only), "
          "%d skipped, %d added in B; %d difference(s) in %d file(s)"
          % (counts["identical"], counts["compared"], counts["plots"], counts["skipped"], len(added),
             rep.fails, len(rep.files_failed)))
    if rep.fails:
        print("golden compare: FAILED")
        return 1
    print("golden compare: B reproduces A")
    return 0


def main(argv):
    if len(argv) >= 2 and argv[0] == "manifest" and len(argv) == 2:
        return manifest(argv[1])
    if len(argv) >= 3 and argv[0] == "compare":
        rest = argv[3:]
        allow, mx = False, 5
        while rest:
            o = rest.pop(0)
            if o == "--allow-state-format":
                allow = True
            elif o == "--max-report" and rest:
                mx = int(rest.pop(0))
            else:
                print("golden: unknown option %s" % o, file=sys.stderr)
                return 2
        return compare(argv[1], argv[2], allow, mx)
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
