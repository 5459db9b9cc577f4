"""The main screen: key characters, the glyph canvas, the weights, the history and the live preview.

Everything shown comes from a :class:`SessionView` read by the session
worker; everything changed goes to the worker as a Session call (one
revision each).  What the screen keeps itself is only what a person is
looking at: the key character on the canvas and the selection.
"""

from __future__ import annotations

from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import Screen
from textual.widgets import Footer, Header, OptionList, ProgressBar, Static

from fontsession.tui.canvas import GlyphCanvas, Selection
from fontsession.tui.dialogs.export_dialog import ExportDialog, ExportRequest
from fontsession.tui.dialogs.import_dialog import ImportDialog
from fontsession.tui.dialogs.transform_dialog import TransformDialog, TransformRequest
from fontsession.tui.panels import HistoryList, KeyCharList, WeightsPanel
from fontsession.tui.preview import FontPreview
from fontsession.tui.runner import SessionView


def _spec_chars(spec: str) -> str:
    """The characters a SPEC imports (for choosing what the canvas shows next)."""
    if len(spec) >= 2 and spec[1] == "=":
        return spec[0]
    return spec.rpartition(":")[2]


class MainScreen(Screen):
    BINDINGS = [
        Binding("a", "import", "Import", id="main.import"),
        Binding("e", "export", "Export", id="main.export"),
        Binding("ctrl+z", "undo", "Undo", id="main.undo"),
        Binding("ctrl+y", "redo", "Redo", id="main.redo"),
        Binding("t", "transform", "Transform", id="main.transform", show=False),
        Binding("delete", "remove", "Remove char", id="main.remove", show=False),
        Binding("z", "zoom_preview", "Preview", id="main.zoom", show=False),
        Binding("p", "sample_text", "Sample text", id="main.sample", show=False),
        Binding("g", "glyph_overview", "Glyphs", id="main.glyphs"),
        Binding("c", "compare", "Compare", id="main.compare"),
        Binding("r", "reimport", "Re-import saved files", id="main.reimport", show=False),
        Binding("R", "toggle_watch_mode", "Follow saves: auto / on r", id="main.watch_mode", show=False),
        # before the canvas's escape (clear the selection): a running job is stopped first
        Binding("escape", "cancel", "Cancel", id="main.cancel", priority=True, show=False),
        Binding("question_mark", "app.help", "Help", id="main.help"),
        Binding("q", "app.quit", "Quit", id="main.quit"),
    ]

    def __init__(self, opening: str = ""):
        super().__init__()
        self.opening = opening
        self.view: SessionView | None = None
        self.char: str | None = None  # the key character on the canvas
        self.saved: dict = {}  # path → Saved: files saved on disk, waiting for r (watch mode "key")

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="body"):
            with Vertical(id="left"):
                yield Static("key chars", classes="panel-title")
                yield KeyCharList(id="keychars")
            with Vertical(id="middle"):
                yield Static("", id="canvas-title")
                yield GlyphCanvas(id="canvas")
                yield Static("", id="selection")
            with Vertical(id="right"):
                yield Static("weights", classes="panel-title")
                yield WeightsPanel(id="weights")
                yield Static("history", classes="panel-title")
                yield HistoryList(id="history")
        yield ProgressBar(total=None, show_eta=False, id="progress")
        yield FontPreview(id="preview")
        yield Footer()

    def progress(self, done: int, total: int, message: str) -> None:
        """The first run's template conversion (or any long job that reports progress)."""
        bar = self.query_one("#progress", ProgressBar)
        bar.update(total=max(total, 1), progress=done)
        bar.display = done < total
        self.sub_title = f"{message or 'working'} {done}/{total}" if done < total else self.sub_title

    def on_mount(self) -> None:
        if self.view is None and self.opening:
            self.title = f"fontsession — {Path(self.opening).name}"
            self.sub_title = "opening…"

    def on_resize(self, event) -> None:
        self.set_class(self.size.width >= 120, "-wide")

    @property
    def runner(self):
        return self.app.runner

    # -- the session's state in -----------------------------------------------------------

    def apply(self, view: SessionView) -> None:
        """Show ``view`` (UI thread)."""
        if self.view is None:  # the session just opened: its sample text (later the screen's own)
            self.query_one(FontPreview).sample_text = view.sample_text
        self.view = view
        self.title = f"fontsession — {Path(view.path).name}"
        chars = [k.char for k in view.key_chars]
        if self.char not in chars:
            self.char = chars[0] if chars else None
        self.query_one(KeyCharList).show(view.key_chars, self.char)
        self.query_one(WeightsPanel).show(view.revision)
        self.query_one(HistoryList).show(view.revisions, view.current)
        self.query_one(FontPreview).show(view.current, view.glyphs, view.metrics)
        self._show_char()
        self.busy(None)
        follower = getattr(self.app, "follower", None)
        if follower is not None:
            follower.follow(view.path, view.sources)
        followed = {src.path for src in view.sources if src.followed}
        self.saved = {p: v for p, v in self.saved.items() if p in followed}

    def key_char(self):
        if self.view is None or self.char is None:
            return None
        return next((k for k in self.view.key_chars if k.char == self.char), None)

    def _show_char(self) -> None:
        kc = self.key_char()
        self.query_one(GlyphCanvas).show(kc)
        title = self.query_one("#canvas-title", Static)
        if kc is None:
            title.update("no key character yet — press a to import one")
            title.set_class(False, "warn")
            return
        variant = f" · {kc.variant}" if kc.variant else ""
        if kc.state == "ok":
            title.update(f"{kc.char}{variant} · used")
            title.set_class(False, "warn")
        else:
            title.update(f"{kc.char}{variant} · needs correction: {kc.reason or '?'}")
            title.set_class(True, "warn")

    def busy(self, label: str | None) -> None:
        view = self.view
        rev = "empty session" if view is None or view.current is None else f"revision {view.current}"
        if view is not None and view.warnings:
            rev += " · " + "; ".join(view.warnings)
        self.sub_title = f"{rev} · working: {label}…" if label else rev

    # -- lists ------------------------------------------------------------------------

    @on(OptionList.OptionHighlighted, "#keychars")
    def _char_highlighted(self, event: OptionList.OptionHighlighted) -> None:
        char = KeyCharList.char_of(event.option.id)
        if char and char != self.char:
            self.char = char
            self._show_char()

    @on(OptionList.OptionSelected, "#keychars")
    def _char_selected(self, event: OptionList.OptionSelected) -> None:
        self.query_one(GlyphCanvas).focus()

    @on(OptionList.OptionHighlighted, "#history")
    def _revision_highlighted(self, event: OptionList.OptionHighlighted) -> None:
        n = HistoryList.revision_of(event.option.id)
        view = self.view
        if n is None or view is None:
            return
        preview = self.query_one(FontPreview)
        if n == view.current:
            if preview.revision != n:
                preview.show(n, view.glyphs, view.metrics)
            return

        def read(s, n=n):
            return n, s.glyphs(n), s.font_metrics(n)

        def show(result):
            m, glyphs, metrics = result
            hist = self.query_one(HistoryList)
            if hist.highlighted_option is not None and HistoryList.revision_of(hist.highlighted_option.id) == m:
                preview.show(m, glyphs, metrics, note="enter checks it out")

        self.runner.submit(f"preview revision {n}", read, view=False, then=show)

    @on(OptionList.OptionSelected, "#history")
    def _revision_selected(self, event: OptionList.OptionSelected) -> None:
        n = HistoryList.revision_of(event.option.id)
        if n is not None and self.view is not None and n != self.view.current:
            self.runner.submit(f"check out {n}", lambda s: s.checkout(n))

    # -- canvas requests ------------------------------------------------------------------

    @on(GlyphCanvas.MoveRequested)
    def _move(self, event: GlyphCanvas.MoveRequested) -> None:
        sel: Selection = event.selection
        ch, dx, dy = event.char, event.dx, event.dy
        if sel.kind == "vertex":
            self.runner.submit(f"move {sel.name}", lambda s: s.move_vertex(ch, sel.name, dx, dy))
        else:
            self.runner.submit(
                f"move point {sel.contour}:{sel.index}", lambda s: s.move_point(ch, sel.contour, sel.index, dx, dy)
            )

    @on(GlyphCanvas.AssignRequested)
    def _assign(self, event: GlyphCanvas.AssignRequested) -> None:
        e = event
        self.runner.submit(f"assign to {e.element}", lambda s: s.assign(e.char, e.contour, e.start, e.end, e.element))

    @on(GlyphCanvas.SelectionChanged)
    def _selection(self, event: GlyphCanvas.SelectionChanged) -> None:
        hint = "click select · drag move · arrows nudge · tab vertex · shift-click stretch · s assign"
        self.query_one("#selection", Static).update(event.text or hint)

    # -- actions ------------------------------------------------------------------------

    def import_folder(self) -> Path:
        """Where the import dialog starts browsing: the session's folder."""
        return Path(self.view.path).parent if self.view else Path.cwd()

    def action_import(self) -> None:
        self.app.push_screen(ImportDialog(self.import_folder()), self._imported)

    def _imported(self, specs: list[str] | None) -> None:
        if not specs:
            return
        wanted = "".join(_spec_chars(s) for s in specs)

        def choose(_rev):
            # the canvas shows what was just imported — first what needs correction
            view = self.view
            if view is None:
                return
            fresh = [k for k in view.key_chars if k.char in wanted]
            fix = [k for k in fresh if k.state != "ok"]
            pick = (fix or fresh or [None])[0]
            if pick is not None and pick.char != self.char:
                self.char = pick.char
                self.query_one(KeyCharList).show(view.key_chars, self.char)
                self._show_char()
            if fix:
                self.notify(
                    f"{pick.char} needs correction: {pick.reason} — fix it on the canvas.",
                    severity="warning",
                    timeout=8,
                )

        self.runner.submit("import " + " ".join(specs), lambda s: s.add(list(specs)), then=choose)

    def action_export(self) -> None:
        view = self.view
        if view is None or view.current is None:
            self.notify("Nothing to export yet: import a key character first (a).", severity="warning")
            return
        hist = self.query_one(HistoryList)
        rev = HistoryList.revision_of(hist.highlighted_option.id) if hist.highlighted_option else None
        self.app.push_screen(ExportDialog(view.path, rev or view.current, [r.id for r in view.revisions]), self._export)

    def _export(self, req: ExportRequest | None) -> None:
        if req is None:
            return
        if req.every_revision:
            self.runner.submit(
                f"export every revision to {req.path}",
                lambda s: s.export_all(req.path, fmt=req.fmt),
                view=False,
                then=lambda paths: self.notify(f"{len(paths)} files written to {req.path}"),
            )
        else:
            self.runner.submit(
                f"export revision {req.revision}",
                lambda s: s.export(req.path, revision=req.revision),
                view=False,
                then=lambda p: self.notify(f"revision {req.revision} written to {p}"),
            )

    def action_cancel(self) -> None:
        """Stop the running import, edit or re-estimation (the session stays as it was); with
        nothing running, Escape clears the canvas's selection as it always has.  While the
        sample text is typed, Escape puts the one before back."""
        preview = self.query_one(FontPreview)
        if preview.editing:
            preview.stop_editing(keep=False)
            return
        label = self.runner.cancel()
        if label is not None:
            self.sub_title = f"cancelling {label}…"
            return
        canvas = self.query_one(GlyphCanvas)
        if self.focused is canvas:
            canvas.action_clear()

    def action_undo(self) -> None:
        if self.view is not None and not self.view.can_undo:
            self.notify("Nothing to undo.")
            return
        self.runner.submit("undo", lambda s: s.undo())

    def action_redo(self) -> None:
        if self.view is not None and not self.view.can_redo:
            self.notify("Nothing to redo.")
            return
        self.runner.submit("redo", lambda s: s.redo())

    def action_transform(self) -> None:
        kc = self.key_char()
        if kc is None:
            self.notify("Import a key character first (a).", severity="warning")
            return
        ch = kc.char

        def done(req: TransformRequest | None):
            if req is not None:
                self.runner.submit(
                    f"transform {ch}", lambda s: s.transform(ch, scale=req.scale, slant=req.slant, weight=req.weight)
                )

        self.app.push_screen(TransformDialog(ch), done)

    def action_remove(self) -> None:
        kc = self.key_char()
        if kc is None:
            return
        ch = kc.char
        self.runner.submit(f"remove {ch}", lambda s: s.remove([ch]))

    async def action_focus_canvas_then(self, action: str) -> None:
        canvas = self.query_one(GlyphCanvas)
        canvas.focus()
        await canvas.run_action(action)

    # -- the key characters' files, saved by another application (issue 21) -------------------

    def source_saved(self, saved) -> None:
        """A key character's file changed on disk: re-import it (watch mode ``auto``), or say so
        and wait for ``r`` (``key``)."""
        if saved.sha256 is None:
            self.notify(f"{saved.path.name} is gone — the session keeps {', '.join(saved.chars)} as it was", timeout=8)
            return
        if self.view is not None and self.view.watch_mode == "key":
            self.saved[saved.path] = saved
            self.notify(f"{saved.label} saved — press r to re-import", title="file saved", timeout=10)
            return
        self._reimport([saved])

    def _reimport(self, saved: list) -> None:
        for item in saved:
            self.saved.pop(item.path, None)

            def said(rev, item=item):
                if rev is None:
                    self.notify(f"{item.label}: already what the session holds")
                else:
                    self.notify(f"{item.label} re-imported: revision {rev.id}", title="file saved")

            self.runner.submit(f"re-import {item.label}", lambda s, p=item.path: s.reimport(p), then=said)

    def action_reimport(self) -> None:
        """Re-import the files saved since (watch mode ``key``), and any followed file that is not
        what its key character was read from."""
        from fontsession.session.watch import Saved

        pending = dict(self.saved)
        stale: dict = {}
        for src in self.view.sources if self.view is not None else []:
            if src.followed and src.path not in pending and src.stale():
                stale.setdefault(src.path, []).append(src.char)
        pending |= {p: Saved(p, tuple(chars), "") for p, chars in stale.items()}
        if not pending:
            self.notify("No key character's file has changed since it was read.")
            return
        self._reimport(list(pending.values()))

    def action_toggle_watch_mode(self) -> None:
        """A saved file re-imported at once, or on r (a setting of the session: no revision)."""
        if self.view is None:
            return
        mode = "key" if self.view.watch_mode == "auto" else "auto"
        said = "on r" if mode == "key" else "automatically"
        self.runner.submit(
            "set how saved files are followed",
            lambda s: s.set_watch_mode(mode),
            then=lambda _r: self.notify(f"A saved key character's file is re-imported {said}."),
        )

    # -- the glyph overview -------------------------------------------------------------

    def action_glyph_overview(self) -> None:
        """Every glyph of the current revision (read by the worker: how each was made needs
        the templates), then the overview screen."""
        from fontsession.tui.screens.overview import OverviewData, OverviewScreen

        view = self.view
        if view is None or view.current is None or not view.glyphs:
            self.notify("Nothing generated yet: import a key character first (a).", severity="warning")
            return
        start = self.char

        def read(s):
            n = s.current
            origins = s.glyph_origins(n)  # in the font's order
            if n == view.current:  # the glyphs on screen are that revision's: not read again
                return OverviewData(n, view.glyphs, view.metrics, origins, tuple(origins))
            return OverviewData(n, s.glyphs(n), s.font_metrics(n), origins, tuple(origins))

        def show(data):
            if self.app.screen is self:
                self.app.push_screen(OverviewScreen(data, start))

        self.runner.submit("read every glyph", read, view=False, then=show)

    # -- comparing revisions ------------------------------------------------------------

    def action_compare(self) -> None:
        """The current revision above, the one highlighted in the history below (or, with the
        current one highlighted, its parent)."""
        from fontsession.tui.screens.compare import CompareScreen, Shown

        view = self.view
        if view is None or view.current is None or len(view.revisions) < 2:
            self.notify("Nothing to compare yet: it takes two revisions.", severity="warning")
            return
        hist = self.query_one(HistoryList)
        chosen = HistoryList.revision_of(hist.highlighted_option.id) if hist.highlighted_option else None
        ids = [r.id for r in view.revisions]
        if chosen is None or chosen == view.current or chosen not in ids:
            parent = view.revision.parent if view.revision is not None else None
            others = [i for i in ids if i != view.current]
            chosen = parent if parent in others else min(others, key=lambda i: abs(i - view.current))
        messages = {r.id: r.message or "" for r in view.revisions}
        current = Shown(view.current, messages.get(view.current, ""), view.glyphs, view.metrics)
        self.app.push_screen(CompareScreen(current, chosen, messages, self.query_one(FontPreview).sample_text))

    # -- the sample text ----------------------------------------------------------------

    def action_sample_text(self) -> None:
        """Edit the preview's words in place (an input over its title line)."""
        if self.view is None:
            return
        self.query_one(FontPreview).edit_text()

    def action_sample_preset(self, index: int) -> None:
        from fontsession.tui.sample import PRESETS

        self._keep_sample_text(PRESETS[index][1])

    @on(FontPreview.SampleChosen)
    def _sample_chosen(self, event: FontPreview.SampleChosen) -> None:
        self._keep_sample_text(event.text)

    def _keep_sample_text(self, text: str | None) -> None:
        """Show ``text`` and keep it in the session (a setting: no revision)."""
        self.query_one(FontPreview).set_sample_text(text)
        self.runner.submit("keep the sample text", lambda s: s.set_sample_text(text), view=False)

    def action_zoom_preview(self) -> None:
        if self.maximized is not None:
            self.minimize()
        else:
            self.maximize(self.query_one(FontPreview))
