#!/usr/bin/env python3
"""Regenerate the seed corpora of the fuzz targets (tests/fuzz/corpus/*).

    python3 tests/fuzz/make_corpus.py build/vmrheo

Valid files come from the CLI itself (a prepared state, a checkpoint with its
metadata, `vmrheo config --defaults`) and from small hand-written CSV tables
in the layouts of docs/formats.md; every valid file then gets truncated
copies and copies with flipped bytes, chosen deterministically. State files
also get damaged copies whose checksum was recomputed, so that the reader's
checks behind the checksum see them too. Everything is a few KB. Inputs the fuzzers
found (regress_*: crashes, found_*: new coverage; docs/reliability.md) are left
alone.
"""
import os
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")


def write(target, name, data):
    if isinstance(data, str):
        data = data.encode()
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def flip(data, pos, mask=0x01):
    b = bytearray(data)
    b[pos % len(b)] ^= mask
    return bytes(b)


def variants(target, stem, ext, data, flips):
    """truncated and flipped copies of one valid file"""
    n = len(data)
    for frac, tag in ((0.5, "half"), (0.9, "most")):
        write(target, f"{stem}.trunc_{tag}{ext}", data[: int(n * frac)])
    write(target, f"{stem}.trunc_last{ext}", data[: n - 1])
    for pos in flips:
        write(target, f"{stem}.flip_{pos}{ext}", flip(data, pos, 0x04))


# ---------------------------------------------------------------- states
def fix_crc(b):
    b = bytearray(b)
    b[16:24] = struct.pack("<Q", len(b))
    b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])) & 0xFFFFFFFF)
    return bytes(b)


def records(b):
    """name -> (offset of the record header, type, count)"""
    out, pos = {}, 24
    for _ in range(struct.unpack_from("<I", b, 12)[0]):
        name = b[pos : pos + 16].split(b"\0")[0].decode()
        typ, _, count = struct.unpack_from("<IIQ", b, pos + 16)
        out.setdefault(name, (pos, typ, count))
        size = {1: 8, 2: 4, 3: 8, 4: 1}[typ]
        pos += 32 + count * size
    return out


def poke(b, rec, field_index, fmt, value):
    pos, typ, _ = records(b)[rec]
    size = struct.calcsize(fmt)
    b = bytearray(b)
    struct.pack_into(fmt, b, pos + 32 + field_index * size, value)
    return fix_crc(bytes(b))


