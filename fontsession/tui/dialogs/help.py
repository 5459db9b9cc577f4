"""The help screen (``?``): the screen, the keys, the mouse."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Markdown

HELP = """\
# fontsession

Import a key character, see the font it implies, correct it, add another.
Every change is one revision, saved in the session file at once.

| key | does |
|---|---|
| `a` | import key characters (`FONTFILE:CHARS`, `CHAR=FILE.svg`) |
| `e` | export a revision (OTF, TTF, UFO, PNG, SVG), or all |
| `ctrl+z` | undo |
| `ctrl+y` | redo |
| `t` | transform the key character (scale, slant, weight) |
| `delete` | remove the key character |
| `z` | the preview full screen (again: back) |
| `p` | the preview's sample text: type it (`↑` `↓` presets, `enter` keep, `escape` back) |
| `g` | the glyph overview: every glyph, how it was made (● example, blended, + composite, ↓ borrowed); `enter` shows one large with its templates, `a` imports it as a key character |
| `c` | compare revisions: the current one above, the one highlighted in the history below (`↑` `↓` another, `o` checks it out, `escape` back) |
| `r` | re-import the key characters whose files were saved in another application (Inkscape, a font editor) |
| `R` | a saved file: re-imported at once, or only on `r` (kept in the session) |
| `ctrl+p` | every command |
| `?` | this help |
| `q` | quit (nothing is lost: the session is saved) |

**On the canvas** (click it, or `tab` to it):

| | |
|---|---|
| click | select the nearest outline point, skeleton vertex or edge |
| drag | move it, the outline (a point) or the skeleton (a vertex) following the pointer; one revision on release |
| arrows | nudge the selection (1% of the em; with `shift` ×10) |
| `tab` | next skeleton vertex (`shift+tab`: previous) |
| `w` | next skeleton edge |
| click, then shift-click (or ctrl-click) | select a stretch of outline |
| `s` | assign the stretch to the chosen vertex or edge |
| `escape` | stop the running import or re-estimation (the session stays as it was); else clear the selection |

Colours: the outline is coloured by correspondence, as `fontsession inspect`
draws it — blue–green where it belongs to a skeleton vertex (serifs,
terminals, joints), red–orange where it belongs to an edge (stroke sides),
grey where it is unknown. The skeleton is drawn in blue, the selection in
yellow.

**History**: select a revision to preview it, `enter` to check it out.
"""


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,q,question_mark", "dismiss", "Close")]

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="dialog"):
            yield Markdown(HELP)

    def action_dismiss(self) -> None:
        self.dismiss(None)
