# SPDX-License-Identifier: GPL-3.0-or-later
"""Lazy import of the compiled core `_segrefine` from this package, with one clear message when it cannot load.

The module is built for one Python minor version (its file name says which, e.g. `cpython-311`): Blender 3.4 on
Debian bookworm runs Python 3.11, Blender 4.3 on trixie Python 3.13. Nothing here imports bpy.
"""
import glob
import importlib
import os
import re
import sys

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
_module = None
_override = None


class NativeModuleError(RuntimeError):
    """The compiled module is missing, built for another Python, or lacks a function the add-on needs."""


def built_python_versions(directory=_PACKAGE_DIR):
    """Python versions ("3.11", ...) that the `_segrefine*.so` files in `directory` were built for."""
    versions = []
    for path in sorted(glob.glob(os.path.join(directory, "_segrefine*.so"))):
        match = re.search(r"cpython-(\d)(\d+)", os.path.basename(path))
        if match:
            versions.append("%s.%s" % match.groups())
    return versions


def running_python_version():
    return "%d.%d" % sys.version_info[:2]


def load_error_message(directory=_PACKAGE_DIR, cause=None):
    """The one message the user sees when the module does not load."""
    running = running_python_version()
    built = built_python_versions(directory)
    if not built:
        message = ("segrefine: the compiled module _segrefine is missing from %s; build it (scripts/build.sh) or "
                   "install a package made for Python %s" % (directory, running))
    elif running not in built:
        message = ("segrefine: the compiled module was built for Python %s, but this Blender runs Python %s; install "
                   "the segrefine package made for Python %s" % (", ".join(built), running, running))
    else:
        message = "segrefine: the compiled module for Python %s failed to load" % running
    if cause is not None:
        message += " (%s)" % cause
    return message


def set_module(module):
    """Use `module` instead of the compiled one (tests); None restores the compiled module."""
    global _override
    _override = module


def get():
    """The compiled module, imported on first use. Raises NativeModuleError with a readable message."""
    global _module
    if _override is not None:
        return _override
    if _module is None:
        try:
            _module = importlib.import_module("._segrefine", __package__) if __package__ else \
                importlib.import_module("_segrefine")
        except ImportError as error:
            raise NativeModuleError(load_error_message(cause=error)) from error
    return _module


def require(function_name):
    """The compiled function `function_name`, or NativeModuleError saying that this build lacks it."""
    module = get()
    function = getattr(module, function_name, None)
    if function is None:
        raise NativeModuleError("segrefine: this build of the compiled module has no %s() (version %s); rebuild it"
                                % (function_name, getattr(module, "__version__", "?")))
    return function


def cancelled_exception():
    """The exception class the core raises when the progress callback returns False."""
    try:
        return getattr(get(), "Cancelled", _Cancelled)
    except NativeModuleError:
        return _Cancelled


class _Cancelled(Exception):
    """Stand-in for _segrefine.Cancelled when the module does not define it."""


def is_available():
    try:
        get()
        return True
    except NativeModuleError:
        return False


def describe():
    """One line for the panel: which module is loaded, for which Python."""
    try:
        module = get()
    except NativeModuleError as error:
        return str(error)
    return "core %s, Python %s" % (getattr(module, "__version__", "?"), getattr(module, "python_version", "?"))

