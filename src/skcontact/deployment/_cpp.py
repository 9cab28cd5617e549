"""Where the C++ runtime's sources lie: a CMake project shipped inside the package.

The runtime (``cpp/`` next to this module: ``CMakeLists.txt``, ``include/skcontact/``,
``src/``, ``tools/``, ``tests/``) reads a deployment bundle and decides as
:class:`~skcontact.deployment.StreamingClassifier` does, one sample at a time, with a C++
class and a C API for libfranka or ROS 2 code (``docs/howto/cpp-runtime.md``).
"""

from __future__ import annotations

from pathlib import Path


def cpp_dir() -> Path:
    """The folder of the C++ runtime's CMake project (it holds ``CMakeLists.txt``).

    Build it with ``cmake -S "$(python -c 'import skcontact.deployment as d;
    print(d.cpp_dir())')" -B build && cmake --build build``, as one builds against the
    headers other packages ship.

    Examples
    --------
    >>> folder = cpp_dir()
    >>> (folder / "CMakeLists.txt").is_file(), (folder / "include" / "skcontact").is_dir()
    (True, True)
    """
    return Path(__file__).resolve().parent / "cpp"
