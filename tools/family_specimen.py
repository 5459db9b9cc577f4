"""Draw the four styles of an exported family, one line each (Pillow's FreeType), for looking at.

python tools/family_specimen.py DIR OUT.png
"""

from __future__ import annotations

import sys
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

STYLES = ("Regular", "Bold", "Italic", "BoldItalic")
LINES = ("Hamburgefonstiv HAVANA", "The quick brown fox jumps 0123", "agfy &?! minimum Typography")


def main(folder: str, out: str, size: int = 56) -> None:
    fonts = {s: next(Path(folder).glob(f"*-{s}.otf")) for s in STYLES}
    label = ImageFont.load_default()
    rows = [(s, line) for s in STYLES for line in LINES]
    h = int(size * 1.45)
    img = Image.new("L", (1500, 30 + h * len(rows)), 255)
    d = ImageDraw.Draw(img)
    y = 15
    for style, line in rows:
        font = ImageFont.truetype(str(fonts[style]), size)
        d.text((10, y + size // 2), style, fill=120, font=label)
        d.text((130, y), line, fill=0, font=font)
        y += h
    img.save(out)


if __name__ == "__main__":
    main(*sys.argv[1:3])