def states(vmrheo, tmp):
    small = ["--set", "tissue.N=16", "--set", "prepare.time_hot=1", "--quiet"]
    subprocess.run([vmrheo, "prepare", *small, "--out", f"{tmp}/p"], check=True)
    subprocess.run([vmrheo, "prepare", *small, "--set", "tissue.A0=0.9,1.0,1.1", "--set", "shear.mode=stress",
                    "--set", "stress.convention=virial", "--out", f"{tmp}/q"], check=True)
    # a checkpoint with its metadata: a long run stopped by SIGTERM
    p = subprocess.Popen([vmrheo, "run", *small, "--set", "run.strain=0", "--set", "run.steps=100000000",
                          "--set", "run.checkpoint_every=100", "--set", "run.output_every=100",
                          "--out", f"{tmp}/c"])
    for _ in range(1000):
        if os.path.exists(f"{tmp}/c/checkpoint.prev.state"):
            break
        time.sleep(0.01)
    p.send_signal(signal.SIGTERM)
    p.wait()
    valid = {
        "prepared": open(f"{tmp}/p/prepared.state", "rb").read(),
        "stress_virial_3species": open(f"{tmp}/q/prepared.state", "rb").read(),
        "checkpoint": open(f"{tmp}/c/checkpoint.state", "rb").read(),
    }
    for name, data in valid.items():
        write("state", f"{name}.state", data)
        n = len(data)
        variants("state", name, ".state", data, [0, 9, 13, 17, 40, n // 2, n - 2])
        write("state", f"{name}.header_only.state", data[:24])
    for name in ("good", "truncated", "flipped", "version0", "badmagic", "badclock"):
        shutil.copy(os.path.join(ROOT, "tests", "data", f"{name}.state"),
                    os.path.join(CORPUS, "state", f"testdata_{name}.state"))
    # damaged behind a valid checksum: each reaches one check of the reader
    b = valid["prepared"]
    damaged = {
        "counts_inconsistent": poke(b, "counts", 0, "<i", 31),
        "cells_too_many": poke(poke(poke(poke(b, "N", 0, "<i", 50000000), "counts_c", 0, "<i", 50000000),
                                    "counts", 0, "<i", 100000000), "counts_e", 0, "<i", 150000000),
        "edge_out_of_range": poke(b, "ea", 3, "<i", 1000),
        "edge_negative": poke(b, "ecl", 0, "<i", -1),
        "nan_vertex": poke(b, "x", 5, "<d", float("nan")),
        "far_vertex": poke(b, "y", 2, "<d", 1e300),
        "species_out_of_range": poke(b, "species", 1, "<i", 7),
        "sides_too_many": poke(b, "cn", 0, "<i", 25),
        "image_huge": poke(b, "esx", 4, "<i", 2147483647),
        "box_zero": poke(b, "Lx", 0, "<d", 0.0),
        "offset_huge": poke(b, "offset", 0, "<d", 1e300),
        "dt_huge": poke(b, "dt", 0, "<d", 1e300),
        "gdot_huge": poke(b, "gdot", 0, "<d", -1.4e42),
        "noise_stream_reserved": poke(b, "noise_stream", 0, "<i", 2),
        "type_unknown": fix_crc(b[:40] + struct.pack("<I", 9) + b[44:]),
        "nrec_zero": fix_crc(b[:12] + struct.pack("<I", 0) + b[16:]),
        "nrec_large": fix_crc(b[:12] + struct.pack("<I", 10001) + b[16:]),
    }
    for name, data in damaged.items():
        write("state", f"crc_ok.{name}.state", data)
    active_states(vmrheo, tmp)


def active_states(vmrheo, tmp):
    """prepared states of the active models (docs/physics.md "Active tissues"): their parameter
    records and the records polarity / active_eta, valid and damaged"""
    small = ["--set", "tissue.N=16", "--set", "prepare.time_hot=1", "--quiet"]
    models = {"abp": ["--set", "active.model=abp", "--set", "active.v0=0.05", "--set", "active.Dr=0.5",
                      "--set", "active.distribution=length", "--set", "active.align=1"],
              "aoup": ["--set", "active.model=aoup", "--set", "active.T=1e-3", "--set", "active.tau=2"]}
    valid = {}
    for model, keys in models.items():
        subprocess.run([vmrheo, "prepare", *small, *keys, "--out", f"{tmp}/active_{model}"], check=True)
        valid[model] = open(f"{tmp}/active_{model}/prepared.state", "rb").read()
        write("state", f"active_{model}.state", valid[model])
        n = len(valid[model])
        variants("state", f"active_{model}", ".state", valid[model], [n // 3, n - 40])
    damaged = {
        "active_model_bad": poke(valid["abp"], "active_model", 0, "<i", 7),
        "polarity_nan": poke(valid["abp"], "polarity", 3, "<d", float("nan")),
        "polarity_inf": poke(valid["abp"], "polarity", 0, "<d", float("inf")),
        "active_eta_nan": poke(valid["aoup"], "active_eta", 5, "<d", float("nan")),
        "active_tau_negative": poke(valid["aoup"], "active_tau", 0, "<d", -1.0),
        "active_model_switched": poke(valid["abp"], "active_model", 0, "<i", 2),
    }
    for name, data in damaged.items():
        write("state", f"crc_ok.{name}.state", data)


# ---------------------------------------------------------------- configs
def configs(vmrheo):
    defaults = subprocess.run([vmrheo, "config", "--defaults"], check=True, capture_output=True).stdout
    write("config", "defaults.ini", defaults)
    variants("config", "defaults", ".ini", defaults, [0, 50, 400, len(defaults) // 2])
    for f in sorted(os.listdir(os.path.join(ROOT, "examples", "paper"))):
        if f.endswith(".ini"):
            data = open(os.path.join(ROOT, "examples", "paper", f), "rb").read()
            write("config", f"example_{f}", data)
            variants("config", f"example_{f[:-4]}", ".ini", data, [len(data) // 3])
    long_list = ", ".join("%.17g" % (1e-4 * 1.1 ** i) for i in range(64))
    small = {
        "minimal.ini": "[tissue]\nN = 64\n[run]\nsteps = 10\n",
        "every_section.ini": "[tissue]\nN=36\np0=3.8\nA0=0.8,1.2,1.0\nseed=0x10\n[prepare]\nT_hot=0.2\n"
                            "[dynamics]\nT=0\ndt=0.005\n[t1]\nthreshold=0.02\n[shear]\nmode=STRESS\nstress=0.01\n"
                            "[stress]\nconvention=virial\n[run]\nsteps=100\n[flowcurve]\nvalues=0.1,0.01\n"
                            "ramp=updown\n[relax]\np0=3.7,3.9\n[observe]\nframe_field=none\n[sweep]\nseeds=1,2\n",
        "long_list.ini": "[flowcurve]\nvalues = " + long_list + "\n[sweep]\nvalues = " + long_list + "\n",
        "crlf_bom_comments.ini": "\ufeff; comment\r\n[tissue] ; inline\r\nN = 64 ; sixty-four\r\n# hash\r\n"
                                 "p0 : 3.85\r\n",
        "continuation.ini": "[sweep]\np0 = 3.7,\n  3.8\n",
        "unknown_key.ini": "[tissue]\nNN = 1\n",
        "unknown_section.ini": "[tissues]\nN = 1\n",
        "bad_number.ini": "[tissue]\nN = 1e\n",
        "out_of_range.ini": "[tissue]\nN = 3\n",
        "not_integer.ini": "[tissue]\nN = 64.5\n",
        "nan.ini": "[dynamics]\nT = nan\n",
        "negative_seed.ini": "[tissue]\nseed = -1\n",
        "bad_choice.ini": "[shear]\nmode = rates\n",
        "list_too_long.ini": "[sweep]\nT = " + ",".join(["0.001"] * 65) + "\n",
        "empty_list_entries.ini": "[sweep]\nT = ,, 0.1 ,\n",
        "no_bracket.ini": "[tissue\nN = 64\n",
        "no_equals.ini": "[tissue]\nN 64\n",
        "empty_value.ini": "[tissue]\nN =\n",
        "no_section.ini": "N = 64\n",
        "overrides.ini": "tissue.N=64\nrun.steps=5\nshear.mode=stress\nsweep.seeds=1,2,3\n.x=1\nx.=1\n=\n",
        "validate_fails.ini": "[observe]\nhist_min = 1\nhist_max = 0\n[run]\nsteps = 0\nstrain = 0\n",
    }
    for name, text in small.items():
        write("config", name, text)


# ---------------------------------------------------------------- csv
FLOW_HEADER = ("point,control,direction,target,p0,T,seed,sigma,sigma_err,gdot,gdot_err,eta,eta_err,strain,"
               "steps,steady,reason,n_blocks,plateau,drift,t1_rate,frac_solid_perimeter,frac_solid_perimeter_err,"
               "frac_solid_stress,frac_solid_stress_err\n")


def csvs(tmp):
    flow = FLOW_HEADER + "".join(
        f"{i},rate,up,{g:.10g},3.85,0.0002,1,{0.01 + g:.10g},0.0004,{g:.10g},0,{(0.01 + g) / g:.10g},3.1,3,"
        f"300,{int(i != 2)},{'ok' if i != 2 else 'drift'},12,1,0.5,0.01,0.4,0.02,0.3,0.03\n"
        for i, g in enumerate((1e-4, 1e-3, 1e-2, 1e-1)))
    sweep = FLOW_HEADER + (
        "0,stress,-,0.004,3.7,0,1,0.004,0.0001,1.5e-05,2e-06,266.6,40,3,1000,1,ok,10,1,0.2,0,0.9,0.01,0.8,0.01\n"
        "1,stress,-,0.008,3.7,0,2,0.008,nan,2.2e-03,,3.63,nan,3,1000,0,too_short,3,0,nan,0,0.5,0.05,0.4,0.05\n")
    relax = ("p0,T,tau,tau_err,runs,runs_reached,cutoff,time\n"
             "3.7,0.0002,1200,150,4,4,0.3,1000\n3.8,0.0002,410,40,4,4,0.3,1000\n3.9,0.0002,88,9,4,4,0.3,1000\n")
    pstar = "T,pstar,pstar_err\n0,3.81,0.01\n0.0002,3.84,0.01\n0.0005,3.87,0.02\n0.001,3.9,0.02\n"
    tau = "p0,T,tau,tau_err,gdot_c\n3.7,0.0002,1200,150,0.001\n3.8,0.0002,410,40,0.003\n"
    timeseries = open(f"{tmp}/c/timeseries.csv.partial", "rb").read()
    valid = {"flowcurve": flow, "sweep": sweep, "relax": relax, "pstar": pstar, "tau": tau,
             "timeseries": timeseries.decode()}
    for name, text in valid.items():
        write("csv", f"{name}.csv", text)
        variants("csv", name, ".csv", text.encode(), [0, len(text) // 3, 2 * len(text) // 3])
    small = {
        "minimal.csv": "sigma,gdot\n0.01,0.001\n",
        "header_only.csv": "sigma,gdot,T\n",
        "empty.csv": "",
        "comments_blank.csv": "# made by hand\n\n  sigma , gdot \n# a comment row\n\n0.1,0.2\n   \n",
        "crlf_quoted.csv": "\"sigma\",\"gdot\",\"control\"\r\n\"0.01\",\"1e-3\",\"rate\"\r\n 2e-2 , 1e-2 ,stress\r\n",
        "missing_values.csv": "sigma,gdot,sigma_err,gdot_err\n0.01,0.001,,nan\n0.02,0.002,-nan,NaN\n",
        "non_finite.csv": "sigma,gdot\ninf,1\n1e999,1\n-inf,nan\n0x1p-3,1e-320\n",
        "not_numbers.csv": "sigma,gdot\nabc,1\n1.5.5,2\n\"\",3\n\",4\n",
        "too_many_columns.csv": "sigma,gdot\n1,2,3\n",
        "too_few_columns.csv": "sigma,gdot,T\n1,2\n",
        "duplicate_column.csv": "sigma,gdot,sigma\n1,2,3\n",
        "empty_column_name.csv": "sigma,,gdot\n1,2,3\n",
        "commas_only.csv": ",,,,\n,,,,\n",
        "nul_byte.csv": "sigma,gdot\n1,\0\n",
        "no_newline_at_end.csv": "sigma,gdot\n0.1,0.2",
        "single_column.csv": "tau\n1\n2\n\n3\n",
    }
    for name, text in small.items():
        write("csv", name, text)


def main():
    vmrheo = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "vmrheo"))
    # regress_* (crashes) and found_* (new coverage) are inputs the fuzzers found
    # (docs/reliability.md): kept as they are
    for t in ("state", "config", "csv"):
        d = os.path.join(CORPUS, t)
        for f in os.listdir(d) if os.path.isdir(d) else []:
            if not f.startswith(("regress_", "found_")):
                os.remove(os.path.join(d, f))
    with tempfile.TemporaryDirectory() as tmp:
        states(vmrheo, tmp)
        configs(vmrheo)
        csvs(tmp)
    total = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(CORPUS) for f in fs)
    count = sum(len(fs) for _, _, fs in os.walk(CORPUS))
    print(f"corpus: {count} files, {total} bytes")


if __name__ == "__main__":
    main()
