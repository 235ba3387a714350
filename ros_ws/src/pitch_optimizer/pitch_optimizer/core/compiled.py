"""CasADi functions compiled to machine code with the C compiler, cached on disk by their source.

CasADi generates C for a function; gcc compiles it to a shared library that ``ca.external``
loads. The library is named by a digest of the C source and the compiler flags, so a function
is compiled once per machine (the first solve of a model) and found again by every later
process; a changed model makes another source, hence another library. Libraries are
written under a temporary name and renamed when complete: an interrupted compilation leaves no
library that a later process would load.
"""
from __future__ import annotations

import hashlib
import os
import pathlib
import shutil
import subprocess
import tempfile

import casadi as ca

from pitch_model.core.files import publish

COMPILER_FLAGS = ("-O1", "-fPIC", "-shared")


def compiler_flags() -> tuple[str, ...]:
    """$PITCH_COMPILE_FLAGS (whitespace-separated), else :data:`COMPILER_FLAGS`. The flags name the
    library too, so libraries of other flags live side by side."""
    return tuple(os.environ["PITCH_COMPILE_FLAGS"].split()) if os.environ.get("PITCH_COMPILE_FLAGS") else COMPILER_FLAGS


def default_cache_directory() -> pathlib.Path:
    """$PITCH_COMPILE_CACHE, else $XDG_CACHE_HOME/pitch-sim (~/.cache/pitch-sim)."""
    if os.environ.get("PITCH_COMPILE_CACHE"):
        return pathlib.Path(os.environ["PITCH_COMPILE_CACHE"])
    return pathlib.Path(os.environ.get("XDG_CACHE_HOME") or pathlib.Path.home() / ".cache") / "pitch-sim"


def compiler() -> str | None:
    """The C compiler used (gcc, else cc), or None if there is none."""
    return shutil.which("gcc") or shutil.which("cc")


def _source(function: ca.Function) -> str:
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


def _library(function: ca.Function, source: str, directory: pathlib.Path, cc: str, flags) -> pathlib.Path:
    digest = hashlib.sha256("\0".join([source, cc, *flags]).encode()).hexdigest()[:20]
    return directory / f"{function.name()}_{digest}.so"


def missing(functions: list[ca.Function], directory: pathlib.Path, flags=None) -> list[str]:
    """Names of ``functions`` that :func:`compiled` would compile (not in ``directory`` yet)."""
    cc, flags = compiler() or "", flags or compiler_flags()
    return [f.name() for f in functions if not _library(f, _source(f), directory, cc, flags).exists()]


def compiled(functions: list[ca.Function], directory: pathlib.Path, flags=None) -> list[ca.Function]:
    """``functions`` compiled with the C compiler's ``flags`` (default :func:`compiler_flags`; in
    parallel, those not in ``directory`` yet) and loaded."""
    flags = flags or compiler_flags()
    directory.mkdir(parents=True, exist_ok=True)
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (gcc or cc) on PATH to compile the NLP's derivatives")
    jobs, libraries = [], []
    with tempfile.TemporaryDirectory(dir=directory) as work:
        for function in functions:
            source = _source(function)
            library = _library(function, source, directory, cc, flags)
            libraries.append(library)
            if library.exists():
                continue
            c_file = pathlib.Path(work) / f"{function.name()}.c"
            c_file.write_text(source)
            partial = pathlib.Path(work) / library.name
            jobs.append((subprocess.Popen([cc, *flags, str(c_file), "-o", str(partial)],
                                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT), partial, library))
        try:
            for process, partial, library in jobs:
                output = process.communicate()[0]
                if process.returncode:
                    raise RuntimeError(f"{cc} failed on {library.name}: {output.decode(errors='replace')[-2000:]}")
                publish(partial, library)
        finally:            # an error or an interrupt: stop the other compilations
            for process, _, _ in jobs:
                if process.poll() is None:
                    process.kill()
                    process.wait()
    return [ca.external(function.name(), str(library)) for function, library in zip(functions, libraries)]
