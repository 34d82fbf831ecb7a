"""pip install . : builds the Python package `diskify` with CMake (the module _diskify and the
tools diskify-segment / diskify-cut that `python3 -m diskify.batch --isolate` runs).

Offline on Debian 12 (no build isolation: Debian's setuptools, wheel and pybind11-dev are used):
    scripts/install-deps.sh
    /usr/bin/python3 -m venv --system-site-packages .venv
    .venv/bin/python -m pip install --no-build-isolation .
Environment: DISKIFY_CMAKE_ARGS (extra CMake arguments), DISKIFY_BUILD_JOBS (default 2).
"""

import os
import pathlib
import shlex
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    """Configures, builds and installs the CMake component `python` into the wheel's folder."""

    def build_extension(self, ext):
        package_parent = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve().parent.parent
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build), "-G", "Ninja",
            "-DCMAKE_BUILD_TYPE=Release", "-DDISKIFY_BUILD_PYTHON=ON",
            "-DDISKIFY_BUILD_TESTS=OFF", f"-DPython3_EXECUTABLE={sys.executable}",
        ] + shlex.split(os.environ.get("DISKIFY_CMAKE_ARGS", ""))
        jobs = os.environ.get("DISKIFY_BUILD_JOBS", "2")
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", str(build), "-j", jobs, "--target", "diskify_python"],
                       check=True)
        subprocess.run(["cmake", "--install", str(build), "--component", "python", "--prefix",
                        str(package_parent)], check=True)


setup(
    name="diskify",
    version="0.1.0",
    description="Cut any mesh into topological disks and unwrap it into a UV atlas",
    packages=["diskify"],
    package_dir={"": "python"},
    ext_modules=[Extension("diskify._diskify", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.8",
    install_requires=["numpy"],
    extras_require={"batch": ["distributed"]},
    zip_safe=False,
)
