"""The side panels: key characters with their state, the weights, the revision history.

Each panel is handed plain data from the session (KeyChar, Revision) and
draws it; choosing a row posts the list's own ``OptionList`` messages,
which the main screen turns into session calls.
"""

from __future__ import annotations

from rich.text import Text
from textual.widgets import OptionList, Static
from textual.widgets.option_list import Option

BAR = "█"
PARTIAL = " ▏▎▍▌▋▊▉"


def bar(fraction: float, width: int) -> str:
    """A horizontal bar of ``fraction`` × ``width`` cells, in eighths."""
    eighths = int(round(max(0.0, min(1.0, fraction)) * width * 8))
    full, rest = divmod(eighths, 8)
    return (BAR * full + (PARTIAL[rest] if rest else "")).ljust(width)


def short_template(tid: str) -> str:
    """``roboto-slab-latin-400-normal`` → ``roboto-slab 400``."""
    parts = tid.replace("-latin", "").split("-")
    if len(parts) >= 3 and parts[-1] in ("normal", "italic"):
        name, weight, style = "-".join(parts[:-2]), parts[-2], parts[-1]
        return f"{name} {weight}{' it' if style == 'italic' else ''}"
    return tid


class KeyCharList(OptionList):
    """The session's key characters: ✓ used, ⚠ needs correction (with the reason)."""

    def show(self, key_chars, selected: str | None = None) -> None:
        self.clear_options()
        for kc in key_chars:
            if kc.state == "ok":
                used = f"✓ used as {kc.drawn_as}" if kc.drawn_as else "✓ used"
                prompt = Text.assemble((f" {kc.char} ", "bold"), (used, "green"))
            else:
                reason = kc.reason or "needs correction"
                prompt = Text.assemble(
                    (f" {kc.char} ", "bold"), ("⚠ needs correction", "yellow"), "\n   ", (reason, "dim yellow")
                )
            self.add_option(Option(prompt, id=f"kc-{ord(kc.char)}"))
        if key_chars:
            chars = [k.char for k in key_chars]
            self.highlighted = chars.index(selected) if selected in chars else 0

    @staticmethod
    def char_of(option_id: str | None) -> str | None:
        return chr(int(option_id[3:])) if option_id and option_id.startswith("kc-") else None


class WeightsPanel(Static):
    """The top templates for style and for skeleton, with bars, and the penalty J."""

    TOP = 4

    def show(self, revision) -> None:
        self._revision = revision
        if revision is None:
            self.update(Text("no weights yet", style="dim"))
            return
        width = max(self.size.width or 30, 20)
        name_w = max(min(width - 15, 22), 8)
        bar_w = max(width - name_w - 7, 3)
        t = Text()
        for title, weights in (("style", revision.skin_weights), ("skeleton", revision.skeleton_weights)):
            t.append(f"{title}\n", style="bold")
            top = sorted((weights or {}).items(), key=lambda kv: -kv[1])[: self.TOP]
            if not top:
                t.append("  —\n", style="dim")
            for tid, w in top:
                name = short_template(tid)
                name = name if len(name) <= name_w else name[: name_w - 1] + "…"
                t.append(f" {name:<{name_w}} ")
                t.append(bar(w, bar_w), style="cyan" if title == "style" else "magenta")
                t.append(f" {w:4.2f}\n")
        pen = revision.penalty
        t.append("penalty J = ", style="bold")
        t.append("—" if pen is None else f"{pen:.3f}")
        self.update(t)

    def on_resize(self, event) -> None:
        rev = getattr(self, "_revision", None)  # bars follow the panel's width
        if rev is not None:
            self.show(rev)


def short_message(msg: str) -> str:
    """``add A from lora-latin-400-normal.woff2`` → ``add A from lora-latin-400-normal``."""
    for ext in (".woff2", ".woff", ".otf", ".ttf", ".ufo"):
        msg = msg.replace(ext, "")
    return msg.replace("-latin-", "-")


class HistoryList(OptionList):
    """Every revision, newest first: its message and top template; ● marks the current one."""

    _shown = None

    def show(self, revisions, current: int | None) -> None:
        self._shown = (revisions, current)
        keep = self.highlighted_option.id if self.highlighted_option is not None else None
        self.clear_options()
        ids = []
        width = max((self.size.width or 30) - 2, 16)
        for rev in sorted(revisions, key=lambda r: -r.id):
            top = short_template(rev.top_templates[0]) if rev.top_templates else "—"
            mark = ("●", "bold green") if rev.id == current else (" ", "")
            head = f"{rev.id:>3} "
            room = width - 1 - len(head) - len(top) - 1
            msg = short_message(rev.message or "")
            msg = msg if len(msg) <= room else msg[: max(room - 1, 0)] + "…"
            prompt = Text.assemble(mark, (head, "bold"), msg.ljust(max(room, 0)), " ", (top, "dim"))
            self.add_option(Option(prompt, id=f"rev-{rev.id}"))
            ids.append(f"rev-{rev.id}")
        target = f"rev-{current}" if current is not None else keep
        if target in ids:
            self.highlighted = ids.index(target)

    def on_resize(self, event) -> None:
        if self._shown is not None:
            self.show(*self._shown)

    @staticmethod
    def revision_of(option_id: str | None) -> int | None:
        return int(option_id[4:]) if option_id and option_id.startswith("rev-") else None
