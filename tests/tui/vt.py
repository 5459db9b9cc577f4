"""A small terminal for the tests: what the app's output would leave on a screen.

It plays the bytes an app writes (the subset Textual and the preview use:
cursor moves, ``\\r``, ``\\n``, DECSC/DECRC, SGR colours, text, Sixel
pictures in DCS and Kitty's graphics protocol in APC) onto a grid of
cells and a picture of pixels, as xterm does:

* text written into a cell wipes the Sixel pixels of that cell, and so does
  ECH (``CSI n X``), which blanks cells without moving the cursor;
* a Sixel picture is placed at the cursor; one that reaches the screen's
  last row scrolls the screen by a line (xterm's VT340 rule), and so does
  ``\\n`` on the last row — :attr:`Terminal.scrolled` counts them;
* Kitty's pictures are drawn through their placeholder cells (U+10EEEE,
  a row and a column diacritic, the image id in the foreground colour).

Nothing here is the app's code: it decodes what was sent, independently.
"""

from __future__ import annotations

import base64
import io
import re

import numpy as np
from PIL import Image
from rich.cells import get_character_cell_size

PLACEHOLDER = chr(0x10EEEE)


def decode_sixel(body: str) -> tuple[np.ndarray, np.ndarray]:
    """The data of a DCS sixel string (after ``ESC P``, up to ST) → (rgb, painted) arrays."""
    m = re.match(r"([0-9;]*)q", body)
    assert m, f"not a sixel string: {body[:20]!r}"
    params = [int(p or 0) for p in m.group(1).split(";")] if m.group(1) else []
    transparent = len(params) > 1 and params[1] == 1
    i = m.end()
    width = height = 0
    if body.startswith('"', i):
        m2 = re.match(r'"(\d+);(\d+);(\d+);(\d+)', body[i:])
        assert m2, "bad raster attributes"
        width, height = int(m2.group(3)), int(m2.group(4))
        i += m2.end()
    colours: dict[int, tuple[int, int, int]] = {}
    pixels: dict[tuple[int, int], tuple[int, int, int]] = {}
    x = y = 0
    colour = 0
    n = len(body)
    while i < n:
        ch = body[i]
        if ch == "#":
            m3 = re.match(r"#(\d+)(?:;(\d+);(\d+);(\d+);(\d+))?", body[i:])
            reg = int(m3.group(1))
            if m3.group(2) is not None:
                assert m3.group(2) == "2", "only RGB colour definitions are decoded"
                colours[reg] = tuple(round(int(m3.group(k)) * 255 / 100) for k in (3, 4, 5))
            colour = reg
            i += m3.end()
            continue
        if ch == "!":
            m4 = re.match(r"!(\d+)(.)", body[i:])
            count, sym = int(m4.group(1)), m4.group(2)
            i += m4.end()
        elif "?" <= ch <= "~":
            count, sym = 1, ch
            i += 1
        elif ch == "$":
            x = 0
            i += 1
            continue
        elif ch == "-":
            x, y = 0, y + 6
            i += 1
            continue
        else:
            i += 1
            continue
        bits = ord(sym) - 63
        for dx in range(count):
            for r in range(6):
                if bits >> r & 1:
                    pixels[(x + dx, y + r)] = colours.get(colour, (0, 0, 0))
        x += count
    w = max([width] + [px + 1 for px, _ in pixels])
    h = max([height] + [py + 1 for _, py in pixels])
    if height:  # the raster attributes clip the picture (the last band's unused rows)
        h = height
    rgb = np.zeros((h, w, 3), dtype=np.uint8)
    painted = np.zeros((h, w), dtype=bool)
    for (px, py), c in pixels.items():
        if py < h and px < w:
            rgb[py, px] = c
            painted[py, px] = True
    if not transparent:
        painted[:] = True
    return rgb, painted


