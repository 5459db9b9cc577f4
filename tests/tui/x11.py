"""A virtual X display for the tests: Xvfb, xterm windows on it, screenshots, and keys.

* :func:`ensure_tools` finds ``Xvfb``, ``xterm``, ``xwd`` and ``xwdtopnm``,
  and where they are missing installs the Debian packages that have them
  (``apt-get``, only as root); it returns why it could not, or None.
* :class:`Display` starts ``Xvfb`` on a display number it picks itself
  (``-displayfd``: no clash with another run), with a white root window so a
  terminal's window stands out; :meth:`Display.shot` is ``xwd -root |
  xwdtopnm`` read by Pillow; :meth:`Display.keys` types through the XTest
  extension (libXtst, with ctypes), at the pointer's window — a display
  with no window manager gives the keyboard to the window under the pointer.
"""

from __future__ import annotations

import ctypes
import functools
import io
import os
import shutil
import subprocess
import time

import numpy as np
from PIL import Image

TOOLS = ("Xvfb", "xterm", "xwd", "xwdtopnm")
#: the Debian packages of those tools, of the XTest library the keys go through and of xterm's
#: "fixed" font (only recommended by xvfb: not there where apt installs no recommendations)
PACKAGES = ("xvfb", "xterm", "x11-apps", "netpbm", "libxtst6", "xfonts-base")


#: where xfonts-base puts the alias of the "fixed" font
FIXED_FONT = "/usr/share/fonts/X11/misc/fonts.alias"


def _missing() -> list[str]:
    missing = [t for t in TOOLS if shutil.which(t) is None]
    return missing + ([] if os.path.exists(FIXED_FONT) else ["the fixed font"])


def _xtest_loads() -> bool:
    try:
        ctypes.CDLL("libX11.so.6")
        ctypes.CDLL("libXtst.so.6")
        return True
    except OSError:
        return False


def ensure_tools(timeout: float = 900.0) -> str | None:
    """None when everything is there (installed now if it was not), else the reason it is not."""
    if not _missing() and _xtest_loads():
        return None
    if shutil.which("apt-get") is None or os.geteuid() != 0:
        return f"needs {', '.join(_missing()) or 'libXtst'} (Debian: apt-get install {' '.join(PACKAGES)}); not root with apt-get here, so not installed"
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    install = ["apt-get", "install", "-y", "-q", *PACKAGES]
    try:
        done = subprocess.run(install, capture_output=True, text=True, env=env, timeout=timeout)
        if done.returncode != 0:  # the package lists may be missing or old: once more after an update
            subprocess.run(["apt-get", "update", "-q"], capture_output=True, env=env, timeout=timeout)
            done = subprocess.run(install, capture_output=True, text=True, env=env, timeout=timeout)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"apt-get install {' '.join(PACKAGES)} failed: {exc}"
    if done.returncode != 0 or _missing() or not _xtest_loads():
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or [""]
        return f"apt-get install {' '.join(PACKAGES)} failed ({done.returncode}): {tail[0]}"
    return None


@functools.cache
def _xlib():
    """libX11 and libXtst, with the signatures of the few calls used."""
    x11 = ctypes.CDLL("libX11.so.6")
    xtst = ctypes.CDLL("libXtst.so.6")
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    x11.XFlush.argtypes = [ctypes.c_void_p]
    x11.XStringToKeysym.restype = ctypes.c_ulong
    x11.XStringToKeysym.argtypes = [ctypes.c_char_p]
    x11.XKeysymToKeycode.restype = ctypes.c_ubyte
    x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
    xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
    xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int, ctypes.c_ulong]
    return x11, xtst


class Display:
    """An Xvfb screen of ``width`` × ``height`` pixels; a context manager (stops what it started)."""

    def __init__(self, width: int = 1100, height: int = 800):
        self.width, self.height = width, height
        self.procs: list[subprocess.Popen] = []
        self.name = ""
        self._x = None

    def __enter__(self) -> Display:
        read, write = os.pipe()
        server = subprocess.Popen(
            [
                "Xvfb",
                "-displayfd",
                str(write),
                "-screen",
                "0",
                f"{self.width}x{self.height}x24",
                "-nolisten",
                "tcp",
                "-wr",
            ],
            pass_fds=(write,),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(write)
        self.procs.append(server)
        number = b""
        deadline = time.monotonic() + 20
        with os.fdopen(read, "rb") as pipe:
            while not number.endswith(b"\n") and time.monotonic() < deadline:
                chunk = pipe.read(1)
                if not chunk:
                    break
                number += chunk
        if not number.strip():
            self.__exit__(None, None, None)
            raise RuntimeError("Xvfb did not start")
        self.name = f":{number.decode().strip()}"
        return self

    def __exit__(self, *exc) -> None:
        if self._x is not None:
            _xlib()[0].XCloseDisplay(self._x)
            self._x = None
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.terminate()
                try:
                    proc.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()

    @property
    def env(self) -> dict:
        return dict(os.environ, DISPLAY=self.name)

    def start(self, argv: list[str], env: dict | None = None, log=None) -> subprocess.Popen:
        """A program on this display (stopped with the display); its output to the file ``log``."""
        with open(log or os.devnull, "wb") as out:
            proc = subprocess.Popen(argv, env=dict(env or os.environ, DISPLAY=self.name), stdout=out, stderr=out)
        self.procs.insert(1, proc)  # stopped before the server
        return proc

    def shot(self) -> np.ndarray:
        """The whole screen, (height, width, 3) uint8: ``xwd -root | xwdtopnm``."""
        xwd = subprocess.run(
            ["xwd", "-root", "-silent", "-display", self.name], capture_output=True, check=True, timeout=20
        )
        pnm = subprocess.run(["xwdtopnm"], input=xwd.stdout, capture_output=True, check=True, timeout=20)
        return np.asarray(Image.open(io.BytesIO(pnm.stdout)).convert("RGB"))

    # -- the keyboard (XTest) ----------------------------------------------------------

    def _open(self):
        x11, xtst = _xlib()
        if self._x is None:
            self._x = x11.XOpenDisplay(self.name.encode())
            if not self._x:
                raise RuntimeError(f"cannot open display {self.name}")
        return x11, xtst, self._x

    def point(self, x: int, y: int) -> None:
        """Move the pointer to (x, y): the window there gets the keys."""
        x11, xtst, d = self._open()
        xtst.XTestFakeMotionEvent(d, -1, int(x), int(y), 0)
        x11.XFlush(d)

    def keys(self, *names: str) -> None:
        """Press and release each key, by X keysym name (``a``, ``Escape``, ``z``…)."""
        x11, xtst, d = self._open()
        for name in names:
            code = x11.XKeysymToKeycode(d, x11.XStringToKeysym(name.encode()))
            if not code:
                raise ValueError(f"no key for {name!r}")
            xtst.XTestFakeKeyEvent(d, code, 1, 0)
            xtst.XTestFakeKeyEvent(d, code, 0, 0)
            x11.XFlush(d)
            time.sleep(0.05)
