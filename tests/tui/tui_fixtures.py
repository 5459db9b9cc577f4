"""Helpers of the app tests: the fonts they import, opening the app, waiting for the session worker."""

from helpers import FONTS

from fontsession.tui.app import FontsessionApp

LORA = FONTS / "lora-latin-400-normal.woff2"
ROBOTO = FONTS / "roboto-latin-400-normal.woff2"


def open_app(path, env) -> FontsessionApp:
    return FontsessionApp(path, templates=env["templates"], cache=env["cache"])


async def settle(pilot) -> None:
    """Until every queued Session call has run and the screen has shown its result."""
    app = pilot.app
    await app.runner.wait_idle()
    others = [w for w in app.workers if w.group != "session"]
    if others:
        await app.workers.wait_for_complete(others)
    await pilot.pause()
