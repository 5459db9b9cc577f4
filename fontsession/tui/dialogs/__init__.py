"""Modal dialogs: import, export, transform, help."""
