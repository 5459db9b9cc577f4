"""Draw five instances of a family's variable font (wght 400, 475, 550, 625, 700), one line each
(Pillow's FreeType, ``set_variation_by_axes``), for looking at kinks, jumps and flips.

python tools/variable_waterfall.py DIR OUT.png [TEXT]
"""

from __future__ import annotations

import sys
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

WEIGHTS = (400, 475, 550, 625, 700)


def main(folder: str, out: str, text: str = "Hamburgefonstiv", size: int = 96) -> None:
    vf = next(Path(folder).glob("*-VF.ttf"))
    label = ImageFont.load_default()
    h = int(size * 1.3)
    img = Image.new("L", (950, 20 + h * len(WEIGHTS)), 255)
    d = ImageDraw.Draw(img)
    for k, w in enumerate(WEIGHTS):
        font = ImageFont.truetype(str(vf), size)
        font.set_variation_by_axes([w])
        y = 10 + k * h
        d.text((10, y + size // 2), f"wght {w}", fill=120, font=label)
        d.text((90, y), text, fill=0, font=font)
    img.save(out)


if __name__ == "__main__":
    main(*sys.argv[1:])