class Terminal:
    """Cells (text, foreground colour) and a pixel layer, fed with :meth:`feed`."""

    def __init__(self, cols: int, rows: int, cell=(10, 20)):
        self.cols, self.rows = cols, rows
        self.cw, self.ch = cell
        self.text = [[" "] * cols for _ in range(rows)]
        self.fg = [[None] * cols for _ in range(rows)]
        self.pixels = np.zeros((rows * self.ch, cols * self.cw, 3), dtype=np.uint8)
        self.painted = np.zeros((rows * self.ch, cols * self.cw), dtype=bool)
        self.x = self.y = 0
        self.saved = (0, 0)
        self.colour = None
        self.scrolled = 0
        self.sixels = 0
        self.kitty_images: dict[int, np.ndarray] = {}
        self.kitty_places: dict[int, tuple[int, int]] = {}
        self._kitty_chunks: dict[int, list[str]] = {}
        self._kitty_open: int | None = None

    # -- the screen ---------------------------------------------------------------

    def _scroll(self) -> None:
        self.scrolled += 1
        self.text = self.text[1:] + [[" "] * self.cols]
        self.fg = self.fg[1:] + [[None] * self.cols]
        self.pixels = np.roll(self.pixels, -self.ch, axis=0)
        self.pixels[-self.ch :] = 0
        self.painted = np.roll(self.painted, -self.ch, axis=0)
        self.painted[-self.ch :] = False

    def _put(self, ch: str) -> None:
        w = get_character_cell_size(ch)
        if w == 0:  # a combining mark joins the cell before it
            if self.x > 0:
                self.text[self.y][self.x - 1] += ch
            return
        if self.x >= self.cols:  # autowrap off (Textual): the last column is overwritten
            self.x = self.cols - 1
        self.text[self.y][self.x] = ch
        self.fg[self.y][self.x] = self.colour
        px, py = self.x * self.cw, self.y * self.ch
        self.painted[py : py + self.ch, px : px + self.cw * w] = False
        self.x += w

    def _sgr(self, params: str) -> None:
        p = [int(v) if v else 0 for v in params.split(";")] if params else [0]
        k = 0
        while k < len(p):
            if p[k] == 0 or p[k] == 39:
                self.colour = None
            elif p[k] == 38 and k + 4 < len(p) and p[k + 1] == 2:
                self.colour = (p[k + 2], p[k + 3], p[k + 4])
                k += 4
            elif p[k] in (38, 48) and k + 2 < len(p) and p[k + 1] == 5:
                k += 2
            elif p[k] == 48 and k + 1 < len(p) and p[k + 1] == 2:
                k += 4
            k += 1

    def _csi(self, params: str, final: str) -> None:
        if params.startswith(("?", ">", "<", "=")) or "$" in params:
            return
        nums = [int(v) if v else 0 for v in params.split(";")] if params else []
        if final in "Hf":
            r = (nums[0] if nums else 1) or 1
            c = (nums[1] if len(nums) > 1 else 1) or 1
            self.y, self.x = min(r, self.rows) - 1, min(c, self.cols) - 1
        elif final == "C":
            self.x = min(self.x + ((nums[0] if nums else 1) or 1), self.cols - 1)
        elif final == "D":
            self.x = max(self.x - ((nums[0] if nums else 1) or 1), 0)
        elif final == "A":
            self.y = max(self.y - ((nums[0] if nums else 1) or 1), 0)
        elif final == "B":
            self.y = min(self.y + ((nums[0] if nums else 1) or 1), self.rows - 1)
        elif final == "X":  # ECH: blank cells from the cursor on (text and pixels), no move
            n = min((nums[0] if nums else 1) or 1, self.cols - self.x)
            for x in range(self.x, self.x + n):
                self.text[self.y][x], self.fg[self.y][x] = " ", None
            px, py = self.x * self.cw, self.y * self.ch
            self.painted[py : py + self.ch, px : px + n * self.cw] = False
        elif final == "m":
            self._sgr(params)
        elif final == "J" and nums[:1] == [2]:
            self.text = [[" "] * self.cols for _ in range(self.rows)]
            self.painted[:] = False

    def _sixel(self, body: str) -> None:
        self.sixels += 1
        rgb, painted = decode_sixel(body)
        h, w = painted.shape
        py, px = self.y * self.ch, self.x * self.cw
        hh, ww = min(h, self.pixels.shape[0] - py), min(w, self.pixels.shape[1] - px)
        if hh > 0 and ww > 0:
            sel = painted[:hh, :ww]
            self.pixels[py : py + hh, px : px + ww][sel] = rgb[:hh, :ww][sel]
            self.painted[py : py + hh, px : px + ww] |= sel
        # xterm leaves the cursor on the picture's last row, at its left column; a picture
        # that reaches the last row of the screen scrolls it (by as many lines as it needs, and one)
        last = self.y + (h + self.ch - 1) // self.ch - 1
        k = max(0, last - (self.rows - 1) + 1)
        for _ in range(k):
            self._scroll()
        self.y = max(last - k, 0)

    def _apc(self, body: str) -> None:
        if not body.startswith("G"):
            return
        head, _, payload = body[1:].partition(";")
        keys = dict(kv.split("=", 1) for kv in head.split(",") if "=" in kv)
        action = keys.get("a", "t" if "m" not in keys or self._kitty_open is None else "")
        if action == "d":
            iid = int(keys.get("i", 0))
            self.kitty_images.pop(iid, None)
            self.kitty_places.pop(iid, None)
        elif action == "p":
            self.kitty_places[int(keys["i"])] = (int(keys["c"]), int(keys["r"]))
        elif "i" in keys and action in ("t", "T"):
            iid = int(keys["i"])
            assert keys.get("f") == "100", "only PNG transmissions are decoded"
            self._kitty_chunks[iid] = [payload]
            self._kitty_open = iid
            if keys.get("m", "0") == "0":
                self._kitty_done()
        elif self._kitty_open is not None:  # a continuation chunk
            self._kitty_chunks[self._kitty_open].append(payload)
            if keys.get("m", "0") == "0":
                self._kitty_done()

    def _kitty_done(self) -> None:
        iid = self._kitty_open
        data = base64.b64decode("".join(self._kitty_chunks.pop(iid)))
        self.kitty_images[iid] = np.asarray(Image.open(io.BytesIO(data)).convert("RGB"))
        self._kitty_open = None

    def feed(self, data: str) -> None:
        i, n = 0, len(data)
        while i < n:
            c = data[i]
            if c == "\x1b":
                nxt = data[i + 1 : i + 2]
                if nxt == "[":
                    m = re.compile(r"\x1b\[([0-9;?<>=$ ]*)([@-~])").match(data, i)
                    self._csi(m.group(1), m.group(2))
                    i = m.end()
                elif nxt in ("P", "_", "]"):
                    end = data.find("\x1b\\", i + 2)
                    bel = data.find("\x07", i + 2) if nxt == "]" else -1
                    if bel != -1 and (end == -1 or bel < end):
                        i = bel + 1
                        continue
                    assert end != -1, "an unterminated string"
                    body = data[i + 2 : end]
                    if nxt == "P":
                        self._sixel(body)
                    elif nxt == "_":
                        self._apc(body)
                    i = end + 2
                elif nxt == "7":
                    self.saved = (self.x, self.y)
                    i += 2
                elif nxt == "8":
                    self.x, self.y = self.saved
                    i += 2
                else:
                    i += 2
            elif c == "\r":
                self.x = 0
                i += 1
            elif c == "\n":
                if self.y == self.rows - 1:
                    self._scroll()
                else:
                    self.y += 1
                i += 1
            elif c < " ":
                i += 1
            else:
                self._put(c)
                i += 1

    # -- reading it -----------------------------------------------------------------

    def lines(self) -> list[str]:
        """The text on the screen, a string a row (placeholders and marks left out)."""
        return ["".join(cell[0] if cell[0] != PLACEHOLDER else " " for cell in row) for row in self.text]

    def picture(self) -> np.ndarray:
        """The pixels on the screen: Sixel pixels, and Kitty pictures through their placeholder cells."""
        out = self.pixels.copy()
        out[~self.painted] = 0
        from textual_image.renderable.tgp import _NUMBER_TO_DIACRITIC as marks

        index = {cp: k for k, cp in enumerate(marks)}
        for y, row in enumerate(self.text):
            for x, cell in enumerate(row):
                if not cell.startswith(PLACEHOLDER) or len(cell) < 3 or self.fg[y][x] is None:
                    continue
                r, g, b = self.fg[y][x]
                iid = r << 16 | g << 8 | b
                img = self.kitty_images.get(iid)
                if img is None or iid not in self.kitty_places:
                    continue
                cols, rows = self.kitty_places[iid]
                ir, ic = index[ord(cell[1])], index[ord(cell[2])]
                # the picture is scaled into the placement's cells; sizes here are exact
                sy, sx = img.shape[0] / (rows * self.ch), img.shape[1] / (cols * self.cw)
                ys = (np.arange(ir * self.ch, (ir + 1) * self.ch) * sy).astype(int)
                xs = (np.arange(ic * self.cw, (ic + 1) * self.cw) * sx).astype(int)
                ys, xs = np.clip(ys, 0, img.shape[0] - 1), np.clip(xs, 0, img.shape[1] - 1)
                out[y * self.ch : (y + 1) * self.ch, x * self.cw : (x + 1) * self.cw] = img[np.ix_(ys, xs)]
        return out
