"""Dialogs: message boxes, column/unit mapping, export."""
