"""Screens: the start screen, the loading screen, the main screen."""
