"""``fontsession bench sheet``: generated alphabets from "A" and from "AKMg" above the true
font's alphabet, for four held-out templates.
"""

from __future__ import annotations

from pathlib import Path

from .common import (
    DEFAULT_PAPER_TIME,
    EXAMPLE_SETS,
    LETTERS,
    SHEET_TEMPLATES,
    Bench,
    glyph_image,
    log_line,
    pick,
)


def _draw_line(img, draw, glyphs, x: float, baseline: float, px: float, top: float, bottom: float, gap: float = 0.08):
    """Draw (contours, advance, colour) glyphs left to right; returns the x reached."""
    from PIL import Image

    for contours, advance, colour in glyphs:
        mask, off = glyph_image(contours, px, top, bottom)
        if mask is not None:
            solid = Image.new("RGB", mask.size, colour)
            img.paste(solid, (int(round(x + off)), int(round(baseline - top * px))), mask)
        x += max(advance, 0.2) * px + gap * px
    return x


def run_sheet(
    bench: Bench,
    out: Path,
    *,
    limit=None,
    solver="fast",
    paper_time=DEFAULT_PAPER_TIME,
    example_sets=EXAMPLE_SETS,
    px: float = 30.0,
) -> dict:
    from PIL import Image, ImageDraw, ImageFont

    from ..errors import FontsessionError

    ids = pick(bench, bench.ids, limit or 4, SHEET_TEMPLATES)
    top, bottom = 1.35, -0.4
    line_h = (top - bottom) * px + 6
    label_h = 16
    blocks = []
    for tid in ids:
        held = bench.held_out(tid)
        lines = []
        for chars in example_sets:
            try:
                gen = bench.generate(tid, chars, solver, paper_time, held)
            except FontsessionError as exc:
                lines.append((f"from {chars}: FAILED {exc}", []))
                continue
            glyphs = []
            for ch in LETTERS:
                g = gen.glyphs.get(ch)
                if g is None:
                    continue
                glyphs.append((g.contours, g.advance, (200, 40, 30) if g.example else (20, 20, 20)))
            top3 = ", ".join(f"{t} {w:.2f}" for t, w in gen.top_templates(3))
            lines.append((f"generated from {chars} ({solver}; examples in red) - blend: {top3}", glyphs))
        truth = []
        for ch in LETTERS:
            got = bench.real_contours(tid, ch)
            if got is not None:
                truth.append((got[0], got[1], (30, 70, 160)))
        lines.append((f"{tid}: the true font", truth))
        blocks.append((tid, lines))
        log_line(f"sheet: {tid}")
    width = 0
    for _, lines in blocks:
        for _, glyphs in lines:
            width = max(width, int(sum(max(a, 0.2) * px + 0.08 * px for _, a, _ in glyphs)))
    width += 40
    height = int(sum(len(lines) * (line_h + label_h) + 18 for _, lines in blocks)) + 30
    img = Image.new("RGB", (width, height), "white")
    draw = ImageDraw.Draw(img)
    try:
        font = ImageFont.load_default(size=13)
    except TypeError:
        font = ImageFont.load_default()
    draw.text(
        (20, 6),
        f"fontsession bench sheet: held-out templates, generated above, truth below ({px:g} px per cap)",
        fill=(0, 0, 0),
        font=font,
    )
    y = 30.0
    for _tid, lines in blocks:
        for label, glyphs in lines:
            draw.text((20, y), label, fill=(90, 90, 90), font=font)
            y += label_h
            baseline = y + top * px
            for level, shade in ((0.0, (190, 190, 190)), (1.0, (225, 225, 225))):
                yy = baseline - level * px
                draw.line([(20, yy), (width - 20, yy)], fill=shade, width=1)
            _draw_line(img, draw, glyphs, 20.0, baseline, px, top, bottom)
            y += line_h
        y += 18
        draw.line([(10, y - 10), (width - 10, y - 10)], fill=(120, 120, 120), width=1)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return {
        "measure": "sheet",
        "output": str(out),
        "templates": ids,
        "examples": list(example_sets),
        "solver": solver,
        "size": [width, height],
    }
