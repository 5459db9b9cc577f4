"""Screens: the start screen and the main screen."""
