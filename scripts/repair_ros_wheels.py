"""Repair the CMake exports of the ROS 2 Jazzy PyPI wheels inside a virtual environment.

Why: the ``ros-jazzy-*`` wheels are built in a manylinux container whose Python lives in
``/opt/python/cp311-cp311``. Their exported CMake targets (for example
``share/std_msgs/cmake/export_std_msgs__rosidl_generator_pyExport.cmake``) hard-code that
prefix as INTERFACE_INCLUDE_DIRECTORIES for the Python and numpy headers, so building any
interface package that depends on them fails ("imported target includes non-existent path").
This rewrites those two paths to the real header directories of the running interpreter.
Only files inside the given virtual environment are touched; running it twice is harmless.

Usage: python repair_ros_wheels.py VENV_DIR
"""
import pathlib
import sys
import sysconfig

import numpy

BROKEN_PREFIX = "/opt/python/cp311-cp311"


def repairs() -> dict[str, str]:
    """The broken header paths and the real ones that replace them."""
    return {
        f"{BROKEN_PREFIX}/include/python3.11": sysconfig.get_paths()["include"],
        f"{BROKEN_PREFIX}/lib/python3.11/site-packages/numpy/_core/include": numpy.get_include(),
    }


def repair(venv: pathlib.Path) -> int:
    """Rewrite every CMake file under ``venv`` that names the broken prefix; return the count."""
    fixed = 0
    table = repairs()
    for path in venv.rglob("*.cmake"):
        text = path.read_text(errors="surrogateescape")
        if BROKEN_PREFIX not in text:
            continue
        for broken, real in table.items():
            text = text.replace(broken, real)
        # A new file renamed over the old: an installer's hard link to its cache keeps the original.
        partial = path.with_name(path.name + ".partial")
        partial.write_text(text, errors="surrogateescape")
        partial.replace(path)
        fixed += 1
    return fixed


if __name__ == "__main__":
    count = repair(pathlib.Path(sys.argv[1]))
    print(f"[setup] repaired {count} CMake export file(s) of the ROS wheels", file=sys.stderr)
