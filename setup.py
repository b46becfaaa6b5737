"""Build of the Python package vmrheo (docs/python.md, "Build and install").

`pip install --no-build-isolation .` (or `python3 setup.py build_ext`) runs
CMake on this source tree to build the library's static core,
libvmrheo.a (target vmrheo_core_static, with the project's own compiler
flags: -O3 -ffp-contract=off, the SIMD dispatch), in build-pip/, then
compiles python/vmrheo/_core.c against the public headers and links it with
that archive and the core's system libraries (qhull_r, GSL, zlib, cJSON;
inih for Params.from_ini), found by pkg-config. The module is
self-contained: it needs no installed libvmrheo. Needs cmake, pkg-config
and the Debian packages of scripts/install-deps.sh.
"""
import os
import re
import shlex
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))


def project_version():
    with open(os.path.join(HERE, "CMakeLists.txt")) as f:
        m = re.search(r"project\(vmrheo VERSION ([0-9.]+)", f.read())
    return m.group(1) if m else "0.0.0"


def pkg_config(*args):
    return shlex.split(subprocess.check_output(["pkg-config"] + list(args), text=True))


class CMakeCoreBuildExt(build_ext):
    """Build libvmrheo.a with CMake first, then the extension against it."""

    def run(self):
        import numpy

        bdir = os.path.join(HERE, "build-pip")
        cfg = ["cmake", "-S", HERE, "-B", bdir, "-DCMAKE_BUILD_TYPE=Release", "-DVMR_BUILD_TESTS=OFF",
               "-DVMR_WITH_PYTHON=OFF", "-DVMR_MPI=OFF", "-DVMR_WITH_PLPLOT=OFF", "-DVMR_WITH_CAIRO=OFF",
               "-DVMR_WITH_HDF5=OFF"]
        subprocess.check_call(cfg)
        subprocess.check_call(["cmake", "--build", bdir, "--target", "vmrheo_core_static", "-j",
                               os.environ.get("JOBS", "2")])
        pkgs = ["qhull_r", "gsl", "zlib", "libcjson", "inih"]
        flags = pkg_config("--cflags", *pkgs)
        libs = pkg_config("--libs", *pkgs)
        for ext in self.extensions:
            ext.include_dirs += [os.path.join(HERE, "include"), numpy.get_include()]
            ext.include_dirs += [f[2:] for f in flags if f.startswith("-I")]
            ext.extra_objects = [os.path.join(bdir, "libvmrheo.a")]
            ext.library_dirs += [f[2:] for f in libs if f.startswith("-L")]
            ext.libraries += [f[2:] for f in libs if f.startswith("-l")] + ["m"]
            ext.extra_compile_args += ["-ffp-contract=off", "-fno-fast-math", "-std=c11"]
            ext.extra_link_args += ["-Wl,--exclude-libs,ALL"]
        super().run()


setup(
    name="vmrheo",
    version=project_version(),
    description="Sheared thermal vertex model of epithelial tissue: Python bindings of the vmrheo library",
    long_description=open(os.path.join(HERE, "docs", "python.md")).read()
    if os.path.exists(os.path.join(HERE, "docs", "python.md")) else "",
    long_description_content_type="text/markdown",
    python_requires=">=3.9",
    install_requires=["numpy", "pandas"],
    extras_require={"plot": ["matplotlib"], "hdf5": ["h5py"]},
    package_dir={"": "python"},
    packages=["vmrheo"],
    ext_modules=[Extension("vmrheo._core", ["python/vmrheo/_core.c"])],
    cmdclass={"build_ext": CMakeCoreBuildExt},
    zip_safe=False,
)
